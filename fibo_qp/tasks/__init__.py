"""fibo_qp's own kinematic tasks, written like mink's (``compute_error``, ``compute_jacobian``)."""

from fibo_qp.tasks.plane_task import PlaneTask

__all__ = ["PlaneTask"]
