"""Seams: where a closed stroke (an O, a 0, a loop of an SVG) starts and ends, chosen to shorten the pen-up travel.

A closed stroke ends where it starts, and may start anywhere along it: :func:`seam_candidates` gives it drawn from
each joint of its segments and from the middle of each arc (the arc split in two there), in the same direction.
The ink is the same curve; only the point where the pen meets and leaves the paper moves. :func:`place_seams`
picks for each closed stroke of an ordered sequence the candidate nearest (in and out) to its neighbours: the end
of the stroke before (or home) and the start of the stroke after (or home). Pen plotters' tools do the same
(vpype's ``reloop`` moves seams, at random).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from fibo_qp.paths.segments import Arc, Segment
from fibo_qp.planning.hops import JOIN_DISTANCE


def is_closed(ws: Any) -> bool:
    """Whether the stroke ends where it starts (within JOIN_DISTANCE) and has more than one point."""
    return bool(ws.segments) and float(np.linalg.norm(ws.end - ws.start)) <= JOIN_DISTANCE


def _split(arc: Arc) -> tuple[Arc, Arc]:
    """An arc as its two halves."""
    middle = arc.point(0.5)
    return Arc(arc.start, arc.point(0.25), middle), Arc(middle, arc.point(0.75), arc.end)


def seam_candidates(ws: Any) -> list[Any]:
    """The stroke drawn from each joint of its segments and from the middle of each arc (module docstring); the
    stroke as it is first. A stroke that is not closed has only itself."""
    if not is_closed(ws):
        return [ws]
    segs: list[Segment] = list(ws.segments)
    out = [ws]
    for k in range(len(segs)):
        if k > 0:
            out.append(dataclasses.replace(ws, segments=segs[k:] + segs[:k], _points=None))
        seg = segs[k]
        if isinstance(seg, Arc):
            first, second = _split(seg)
            out.append(dataclasses.replace(ws, segments=[second, *segs[k + 1 :], *segs[:k], first], _points=None))
    return out


def place_seams(strokes: Sequence[Any], home: np.ndarray | None = None) -> list[Any]:
    """The ordered strokes with each closed one started at its candidate seam nearest its neighbours: the stroke
    before's end (home, or none, for the first) and the stroke after's start (home, or none, for the last). Only
    the ways into and out of a closed stroke change, and each only gets shorter or stays."""
    out = list(strokes)
    for i, ws in enumerate(out):
        options = seam_candidates(ws)
        if len(options) == 1:
            continue
        before = out[i - 1].end if i > 0 else home
        after = out[i + 1].start if i + 1 < len(out) else home
        if before is None and after is None:
            continue
        near = [sum(float(np.linalg.norm(c.start - p)) for p in (before, after) if p is not None) for c in options]
        out[i] = options[int(np.argmin(near))]  # the first (as it is) on a tie
    return out
