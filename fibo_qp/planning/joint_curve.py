"""A pen-up move along a quadratic Bézier curve in joint space, to leave or meet the plane along its normal.

q(α) = (1 − α)²·q_a + 2α(1 − α)·q_c + α²·q_b: the joints start along q_c − q_a and end along q_b − q_c. With the
control point q_c = q_a + λ·J⁺(q_a)·n (or q_b + λ·J⁺(q_b)·n) the pen leaves (or meets) the plane along the
normal n, to first order in α, and then bends toward the other end; a straight joint-space line
(:mod:`fibo_qp.planning.jointpath`) leaves at whatever angle the joints give. Like that line, the move hands the
tracker its joint reference (the inverse kinematics is skipped and takes over from q_b after it), its image
FK(q(α)) is the pen reference, its end is judged in joint space, and α(t) is timed from the joint limits and the
pen-up speed (:func:`fibo_qp.timing.path.time_path`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fibo_qp.planning.jointpath import JointPathMove
from fibo_qp.robot import Robot
from fibo_qp.timing.settings import TimingSettings


class JointCurveMove(JointPathMove):
    """The joint-space Bézier ``q_start`` → ``q_end`` with control point ``q_control`` [rad], timed by ``profile``
    (a :class:`~fibo_qp.planning.jointpath.JointPathMove` along another curve).

    Attributes:
        kind, letter, stroke: Its place in the plan (the scheduler state, the trace's labels).
        start, end: The pen at both ends, FK(q_start) and FK(q_end) [m, world].
        q_start, q_control, q_end: The curve's configurations [rad].
        profile: α(t).
    """

    def __init__(
        self,
        kind: str,
        letter: str,
        stroke: int,
        robot: Robot,
        q_start: np.ndarray,
        q_control: np.ndarray,
        q_end: np.ndarray,
        profile: Any,
    ):
        super().__init__(kind, letter, stroke, robot, q_start, q_end, profile)
        self.q_control = np.array(q_control, dtype=float)

    def q(self, a: float | np.ndarray) -> np.ndarray:
        """q(α) [rad] (α a scalar, or shape (k, 1) for k points)."""
        return (1 - a) ** 2 * self.q_start + 2 * a * (1 - a) * self.q_control + a**2 * self.q_end

    def dq(self, a: float | np.ndarray) -> np.ndarray:
        """q′(α) [rad]."""
        return 2 * (1 - a) * (self.q_control - self.q_start) + 2 * a * (self.q_end - self.q_control)

    def d2q(self, a: float | np.ndarray) -> np.ndarray:
        """q″(α) = 2·(q_a − 2·q_c + q_b) [rad]."""
        return 2 * (self.q_start - 2 * self.q_control + self.q_end)


def plan_joint_curve(
    kind: str,
    letter: str,
    stroke: int,
    robot: Robot,
    q_start: np.ndarray,
    q_control: np.ndarray,
    q_end: np.ndarray,
    settings: TimingSettings,
) -> JointCurveMove:
    """Time the joint-space Bézier (module docstring); ``settings.pen_speed`` caps the pen's speed [m/s]."""
    move = JointCurveMove(kind, letter, stroke, robot, q_start, q_control, q_end, None)
    move.time(robot, settings)
    return move
