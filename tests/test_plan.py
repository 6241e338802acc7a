"""The plan: moves in the right order, clearance kept by construction, and travel timed by its own speed limit."""

from __future__ import annotations

import numpy as np
import pytest

from fibo_qp.planning.prepare import prepare


def test_moves_in_order_and_clear_of_the_canvas() -> None:
    job = prepare("FI", overrides={"ik": {"backend": "analytic"}, "trajectory": {"hops": "straight"}})
    kinds = [m.kind for m in job.moves]
    assert kinds[0] == "travel" and kinds[-1] == "home"
    lift = job.canvas.lift
    for m in job.moves:
        heights = np.array([job.canvas.distance(m.motion.path.point(s)) for s in np.linspace(0, 1, 51)])
        if m.kind in ("travel", "home"):
            assert heights.min() >= lift - 1e-12  # pen-up moves keep the lift along their whole path
        elif m.kind == "draw":
            np.testing.assert_allclose(heights, 0.0, atol=1e-12)  # strokes lie on the plane
        else:  # lower / raise: straight along the normal, between the plane and the lift
            assert heights.min() == pytest.approx(0.0, abs=1e-12) and heights.max() == pytest.approx(lift)
    # Each stroke: lower, draw..., raise.
    for i, m in enumerate(job.moves):
        if m.kind == "lower":
            assert job.moves[i + 1].kind == "draw"
        if m.kind == "raise":
            assert job.moves[i - 1].kind == "draw"


def test_travel_speed_only_changes_pen_up_moves() -> None:
    slow = prepare("FI", overrides={"trajectory": {"travel_speed": 0.05}, "ik": {"backend": "analytic"}})
    fast = prepare("FI", overrides={"trajectory": {"travel_speed": 0.2}, "ik": {"backend": "analytic"}})
    for a, b in zip(slow.moves, fast.moves, strict=True):
        assert a.kind == b.kind
        if a.kind in ("travel", "home"):
            assert b.duration < a.duration
        else:
            assert b.duration == pytest.approx(a.duration, rel=1e-12)
