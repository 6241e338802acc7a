"""Cheap reach tests: whether pen positions are within the arm's reach, without planning a motion.

Fitting (:mod:`fibo_qp.planning.fit`) tries many sizes and positions of a drawing; each try asks one of these tests
about a few hundred to a few thousand points. The plan's preflight (:func:`fibo_qp.planning.plan.time_plan`)
then confirms the choice on the real paths. Both tests answer with a *margin* per point [m]: ≥ 0 reachable, < 0
out of reach by that much (the "off by" of the error messages).

- :class:`AnalyticReach` (the lab's 3-joint arm): the closed form's reach, vectorised. A point at distance d from
  the shoulder is reachable when ``reach_min + REACH_MARGIN ≤ d ≤ reach_max − REACH_MARGIN``, and its distance
  from the yaw axis is at least ``AXIS_CLEARANCE`` (there joint_1 turns at q̇1 = v_t / R, so near the axis any pen
  speed needs an unbounded yaw rate). Every pose it solves is within the arm's ±π joint ranges (IPK wraps q2 to
  (−π, π], q1 = atan2, q3 = ±acos). The margin is the distance to the nearest of these bounds.
- :class:`NumericReach` (any arm): each point is solved by the control loop's own QP, converged
  (:class:`~fibo_qp.kinematics.numeric.NumericIK`, joint ranges held), warm-started from the previous point. Its
  margin is 0 for a reached point and minus the distance the arm stays away from the others; :meth:`all_reachable`
  stops at the first point out of reach.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from fibo_qp.errors import ReachabilityError

REACH_MARGIN = 0.01
"""Distance [m] kept from the lab arm's full stretch and full fold: the Jacobian is singular there, and the QP IK
(whose posture task pulls toward home) stops short of the point by more than the proximity tolerance within 3 mm
of the stretch."""
AXIS_CLEARANCE = 0.05
"""Smallest distance [m] of a lab-arm pen position ahead of the yaw axis (joint_1's rate is v_t / R)."""


class ReachTest(Protocol):
    """What fitting asks of an arm.

    Attributes:
        exact: True when the margin of a reachable point measures how far inside it is (then fitting may centre a
            drawing by maximising it); False when it is only 0.
    """

    exact: bool

    def margin(self, points: np.ndarray) -> np.ndarray:
        """Reach margin of each world point [m], shape (k,), from points of shape (k, 3): ≥ 0 reachable."""
        ...

    def all_reachable(self, points: np.ndarray) -> bool:
        """Whether every point (k, 3) [m, world] is reachable."""
        ...


class AnalyticReach:
    """The lab arm's reach in closed form (module docstring).

    Args:
        kin: The arm's closed-form kinematics (:class:`~fibo_qp.kinematics.analytic.AnalyticKinematics`).
        ahead: The direction the arm points at home (world, horizontal; the pen's direction from the yaw axis).
    """

    exact = True

    def __init__(self, kin: Any, ahead: np.ndarray) -> None:
        self.h, self.a0 = float(kin.h), float(kin.a0)
        self.d_max = float(kin.reach_max) - REACH_MARGIN
        self.d_min = float(kin.reach_min) + REACH_MARGIN
        f = np.array([float(ahead[0]), float(ahead[1])])
        self.ahead = f / float(np.linalg.norm(f))

    def margin(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        axis = np.hypot(p[:, 0], p[:, 1])
        d = np.hypot(axis - self.a0, p[:, 2] - self.h)
        front = p[:, :2] @ self.ahead - AXIS_CLEARANCE
        return np.minimum(np.minimum(self.d_max - d, d - self.d_min), front)

    def all_reachable(self, points: np.ndarray) -> bool:
        return bool(np.all(self.margin(points) >= 0.0))


class NumericReach:
    """Any arm's reach by its converged QP (module docstring).

    Args:
        nik: The numeric IK (:class:`~fibo_qp.kinematics.numeric.NumericIK`) with the canvas's plane and axis tasks.
        q_seed: The configuration the first point is solved from [rad].
    """

    exact = False

    def __init__(self, nik: Any, q_seed: np.ndarray) -> None:
        self.nik = nik
        self.q_seed = np.asarray(q_seed, dtype=float)
        self.solves = 0

    def _one(self, p: np.ndarray, q: np.ndarray) -> tuple[float, np.ndarray]:
        self.solves += 1
        try:
            return 0.0, self.nik.solve(p, q)
        except ReachabilityError as exc:
            off = exc.distance if math.isfinite(exc.distance) else 1.0
            return -float(off), q

    def margin(self, points: np.ndarray) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.empty(len(p))
        q = self.q_seed
        for i, row in enumerate(p):
            out[i], q = self._one(row, q)
        return out

    def all_reachable(self, points: np.ndarray) -> bool:
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        q = self.q_seed
        for row in p:
            m, q = self._one(row, q)
            if m < 0.0:
                return False
        return True


def reach_test(config: dict[str, Any], robot: Any, canvas: Any, q_start: np.ndarray) -> ReachTest:
    """The cheap reach test of this arm: closed form for the lab arm, the converged QP for any other."""
    from fibo_qp.errors import ModelError
    from fibo_qp.kinematics.analytic import AnalyticKinematics

    try:
        kin = AnalyticKinematics(robot, branch=config["ik"]["branch"])
    except ModelError:
        pass
    else:
        return AnalyticReach(kin, kin.position(robot.q_home))
    from fibo_qp.ik.qp_ik import IKSettings
    from fibo_qp.kinematics.numeric import NumericIK

    nik = NumericIK(robot, IKSettings.from_mapping(config["ik"]), canvas.normal, canvas.origin)
    return NumericReach(nik, q_start)
