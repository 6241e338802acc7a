"""The generator (the lab's ``/via_points`` → ``/reference/task_states`` node): α(t) profiles and the moves they time.

A move goes from one via point to the next along a fixed geometric path, timed by a path parameter α(t) that Ruckig
plans from 0 to 1, at rest at both ends, with limits on α̇ [1/s], α̈ [1/s²] and α⃛ [1/s³]:

- linear mode (task space), along a segment p(s) of :mod:`fibo_qp.paths.segments`::

      p_r = p(α),   ṗ_r = p′(α)·α̇,   p̈_r = p″(α)·α̇² + p′(α)·α̈

- joint mode: q_r = (1 − α)·q_i + α·q_f,  q̇_r = α̇·(q_f − q_i).

How α(t) keeps the joints and the pen within their limits is decided in :mod:`fibo_qp.timing.linear`; the moves here
only evaluate. A move's α(t) is any :class:`Profile`: an :class:`AlphaProfile` (one Ruckig profile, uniform
limits) or a :class:`~fibo_qp.trajectory.chained.ChainedRuckigProfile` (one Ruckig profile per piece of the path, each
with its own limits, joined at non-zero speed). A move is sampled at any time t [s] since its start; before 0 it
holds its start, after its duration its end (exactly). Per call, :meth:`LinearMove.reference` costs one profile
evaluation (≤ 1 µs) and a few 3-vector operations.

Any path with ``point(s)``, ``d1(s)``, ``d2(s)`` and ``length`` for s ∈ [0, 1] (:class:`PathLike`) can be a linear
move's path: tangent-continuous segments joined into one such path (:class:`~fibo_qp.paths.chain.PathChain`) are
drawn with one profile, without a stop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from ruckig import InputParameter, Result, Ruckig, RuckigError, Trajectory

from fibo_qp.errors import ConfigError, FiboQPError
from fibo_qp.messages import TaskState

_DURATION_TOL = 1e-6  # a profile longer than requested by more than this fraction (or 1 ns) was lengthened


class TrajectoryError(FiboQPError):
    """A move cannot be timed: Ruckig failed on valid limits, or the path crosses a singular configuration."""


class PathLike(Protocol):
    """A geometric path p(s), s ∈ [0, 1], in world coordinates (:class:`fibo_qp.paths.segments.Line`, ``Arc``, ...)."""

    @property
    def length(self) -> float:
        """Length [m]."""
        ...

    def point(self, s: float) -> np.ndarray:
        """p(s) [m], shape (3,)."""
        ...

    def d1(self, s: float) -> np.ndarray:
        """p′(s) = dp/ds [m], shape (3,)."""
        ...

    def d2(self, s: float) -> np.ndarray:
        """p″(s) = d²p/ds² [m], shape (3,)."""
        ...


class Profile(Protocol):
    """A path parameter α(t) from 0 to 1, at rest at both ends (:class:`AlphaProfile`, ``ChainedRuckigProfile``)."""

    duration: float
    requested_duration: float | None

    @property
    def lengthened(self) -> bool:
        """True when a requested duration was too short and the profile takes longer."""
        ...

    def at(self, t: float) -> tuple[float, float, float]:
        """(α, α̇ [1/s], α̈ [1/s²]) at ``t`` [s]; (0, 0, 0) for t ≤ 0 and exactly (1, 0, 0) for t ≥ duration."""
        ...


@dataclass(frozen=True)
class AlphaLimits:
    """α limits chosen for a move, and what bounds them (for the report).

    Attributes:
        velocity: Limit on α̇ [1/s].
        acceleration: Limit on α̈ [1/s²].
        jerk: Limit on α⃛ [1/s³].
        velocity_bound: What sets ``velocity``, e.g. ``"joint_2 velocity at s=0.97"`` or ``"pen speed"``.
        acceleration_bound: What sets ``acceleration``.
    """

    velocity: float
    acceleration: float
    jerk: float
    velocity_bound: str
    acceleration_bound: str


def _positive(name: str, value: float, allow_inf: bool = False) -> float:
    value = float(value)
    if not (value > 0.0) or (math.isinf(value) and not allow_inf):
        kind = "a positive number (inf allowed)" if allow_inf else "a positive finite number"
        raise ConfigError(f"α profile: {name} must be {kind}, not {value!r}")
    return value


class AlphaProfile:
    """A jerk-limited, time-optimal α(t) from 0 to 1, at rest (α̇ = α̈ = 0) at both ends, planned offline by Ruckig.

    Args:
        max_velocity: Limit on |α̇| [1/s].
        max_acceleration: Limit on |α̈| [1/s²].
        max_jerk: Limit on |α⃛| [1/s³]; ``inf`` for none.
        minimum_duration: Requested duration [s]; the profile takes at least this long (Ruckig stretches it while
            keeping the limits). ``None``: as fast as the limits allow.

    Attributes:
        max_velocity: Limit on |α̇| [1/s].
        max_acceleration: Limit on |α̈| [1/s²].
        max_jerk: Limit on |α⃛| [1/s³].
        requested_duration: ``minimum_duration`` as given [s], or ``None``.
        duration: The profile's duration T [s].

    Raises:
        ConfigError: A limit is not positive (or is not finite, except the jerk), or ``minimum_duration`` is negative
            or not finite.
        TrajectoryError: Ruckig failed on valid input.
    """

    def __init__(
        self,
        max_velocity: float,
        max_acceleration: float,
        max_jerk: float = math.inf,
        minimum_duration: float | None = None,
    ):
        self.max_velocity = _positive("max_velocity [1/s]", max_velocity)
        self.max_acceleration = _positive("max_acceleration [1/s²]", max_acceleration)
        self.max_jerk = _positive("max_jerk [1/s³]", max_jerk, allow_inf=True)
        if minimum_duration is not None:
            minimum_duration = float(minimum_duration)
            if not (0.0 <= minimum_duration < math.inf):
                raise ConfigError(
                    f"α profile: minimum_duration must be a finite number >= 0 [s], not {minimum_duration!r}"
                )
        self.requested_duration = minimum_duration
        inp = InputParameter(1)
        inp.current_position = [0.0]
        inp.target_position = [1.0]
        inp.max_velocity = [self.max_velocity]
        inp.max_acceleration = [self.max_acceleration]
        inp.max_jerk = [self.max_jerk]
        if minimum_duration is not None:
            inp.minimum_duration = minimum_duration
        self._trajectory = Trajectory(1)
        try:
            result = Ruckig(1).calculate(inp, self._trajectory)
        except RuckigError as exc:
            raise TrajectoryError(f"Ruckig rejected the α profile: {str(exc).strip()}") from None
        if result != Result.Working:
            raise TrajectoryError(
                f"Ruckig failed to plan the α profile ({result}) for max_velocity={self.max_velocity} 1/s, "
                f"max_acceleration={self.max_acceleration} 1/s², max_jerk={self.max_jerk} 1/s³"
            )
        self.duration: float = float(self._trajectory.duration)

    @property
    def lengthened(self) -> bool:
        """True when a duration was requested and the limits made the profile longer than that."""
        return is_lengthened(self.duration, self.requested_duration)

    def at(self, t: float) -> tuple[float, float, float]:
        """(α, α̇ [1/s], α̈ [1/s²]) at time ``t`` [s]; (0, 0, 0) for t ≤ 0 and exactly (1, 0, 0) for t ≥ T."""
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t >= self.duration:
            return 1.0, 0.0, 0.0
        pos, vel, acc = self._trajectory.at_time(t)
        return pos[0], vel[0], acc[0]


def is_lengthened(duration: float, requested: float | None) -> bool:
    """Whether a profile of ``duration`` [s] is longer than ``requested`` [s] beyond rounding (1e-6 relative)."""
    return requested is not None and duration > requested * (1.0 + _DURATION_TOL) + 1e-9


class _TimedMove:
    """What every move has from its α profile: its duration and whether a requested one was lengthened."""

    profile: Profile

    @property
    def duration(self) -> float:
        """Duration [s]."""
        return self.profile.duration

    @property
    def requested_duration(self) -> float | None:
        """The duration asked for [s], or ``None``."""
        return self.profile.requested_duration

    @property
    def lengthened(self) -> bool:
        """True when the requested duration was too short for the limits and the move takes longer."""
        return self.profile.lengthened


class LinearMove(_TimedMove):
    """Linear (task-space) mode: the pen follows ``path`` with p_r = p(α(t)).

    Args:
        path: The segment (or any :class:`PathLike`), s ∈ [0, 1].
        profile: Its timing α(t).
        limits: What timed it: :class:`AlphaLimits`, a ``PathTimingInfo``, or ``None``.

    Attributes:
        path: The segment.
        profile: The α profile.
        start: p(0) [m, world], shape (3,).
        end: p(1) [m, world], shape (3,).
        limits: What :mod:`fibo_qp.timing.linear` chose and what bound it, or ``None``.
    """

    def __init__(self, path: PathLike, profile: Profile, limits: Any = None):
        self.path = path
        self.profile = profile
        self.start = np.array(path.point(0.0), dtype=float)
        self.end = np.array(path.point(1.0), dtype=float)
        self.limits = limits

    def reference(self, t: float) -> TaskState:
        """The pen reference at ``t`` [s]: p_r = p(α) [m], ṗ_r = p′(α)·α̇ [m/s]."""
        a, da, _ = self.profile.at(t)
        if da == 0.0 and (a == 0.0 or a == 1.0):  # at rest at an end: the via point itself
            return TaskState(p=(self.start if a == 0.0 else self.end).copy(), dp=np.zeros(3))
        return TaskState(p=self.path.point(a), dp=self.path.d1(a) * da)

    def acceleration(self, t: float) -> np.ndarray:
        """p̈_r = p″(α)·α̇² + p′(α)·α̈ [m/s²], shape (3,), at ``t`` [s]."""
        a, da, dda = self.profile.at(t)
        return self.path.d2(a) * (da * da) + self.path.d1(a) * dda
