"""The planner's shortcuts give what the plain computations give, to the last bit (random, seeded inputs)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from fibo_qp.errors import LetterError
from fibo_qp.paths.segments import Arc
from fibo_qp.text.glyph import POINT_TOLERANCE
from fibo_qp.text.glyph_check import Checker, _surely_a_circle
from fibo_qp.timing import box, path
from fibo_qp.timing.box import linspace_list
from fibo_qp.trajectory.chained import PieceLimits, PieceProbe, ProfileError, plan_piece


def envelope_by_points(c0: np.ndarray, c1: np.ndarray, x_top: float) -> tuple[np.ndarray, np.ndarray]:
    """The envelope's test as it reads: every line against the lowest line at each of five points in turn."""
    if c0.size <= 8:
        return c0, c1
    ends = c0 - c1 * x_top
    xs = np.array(linspace_list(0.0, x_top, 5))
    lowest = (c0[None, :] - c1[None, :] * xs[:, None]).argmin(axis=1)
    above = (c0[None, :] < c0[lowest][:, None]) | (ends[None, :] < ends[lowest][:, None])
    keep = np.ones(c0.size, dtype=bool)
    for row, j in zip(above, lowest, strict=True):
        keep &= row
        keep[j] = True
    return c0[keep], c1[keep]


def test_envelope_keeps_the_lines_the_point_by_point_test_keeps() -> None:
    rng = np.random.default_rng(7)
    dropped = 0
    for _ in range(3000):
        m = int(rng.integers(1, 80))
        c0, c1 = rng.random(m), rng.random(m) * rng.choice([0.0, 1.0, 5.0])
        if rng.random() < 0.3:  # ties: repeated lines and values on a coarse grid
            pick = rng.integers(0, m, m)
            c0, c1 = np.round(c0[pick], 1), np.round(c1[pick], 1)
        x_top = float(rng.choice([0.0, 1.0, rng.random() * 3.0]))
        got, want = box.envelope(c0, c1, x_top), envelope_by_points(c0, c1, x_top)
        assert got[0].tobytes() == want[0].tobytes() and got[1].tobytes() == want[1].tobytes()
        dropped += got[0].size < c0.size
    assert dropped > 1000  # the test did drop lines, not only keep all


def test_speed_limit_from_the_two_sided_columns_is_that_of_every_pair() -> None:
    rng = np.random.default_rng(3)
    n, m = 40, 25
    a = rng.normal(size=(n, m))
    a[:, 5:9] = np.abs(a[:, 5:9])  # columns that bound u from above only
    a[:, 12] = 0.0  # a row on x alone
    b, c, x_cap = rng.normal(size=(n, m)), rng.random((n, m)) + 0.1, rng.random(n) * 10.0
    lo, hi = a < -1e-12, a > 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        al_lo, be_lo = np.where(lo, c / a, -np.inf), np.where(lo, -b / a, 0.0)
        al_hi, be_hi = np.where(hi, c / a, np.inf), np.where(hi, -b / a, 0.0)
        num = al_hi[:, None, :] - al_lo[:, :, None]
        den = be_lo[:, :, None] - be_hi[:, None, :]
        pair = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.inf).reshape(n, -1).min(axis=1)
    got = path.speed_limit(a, b, c, x_cap)
    assert np.all(np.isfinite(got))
    flat = ~(lo | hi) & (b > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.minimum(x_cap, np.where(flat, c / np.where(flat, b, 1.0), np.inf).min(axis=1))
    assert got.tobytes() == np.minimum(cap, pair).tobytes()


def test_piece_probe_durations_are_plan_piece_durations() -> None:
    rng = np.random.default_rng(11)
    probe = PieceProbe(0.2, 0.45, 0.3, 0.8, 40.0)
    tried = failed = 0
    for _ in range(300):
        lim = PieceLimits(0.8 + 2.0 * rng.random(), 0.1 + 5.0 * rng.random(), 0.1 + 5.0 * rng.random(), 40.0)
        got = probe.duration(lim.velocity, lim.acceleration, lim.deceleration)
        try:
            want: float | None = float(plan_piece(0.2, 0.45, 0.3, 0.8, lim).duration)
        except ProfileError:
            want, failed = None, failed + 1
        assert got == want
        tried += 1
    assert tried - failed > 100 and failed > 10  # both outcomes were met


def test_the_glyph_check_refuses_the_arcs_no_arc_can_be_built_through() -> None:
    rng = np.random.default_rng(5)
    seen = Counter()
    for i in range(2000):
        # Up to the largest glyph number; every other arc near 1e3, where past the line test the arc's own decides.
        size = 10.0 ** rng.uniform(0, 3) if i % 2 else 900.0
        start, to = (size * rng.random(), size * rng.random()), (size * (rng.random() + 1.0), size * rng.random())
        off = 10.0 ** (rng.uniform(-13, -1) if i % 2 else rng.uniform(-9.5, -8.5))  # via off the chord's middle
        via = ((start[0] + to[0]) / 2 + off * (start[1] - to[1]), (start[1] + to[1]) / 2 + off * (to[0] - start[0]))
        chord, rel = (to[0] - start[0], to[1] - start[1]), (via[0] - start[0], via[1] - start[1])
        near_line = abs(chord[0] * rel[1] - chord[1] * rel[0]) / math.hypot(*chord) <= POINT_TOLERANCE
        try:
            Arc(np.array([*start, 0.0]), np.array([*via, 0.0]), np.array([*to, 0.0]))
            no_arc = False
        except ValueError:
            no_arc = True
        try:
            Checker("x.yaml").check_arc(start, via, to, 0, 1)
            assert not (near_line or no_arc)
        except LetterError:
            assert near_line or no_arc
        seen[near_line, no_arc, _surely_a_circle(rel, chord)] += 1
    kept = seen[False, False, True] + seen[False, False, False]
    assert kept > 100 and sum(seen.values()) - kept > 100  # both verdicts
    assert seen[False, True, False] + seen[False, False, False] > 10  # the arc's own test reached, past the line test
    assert not any(n for (_, no_arc, surely), n in seen.items() if no_arc and surely)  # "surely" never errs
