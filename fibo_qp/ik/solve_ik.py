"""A drop-in ``mink.solve_ik``: the same signature, problem and result, assembled into preallocated arrays.

:func:`solve_ik` takes any mink tasks and limits. It assembles the tasks it recognises from one Jacobian per frame
(:mod:`fibo_qp.ik.objective`) and the joint-range and joint-velocity limits as a box (:mod:`fibo_qp.ik.limits`),
hands every other task and limit to mink's own ``compute_qp_residual`` / ``compute_qp_objective`` /
``compute_qp_inequalities``, and calls DAQP directly (the other solvers through qpsolvers, as mink does)::

    import mink
    from fibo_qp.ik import solve_ik

    v = solve_ik(configuration, [frame_task, posture_task, mink.ComTask(cost=1.0)], dt, "daqp", limits=limits)
    configuration.integrate_inplace(v, dt)

The problem is mink's (tests compare with ``mink.solve_ik`` at every step of long runs, to 1e-8 rad/s); the
buffers live in an :class:`IKProblem` kept per configuration, which a caller may also hold and call itself
(:class:`~fibo_qp.ik.qp_ik.QPInverseKinematics` does).
"""

from __future__ import annotations

import logging
import weakref
from collections.abc import Sequence
from typing import Any

import mink
import numpy as np
from mink.exceptions import NoSolutionFound
from mink.tasks import BaseTask

from fibo_qp.ik.box_qp import BoxQP
from fibo_qp.ik.limits import Bounds
from fibo_qp.ik.objective import Objective

_MINK_LOGGER = logging.getLogger("mink")


class IKProblem:
    """The preallocated QP of one configuration: its objective, its bounds and its solver buffers.

    Args:
        configuration: The mink configuration (its model and data are those of every solve).
    """

    def __init__(self, configuration: mink.Configuration):
        self.configuration = configuration
        self.data = configuration.data
        self.objective = Objective(configuration)
        self.bounds = Bounds(configuration.model)
        self._default = self.bounds.default_limits()
        self._qps: dict[tuple[Any, ...], BoxQP] = {}
        self.qp: BoxQP | None = None

    def qp_for(self, solver: str, options: dict[str, Any] | None = None, check: bool = False) -> BoxQP:
        """The QP buffers for ``solver`` with the solver keyword arguments ``options`` (made once, see BoxQP)."""
        key = (solver, None if options is None else tuple(sorted(options.items())), check)
        qp = self._qps.get(key)
        if qp is None:
            qp = self._qps[key] = BoxQP(self.configuration.model.nv, solver, options=options, check=check)
        return qp

    def build(
        self,
        qp: BoxQP,
        tasks: Sequence[BaseTask],
        dt: float,
        damping: float,
        limits: Sequence[mink.Limit] | None,
        constraints: Sequence[mink.Task] | None = None,
    ) -> None:
        """Write mink's QP (``mink.build_ik``) at the configuration's current q into ``qp``."""
        self.objective.assemble(tasks, damping, qp)
        self.bounds.assemble(self.configuration, self._default if limits is None else limits, dt, qp)
        if constraints:
            self._equalities(qp, constraints)
        else:
            qp.A = qp.b = None

    def _equalities(self, qp: BoxQP, constraints: Sequence[mink.Task]) -> None:
        """mink's equality rows: J Δq = −α e for each constraint task."""
        cfg = self.configuration
        qp.A = np.ascontiguousarray(np.vstack([t.compute_jacobian(cfg) for t in constraints]))
        qp.b = np.ascontiguousarray(np.hstack([-t.gain * t.compute_error(cfg) for t in constraints]))

    def solve_dq(
        self,
        qp: BoxQP,
        tasks: Sequence[BaseTask],
        dt: float,
        damping: float,
        limits: Sequence[mink.Limit] | None,
        constraints: Sequence[mink.Task] | None = None,
    ) -> bool:
        """Build and solve the QP; Δq [rad] lands in ``qp.x``.

        Returns:
            Whether the solver found a finite solution (``qp.status`` says more).
        """
        self.build(qp, tasks, dt, damping, limits, constraints)
        self.qp = qp
        return qp.solve()


_PROBLEMS: weakref.WeakKeyDictionary[mink.Configuration, IKProblem] = weakref.WeakKeyDictionary()


def problem_for(configuration: mink.Configuration) -> IKProblem:
    """The :class:`IKProblem` of ``configuration`` (made at its first solve, dropped with it)."""
    problem = _PROBLEMS.get(configuration)
    if problem is None or problem.data is not configuration.data:
        problem = _PROBLEMS[configuration] = IKProblem(configuration)
    return problem


def solve_ik(
    configuration: mink.Configuration,
    tasks: Sequence[BaseTask],
    dt: float,
    solver: str,
    damping: float = 1e-12,
    safety_break: bool = False,
    limits: Sequence[mink.Limit] | None = None,
    constraints: Sequence[mink.Task] | None = None,
    **kwargs: Any,
) -> np.ndarray:
    """Solve the differential inverse kinematics problem: :func:`mink.solve_ik`, faster.

    Args:
        configuration: Robot configuration.
        tasks: Kinematic tasks (any mink ``BaseTask``).
        dt: Integration timestep [s].
        solver: QP solver (``"daqp"`` is called directly, any other through qpsolvers).
        damping: Levenberg-Marquardt damping added to the Hessian's diagonal [cost].
        safety_break: If True, raise when the configuration is outside its limits (mink's ``check_limits``).
        limits: Limits to enforce; None: the model's configuration limit; ``[]``: none.
        constraints: Tasks enforced as equality constraints.
        kwargs: Keyword arguments for the QP solver (with any, DAQP too goes through qpsolvers).

    Returns:
        Velocity v = Δq / dt in tangent space [rad/s], shape (nv,).

    Raises:
        NotWithinConfigurationLimits: The configuration is outside its limits and ``safety_break`` is True.
        NoSolutionFound: The QP solver found no solution.
    """
    if safety_break or _MINK_LOGGER.isEnabledFor(logging.DEBUG):  # else check_limits has no effect
        configuration.check_limits(safety_break=safety_break)
    problem = problem_for(configuration)
    qp = problem.qp_for(solver, kwargs)
    if not problem.solve_dq(qp, tasks, dt, damping, limits, constraints):
        raise NoSolutionFound(solver)
    v: np.ndarray = qp.x / dt
    return v
