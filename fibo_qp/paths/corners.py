"""Cornering within a tolerance: a stroke's gentle corners rounded so that the pen need not stop there.

At a join of two straight segments turning by θ (more than the smooth-join tolerance, at most ``max_angle``), the
corner is replaced by the tangent arc whose deviation from it is at most δ (``trajectory.corner_tolerance``), as
CNC controllers' junction deviation and MoveIt Pilz's blend radius do (:mod:`fibo_qp.paths.blend`):

    R = δ·cos(θ/2) / (1 − cos(θ/2)),   tangent length t = R·tan(θ/2),

with t at most half of each adjacent segment (each segment shares its length between the arcs at its two ends;
where t is cut, R = t / tan(θ/2) and the deviation is below δ). The stroke then is one smooth run, drawn without a
stop at the speed the joints allow through the arcs' curvature (:func:`fibo_qp.timing.path.time_path`).

Sharper corners (the apex of an A, a cusp) keep their stop; joins next to an arc are left as they are. The
intended stroke (``strokes.json``) stays the glyph's, so the report's path error counts δ within its budget.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from fibo_qp.paths.blend import corner_radius, round_polyline, turning_angle
from fibo_qp.paths.segments import Line, Segment

SHARE = 0.5
"""Largest fraction of a segment's length that the arc at one of its ends may take."""


def _radius(
    p0: np.ndarray, p1: np.ndarray, p2: np.ndarray, deviation: float, min_angle: float, max_angle: float
) -> float:
    theta = turning_angle(p1 - p0, p2 - p1)
    if not min_angle < theta <= max_angle:
        return 0.0
    r = corner_radius(theta, deviation)
    room = SHARE * min(float(np.linalg.norm(p1 - p0)), float(np.linalg.norm(p2 - p1)))
    half = math.tan(theta / 2.0)
    return min(r, room / half) * (1.0 - 1e-9)


def round_corners(
    segments: Sequence[Segment], deviation: float, max_angle: float, min_angle: float = 0.0
) -> list[Segment]:
    """A stroke's segments with every line-to-line corner turning by (``min_angle``, ``max_angle``] [rad] rounded.

    Args:
        segments: The stroke, each segment starting where the previous one ends.
        deviation: Largest distance δ [m] of an arc from the corner it replaces (0: nothing is rounded).
        max_angle: Corners turning more than this [rad] keep their stop.
        min_angle: Corners turning this little or less [rad] are smooth joins already and stay as they are.

    Returns:
        The segments with arcs in place of the rounded corners (the same list if none is).
    """
    if deviation <= 0.0 or max_angle <= 0.0:
        return list(segments)
    out: list[Segment] = []
    run: list[np.ndarray] = []  # vertices of the current run of lines

    def flush() -> None:
        if len(run) >= 2:
            radii = [
                _radius(run[i - 1], run[i], run[i + 1], deviation, min_angle, max_angle) for i in range(1, len(run) - 1)
            ]
            out.extend(round_polyline(run, radii) if any(radii) else [Line(a, b) for a, b in itertools.pairwise(run)])
        run.clear()

    for seg in segments:
        if isinstance(seg, Line):
            if not run:
                run.append(np.asarray(seg.start, dtype=float))
            run.append(np.asarray(seg.end, dtype=float))
        else:
            flush()
            out.append(seg)
    flush()
    return out
