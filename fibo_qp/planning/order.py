"""Stroke order: the order and direction of strokes that shorten the pen-up travel between them.

The pen-up travel of a sequence of strokes is ``Σ_i ‖start_{i+1} − end_i‖`` [m] (from each stroke's end to the
next one's start), plus, when the pen's ``home`` is given, ``‖start_0 − home‖ + ‖home − end_last‖``: the ways from
and back to home, which the arm travels too. :func:`order_strokes` shortens it as vpype's ``linesort`` does: a
greedy nearest-neighbour tour (each next stroke the one with the nearest free end, turned when that end is its last
point), then 2-opt moves that reverse a run of strokes (order and direction; a run may start at the first stroke
and end at the last) while that shortens the travel. The 2-opt runs from the given order and from greedy tours
that start at the first stroke and, with ``home``, at home; with ``home`` each first runs as if there were none
(the tour free to start and end anywhere), then with the ways home, which often ends in a better local optimum
than either alone. The shortest result is kept. With ``seams`` the closed strokes are then started where they
come nearest their neighbours (:mod:`fibo_qp.planning.seams`) and the strokes ordered again, while that shortens
the travel.

``fibo-qp`` orders with the pen's home: a tour closed through home starts and ends near it, where one that only
counts the travel between strokes may start at one side of the drawing and end at the other. On the lab arm's
default canvas that shortens the planned job by 0.33 s for FIBO and 0.43 s for "FRA333 LAB4" in futural
(docs/bench.md, "Stroke order"). Each stroke keeps its ``letter`` and ``stroke`` labels, so that ``trace.csv`` and
``strokes.json`` still say what is drawn; a turned stroke is drawn from its end.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from fibo_qp.paths.segments import Arc, Line, Segment
from fibo_qp.planning.seams import place_seams

MAX_PASSES = 100
"""Most 2-opt passes over the sequence (each pass tries every pair of cut points)."""

SEAM_ROUNDS = 3
"""Most rounds of seam moves and reordering (:func:`order_strokes` with ``seams``)."""


def travel_length(strokes: Sequence[Any], home: npt.ArrayLike | None = None) -> float:
    """Pen-up travel [m] from each stroke's end to the next one's start, and from and back to ``home`` [m] when it
    is given (module docstring)."""
    travel = float(sum(np.linalg.norm(b.start - a.end) for a, b in itertools.pairwise(strokes)))
    if home is not None and len(strokes):
        p = np.asarray(home, dtype=float)
        travel += float(np.linalg.norm(strokes[0].start - p) + np.linalg.norm(p - strokes[-1].end))
    return travel


def reverse_segment(seg: Segment) -> Segment:
    """The same segment drawn from its end to its start."""
    if isinstance(seg, Line):
        return Line(seg.end, seg.start)
    return Arc(seg.end, seg.point(0.5), seg.start)


def reversed_stroke(ws: Any) -> Any:
    """A laid-out stroke (:class:`~fibo_qp.strokes.Stroke`) drawn the other way, same labels."""
    return dataclasses.replace(ws, segments=[reverse_segment(s) for s in reversed(ws.segments)], _points=None)


def _greedy(starts: np.ndarray, ends: np.ndarray, home: np.ndarray | None = None) -> list[tuple[int, bool]]:
    """Nearest-neighbour tour from ``home`` [m], or else from stroke 0: (index, turned) pairs."""
    n = len(starts)
    free = np.ones(n, dtype=bool)
    tour: list[tuple[int, bool]] = []
    here = home
    if home is None:
        free[0] = False
        tour.append((0, False))
        here = ends[0]
    while len(tour) < n:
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


def _two_opt(
    a: np.ndarray, b: np.ndarray, home: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """2-opt on oriented strokes with first points ``a`` and last points ``b`` (k, 3), the tour from and back to
    ``home`` [m] if given.

    Reversing the run i..j (order and direction) replaces the joins (b[i−1] → a[i]) and (b[j] → a[j+1]) by
    (b[i−1] → b[j]) and (a[i] → a[j+1]); before the first stroke and after the last, the join is with home, or
    none (the tour may then start and end anywhere). Returns the new order (indices into the input), which strokes
    are turned relative to the input, and the new a, b.
    """
    n = len(a)
    idx = np.arange(n)
    flip = np.zeros(n, dtype=bool)
    a, b = a.copy(), b.copy()
    after = np.full((1, 3), np.nan) if home is None else np.asarray(home, dtype=float)[None, :]
    for _ in range(MAX_PASSES):
        improved = False
        for i in range(n):
            j = np.arange(i, n)
            nxt = np.vstack([a[i + 1 :], after])  # a[j+1]; after the last: home, or none
            last = (j == n - 1) if home is None else np.zeros(len(j), dtype=bool)
            old_out = np.where(last, 0.0, np.linalg.norm(b[j] - nxt, axis=1))
            prev = b[i - 1] if i > 0 else (None if home is None else after[0])
            if prev is not None:
                old_in = float(np.linalg.norm(a[i] - prev))
                new_in = np.linalg.norm(b[j] - prev, axis=1)
            else:
                old_in, new_in = 0.0, np.zeros(len(j))
            new_out = np.where(last, 0.0, np.linalg.norm(a[i] - nxt, axis=1))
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


def order_strokes(strokes: Sequence[Any], home: npt.ArrayLike | None = None, seams: bool = False) -> list[Any]:
    """The strokes reordered and turned to shorten the pen-up travel (module docstring).

    Args:
        strokes: Laid-out strokes, each with ``start``, ``end`` [m, world] and ``segments``.
        home: The pen at home [m, world]: the travel counts the ways from and back to it. None: only the travel
            between strokes counts (as vpype's ``linesort``).
        seams: Also move the seams of closed strokes (:func:`~fibo_qp.planning.seams.place_seams`), ordering
            again after each move, for at most SEAM_ROUNDS rounds.

    Returns:
        The same strokes (turned ones replaced by :func:`reversed_stroke`) in the new order; never longer in
        travel (:func:`travel_length` with the same ``home``) than the input.
    """
    p_home = None if home is None else np.asarray(home, dtype=float)
    if len(strokes) < (2 if p_home is not None else 3):
        return list(strokes)  # one stroke: from and back to home is as long either way
    starts = np.array([ws.start for ws in strokes])
    ends = np.array([ws.end for ws in strokes])
    best, best_cost = None, travel_length(strokes, p_home)
    tours = [_greedy(starts, ends), [(k, False) for k in range(len(strokes))]]
    if p_home is not None:
        tours.append(_greedy(starts, ends, p_home))
    for tour in tours:  # 2-opt from each: each may end in a better local optimum
        order = np.array([k for k, _ in tour])
        turned = np.array([t for _, t in tour])
        a = np.where(turned[:, None], ends[order], starts[order])
        b = np.where(turned[:, None], starts[order], ends[order])
        idx, flip = np.arange(len(a)), np.zeros(len(a), dtype=bool)
        for way_home in [None] if p_home is None else [None, p_home]:  # with home: first as if without it
            i2, f2, a, b = _two_opt(a, b, way_home)
            idx, flip = idx[i2], flip[i2] ^ f2  # slot k now holds what slot i2[k] held, turned once more if f2[k]
            cost = float(np.linalg.norm(a[1:] - b[:-1], axis=1).sum())
            if p_home is not None:
                cost += float(np.linalg.norm(a[0] - p_home) + np.linalg.norm(p_home - b[-1]))
            if cost < best_cost:
                best_cost = cost
                best = [(int(order[i]), bool(turned[i] ^ f)) for i, f in zip(idx, flip, strict=True)]
    result = list(strokes) if best is None else [reversed_stroke(strokes[k]) if t else strokes[k] for k, t in best]
    if not seams:
        return result
    for _ in range(SEAM_ROUNDS):  # closed strokes started nearer their neighbours, then the order again
        moved = place_seams(result, p_home)
        if travel_length(moved, p_home) >= travel_length(result, p_home) - 1e-12:
            break
        result = order_strokes(moved, p_home)
    return result
