"""Seams of closed strokes: the same curve from another start, placed nearest the neighbours."""

from __future__ import annotations

import numpy as np
import pytest

from fibo_qp.paths.segments import Arc, Line
from fibo_qp.planning.order import order_strokes, travel_length
from fibo_qp.planning.seams import is_closed, place_seams, seam_candidates
from fibo_qp.strokes import Stroke


def circle(cx: float, cy: float, r: float, label: str = "O") -> Stroke:
    """A circle from its top, counter-clockwise, as two half circles (the repository font's O)."""
    p = lambda x, y: np.array([cx + x * r, cy + y * r, 0.0])  # noqa: E731
    return Stroke(label, 0, [Arc(p(0, 1), p(-1, 0), p(0, -1)), Arc(p(0, -1), p(1, 0), p(0, 1))])


def line(a: tuple[float, float], b: tuple[float, float], label: str) -> Stroke:
    return Stroke(label, 0, [Line(np.array([*a, 0.0]), np.array([*b, 0.0]))])


def test_a_closed_stroke_has_a_seam_at_each_joint_and_arc_middle_all_the_same_curve() -> None:
    o = circle(0.0, 0.0, 1.0)
    options = seam_candidates(o)
    starts = sorted(tuple(np.round(c.start[:2], 12) + 0.0) for c in options)
    assert starts == [(-1.0, 0.0), (0.0, -1.0), (0.0, 1.0), (1.0, 0.0)]  # 2 joints, 2 arc middles
    dense = o.sample(1e-3)
    for c in options:
        assert is_closed(c)
        np.testing.assert_allclose(c.end, c.start, atol=1e-12)
        assert sum(s.length for s in c.segments) == pytest.approx(2 * np.pi, rel=1e-12)
        pts = c.sample(1e-3)
        assert np.abs(np.linalg.norm(pts[:, :2], axis=1) - 1.0).max() < 1e-12  # on the circle
        gaps = np.linalg.norm(dense[:, None, :] - pts[None, :, :], axis=2).min(axis=1)
        assert gaps.max() < 1e-3  # and all of it
        turn = np.cross(pts[1] - c.start, pts[2] - pts[1])
        assert turn[2] > 0  # still counter-clockwise


def test_an_open_stroke_keeps_its_ends() -> None:
    ws = line((0, 0), (1, 0), "l")
    assert seam_candidates(ws) == [ws]


def test_the_seam_goes_nearest_the_neighbours() -> None:
    before, o, after = line((-4, 0), (-3, 0), "a"), circle(0.0, 0.0, 1.0), line((-3, 0.5), (-4, 0.5), "b")
    placed = place_seams([before, o, after])
    np.testing.assert_allclose(placed[1].start, [-1.0, 0.0, 0.0], atol=1e-12)
    assert placed[0] is before and placed[2] is after
    assert travel_length(placed) < travel_length([before, o, after])


def test_ordering_with_seams_is_never_longer() -> None:
    rng = np.random.default_rng(7)
    strokes = [circle(*rng.uniform(0, 5, 2), rng.uniform(0.2, 0.6), f"o{k}") for k in range(4)]
    strokes += [line(tuple(rng.uniform(0, 5, 2)), tuple(rng.uniform(0, 5, 2)), f"l{k}") for k in range(4)]
    home = np.array([2.5, -1.0, 1.0])
    plain, moved = order_strokes(strokes, home), order_strokes(strokes, home, seams=True)
    assert travel_length(moved, home) <= travel_length(plain, home) + 1e-12
    assert sorted(ws.letter for ws in moved) == sorted(ws.letter for ws in strokes)
