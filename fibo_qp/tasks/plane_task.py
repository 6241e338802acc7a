"""Plane task: the signed distance of a frame to a plane, one row."""

from __future__ import annotations

import mujoco
import numpy as np
import numpy.typing as npt
from mink import Configuration
from mink.constants import FRAME_TO_COUNT_ATTR, FRAME_TO_ENUM, FRAME_TO_JAC_FUNC, FRAME_TO_POS_ATTR
from mink.exceptions import InvalidFrame, InvalidTarget, TargetNotSet, TaskDefinitionError
from mink.tasks import Task


class PlaneTask(Task):
    """Regulate the signed distance of a frame's origin to a plane.

    With the plane through the point ``o`` [m, world] with unit normal ``n`` (pointing from the surface toward the
    pen), and the frame origin at ``p(q)`` [m, world], the task error (e = current − target) and its Jacobian are::

        e(q) = n·(p(q) − o) − d*    [m], shape (1,)
        J(q) = nᵀ · ∂p/∂q           [m/rad], shape (1, nv)

    where ``d*`` is the target distance [m] (0: on the plane; > 0: above it). As for every mink task, the QP
    drives J·Δq ≈ −α·e with the cost ``cost`` [cost/m].

    Args:
        frame_name: Name or id of the frame, typically the pen site.
        frame_type: ``"body"``, ``"geom"`` or ``"site"``.
        cost: Task cost [cost/m], a non-negative scalar or shape (1,).
        gain: Task gain α in [0, 1].
        lm_damping: Levenberg-Marquardt damping of the task (unitless, mink's meaning).

    Raises:
        TaskDefinitionError: An unknown frame type, or a bad cost.

    Attributes:
        frame_name: Name or id of the frame, typically the pen site.
        frame_type: ``"body"``, ``"geom"`` or ``"site"``.
        point: A point ``o`` of the plane [m, world], shape (3,), or None before :meth:`set_plane`.
        normal: Unit normal ``n`` of the plane, shape (3,), or None before :meth:`set_plane`.
        target_distance: Target signed distance ``d*`` [m].
        offset: n·o [m], so that the distance of p is n·p − offset.

    Example:

    .. code-block:: python

        plane_task = PlaneTask("pen_tip", "site", cost=10.0)
        plane_task.set_plane(point=[0.19, 0.0, 0.0], normal=[0.0, 0.0, 1.0])
        plane_task.set_target(0.0)  # on the plane
    """

    k: int = 1
    point: np.ndarray | None
    normal: np.ndarray | None

    def __init__(
        self,
        frame_name: str | int,
        frame_type: str,
        cost: npt.ArrayLike,
        gain: float = 1.0,
        lm_damping: float = 0.0,
    ):
        super().__init__(cost=np.zeros((self.k,)), gain=gain, lm_damping=lm_damping)
        if frame_type not in FRAME_TO_ENUM:
            raise TaskDefinitionError(
                f"{self.__class__.__name__} frame_type must be one of {tuple(FRAME_TO_ENUM)}, got {frame_type!r}"
            )
        self.frame_name = frame_name
        self.frame_type = frame_type
        self.point = None
        self.normal = None
        self.target_distance = 0.0
        self.offset = 0.0
        self._model: mujoco.MjModel | None = None
        self._frame_id = -1
        self._jacp: np.ndarray = np.zeros((3, 0))  # (3, nv) [m/rad], scratch
        self.set_cost(cost)

    def set_cost(self, cost: npt.ArrayLike) -> None:
        """Set the task cost [cost/m].

        Args:
            cost: A non-negative scalar, or a vector of shape (1,).

        Raises:
            TaskDefinitionError: The cost has another shape, or is negative.
        """
        cost = np.atleast_1d(np.asarray(cost, dtype=float))
        if cost.shape != (self.k,):
            raise TaskDefinitionError(
                f"{self.__class__.__name__} cost must be a scalar or a vector of shape (1,), got shape {cost.shape}"
            )
        if not np.all(cost >= 0.0):
            raise TaskDefinitionError(f"{self.__class__.__name__} cost must be >= 0, got {cost[0]}")
        self.cost[:] = cost

    def set_plane(self, point: npt.ArrayLike, normal: npt.ArrayLike) -> None:
        """Set the plane (copies its inputs).

        Args:
            point: A point of the plane [m, world], shape (3,).
            normal: Plane normal, shape (3,), any non-zero length (it is normalised).

        Raises:
            InvalidTarget: A shape is not (3,), a value is not finite, or the normal is zero.
        """
        point = np.asarray(point, dtype=float)
        normal = np.asarray(normal, dtype=float)
        if point.shape != (3,) or normal.shape != (3,):
            raise InvalidTarget(
                f"{self.__class__.__name__} point and normal must have shape (3,), got {point.shape} and {normal.shape}"
            )
        if not (np.all(np.isfinite(point)) and np.all(np.isfinite(normal))):
            raise InvalidTarget(f"{self.__class__.__name__} point and normal must be finite")
        length = float(np.linalg.norm(normal))
        if length < 1e-12:
            raise InvalidTarget(f"{self.__class__.__name__} normal must not be zero")
        self.point = point.copy()
        self.normal = normal / length
        self.offset = float(self.normal @ self.point)

    def set_target(self, distance: float) -> None:
        """Set the target signed distance ``d*`` [m] from the plane (0 puts the frame on it)."""
        self.target_distance = float(distance)

    def distance(self, configuration: Configuration) -> float:
        """Signed distance n·(p(q) − o) of the frame to the plane [m]."""
        normal, _ = self._plane()
        p = getattr(configuration.data, FRAME_TO_POS_ATTR[self.frame_type])[self._resolve(configuration.model)]
        return float(normal @ p) - self.offset

    def compute_error(self, configuration: Configuration) -> np.ndarray:
        r"""Compute the plane task error.

        .. math::

            e(q) = n^T (p(q) - o) - d^*

        Args:
            configuration: Robot configuration :math:`q`.

        Returns:
            Plane task error [m], shape (1,).
        """
        return np.array([self.distance(configuration) - self.target_distance])

    def compute_jacobian(self, configuration: Configuration) -> np.ndarray:
        r"""Compute the plane task Jacobian.

        .. math::

            J(q) = n^T \frac{\partial p}{\partial q}

        with :math:`\partial p / \partial q` the frame's translational Jacobian in the world frame.

        Args:
            configuration: Robot configuration :math:`q`.

        Returns:
            Plane task Jacobian [m/rad], shape (1, nv).
        """
        normal, _ = self._plane()
        frame_id = self._resolve(configuration.model)
        FRAME_TO_JAC_FUNC[self.frame_type](configuration.model, configuration.data, self._jacp, None, frame_id)
        return (normal @ self._jacp)[None, :]

    def _plane(self) -> tuple[np.ndarray, np.ndarray]:
        if self.normal is None or self.point is None:
            raise TargetNotSet(self.__class__.__name__)
        return self.normal, self.point

    def _resolve(self, model: mujoco.MjModel) -> int:
        """Frame id in ``model`` (memoised per model)."""
        if model is self._model:
            return self._frame_id
        count = getattr(model, FRAME_TO_COUNT_ATTR[self.frame_type])
        if isinstance(self.frame_name, str):
            frame_id = mujoco.mj_name2id(model, FRAME_TO_ENUM[self.frame_type], self.frame_name)
        else:
            frame_id = int(self.frame_name)
        if not 0 <= frame_id < count:
            raise InvalidFrame(self.frame_name, self.frame_type, model)
        self._model, self._frame_id = model, frame_id
        self._jacp = np.zeros((3, model.nv))
        return frame_id
