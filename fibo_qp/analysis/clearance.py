"""The clearance rule off the strokes (docs/canvas.md), as a test on pen positions.

Between strokes the pen stands at least ``lift`` above the plane, except within ``lift`` (measured in the plane) of
the end of the stroke it has just left or of the start of the stroke it is going to: there it may be lower, but it
leaves no ink (it is more than 1 mm above the plane) unless it is on that stroke end.

Both the plan (to check a hop before it is timed) and the report (on every tick of ``trace.csv`` off the strokes)
use :func:`clearance_deficit`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

INK_DISTANCE = 0.001
"""The pen leaves ink within this distance [m] of the plane (docs/canvas.md)."""


def height_and_offsets(
    points: np.ndarray, normal: np.ndarray, anchors: Sequence[np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Height above the plane [m] of each point (k, 3) and its in-plane distance [m] to each anchor, shape (k, a).

    Args:
        points: Pen positions [m, world].
        normal: Unit canvas normal.
        anchors: Points on the plane [m, world]: the stroke end left and the stroke start next.
    """
    n = np.asarray(normal, dtype=float)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    if not len(anchors):
        return np.full(len(pts), np.inf), np.full((len(pts), 0), np.inf)
    anc = np.asarray(anchors, dtype=float)
    rel = pts[:, None, :] - anc[None, :, :]  # (k, a, 3)
    h = rel @ n  # (k, a)
    flat = rel - h[..., None] * n
    return h[:, 0], np.linalg.norm(flat, axis=2)


def clearance_deficit(
    points: np.ndarray,
    normal: np.ndarray,
    anchors: Sequence[np.ndarray],
    lift: float,
    ink_radius: float,
    plane_height: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """How far [m] each point falls short of the rule, and whether it leaves ink off the strokes.

    Args:
        points: Pen positions (k, 3) [m, world], none of them drawing.
        normal: Unit canvas normal.
        anchors: The stroke end just left and/or the stroke start next, on the plane [m, world].
        lift: The clearance [m].
        ink_radius: How far [m] in the plane from an anchor ink still counts as on the stroke.
        plane_height: Heights above the plane [m] if known (else from the first anchor).

    Returns:
        ``deficit`` (k,): lift − height where the point is farther than ``lift`` in the plane from every anchor,
        else 0 (negative values are clipped to 0); ``stray`` (k,), bool: the point is within 1 mm of the plane and
        farther than ``ink_radius`` from every anchor, or below the plane.
    """
    h, off = height_and_offsets(points, normal, anchors)
    if plane_height is not None:
        h = np.asarray(plane_height, dtype=float)
    near = off.min(axis=1) if off.shape[1] else np.full(len(h), np.inf)
    deficit = np.where(near > lift, np.maximum(lift - h, 0.0), 0.0)
    stray = ((h <= INK_DISTANCE) & (near > ink_radius)) | (h < -INK_DISTANCE)
    return deficit, stray
