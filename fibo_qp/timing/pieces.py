"""Pieces of a move for chained Ruckig profiles: where to cut the path, each piece's limits, the join velocities.

Input (from :mod:`fibo_qp.timing.path`): the grid s_k, the limits at each grid point as rows a·u + b·x ≤ c and
x ≤ x_cap (u = α̈, x = α̇²), the time-optimal x*_k of the forward/backward pass, and the speed limit x̄_k (the
largest x with some admissible u).

**A piece's limits.** On a piece Ruckig keeps α̇ ∈ [0, V] and α̈ ∈ [−D, A]. Every state of that box must be
admissible at every grid point of the piece: a row with a > 0 needs a·A + b⁺V² ≤ c, one with a < 0 needs
−a·D + b⁺V² ≤ c (b⁺ = max(b, 0)), and V² ≤ x_cap. Given V this fixes the largest A(V) and D(V) exactly; V_top is
where one of them reaches 0 (beyond it α̈ = 0 is not admissible everywhere on the piece). The rows are linear in
(q′, q″), so the box also holds between grid points for q′, q″ interpolated linearly. Of a join pair (the two
grid points 1e-9 apart at a join of a :class:`~fibo_qp.paths.chain.PathChain`) a piece that only touches the far
member leaves it out: the piece spends ~1e-10 s there, at α̈ = 0.

**Where to cut.** Where x* runs along the limit (x* ≥ γ·x̄), the time-optimal profile cruises or follows the limit:
cut at both ends of each such stretch, and inside it wherever √x̄ varies by more than a factor ρ, so that each
piece's V stays close to the limit all along. Between those stretches x* ramps (speeds up, brakes, or both): one
piece each. A ramp whose acceleration capacity falls with speed (arcs, near the singular pose) is faster in stages:
candidate cuts where √x* crosses fixed fractions of the ramp's peak are kept where they shorten the move, then cuts
are dropped where that shortens it (one greedy sweep each; every join costs a ramp of α̈ to zero and back).

**Join velocities.** v_j ≤ min(V_top on both sides, √x*_j, the largest α̇ at which α̈ = 0 is admissible at the join),
then a backward pass (each piece brakes from v_j to v_{j+1} within its length at V = v_j) and a forward pass (speeds
up from v_j to v_{j+1} at V = v_{j+1}), with the least distance of a jerk-limited velocity change between states of
zero acceleration: d = (v_a + v_b)/2 · T, T = |Δv|/A + A/J if |Δv| ≥ A²/J, else 2√(|Δv|/J). A piece at least that
long has a Ruckig profile (the change, then a cruise at the end velocity); a piece Ruckig still rejects has its join
velocities lowered by 1 % and the passes run again.

**V of a piece:** of a few candidates in [max(v_j, v_{j+1}), V_top], the one whose Ruckig profile is shortest (a
higher V cruises faster but leaves less α̈). A candidate whose A(V) or D(V) leaves the piece shorter than the
least distance of its velocity change is not handed to Ruckig, which would find no profile (and throw: most of the
time such a try costs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fibo_qp.timing.box import TINY, Box, Lines, linspace_list
from fibo_qp.trajectory.chained import PieceLimits, PieceProbe, ProfileError

ON_LIMIT = 0.95
"""γ: a grid point is on the speed limit where x* ≥ γ·x̄."""
LIMIT_RATIO = 1.1
"""ρ: largest ratio of √x̄ within one piece of a stretch on the limit."""
RAMP_LEVELS = (0.3, 0.5, 0.7, 0.85, 0.95)
"""Fractions of a ramp's peak √x* where it may be cut."""
_CANDIDATES = 12  # V candidates per piece above the lowest
_SLACK = 1e-7  # relative length a piece keeps in hand in the join passes
_TINY = TINY  # path parameter: shorter intervals are join pairs, shorter pieces are not made
_GAIN = 1e-4  # [s] a cut is kept, or dropped, when that saves more than this
_LOWER = 0.99  # factor on the join velocities of a piece Ruckig rejects
_RETRIES = 40
_SURE = 1e-6  # a change this much (relative) longer than its piece is surely one Ruckig finds no profile for


@dataclass(frozen=True)
class PiecePlan:
    """The pieces of a move.

    Attributes:
        cuts: Grid indices of the breaks, from 0 to N.
        breaks: s at the cuts.
        velocities: α̇ at the breaks [1/s], zero at both ends.
        limits: Each piece's limits.
        duration: Sum of the pieces' Ruckig durations [s].
    """

    cuts: tuple[int, ...]
    breaks: np.ndarray
    velocities: np.ndarray
    limits: tuple[PieceLimits, ...]
    duration: float


def change_distance(v0: float, v1: float, acc: float, jerk: float) -> float:
    """Least path length (α units) of a jerk-limited change of α̇ from ``v0`` to ``v1`` [1/s], α̈ = 0 at both ends.

    Args:
        v0: Start velocity [1/s].
        v1: End velocity [1/s].
        acc: Acceleration limit in the direction of the change [1/s²].
        jerk: Jerk limit [1/s³].
    """
    dv = abs(v1 - v0)
    if dv == 0.0:
        return 0.0
    if acc <= 0.0:
        return math.inf
    t = dv / acc + acc / jerk if dv >= acc * acc / jerk else 2.0 * math.sqrt(dv / jerk)
    return 0.5 * (v0 + v1) * t


def _reach(box: Box, v_from: float, v_cap: float, length: float, jerk: float, up: bool) -> float:
    """The largest α̇ in [v_from, v_cap] [1/s] that a piece of ``length`` can change to from ``v_from`` (``up``), or
    brake from to ``v_from`` (not ``up``), at V = that α̇ (bisection: the distance grows with it, A(V) and D(V) fall).
    """

    lines = box.lines(up)

    def ok(w: float) -> bool:
        x = w * w  # A(w) or D(w): the least of the lines at V = w
        return change_distance(v_from, w, min([u - b * x for u, b in lines]), jerk) <= length

    if ok(v_cap):
        return v_cap
    lo, hi = v_from, v_cap
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo


def zero_acceleration_cap(rows: tuple[np.ndarray, ...]) -> np.ndarray:
    """Per grid point, the largest α̇ [1/s] at which α̈ = 0 is admissible, shape (N + 1,)."""
    _, b, c, x_cap = rows
    bp = np.maximum(b, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(bp > 0, c / np.where(bp > 0, bp, 1.0), np.inf).min(axis=1)
    return np.sqrt(np.maximum(np.minimum(x_cap, z), 0.0))


class _Planner:
    """Join velocities and piece limits for a set of cuts, with caches (module docstring)."""

    def __init__(self, s: np.ndarray, rows: tuple[np.ndarray, ...], x: np.ndarray, jerk: float):
        self.s, self.rows, self.jerk = s, rows, jerk
        self.v_star = np.sqrt(np.maximum(x, 0.0))
        self.v_zero = zero_acceleration_cap(rows)
        # Python floats for the scalar work of the sweeps (the same values, without numpy's per-element cost)
        self._s, self._v_star, self._v_zero = s.tolist(), self.v_star.tolist(), self.v_zero.tolist()
        self._lines = Lines(rows)
        self._boxes: dict[tuple[int, int], Box] = {}
        self._pieces: dict[tuple[int, int, float, float], tuple[float, PieceLimits] | None] = {}
        self._reached: dict[tuple[int, int, float, float, bool], float] = {}

    def box(self, k0: int, k1: int) -> Box:
        key = (k0, k1)
        if key not in self._boxes:
            self._boxes[key] = Box(self._lines, self.s, k0, k1)
        return self._boxes[key]

    def join_cap(self, k: int) -> float:
        s, cap = self._s, min(self._v_star[k], self._v_zero[k])
        for n in (k - 1, k + 1):
            if 0 <= n < len(s) and abs(s[n] - s[k]) < _TINY:  # the other member of a join pair
                cap = min(cap, self._v_zero[n])
        return cap

    def reach(self, k0: int, k1: int, v_from: float, v_cap: float, length: float, up: bool) -> float:
        """:func:`_reach` on the piece k0..k1, cached."""
        key = (k0, k1, v_from, v_cap, up)
        if key not in self._reached:
            self._reached[key] = _reach(self.box(k0, k1), v_from, v_cap, length, self.jerk, up)
        return self._reached[key]

    def piece(self, k0: int, k1: int, v0: float, v1: float) -> tuple[float, PieceLimits] | None:
        """The shortest Ruckig duration [s] over the V candidates and its limits, or None if none plans."""
        key = (k0, k1, v0, v1)
        if key not in self._pieces:
            box, best, probe = self.box(k0, k1), None, None
            lo, hi = max(v0, v1), box.v_top
            s0, s1 = self._s[k0], self._s[k1]
            cands = [lo, *linspace_list(lo, hi, _CANDIDATES + 1)[1:]] if hi > lo else [lo]
            for v in cands:
                if best is not None and v > 0.0 and (s1 - s0) / v >= best[0]:
                    continue  # α̇ ≤ v all along: no faster than the best so far (and ties keep the first)
                acc, dec = box.acc(v)
                if v <= 0.0 or acc <= 0.0 or dec <= 0.0:
                    continue
                if change_distance(v0, v1, acc if v1 > v0 else dec, self.jerk) > (s1 - s0) * (1.0 + _SURE):
                    continue  # too short for the change at these limits: Ruckig would find no profile (and throw)
                if probe is None:  # the first candidate Ruckig is asked about
                    probe = PieceProbe(s0, s1, v0, v1, self.jerk)
                t = probe.duration(v, acc, dec)
                if t is not None and (best is None or t < best[0]):
                    best = (t, v, acc, dec)
            self._pieces[key] = None if best is None else (best[0], PieceLimits(*best[1:], self.jerk))
        return self._pieces[key]

    def plan(self, cuts: list[int]) -> PiecePlan | None:
        """Join velocities, limits and durations for ``cuts``; None if some piece cannot be planned."""
        s, n = self._s, len(cuts) - 1
        boxes = [self.box(cuts[i], cuts[i + 1]) for i in range(n)]
        lengths = [(s[cuts[i + 1]] - s[cuts[i]]) * (1.0 - _SLACK) for i in range(n)]
        cap = [0.0] + [min(boxes[i].v_top, boxes[i + 1].v_top, self.join_cap(cuts[i + 1])) for i in range(n - 1)]
        cap.append(0.0)
        for _ in range(_RETRIES):
            v = list(cap)
            for i in range(n - 1, -1, -1):  # backward: brake within piece i
                if v[i] > v[i + 1]:
                    v[i] = self.reach(cuts[i], cuts[i + 1], v[i + 1], v[i], lengths[i], up=False)
            for i in range(n):  # forward: speed up within piece i
                if v[i + 1] > v[i]:
                    v[i + 1] = self.reach(cuts[i], cuts[i + 1], v[i], v[i + 1], lengths[i], up=True)
            found = [self.piece(cuts[i], cuts[i + 1], v[i], v[i + 1]) for i in range(n)]
            bad = [i for i, f in enumerate(found) if f is None]
            if not bad:
                limits = tuple(f[1] for f in found if f is not None)
                total = sum(f[0] for f in found if f is not None)
                return PiecePlan(tuple(cuts), self.s[list(cuts)].copy(), np.array(v), limits, total)
            for i in bad:
                cap[i], cap[i + 1] = v[i] * _LOWER, v[i + 1] * _LOWER
            cap[0] = cap[-1] = 0.0
        return None


def _limit_runs(x: np.ndarray, x_bar: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [k0, k1] where x* runs along the speed limit (not the move's two ends)."""
    on = (x >= ON_LIMIT * x_bar) & (x > 0)
    on[0] = on[-1] = False
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
    return [(int(k0), int(k1) - 1) for k0, k1 in zip(edges[0::2], edges[1::2], strict=True)]


def _base_cuts(x_bar: np.ndarray, runs: list[tuple[int, int]]) -> set[int]:
    cuts = {0, len(x_bar) - 1}
    for k0, k1 in runs:
        cuts |= {k0, k1}
        lo = hi = x_bar[k0]
        for k in range(k0 + 1, k1 + 1):
            lo, hi = min(lo, x_bar[k]), max(hi, x_bar[k])
            if hi > LIMIT_RATIO**2 * lo:
                cuts.add(k)
                lo = hi = x_bar[k]
    return cuts


def _ramp_cuts(v_star: np.ndarray, runs: list[tuple[int, int]]) -> list[int]:
    bounds = [0, *(k for r in runs for k in r), len(v_star) - 1]
    out: set[int] = set()
    for k0, k1 in zip(bounds[0::2], bounds[1::2], strict=True):
        ramp = v_star[k0 : k1 + 1]
        for level in RAMP_LEVELS:
            above = ramp >= level * ramp.max()
            out |= {k0 + int(i) + 1 for i in np.flatnonzero(above[1:] != above[:-1])}
    return sorted(out)


def _clean(s: np.ndarray, cuts: set[int] | list[int]) -> list[int]:
    """Sorted cuts without pieces shorter than _TINY (the move's ends kept)."""
    ordered = sorted(cuts)
    out = [ordered[0]]
    for k in ordered[1:-1]:
        if s[k] - s[out[-1]] > _TINY:
            out.append(k)
    if len(out) > 1 and s[ordered[-1]] - s[out[-1]] <= _TINY:
        out.pop()
    return [*out, ordered[-1]]


def plan_pieces(
    s: np.ndarray, rows: tuple[np.ndarray, ...], x: np.ndarray, x_bar: np.ndarray, jerk: float
) -> PiecePlan:
    """Cut a move into pieces and choose their limits and join velocities (module docstring).

    Args:
        s: Grid, shape (N + 1,), from 0 to 1.
        rows: (a, b, c, x_cap) of :func:`fibo_qp.timing.path.constraint_rows`.
        x: Time-optimal α̇² at the grid points [1/s²], shape (N + 1,).
        x_bar: Speed limit: the largest admissible α̇² at each grid point [1/s²], shape (N + 1,).
        jerk: Limit on |α⃛| [1/s³].

    Returns:
        The plan.

    Raises:
        ProfileError: No piece plan Ruckig accepts (not expected: standing still is always admissible).
    """
    planner = _Planner(s, rows, x, jerk)
    runs = _limit_runs(x, x_bar)
    cuts = _clean(s, _base_cuts(x_bar, runs))
    best = planner.plan(cuts)
    if best is None:
        raise ProfileError(f"no chain of Ruckig pieces fits the move's limits (cuts at s = {s[cuts].round(4)})")
    for k in _ramp_cuts(planner.v_star, runs):
        if k not in cuts:
            trial = planner.plan(_clean(s, [*cuts, k]))
            if trial is not None and trial.duration < best.duration - _GAIN:
                best, cuts = trial, list(trial.cuts)
    for k in list(cuts[1:-1]):
        trial = planner.plan([c for c in cuts if c != k])
        if trial is not None and trial.duration < best.duration - _GAIN:
            best, cuts = trial, list(trial.cuts)
    return best
