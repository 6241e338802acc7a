"""A pen-up move along a straight line in joint space, for where a task-space line cannot go (a singular end).

The joints follow q(α) = (1 − α)·q_i + α·q_f: the move hands the tracker that joint reference itself
(:meth:`JointPathMove.joint_reference`: the inverse kinematics is skipped and takes over from q_f after the move),
and its image p(α) = FK(q(α)) as the pen reference (the trace's ``p_ref``). Its end is judged in joint space. This
is how the arm reaches, or leaves, the stretched zero pose: there the QP would stall short of the point (its
posture task outweighs a pen error that is second order in the elbow angle).

Timing: α(t) is the fastest chain of Ruckig profiles that keeps every joint within its limits and the pen within
the pen-up speed (:func:`fibo_qp.timing.path.time_path`, on samples of q(α) and of |p′(α)|, |p″(α)|).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.messages import JointTrajectoryPoint, TaskState
from fibo_qp.robot import Robot
from fibo_qp.timing.path import time_path
from fibo_qp.timing.samples import JointPathSamples
from fibo_qp.timing.settings import TimingSettings

SAMPLES = 64
"""Intervals of α at which a joint-space move is sampled for its timing."""


class JointPathMove:
    """A move along the straight joint-space line from ``q_start`` to ``q_end`` [rad], timed by ``profile``.

    Attributes:
        kind, letter, stroke: Its place in the plan (the scheduler state, the trace's labels).
        start, end: The pen at both ends, FK(q_start) and FK(q_end) [m, world].
        q_start, q_end: The joint positions at both ends [rad].
        profile: α(t).
    """

    pen_down = False
    reached_in_joint_space = True
    requested_duration = None
    lengthened = False

    def __init__(
        self, kind: str, letter: str, stroke: int, robot: Robot, q_start: np.ndarray, q_end: np.ndarray, profile: Any
    ):
        self.kind, self.letter, self.stroke = kind, letter, stroke
        self.q_start = np.array(q_start, dtype=float)
        self.q_end = np.array(q_end, dtype=float)
        self.delta = self.q_end - self.q_start
        self.profile = profile
        self._fk = ForwardKinematics(robot)
        self.start = self._fk.position(self.q_start)
        self.end = self._fk.position(self.q_end)

    def q(self, a: float | np.ndarray) -> np.ndarray:
        """q(α) = q_i + α·(q_f − q_i) [rad] (α a scalar, or shape (k, 1) for k points)."""
        return self.q_start + a * self.delta

    def dq(self, a: float | np.ndarray) -> np.ndarray:
        """q′(α) = q_f − q_i [rad]."""
        return self.delta

    def d2q(self, a: float | np.ndarray) -> np.ndarray:
        """q″(α) = 0 [rad]."""
        return np.zeros_like(self.delta)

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
        """q_r = q(α) [rad], q̇_r = q′(α)·α̇ [rad/s] at ``tau`` [s] (q_f itself once at rest)."""
        a, da, _ = self.profile.at(tau)
        if da == 0.0 and a == 1.0:
            return JointTrajectoryPoint(q=self.q_end.copy(), dq=np.zeros_like(self.q_end))
        return JointTrajectoryPoint(q=self.q(a), dq=self.dq(a) * da)

    def time(self, robot: Robot, settings: TimingSettings) -> None:
        """Set :attr:`profile`: α(t) timed from the joint limits and ``settings.pen_speed`` [m/s] (module
        docstring), on :data:`SAMPLES` intervals of α."""
        fk = ForwardKinematics(robot)
        s = np.linspace(0.0, 1.0, SAMPLES + 1)
        qs = self.q(s[:, None])
        dqs = np.array(np.broadcast_to(self.dq(s[:, None]), qs.shape))
        d2qs = np.array(np.broadcast_to(self.d2q(s[:, None]), qs.shape))
        dp = np.array([fk.jacobian(q) @ d for q, d in zip(qs, dqs, strict=True)])  # p′(s) [m]
        d2p = np.gradient(dp, s, axis=0)  # p″(s) [m]
        samples = JointPathSamples(s, qs, dqs, d2qs, np.linalg.norm(dp, axis=1), np.linalg.norm(d2p, axis=1))
        self.profile, _ = time_path(samples, robot.limits, settings)


def plan_joint_path(
    kind: str,
    letter: str,
    stroke: int,
    robot: Robot,
    q_start: np.ndarray,
    q_end: np.ndarray,
    settings: TimingSettings,
) -> JointPathMove:
    """Time the joint-space move ``q_start`` → ``q_end`` [rad] (module docstring); ``settings.pen_speed`` caps the
    pen's speed along it [m/s]."""
    move = JointPathMove(kind, letter, stroke, robot, q_start, q_end, None)
    move.time(robot, settings)
    return move
