"""Stroke order: the order and direction of strokes that shorten the pen-up travel between them.

The pen-up travel of a sequence of strokes is ``Σ_i ‖start_{i+1} − end_i‖`` [m] (from each stroke's end to the
next one's start; the ways from and back to home are not counted). :func:`order_strokes` shortens it as vpype's
``linesort`` does: a greedy nearest-neighbour tour (from the first stroke as given, each next stroke the one with
the nearest free end, turned when that end is its last point), then 2-opt moves that reverse a run of strokes
(order and direction; a run may start at the first stroke, so the tour may start with any stroke) while that
shortens the travel; the 2-opt runs from the greedy tour and from the given order, and the shorter result is kept.
Each stroke keeps its ``letter`` and ``stroke`` labels, so
that ``trace.csv`` and ``strokes.json`` still say what is drawn; a turned stroke is drawn from its end.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from fibo_qp.paths.segments import Arc, Line, Segment

MAX_PASSES = 100
"""Most 2-opt passes over the sequence (each pass tries every pair of cut points)."""


def travel_length(strokes: Sequence[Any]) -> float:
    """Pen-up travel [m] from each stroke's end to the next one's start (module docstring)."""
    return float(sum(np.linalg.norm(b.start - a.end) for a, b in itertools.pairwise(strokes)))


def reverse_segment(seg: Segment) -> Segment:
    """The same segment drawn from its end to its start."""
    if isinstance(seg, Line):
        return Line(seg.end, seg.start)
    return Arc(seg.end, seg.point(0.5), seg.start)


def reversed_stroke(ws: Any) -> Any:
    """A laid-out stroke (:class:`~fibo_qp.strokes.Stroke`) drawn the other way, same labels."""
    return dataclasses.replace(ws, segments=[reverse_segment(s) for s in reversed(ws.segments)], _points=None)


def _greedy(starts: np.ndarray, ends: np.ndarray) -> list[tuple[int, bool]]:
    """Nearest-neighbour tour from stroke 0: (index, turned) pairs."""
    n = len(starts)
    free = np.ones(n, dtype=bool)
    free[0] = False
    tour = [(0, False)]
    here = ends[0]
    for _ in range(n - 1):
        d_start = np.linalg.norm(starts - here, axis=1)
        d_end = np.linalg.norm(ends - here, axis=1)
        d_start[~free] = np.inf
        d_end[~free] = np.inf
        i, j = int(np.argmin(d_start)), int(np.argmin(d_end))
        k, turned = (i, False) if d_start[i] <= d_end[j] else (j, True)
        free[k] = False
        tour.append((k, turned))
        here = starts[k] if turned else ends[k]
    return tour


def _two_opt(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """2-opt on oriented strokes with first points ``a`` and last points ``b`` (k, 3).

    Reversing the run i..j (order and direction) replaces the joins (b[i−1] → a[i]) and (b[j] → a[j+1]) by
    (b[i−1] → b[j]) and (a[i] → a[j+1]); a run that starts at the first stroke has no join before it (the tour
    may start anywhere). Returns the new order (indices into the input), which strokes are turned relative to the
    input, and the new a, b.
    """
    n = len(a)
    idx = np.arange(n)
    flip = np.zeros(n, dtype=bool)
    a, b = a.copy(), b.copy()
    for _ in range(MAX_PASSES):
        improved = False
        for i in range(n):
            j = np.arange(i, n)
            nxt = np.vstack([a[i + 1 :], np.full((1, 3), np.nan)])  # a[j+1], none after the last
            old_out = np.where(j < n - 1, np.linalg.norm(b[j] - nxt, axis=1), 0.0)
            if i > 0:
                old_in = float(np.linalg.norm(a[i] - b[i - 1]))
                new_in = np.linalg.norm(b[j] - b[i - 1], axis=1)
            else:
                old_in, new_in = 0.0, np.zeros(len(j))
            new_out = np.where(j < n - 1, np.linalg.norm(a[i] - nxt, axis=1), 0.0)
            gain = old_in + old_out - new_in - new_out
            k = int(np.argmax(gain))
            if gain[k] > 1e-12:
                jj = i + k
                sl = slice(i, jj + 1)
                a[sl], b[sl] = b[sl][::-1].copy(), a[sl][::-1].copy()
                idx[sl] = idx[sl][::-1].copy()
                flip[sl] = ~flip[sl][::-1]
                improved = True
        if not improved:
            break
    return idx, flip, a, b


def order_strokes(strokes: Sequence[Any]) -> list[Any]:
    """The strokes reordered and turned to shorten the pen-up travel (module docstring).

    Args:
        strokes: Laid-out strokes, each with ``start``, ``end`` [m, world] and ``segments``.

    Returns:
        The same strokes (turned ones replaced by :func:`reversed_stroke`) in the new order; never longer in
        travel than the input.
    """
    if len(strokes) < 3:
        return list(strokes)
    starts = np.array([ws.start for ws in strokes])
    ends = np.array([ws.end for ws in strokes])
    best, best_travel = None, travel_length(strokes)
    given = [(k, False) for k in range(len(strokes))]
    for tour in (_greedy(starts, ends), given):  # 2-opt from both: each may end in a better local optimum
        order = np.array([k for k, _ in tour])
        turned = np.array([t for _, t in tour])
        a = np.where(turned[:, None], ends[order], starts[order])
        b = np.where(turned[:, None], starts[order], ends[order])
        idx, flip, a, b = _two_opt(a, b)
        travel = float(np.linalg.norm(a[1:] - b[:-1], axis=1).sum())
        if travel < best_travel:
            best_travel = travel
            best = [(int(order[i]), bool(turned[i] ^ f)) for i, f in zip(idx, flip, strict=True)]
    if best is None:
        return list(strokes)
    return [reversed_stroke(strokes[k]) if t else strokes[k] for k, t in best]
