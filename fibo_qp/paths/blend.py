"""Corners rounded by tangent arcs: a polyline becomes one tangent-continuous path.

At an interior vertex P with incoming direction u₁ and outgoing u₂ (unit), turning angle θ = acos(u₁·u₂), a circular
arc of radius R tangent to both legs replaces the corner. It touches the legs at the tangent points
A = P − t·u₁ and B = P + t·u₂, t = R·tan(θ/2), and passes through the point M = P + (R/cos(θ/2) − R)·b on the
bisector b = (u₂ − u₁)/|u₂ − u₁|. Its deviation from the corner is |P − M| = R·(1/cos(θ/2) − 1); for a deviation δ
the radius is

    R = δ·cos(θ/2) / (1 − cos(θ/2)).

The same construction rounds a stroke's corner within a tolerance (:func:`corner_radius`) and the corners of a
hop from one stroke to the next (:mod:`fibo_qp.planning.hops`), in any plane of space.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fibo_qp.paths.segments import Arc, Line, Segment

_STRAIGHT = 1e-9  # [rad] a vertex turning less than this is not a corner
_TINY = 1e-9  # [m] shorter lines are dropped (their direction is noise); the next piece starts where the last ends


def turning_angle(u1: np.ndarray, u2: np.ndarray) -> float:
    """The angle [rad] between two directions: 0 straight on, π a reversal."""
    n1, n2 = float(np.linalg.norm(u1)), float(np.linalg.norm(u2))
    return math.acos(max(-1.0, min(1.0, float(u1 @ u2) / (n1 * n2))))


def corner_radius(theta: float, deviation: float) -> float:
    """The arc radius [m] that rounds a corner of turning angle ``theta`` [rad] within ``deviation`` [m]."""
    c = math.cos(theta / 2.0)
    return deviation * c / (1.0 - c) if c < 1.0 else math.inf


def tangent_length(theta: float, radius: float) -> float:
    """How far [m] from the corner the arc of ``radius`` [m] touches each leg: R·tan(θ/2)."""
    return radius * math.tan(theta / 2.0)


def corner_arc(p_prev: np.ndarray, p: np.ndarray, p_next: np.ndarray, radius: float) -> Arc:
    """The tangent arc of ``radius`` [m] at the corner ``p`` between the legs from ``p_prev`` and to ``p_next``.

    Raises:
        ValueError: The legs are collinear (no corner) or shorter than the arc's tangent length.
    """
    p_prev, p, p_next = (np.asarray(x, dtype=float) for x in (p_prev, p, p_next))
    l1, l2 = float(np.linalg.norm(p - p_prev)), float(np.linalg.norm(p_next - p))
    u1, u2 = (p - p_prev) / l1, (p_next - p) / l2
    theta = turning_angle(u1, u2)
    if theta < _STRAIGHT or theta > math.pi - 1e-6:
        raise ValueError(f"no tangent arc at a vertex turning {math.degrees(theta):.3g} deg")
    t = tangent_length(theta, radius)
    if t > min(l1, l2) * (1.0 + 1e-9):
        raise ValueError(f"a tangent arc of radius {radius:.3g} m needs legs of {t:.3g} m, not {min(l1, l2):.3g} m")
    bis = (u2 - u1) / float(np.linalg.norm(u2 - u1))
    mid = p + radius * (1.0 / math.cos(theta / 2.0) - 1.0) * bis
    return Arc(p - t * u1, mid, p + t * u2)


def round_polyline(points: Sequence[np.ndarray], radii: Sequence[float]) -> list[Segment]:
    """The polyline through ``points`` with interior vertex i + 1 rounded by a tangent arc of ``radii[i]`` [m].

    A radius of 0 (or a vertex that does not turn) keeps the corner sharp. The caller keeps the tangent lengths
    of the two arcs on each leg within its length.

    Returns:
        Lines and arcs, each starting where the previous one ends; tangent-continuous at every rounded vertex.
    """
    pts = [np.asarray(p, dtype=float) for p in points]
    if len(radii) != max(0, len(pts) - 2):
        raise ValueError(f"{len(pts)} points need {max(0, len(pts) - 2)} radii, not {len(radii)}")
    segments: list[Segment] = []
    here = pts[0]
    for i in range(1, len(pts) - 1):
        r = float(radii[i - 1])
        arc = None
        if r > 0:
            try:
                arc = corner_arc(pts[i - 1], pts[i], pts[i + 1], r)
            except ValueError:
                arc = None
        if arc is None:
            if float(np.linalg.norm(pts[i] - here)) > _TINY:
                segments.append(Line(here, pts[i]))
            here = pts[i]
            continue
        if float(np.linalg.norm(arc.start - here)) > _TINY:
            segments.append(Line(here, np.asarray(arc.start)))
            here = np.asarray(arc.start)
        segments.append(Arc(here, arc.via, arc.end))
        here = np.asarray(arc.end)
    if float(np.linalg.norm(pts[-1] - here)) > _TINY:
        segments.append(Line(here, pts[-1]))
    return segments
