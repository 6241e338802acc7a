"""Stroke order: greedy nearest neighbour + 2-opt shortens the pen-up travel, keeps every stroke and its label."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fibo_qp.paths.segments import Arc, Line
from fibo_qp.planning.order import order_strokes, reversed_stroke, travel_length
from fibo_qp.strokes import Stroke


def line(a: tuple[float, float], b: tuple[float, float], k: int) -> Stroke:
    return Stroke(f"s{k}", 0, [Line(np.array([*a, 0.0]), np.array([*b, 0.0]))])


def brute_force(strokes: list[Stroke], home: np.ndarray | None = None) -> float:
    """The shortest travel (from and back to ``home`` if given) over every order and direction."""
    best = np.inf
    for perm in itertools.permutations(strokes):
        for flips in itertools.product([False, True], repeat=len(perm)):
            seq = [reversed_stroke(s) if f else s for s, f in zip(perm, flips, strict=True)]
            best = min(best, travel_length(seq, home))
    return best


def test_travel_length_is_the_sum_of_the_hops() -> None:
    s = [line((0, 0), (1, 0), 0), line((1, 1), (0, 1), 1), line((3, 1), (3, 0), 2)]
    assert travel_length(s) == pytest.approx(1.0 + 3.0)


def test_travel_length_with_home_adds_the_ways_from_and_back_to_it() -> None:
    s = [line((0, 0), (1, 0), 0), line((1, 1), (0, 1), 1)]
    home = np.array([0.0, 0.0, 2.0])
    assert travel_length(s, home) == pytest.approx(1.0 + 2.0 + np.sqrt(1 + 4))


@pytest.mark.parametrize("seed", range(6))
def test_order_with_home_is_never_longer_and_near_the_optimum(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    strokes = [line(tuple(rng.uniform(0, 1, 2)), tuple(rng.uniform(0, 1, 2)), k) for k in range(6)]
    home = np.array([*rng.uniform(0, 1, 2), 0.5])
    ordered = order_strokes(strokes, home)
    assert travel_length(ordered, home) <= travel_length(strokes, home) + 1e-15
    # never longer, counting the ways home, than the order chosen without them
    assert travel_length(ordered, home) <= travel_length(order_strokes(strokes), home) + 1e-15
    assert travel_length(ordered, home) <= 1.25 * brute_force(strokes, home)
    assert sorted(ws.letter for ws in ordered) == sorted(ws.letter for ws in strokes)


def test_with_home_a_drawing_is_begun_and_ended_near_it() -> None:
    # two rows of strokes; home above the left end of the lower row: without home the tour may begin at the
    # far (right) end, with it the tour starts at home's end and comes back there
    strokes = [line((x, 0), (x + 0.5, 0), k) for k, x in enumerate(range(0, 6))]
    strokes += [line((x, 2), (x + 0.5, 2), 6 + k) for k, x in enumerate(range(5, -1, -1))]
    home = np.array([0.0, -1.0, 1.0])
    ordered = order_strokes(strokes, home)
    assert travel_length(ordered, home) == pytest.approx(best_rows_tour(), rel=1e-12)
    near = [np.linalg.norm(ordered[0].start - home), np.linalg.norm(ordered[-1].end - home)]
    assert min(near) == pytest.approx(np.sqrt(2.0))  # it starts (or ends) at (0, 0), right below home


def best_rows_tour() -> float:
    """The travel of the best tour of the two rows above: home → (0, 0) (√2), the lower row's five 0.5 gaps, up
    from (5.5, 0) to (5.5, 2) (2), the upper row's five gaps, and from (0, 2) home (√10); or the same backwards."""
    return np.sqrt(2.0) + 5 * 0.5 + np.hypot(0.0, 2.0) + 5 * 0.5 + np.sqrt(0.0 + 9.0 + 1.0)


@pytest.mark.parametrize("seed", range(6))
def test_order_is_never_longer_and_near_the_optimum_on_small_cases(seed: int) -> None:
    rng = np.random.default_rng(seed)
    strokes = [line(tuple(rng.uniform(0, 1, 2)), tuple(rng.uniform(0, 1, 2)), k) for k in range(6)]
    ordered = order_strokes(strokes)
    assert travel_length(ordered) <= travel_length(strokes) + 1e-15
    assert travel_length(ordered) <= 1.25 * brute_force(strokes)  # greedy + 2-opt: within 25 % of the optimum here
    # the same strokes, each once, either direction
    assert sorted(ws.letter for ws in ordered) == sorted(ws.letter for ws in strokes)
    by = {ws.letter: ws for ws in strokes}
    for ws in ordered:
        a, b = ws.sample(0.01), by[ws.letter].sample(0.01)
        assert np.allclose(a, b) or np.allclose(a, b[::-1])


def test_a_row_of_strokes_drawn_back_and_forth_is_sorted_into_a_zigzag() -> None:
    # vertical strokes given in a scrambled order, all upward: the best tour alternates direction
    xs = [0, 3, 1, 4, 2, 5]
    strokes = [line((x, 0), (x, 1), k) for k, x in enumerate(xs)]
    ordered = order_strokes(strokes)
    assert [ws.start[0] for ws in ordered] == [0, 1, 2, 3, 4, 5]
    assert travel_length(ordered) == pytest.approx(5.0)  # one unit between neighbours, no climbing back


def test_a_turned_arc_is_the_same_arc() -> None:
    arc = Arc(np.array([1.0, 0, 0]), np.array([0.0, 1, 0]), np.array([-1.0, 0, 0]))
    back = reversed_stroke(Stroke("o", 0, [arc]))
    (seg,) = back.segments
    assert isinstance(seg, Arc)
    np.testing.assert_allclose(seg.center, arc.center, atol=1e-15)
    assert seg.radius == pytest.approx(arc.radius) and seg.sweep == pytest.approx(arc.sweep)
    np.testing.assert_allclose(seg.point(0.25), arc.point(0.75), atol=1e-12)
