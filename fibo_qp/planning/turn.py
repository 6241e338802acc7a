"""Turning the pen onto the canvas normal in place: the first and last moves of an arm that holds its pen axis.

An arm with the joints to orient its pen (``ik.axis_cost`` > 0) draws with the pen along −n. Its home keyframe need
not hold the pen that way, so the plan begins with a *turn*: the pen stays at home's position while the QP's pen-axis
target swings from home's axis a₀ to −n along the great circle, a(α) = slerp(a₀, −n, α); and it ends with the turn
back. A joint-space interpolation between the two poses would not keep the pen put (on a wall it swings the pen
through the canvas); the QP holding the pen's position does.

Timing: the joint path q(α) is the converged QP at samples of α (:class:`~fibo_qp.kinematics.numeric.NumericIK`),
its derivatives by finite differences, and α(t) the chain of Ruckig profiles that keeps every joint within its
limits (:func:`fibo_qp.timing.path.time_path`), as for any other move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fibo_qp.kinematics.numeric import NumericIK
from fibo_qp.limits import JointLimits
from fibo_qp.messages import TaskState
from fibo_qp.robot import Robot
from fibo_qp.timing.linear import JointPathSamples, TimingSettings
from fibo_qp.timing.path import time_path

TURN_SAMPLES = 41  # samples of α along a turn


def slerp(a: np.ndarray, b: np.ndarray, x: float) -> np.ndarray:
    """The unit vector a fraction ``x`` of the way from unit ``a`` to unit ``b`` along the great circle."""
    cos = float(np.clip(a @ b, -1.0, 1.0))
    angle = math.acos(cos)
    if angle < 1e-9:
        return b.copy()
    out = (math.sin((1 - x) * angle) * a + math.sin(x * angle) * b) / math.sin(angle)
    return out / float(np.linalg.norm(out))


class TurnMove:
    """The generator of a turn: the pen held at ``point`` while its axis target swings from ``axis_from`` to
    ``axis_to`` with the profile α(t).

    Attributes:
        start, end: The pen [m, world] (the same point).
        profile: α(t).
    """

    def __init__(self, point: np.ndarray, axis_from: np.ndarray, axis_to: np.ndarray, profile: object):
        self.start = self.end = np.array(point, dtype=float)
        self.axis_from = np.array(axis_from, dtype=float)
        self.axis_to = np.array(axis_to, dtype=float)
        self.profile = profile

    @property
    def duration(self) -> float:
        """Duration [s]."""
        return float(self.profile.duration)  # type: ignore[attr-defined]

    requested_duration = None
    lengthened = False

    def reference(self, t: float) -> TaskState:
        """The pen reference: held at its point."""
        return TaskState(p=self.start.copy(), dp=np.zeros(3))

    def axis(self, t: float) -> np.ndarray:
        """The pen-axis target at ``t`` [s] (unit, world)."""
        a, _, _ = self.profile.at(t)  # type: ignore[attr-defined]
        return slerp(self.axis_from, self.axis_to, a)


@dataclass
class TimedTurn:
    """A turn in the plan, with the joint configurations at both ends (joint-space proximity checks ``q_end``)."""

    kind: str
    motion: TurnMove
    q_start: np.ndarray
    q_end: np.ndarray
    letter: str = ""
    stroke: int = -1
    pen_down = False
    reached_in_joint_space = True
    """The pen stays put: the turn is over when the joints reach ``q_end``."""

    @property
    def start(self) -> np.ndarray:
        return self.motion.start

    @property
    def end(self) -> np.ndarray:
        return self.motion.end

    @property
    def duration(self) -> float:
        return self.motion.duration

    requested_duration = None
    lengthened = False

    def reference(self, tau: float) -> TaskState:
        """The pen held at its point."""
        return self.motion.reference(tau)

    def pen_axis(self, tau: float) -> np.ndarray:
        """The pen-axis target at ``tau`` [s] (unit, world)."""
        return self.motion.axis(tau)

    def joint_reference(self, tau: float) -> None:
        """None: the IK maps the pen reference."""
        return None


def plan_turn(
    kind: str,
    nik: NumericIK,
    robot: Robot,
    point: np.ndarray,
    q_from: np.ndarray,
    axis_from: np.ndarray,
    axis_to: np.ndarray,
    settings: TimingSettings,
    limits: JointLimits | None = None,
) -> TimedTurn:
    """Plan and time a turn of the pen axis at ``point`` [m] from ``axis_from`` to ``axis_to``, starting at
    configuration ``q_from`` [rad].

    Raises:
        ReachabilityError: The arm cannot hold the pen at ``point`` with some axis of the turn.
    """

    def q_at(x: float, seed: np.ndarray) -> np.ndarray:
        nik.ik.set_pen_axis(slerp(axis_from, axis_to, x))
        return nik.solve(point, seed)

    s = np.linspace(0.0, 1.0, TURN_SAMPLES)
    q = [np.array(q_from, dtype=float)]
    for x in s[1:]:
        q.append(q_at(float(x), q[-1]))
    qs = np.array(q)
    dq = np.gradient(qs, s, axis=0)
    d2q = np.gradient(dq, s, axis=0)
    nik.ik.set_pen_axis(axis_to)
    zeros = np.zeros(len(s))
    samples = JointPathSamples(s, qs, dq, d2q, zeros, zeros)
    profile, _ = time_path(samples, robot.limits if limits is None else limits, settings)
    return TimedTurn(kind, TurnMove(point, axis_from, axis_to, profile), qs[0], qs[-1])
