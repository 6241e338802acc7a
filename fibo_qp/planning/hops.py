"""Blended hops: raise, travel and lower as one smooth move that does not stop above the paper.

A hop from the end A of one stroke to the start B of the next is a polyline in the vertical plane through A and B,
with in-plane coordinate x (from A toward B, d = |B − A|) and height z above the plane, whose corners are rounded
by tangent arcs (:func:`fibo_qp.paths.blend.round_polyline`). It leaves A and meets B straight along the normal
for at least :data:`NORMAL_LEG` (more than the 1 mm within which the pen leaves ink), so that its only ink is on
the stroke ends. The clearance rule (docs/canvas.md) lets it be lower than ``lift`` only within ``lift``, in the
plane, of A or B; every candidate is checked against the rule on samples every 0.2 mm
(:func:`fibo_qp.analysis.clearance.clearance_deficit`) and dropped if it breaks it.

Candidates (the plan times each and keeps the fastest, :func:`fibo_qp.planning.plan.time_plan`):

- the trapezoid (0, 0) → (0, lift) → (d, lift) → (d, 0), its two top corners rounded with tangent length up to
  lift − :data:`NORMAL_LEG` (quarter circles when the hop is long enough; sides inclined toward the middle, with
  the top reached within ``lift`` of A and B, measured 2-8 % slower on FIBO's hops, and were dropped);
- for a short hop (d ≤ 2·lift: every point between A and B is within ``lift`` of one of them) a lower tent
  (0, 0) → (0, z₁) → (d/2, h) → (d, z₁) → (d, 0), and a low box (0, 0) → (0, 2·NORMAL_LEG) → (d, 2·NORMAL_LEG) →
  (d, 0), whose top corners are rounded with up to d/2 (an arch on two legs along the normal when d is under
  2·NORMAL_LEG: the dot of an i, a colon; such a hop was three straight moves, 2·NORMAL_LEG up, across and down,
  stopping at both top corners: 0.37-0.52 s for gaps of 2 µm-2.9 mm on the lab arm, 0.35-0.36 s as one move).

The first move (from home) and the last (back home) are the polyline home → B + lift·n → B (or A → A + lift·n →
home), its corner rounded likewise.
"""

from __future__ import annotations

import math

import numpy as np

from fibo_qp.analysis.clearance import clearance_deficit
from fibo_qp.paths.blend import round_polyline, tangent_length, turning_angle
from fibo_qp.paths.chain import PathChain
from fibo_qp.paths.segments import Segment, sample

JOIN_DISTANCE = 1e-6
"""[m] a stroke that starts this close to where the last one ended is drawn on without a hop: the pen stops there
and goes on, as at a sharp corner (pen plotters' line merging, at zero tolerance). The rule allows it: the pen is
within ``lift`` of both stroke ends and leaves ink only on them."""

NORMAL_LEG = 1.5e-3
"""Least straight run [m] along the normal at both ends of a hop: the 1 mm ink distance plus 0.5 mm for the
tracking error."""

INK_RADIUS = 0.3e-3
"""[m] ink within this in-plane distance of a stroke end counts as on the stroke (the path error budget)."""

_CHECK_SPACING = 2e-4  # [m] samples of a candidate checked against the clearance rule
_CHECK_SAMPLES = 20_000  # at most this many samples per candidate (a 4 m hop at 0.2 mm)


def _radii(verts: list[np.ndarray], caps: list[float]) -> list[float]:
    """Tangent-arc radii at the interior vertices: each leg shared between the arcs at its two ends.

    The first and last legs (along the normal, from and to the paper) keep :data:`NORMAL_LEG` straight; ``caps``
    bounds each vertex's tangent length [m].
    """
    m = len(verts)
    legs = [float(np.linalg.norm(verts[i + 1] - verts[i])) for i in range(m - 1)]
    budget = [[0.0, 0.0] for _ in legs]  # per leg: tangent length available at its start and at its end
    for i, length in enumerate(legs):
        first, last = i == 0, i == len(legs) - 1
        if first and last:
            continue
        if first:
            budget[i] = [0.0, length - NORMAL_LEG]
        elif last:
            budget[i] = [length - NORMAL_LEG, 0.0]
        else:
            budget[i] = [length / 2.0, length / 2.0]
    radii = []
    for k in range(1, m - 1):
        theta = turning_angle(verts[k] - verts[k - 1], verts[k + 1] - verts[k])
        t = min(budget[k - 1][1], budget[k][0], caps[k - 1]) * (1.0 - 1e-9)
        radii.append(t / math.tan(theta / 2.0) if t > 0 and theta > 1e-9 else 0.0)
    return radii


def _chain(verts: list[np.ndarray], caps: list[float]) -> PathChain:
    return PathChain(round_polyline(verts, _radii(verts, caps)))


def _valid(path: PathChain, normal: np.ndarray, anchors: list[np.ndarray], lift: float) -> bool:
    # At most _CHECK_SAMPLES points however long the hop (a hop far out of reach is refused by the preflight later).
    spacing = max(_CHECK_SPACING, float(path.length) / _CHECK_SAMPLES)
    pts = np.vstack([sample(seg, spacing) for seg in path.segments])
    deficit, stray = clearance_deficit(pts, normal, anchors, lift, INK_RADIUS)
    return bool(deficit.max() <= 1e-9 and not stray.any())


def hop_candidates(a: np.ndarray, b: np.ndarray, normal: np.ndarray, lift: float) -> list[PathChain]:
    """The blended hops from stroke end ``a`` to stroke start ``b`` (both on the plane [m, world]) that keep the rule.

    Returns:
        The candidates (module docstring), possibly none (then the plan keeps raise, travel and lower).
    """
    a, b, n = (np.asarray(x, dtype=float) for x in (a, b, normal))
    d = float(np.linalg.norm(b - a))
    if lift <= 2.0 * NORMAL_LEG or d <= JOIN_DISTANCE:
        return []
    u = (b - a) / d

    def at(x: float, z: float) -> np.ndarray:
        return a + x * u + z * n

    top = lift - NORMAL_LEG
    shapes: list[tuple[list[np.ndarray], list[float]]] = [
        ([at(0, 0), at(0, lift), at(d, lift), at(d, 0)], [top, top]),
    ]
    if d <= 2.0 * lift:
        low = 2.0 * NORMAL_LEG
        shapes.append(([at(0, 0), at(0, low), at(d, low), at(d, 0)], [math.inf, math.inf]))
        for h in sorted({min(max(d / 2.0, 3.0 * NORMAL_LEG), lift), min(max(0.5 * lift, 3.0 * NORMAL_LEG), lift)}):
            z1 = max(0.3 * h, 2.0 * NORMAL_LEG)
            if z1 < h:
                shapes.append(([at(0, 0), at(0, z1), at(d / 2.0, h), at(d, z1), at(d, 0)], [math.inf] * 3))
    out = []
    for verts, caps in shapes:
        try:
            path = _chain(verts, caps)
        except ValueError:
            continue
        if _valid(path, n, [a, b], lift):
            out.append(path)
    return out


def home_candidates(p_home: np.ndarray, b: np.ndarray, normal: np.ndarray, lift: float, arrive: bool) -> list:
    """The blended moves between home and a stroke end ``b`` (arrive: from home down onto ``b``; else from ``b``).

    Returns:
        Zero or one path (home → b + lift·n → b, its corner rounded, or the reverse) that keeps the rule.
    """
    p_home, b, n = (np.asarray(x, dtype=float) for x in (p_home, b, normal))
    above = b + lift * n
    if float(np.linalg.norm(p_home - above)) < 2.0 * NORMAL_LEG or lift <= 2.0 * NORMAL_LEG:
        return []
    verts = [p_home, above, b] if arrive else [b, above, p_home]
    theta = turning_angle(verts[1] - verts[0], verts[2] - verts[1])
    if theta < 1e-6 or theta > math.pi - 1e-3:
        return []
    far = float(np.linalg.norm(p_home - above))
    t = min(lift - NORMAL_LEG, 0.5 * far) * (1.0 - 1e-9)
    r = t / math.tan(theta / 2.0)
    assert tangent_length(theta, r) <= lift
    try:
        segs: list[Segment] = round_polyline(verts, [r])
    except ValueError:
        return []
    path = PathChain(segs)
    return [path] if _valid(path, n, [b], lift) else []
