"""Distances from points to polylines in the plane: each segment measured exactly, and the pieces of the polylines
that cannot hold a point's nearest one left out (the path errors of the report and of ``drawing.png``)."""

from __future__ import annotations

import numpy as np


def point_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance [same unit] from each of ``points`` (k, d) to the polyline through ``polyline`` (m, d)."""
    if len(polyline) == 1:
        return np.linalg.norm(points - polyline[0], axis=1)
    a, b = polyline[:-1], polyline[1:]  # (m-1, d)
    ab = b - a
    ab2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    best = np.full(len(points), np.inf)
    for start in range(0, len(points), 512):  # chunks bound the (chunk, m-1, d) temporary
        p = points[start : start + 512, None, :]
        s = np.clip(np.einsum("kij,ij->ki", p - a, ab) / ab2, 0.0, 1.0)
        d = np.linalg.norm(p - (a + s[..., None] * ab), axis=2)
        best[start : start + 512] = d.min(axis=1)
    return best


def distance_to_polylines(points: np.ndarray, lines: list[np.ndarray], chunk: int = 32) -> np.ndarray:
    """Distance from each of ``points`` (k, 2) to the nearest of the polylines ``lines`` [(m, 2)], exactly, without
    measuring every point against every segment.

    The polylines are cut into pieces of ``chunk`` segments. A point's distance to a piece is at least its distance
    to the piece's bounding box and at most its distance to the piece's first vertex; only the pieces whose lower
    bound is within the least upper bound can hold the nearest point, and only those are measured.
    """
    pieces = [line[i : i + chunk + 1] for line in lines for i in range(0, max(len(line) - 1, 1), chunk)]
    out = np.full(len(points), np.inf)
    if not pieces or not len(points):
        return out
    lo = np.array([p.min(axis=0) for p in pieces])  # (c, 2)
    hi = np.array([p.max(axis=0) for p in pieces])
    first = np.array([p[0] for p in pieces])
    for start in range(0, len(points), 1024):  # blocks bound the (block, c, 2) temporaries
        pts = points[start : start + 1024]
        gap = np.maximum(np.maximum(lo[None] - pts[:, None], pts[:, None] - hi[None]), 0.0)  # (b, c, 2)
        lower = np.hypot(gap[..., 0], gap[..., 1])
        to_first = pts[:, None] - first[None]
        upper = np.hypot(to_first[..., 0], to_first[..., 1]).min(axis=1)  # (b,)
        candidates = lower <= upper[:, None] + 1e-12
        block = out[start : start + 1024]  # a view: written in place
        for c in np.flatnonzero(candidates.any(axis=0)):
            sel = np.flatnonzero(candidates[:, c])
            block[sel] = np.minimum(block[sel], point_to_polyline(pts[sel], pieces[c]))
    return out
