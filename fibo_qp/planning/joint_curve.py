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

from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.messages import JointTrajectoryPoint, TaskState
from fibo_qp.planning.jointpath import SAMPLES
from fibo_qp.robot import Robot
from fibo_qp.timing.path import time_path
from fibo_qp.timing.samples import JointPathSamples
from fibo_qp.timing.settings import TimingSettings


class JointCurveMove:
    """The joint-space Bézier ``q_start`` → ``q_end`` with control point ``q_control`` [rad], timed by ``profile``.

    Attributes:
        kind, letter, stroke: Its place in the plan (the scheduler state, the trace's labels).
        start, end: The pen at both ends, FK(q_start) and FK(q_end) [m, world].
        q_start, q_control, q_end: The curve's configurations [rad].
        profile: α(t).
    """

    pen_down = False
    reached_in_joint_space = True
    requested_duration = None
    lengthened = False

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
        self.kind, self.letter, self.stroke = kind, letter, stroke
        self.q_start, self.q_control, self.q_end = (np.array(q, dtype=float) for q in (q_start, q_control, q_end))
        self.profile = profile
        self._fk = ForwardKinematics(robot)
        self.start = self._fk.position(self.q_start)
        self.end = self._fk.position(self.q_end)

    def q(self, a: float | np.ndarray) -> np.ndarray:
        """q(α) [rad] (α a scalar, or shape (k, 1) for k points)."""
        return (1 - a) ** 2 * self.q_start + 2 * a * (1 - a) * self.q_control + a**2 * self.q_end

    def dq(self, a: float | np.ndarray) -> np.ndarray:
        """q′(α) [rad]."""
        return 2 * (1 - a) * (self.q_control - self.q_start) + 2 * a * (self.q_end - self.q_control)

    @property
    def duration(self) -> float:
        """Duration T [s]."""
        return float(self.profile.duration)

    def reference(self, tau: float) -> TaskState:
        """p_r = FK(q(α)) [m], ṗ_r = J(q(α))·q′(α)·α̇ [m/s] at ``tau`` [s] (the end itself once at rest)."""
        a, da, _ = self.profile.at(tau)
        if da == 0.0 and (a == 0.0 or a == 1.0):
            return TaskState(p=(self.start if a == 0.0 else self.end).copy(), dp=np.zeros(3))
        q = self.q(a)
        return TaskState(p=self._fk.position(q), dp=self._fk.jacobian(q) @ self.dq(a) * da)

    def pen_axis(self, tau: float) -> np.ndarray | None:
        """No axis target of its own."""
        return None

    def joint_reference(self, tau: float) -> JointTrajectoryPoint:
        """q_r = q(α) [rad], q̇_r = q′(α)·α̇ [rad/s] at ``tau`` [s] (q_end itself once at rest)."""
        a, da, _ = self.profile.at(tau)
        if da == 0.0 and a == 1.0:
            return JointTrajectoryPoint(q=self.q_end.copy(), dq=np.zeros_like(self.q_end))
        return JointTrajectoryPoint(q=self.q(a), dq=self.dq(a) * da)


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
    fk = ForwardKinematics(robot)
    s = np.linspace(0.0, 1.0, SAMPLES + 1)
    qs, dqs = move.q(s[:, None]), move.dq(s[:, None])
    d2q = np.tile(2 * (move.q_start - 2 * move.q_control + move.q_end), (len(s), 1))
    dp = np.array([fk.jacobian(q) @ d for q, d in zip(qs, dqs, strict=True)])  # p′(s) [m]
    d2p = np.gradient(dp, s, axis=0)  # p″(s) [m]
    samples = JointPathSamples(s, qs, dqs, d2q, np.linalg.norm(dp, axis=1), np.linalg.norm(d2p, axis=1))
    move.profile, _ = time_path(samples, robot.limits, settings)
    return move
