"""α(t) from a path-velocity curve: the timing of a move that varies its speed along the path.

Input: a grid 0 = s_0 < ... < s_N = 1 and the path velocity v_k = α̇ at each grid point [1/s], with v_0 = v_N = 0,
as :mod:`fibo_qp.path_timing` computes it. Between grid points α̈ is constant, u_k = (v_{k+1}² − v_k²)/(2Δs_k), so
each interval takes Δt_k = 2Δs_k/(v_k + v_{k+1}) and α(t) is piecewise quadratic: the classic discrete form of a
time-optimal path parameterisation. Its α̈ jumps (unbounded jerk).

To bound the jerk, α(t) is smoothed by a moving average over a window of τ seconds (a box FIR filter):
α_τ(t) = (1/τ)∫_{t−τ}^{t} α(t′)dt′, so α̇_τ(t) = (α(t) − α(t − τ))/τ and α̈_τ(t) = (α̇(t) − α̇(t − τ))/τ. The path
is unchanged (only its timing is filtered); α̇_τ ≥ 0 and |α̈_τ| ≤ max|α̈|; the jerk |α⃛_τ| ≤ (max α̈ − min α̈)/τ; the
move lasts τ longer and still starts and ends at rest, now with α̈ = 0 too. α_τ is a cubic between knots (the grid
times and the same shifted by τ), stored exactly as one polynomial per knot interval: :meth:`PathProfile.at` costs a
bisection and a few multiplications (about 1 µs).
"""

from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np

from fibo_qp.errors import ConfigError, FiboQPError

_KNOT_TOL = 1e-12  # [s] knots closer than this are merged


class ProfileError(FiboQPError):
    """A path-velocity curve that cannot be a move's timing (not increasing, negative, a stop inside)."""


class PathProfile:
    """A smoothed α(t) from 0 to 1, at rest at both ends, from a path-velocity curve on a grid (module docstring).

    Args:
        s: Grid of the path parameter, shape (N + 1,), increasing from 0 to 1.
        v: α̇ at the grid points [1/s], shape (N + 1,), ≥ 0, zero at both ends and positive inside.
        smoothing: Width τ of the moving average [s]; 0 for none.
        minimum_duration: Requested duration [s]; if longer than the profile, time is stretched uniformly (α̇
            scales by T/T_req, α̈ by its square). ``None``: as fast as the curve allows.
        slowdown: Factor ≥ 1 the natural duration is stretched by (used to keep limits met after smoothing).

    Attributes:
        smoothing: τ [s].
        requested_duration: ``minimum_duration`` as given [s], or ``None``.
        natural_duration: Duration before any requested stretch [s].
        duration: The profile's duration T [s].

    Raises:
        ProfileError: The grid or the velocities are not as described.
        ConfigError: ``minimum_duration`` is negative or not finite, or ``smoothing`` is negative.
    """

    def __init__(
        self,
        s: np.ndarray,
        v: np.ndarray,
        smoothing: float = 0.0,
        minimum_duration: float | None = None,
        slowdown: float = 1.0,
    ):
        s = np.asarray(s, dtype=float)
        v = np.asarray(v, dtype=float)
        if s.ndim != 1 or s.shape != v.shape or s.size < 2:
            raise ProfileError(f"path profile: s {s.shape} and v {v.shape} must be vectors of one size >= 2")
        ds = np.diff(s)
        if abs(s[0]) > 1e-12 or abs(s[-1] - 1.0) > 1e-12 or np.any(ds <= 0):
            raise ProfileError("path profile: the grid must increase strictly from 0 to 1")
        if np.any(v < 0) or not np.all(np.isfinite(v)) or np.any(v[:-1] + v[1:] <= 0):
            raise ProfileError("path profile: velocities must be finite, >= 0, and never zero at two neighbours")
        if not (smoothing >= 0 and math.isfinite(smoothing)):
            raise ConfigError(f"path profile: smoothing must be a finite number >= 0 [s], not {smoothing!r}")
        if minimum_duration is not None and not (0.0 <= float(minimum_duration) < math.inf):
            raise ConfigError(
                f"path profile: minimum_duration must be a finite number >= 0 [s], not {minimum_duration!r}"
            )
        v = v.copy()
        v[0] = v[-1] = 0.0
        dt = 2.0 * ds / (v[:-1] + v[1:])
        self._t = np.concatenate([[0.0], np.cumsum(dt)])  # (N + 1,) grid times of the raw profile [s]
        self._s, self._v = s, v
        self._u = (v[1:] ** 2 - v[:-1] ** 2) / (2.0 * ds)  # (N,) α̈ on each interval [1/s²]
        big_s = s[:-1] * dt + v[:-1] * dt**2 / 2 + self._u * dt**3 / 6
        self._S = np.concatenate([[0.0], np.cumsum(big_s)])  # ∫α dt at the grid times [s]
        self._T = float(self._t[-1])
        self.smoothing = float(smoothing)
        self.requested_duration = None if minimum_duration is None else float(minimum_duration)
        self.natural_duration = (self._T + self.smoothing) * max(1.0, float(slowdown))
        self.duration = max(self.natural_duration, self.requested_duration or 0.0)
        self._k = (self._T + self.smoothing) / self.duration  # time scale of the stored profile
        self._build()

    # --- the raw profile and its filtered version, vectorised -------------------------------------------------

    def _raw(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(∫α dt, α, α̇, α̈) of the unfiltered profile at times ``t`` (any real) [s]."""
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self._t, t, side="right") - 1, 0, len(self._u) - 1)
        h = t - self._t[i]
        s0, v0, u = self._s[i], self._v[i], self._u[i]
        big = self._S[i] + s0 * h + v0 * h**2 / 2 + u * h**3 / 6
        a = s0 + v0 * h + u * h**2 / 2
        da = v0 + u * h
        before, after = t <= 0.0, t >= self._T
        big = np.where(before, 0.0, np.where(after, self._S[-1] + (t - self._T), big))
        a = np.where(before, 0.0, np.where(after, 1.0, a))
        da = np.where(before | after, 0.0, da)
        u = np.where(before | after, 0.0, u)
        return big, a, da, u

    def _filtered(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(α, α̇, α̈, α⃛) of the smoothed profile at times ``t`` [s] of the stored (unstretched) time axis."""
        tau = self.smoothing
        big1, a1, da1, u1 = self._raw(t)
        if tau == 0.0:
            return a1, da1, u1, np.zeros_like(a1)
        big0, a0, da0, u0 = self._raw(np.asarray(t) - tau)
        return (big1 - big0) / tau, (a1 - a0) / tau, (da1 - da0) / tau, (u1 - u0) / tau

    def _build(self) -> None:
        end = self._T + self.smoothing
        knots = np.concatenate([self._t, self._t + self.smoothing]) if self.smoothing > 0 else self._t.copy()
        knots = np.unique(np.clip(knots, 0.0, end))
        keep = np.concatenate([[True], np.diff(knots) > _KNOT_TOL])
        knots = knots[keep]
        knots[-1] = end
        if len(knots) < 2:
            knots = np.array([0.0, end])
        start, w = knots[:-1], np.diff(knots)
        # Each piece is a cubic: its Taylor coefficients at the start follow from the values at the middle, which
        # is never a knot (so no one-sided limits are needed).
        a, da, dda, j = self._filtered(start + w / 2)
        h = -w / 2
        c0 = a + h * (da + h * (dda / 2 + h * j / 6))
        c1 = da + h * (dda + h * j / 2)
        c2 = dda + h * j
        self._knots = [float(x) for x in start]
        self._coef = [
            (float(x0), float(x1), float(x2) / 2.0, float(x3) / 6.0)
            for x0, x1, x2, x3 in zip(c0, c1, c2, j, strict=True)
        ]

    # --- evaluation -------------------------------------------------------------------------------------------

    @property
    def lengthened(self) -> bool:
        """True when a duration was requested and the limits made the profile longer than that."""
        return self.requested_duration is not None and self.duration > self.requested_duration + 1e-9

    @property
    def knots(self) -> np.ndarray:
        """Times [s] where the cubic pieces of α(t) meet, on the profile's own (possibly stretched) time axis."""
        return np.array(self._knots) / self._k

    def at(self, t: float) -> tuple[float, float, float]:
        """(α, α̇ [1/s], α̈ [1/s²]) at time ``t`` [s]; (0, 0, 0) for t ≤ 0 and exactly (1, 0, 0) for t ≥ T."""
        if t <= 0.0:
            return 0.0, 0.0, 0.0
        if t >= self.duration:
            return 1.0, 0.0, 0.0
        k = self._k
        tt = t * k
        i = bisect_right(self._knots, tt) - 1
        c0, c1, c2, c3 = self._coef[i]
        h = tt - self._knots[i]
        a = c0 + h * (c1 + h * (c2 + h * c3))
        return (1.0 if a > 1.0 else a), k * (c1 + h * (2.0 * c2 + 3.0 * h * c3)), k * k * (2.0 * c2 + 6.0 * h * c3)

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised :meth:`at`: (α, α̇, α̈) at times ``t`` [s], each shaped like ``t``."""
        t = np.asarray(t, dtype=float)
        k = self._k
        a, da, dda, _ = self._filtered(np.clip(t, 0.0, self.duration) * k)
        a = np.where(t >= self.duration, 1.0, np.clip(a, 0.0, 1.0))
        return a, np.where(t >= self.duration, 0.0, k * da), np.where(t >= self.duration, 0.0, k * k * dda)
