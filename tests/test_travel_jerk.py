"""Pen-up moves across the canvas are timed with their own jerk limit, trajectory.travel_jerk."""

from __future__ import annotations

import numpy as np
import pytest

from fibo_qp.errors import ConfigError
from fibo_qp.planning.prepare import prepare
from fibo_qp.timing.settings import TimingSettings


def test_pen_up_settings_take_the_travel_speed_and_jerk() -> None:
    s = TimingSettings.from_mapping({"pen_jerk": 30.0, "travel_jerk": 120.0})
    up = s.pen_up(0.25)
    assert (up.pen_speed, up.pen_jerk) == (0.25, 120.0)
    assert (up.pen_acceleration, up.joint_limit_margin) == (s.pen_acceleration, s.joint_limit_margin)
    with pytest.raises(ConfigError, match="travel_jerk"):
        TimingSettings.from_mapping({"travel_jerk": 0.0})


def _alpha_jerk(move: object, n: int = 4001) -> float:
    """The largest |d³s/dt³| [m/s³] of a timed move's path parameter s (arc length), by finite differences."""
    t = np.linspace(0.0, move.duration, n)
    p = np.array([move.reference(x).p for x in t])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    dt = t[1] - t[0]
    return float(np.abs(np.diff(s, 3)).max() / dt**3)


def test_fibo_hops_are_faster_with_the_travel_jerk_and_the_strokes_unchanged() -> None:
    slow = prepare("FIBO", overrides={"trajectory": {"travel_jerk": 30.0}})  # = pen_jerk: as before travel_jerk
    fast = prepare("FIBO")  # travel_jerk 100
    assert [m.kind for m in slow.moves] == [m.kind for m in fast.moves]
    for a, b in zip(slow.moves, fast.moves, strict=True):
        if a.kind == "draw":
            assert b.duration == a.duration  # pen-down moves keep pen_jerk
        else:
            assert b.duration <= a.duration + 1e-12
    off = lambda job: sum(m.duration for m in job.moves if m.kind != "draw")  # noqa: E731
    assert off(fast) < off(slow) - 0.1  # 5.04 → 4.93 s planned (measured)
    for move in fast.moves[1:-1]:  # the hops reach their own jerk limit, the strokes keep the pen's
        limit = 30.0 if move.kind == "draw" else 100.0
        assert _alpha_jerk(move) == pytest.approx(limit, rel=0.03), move.kind
