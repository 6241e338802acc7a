"""A piece's box of admissible (α̇, α̈): A(V) and D(V) from the limit rows of its grid points
(:mod:`fibo_qp.timing.pieces`, whose docstring gives the maths).

:class:`Lines` turns every grid point's rows into the lines A ≤ ua − ub·V² and D ≤ da − db·V² once per move;
:class:`Box` takes a piece's share of them, keeps the few that can be the lowest (:func:`envelope`) and evaluates
A(V), D(V) on Python floats: the planner's bisections call it tens of thousands of times per drawing.
"""

from __future__ import annotations

import math

import numpy as np

TINY = 1e-6
"""Path parameter: shorter intervals are join pairs (the two grid points either side of a join)."""


def linspace_list(start: float, stop: float, num: int) -> list[float]:
    """``np.linspace(start, stop, num).tolist()`` to the last bit (start + i·step, the end exactly ``stop``), without
    numpy's per-call cost: it runs thousands of times on a few points."""
    step = (stop - start) / (num - 1)
    if step == 0.0:  # numpy's other branch (a span too small to step)
        return np.linspace(start, stop, num).tolist()
    return [*(i * step + start for i in range(num - 1)), stop]


def envelope(c0: np.ndarray, c1: np.ndarray, x_top: float) -> tuple[np.ndarray, np.ndarray]:
    """The lines c0 − c1·x that can be the lowest somewhere on [0, x_top]: drops those that lie above another one at
    both ends (then above it all along), the others tested against the lowest lines at five points.

    The test, point after point: a line survives a point if it lies below that point's lowest line at x = 0 or at
    x_top, and a point's lowest line is kept there (a later point may still drop it). The lowest line at x = 0 has
    the least c0 and the one at x_top the least end value, so a line that is the lowest at no point survives those
    two points only if its end is below the first's and its c0 below the second's: the test runs on those few lines
    and on the lowest ones (the same lines kept, in the same order, as testing all of them).
    """
    if c0.size <= 8:
        return c0, c1
    xs = linspace_list(0.0, x_top, 5)
    at = c0 - c1 * np.array(xs[1:])[:, None]  # (4, m): the lines at the inner points and at x_top
    ends = at[-1]
    lowest = [int(c0.argmin()), *at.argmin(axis=1).tolist()]  # the lowest line at each point (at x = 0: c0)
    first, last = lowest[0], lowest[-1]
    maybe = np.flatnonzero((c0 < c0[last]) & (ends < ends[first])).tolist()
    idx = sorted({*maybe, *lowest})
    tests = [(j, float(c0[j]), float(ends[j])) for j in lowest]
    keep = []
    for i, a0, a1 in zip(idx, c0[idx].tolist(), ends[idx].tolist(), strict=True):
        kept = True
        for j, b0, b1 in tests:
            kept = i == j or (kept and (a0 < b0 or a1 < b1))
        if kept:
            keep.append(i)
    return c0[keep], c1[keep]


class Lines:
    """The rows of every grid point as the lines of the box (module docstring), computed once for all pieces.

    Per grid point k and row: A ≤ ua − ub·V² where a > 0, D ≤ da − db·V² where a < 0; and ``x_top[k]``, the
    largest V² at which some row of k leaves A or D no room (or x_cap, or a row on x alone, binds).
    """

    def __init__(self, rows: tuple[np.ndarray, ...]):
        a, b, c, x_cap = rows
        bp = np.maximum(b, 0.0)
        self.up, self.down = a > 1e-12, a < -1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            self.ua, self.ub = c / a, bp / a
            self.da, self.db = c / -a, bp / -a
            flat = ~(self.up | self.down) & (bp > 0)
            tops = [np.where(flat & (bp > 0), c / np.where(flat, bp, 1.0), np.inf)]
            for mask, num, den in ((self.up, self.ua, self.ub), (self.down, self.da, self.db)):
                pos = mask & (den > 0)
                tops.append(np.where(pos, num / np.where(pos, den, 1.0), np.inf))
        self.x_top = np.minimum(x_cap, np.minimum.reduce([t.min(axis=1) for t in tops]))
        # Each kind's lines of all grid points in one flat array, grid point after grid point, and where each point's
        # lines start: a piece's share is one slice (the lines that masking its rows gives, in the same order).
        self.up_lines = (self.ua[self.up], self.ub[self.up], [0, *np.cumsum(self.up.sum(axis=1)).tolist()])
        self.down_lines = (self.da[self.down], self.db[self.down], [0, *np.cumsum(self.down.sum(axis=1)).tolist()])


class Box:
    """A(V) and D(V) on the grid points k0..k1 (module docstring)."""

    def __init__(self, lines: Lines, s: np.ndarray, k0: int, k1: int):
        i0 = k0 + 1 if k1 > k0 + 1 and s[k0 + 1] - s[k0] < TINY else k0
        i1 = k1 - 1 if k1 - 1 > i0 and s[k1] - s[k1 - 1] < TINY else k1
        self.v_top = math.sqrt(max(float(lines.x_top[i0 : i1 + 1].min()), 0.0)) * (1.0 - 1e-6)
        x_top = self.v_top**2
        (ua, ub, at_u), (da, db, at_d) = lines.up_lines, lines.down_lines
        self.ua, self.ub = envelope(ua[at_u[i0] : at_u[i1 + 1]], ub[at_u[i0] : at_u[i1 + 1]], x_top)
        self.da, self.db = envelope(da[at_d[i0] : at_d[i1 + 1]], db[at_d[i0] : at_d[i1 + 1]], x_top)
        # The few lines left as Python floats: acc() runs in the bisections, where numpy's per-call cost dominates.
        self._up = list(zip(self.ua.tolist(), self.ub.tolist(), strict=True))
        self._down = list(zip(self.da.tolist(), self.db.tolist(), strict=True))

    def acc(self, v: float) -> tuple[float, float]:
        """(A, D) [1/s²] for α̇ ≤ ``v`` [1/s]."""
        x = v * v
        return min([u - b * x for u, b in self._up]), min([u - b * x for u, b in self._down])

    def lines(self, up: bool) -> list[tuple[float, float]]:
        """The lines (u, b) [1/s², 1] of A ≤ u − b·V² (``up``) or of D, as Python floats: A or D alone at V is the
        least u − b·V², as :meth:`acc` takes it (for a bisection that needs only one of them)."""
        return self._up if up else self._down
