"""α(t) as a chain of Ruckig profiles: a move whose speed limit varies along its path.

The path parameter's range [0, 1] is cut at breaks 0 = s_0 < s_1 < ... < s_n = 1. Each piece [s_i, s_{i+1}] has
its own limits on α̇, α̈ (separately up and down) and α⃛ (:class:`PieceLimits`), and its own offline Ruckig
profile (1 DoF, ``Ruckig(1).calculate``), in α units, from (α, α̇, α̈) = (s_i, v_i, 0) to (s_{i+1}, v_{i+1}, 0)
with α̇ ≥ 0 throughout (no going back along the path). Consecutive pieces share the state at their join, so α and
α̇ are continuous and α̈ is zero there; v_0 = v_n = 0, so the move starts and ends at rest. The free Ruckig
build plans one such profile per call (intermediate waypoints need Ruckig Pro), hence the chain.

A requested duration longer than the chain's own stretches time uniformly by a factor k: every piece is planned
again with α̇ limits and join velocities divided by k, α̈ limits by k², α⃛ limits by k³, which Ruckig answers with
the same profile k times slower (its time-optimal profile is unique, and these limits scale it exactly).

:meth:`ChainedRuckigProfile.at` costs a bisection on the pieces' start times and one Ruckig ``at_time`` (~0.5 µs).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, Result, Ruckig, RuckigError, Trajectory

from fibo_qp.errors import ConfigError, FiboQPError
from fibo_qp.trajectory.moves import is_lengthened

_END_TOL = 1e-9  # α and α̇ [1/s] (relative above 1) a piece's profile must reach its end state within
_RUCKIG = Ruckig(1)  # offline: calculate only, no delta_time
_INPUT = InputParameter(1)


class ProfileError(FiboQPError):
    """A chain that cannot be planned: bad breaks or velocities, or a piece Ruckig cannot join.

    Attributes:
        piece: Index of the piece that failed, or ``None`` when the input as a whole is wrong.
    """

    def __init__(self, message: str, piece: int | None = None):
        super().__init__(message)
        self.piece = piece


@dataclass(frozen=True)
class PieceLimits:
    """Limits of one piece, in α units.

    Attributes:
        velocity: Largest α̇ [1/s].
        acceleration: Largest α̈ [1/s²].
        deceleration: Largest −α̈ [1/s²] (a positive number).
        jerk: Largest |α⃛| [1/s³].
    """

    velocity: float
    acceleration: float
    deceleration: float
    jerk: float

    def faster(self, k: float) -> PieceLimits:
        """The limits for time running ``k`` times faster (k < 1: slower): α̇·k, α̈·k², α⃛·k³."""
        return PieceLimits(self.velocity * k, self.acceleration * k * k, self.deceleration * k * k, self.jerk * k**3)


@dataclass(frozen=True)
class RuckigPiece:
    """One piece of a chain: its stretch of path, its join velocities, its limits and its Ruckig profile.

    Attributes:
        s_start: α at the start of the piece.
        s_end: α at its end.
        v_start: α̇ at its start [1/s].
        v_end: α̇ at its end [1/s].
        limits: The limits Ruckig planned it with.
        start_time: Time of its start in the chain [s].
        trajectory: Ruckig's trajectory; its time runs from 0 at the piece's start.
    """

    s_start: float
    s_end: float
    v_start: float
    v_end: float
    limits: PieceLimits
    start_time: float
    trajectory: Trajectory

    @property
    def duration(self) -> float:
        """Ruckig's duration of the piece [s]."""
        return float(self.trajectory.duration)

    def phase_times(self) -> np.ndarray:
        """Times [s] since the piece's start where its jerk switches (the ends of Ruckig's phases), with 0."""
        prof = self.trajectory.profiles[0][0]
        t0 = prof.brake.duration + prof.accel.duration
        return np.concatenate([[0.0], t0 + np.cumsum(prof.t)])


class PieceProbe:
    """Ruckig's duration [s] of one piece, (α, α̇) = (s0, v0) → (s1, v1), under the α̇ and α̈ limits a planner tries
    one after another (:func:`plan_piece`'s profile; None where that raises, with no message built): only those
    limits are set again between tries, and the trajectory is only read, so one serves them all."""

    def __init__(self, s0: float, s1: float, v0: float, v1: float, jerk: float):
        self._inp = InputParameter(1)
        _set_ends(self._inp, s0, s1, v0, v1)
        self._inp.min_velocity = [0.0]
        self._inp.max_jerk = [jerk]
        self._traj = Trajectory(1)
        self._s1, self._v1 = s1, v1

    def duration(self, velocity: float, acceleration: float, deceleration: float) -> float | None:
        """Duration [s] under α̇ ≤ ``velocity`` [1/s], −``deceleration`` ≤ α̈ ≤ ``acceleration`` [1/s²], or None."""
        inp = self._inp
        inp.max_velocity = [velocity]
        inp.max_acceleration = [acceleration]
        inp.min_acceleration = [-deceleration]
        return None if _solve(inp, self._traj, self._s1, self._v1) else float(self._traj.duration)


def _set_ends(inp: InputParameter, s0: float, s1: float, v0: float, v1: float) -> None:
    inp.current_position = [s0]
    inp.target_position = [s1]
    inp.current_velocity = [v0]
    inp.target_velocity = [v1]


def _solve(inp: InputParameter, traj: Trajectory, s1: float, v1: float) -> str:
    """Ruckig's profile for ``inp`` into ``traj``, checked to end at (s1, v1): "" when it does, else why not (with one
    ``{}`` for the input)."""
    try:
        result = _RUCKIG.calculate(inp, traj)
    except RuckigError as exc:
        return f"Ruckig found no profile for {{}}: {str(exc).strip().splitlines()[0]}"
    if result != Result.Working:
        return f"Ruckig failed ({result}) for {{}}"
    pos, vel, _ = traj.at_time(traj.duration)
    if abs(pos[0] - s1) > _END_TOL or abs(vel[0] - v1) > _END_TOL * max(1.0, v1):
        return f"Ruckig's profile for {{}} ends at α {pos[0]!r}, α̇ {vel[0]!r}"
    return ""


def plan_piece(s0: float, s1: float, v0: float, v1: float, limits: PieceLimits) -> Trajectory:
    """Ruckig's time-optimal profile from (α, α̇, α̈) = (s0, v0, 0) to (s1, v1, 0) with 0 ≤ α̇ ≤ limits.

    Args:
        s0: α at the start.
        s1: α at the end (> s0).
        v0: α̇ at the start [1/s], in [0, limits.velocity].
        v1: α̇ at the end [1/s], in [0, limits.velocity].
        limits: The piece's limits.

    Returns:
        The trajectory, checked to end at (s1, v1) within 1e-9.

    Raises:
        ProfileError: Ruckig finds no profile (e.g. v0 and v1 too far apart for the piece's length under its
            acceleration and jerk limits), or its profile misses the end state; ``piece`` is ``None``.
    """
    inp = _INPUT  # every field is set here: nothing carries over from the last call
    _set_ends(inp, s0, s1, v0, v1)
    inp.max_velocity = [limits.velocity]
    inp.min_velocity = [0.0]
    inp.max_acceleration = [limits.acceleration]
    inp.min_acceleration = [-limits.deceleration]
    inp.max_jerk = [limits.jerk]
    traj = Trajectory(1)
    why = _solve(inp, traj, s1, v1)
    if why:
        what = f"α {s0:.6g} → {s1:.6g} at α̇ {v0:.6g} → {v1:.6g} 1/s under {limits}"
        head, tail = why.split("{}", 1)
        raise ProfileError(head + what + tail)
    return traj


class ChainedRuckigProfile:
    """α(t) from 0 to 1, at rest at both ends: one Ruckig profile per piece of the path (module docstring).

    Args:
        breaks: s_0 = 0 < s_1 < ... < s_n = 1, shape (n + 1,).
        velocities: α̇ at the breaks [1/s], shape (n + 1,), ≥ 0, zero at both ends.
        limits: Each piece's limits, n of them.
        minimum_duration: Requested duration [s]; if longer than the chain, time is stretched to it (module
            docstring). ``None``: as fast as the limits allow.
        slowdown: Factor ≥ 1 the chain's own duration is stretched by (the planner's last resort to keep limits).

    Attributes:
        pieces: The pieces, in order.
        requested_duration: ``minimum_duration`` as given [s], or ``None``.
        natural_duration: Duration with ``slowdown`` but before any requested stretch [s].
        time_scale: α̇ relative to the chain planned with the given limits (1 / the total stretch), ≤ 1.
        duration: The profile's duration T [s] (the sum of the pieces' Ruckig durations).

    Raises:
        ProfileError: The breaks or velocities are not as described, or a piece cannot be planned (``piece``
            names it).
        ConfigError: ``minimum_duration`` is negative or not finite, or ``slowdown`` is below 1 or not finite.
    """

    def __init__(
        self,
        breaks: Sequence[float] | np.ndarray,
        velocities: Sequence[float] | np.ndarray,
        limits: Sequence[PieceLimits],
        minimum_duration: float | None = None,
        slowdown: float = 1.0,
    ):
        b = np.asarray(breaks, dtype=float)
        v = np.asarray(velocities, dtype=float)
        if b.ndim != 1 or b.shape != v.shape or b.size < 2 or len(limits) != b.size - 1:
            raise ProfileError(
                f"chained profile: breaks {b.shape} and velocities {v.shape} must be vectors of one size n + 1 >= 2, "
                f"with n = {len(limits)} piece limits"
            )
        if abs(b[0]) > 1e-12 or abs(b[-1] - 1.0) > 1e-12 or np.any(np.diff(b) <= 0):
            raise ProfileError("chained profile: the breaks must increase strictly from 0 to 1")
        if not np.all(np.isfinite(v)) or np.any(v < 0) or v[0] != 0.0 or v[-1] != 0.0:
            raise ProfileError("chained profile: velocities must be finite and >= 0, and zero at both ends")
        if not (1.0 <= slowdown < math.inf):
            raise ConfigError(f"chained profile: slowdown must be a finite number >= 1, not {slowdown!r}")
        if minimum_duration is not None and not (0.0 <= float(minimum_duration) < math.inf):
            raise ConfigError(
                f"chained profile: minimum_duration must be a finite number >= 0 [s], not {minimum_duration!r}"
            )
        b[0], b[-1] = 0.0, 1.0
        self._breaks, self._v, self._limits = b, v, list(limits)
        self.requested_duration = None if minimum_duration is None else float(minimum_duration)
        k = 1.0 / float(slowdown)
        self.pieces = self._plan(k)
        self.natural_duration = self._total()
        if self.requested_duration is not None and self.requested_duration > self.natural_duration:
            k *= self.natural_duration / self.requested_duration
            self.pieces = self._plan(k)
        self.time_scale = k
        self.duration = self._total()
        self._starts = [p.start_time for p in self.pieces]
        self._trajectories = [p.trajectory for p in self.pieces]

    def _plan(self, k: float) -> tuple[RuckigPiece, ...]:
        pieces, t = [], 0.0
        b, v = self._breaks, self._v * k
        for i, lim in enumerate(self._limits):
            scaled = lim.faster(k)
            try:
                traj = plan_piece(float(b[i]), float(b[i + 1]), float(v[i]), float(v[i + 1]), scaled)
            except ProfileError as exc:
                raise ProfileError(f"piece {i} of {len(self._limits)}: {exc}", i) from None
            pieces.append(RuckigPiece(float(b[i]), float(b[i + 1]), float(v[i]), float(v[i + 1]), scaled, t, traj))
            t += float(traj.duration)
        return tuple(pieces)

    def _total(self) -> float:
        return self.pieces[-1].start_time + self.pieces[-1].duration

    @property
    def breaks(self) -> np.ndarray:
        """s_0 … s_n, the α at which the pieces meet, shape (n + 1,)."""
        return self._breaks.copy()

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
        i = bisect_right(self._starts, t) - 1
        pos, vel, acc = self._trajectories[i].at_time(t - self._starts[i])
        a = pos[0]
        return (a if a < 1.0 else 1.0), vel[0], acc[0]

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`at` at each of the times ``t`` [s]: (α, α̇, α̈), each shaped like ``t``."""
        t = np.asarray(t, dtype=float)
        out = np.array([self.at(float(x)) for x in t.ravel()]).reshape((*t.shape, 3))
        return out[..., 0], out[..., 1], out[..., 2]

    def check_times(self, step: float = 2e-3, per_piece: int = 16) -> np.ndarray:
        """Times [s] to check the profile at: every phase switch of every piece, and at most ``step`` apart.

        Args:
            step: Largest gap [s] between check times.
            per_piece: Fewest check times per piece (beyond its phase switches).
        """
        parts = []
        for p in self.pieces:
            n = max(per_piece, math.ceil(p.duration / step))
            parts += [p.start_time + np.linspace(0.0, p.duration, n + 1), p.start_time + p.phase_times()]
        t = np.unique(np.concatenate(parts))
        return t[(t >= 0.0) & (t <= self.duration)]
