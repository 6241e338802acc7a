"""The exact order bound (Held-Karp) against brute force over every order, direction and option."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fibo_qp.analysis.order_bound import MAX_STROKES, best_order


def _instance(seed: int, n: int) -> tuple:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1.0, 1.0, size=(2 * n + 1, 2))  # the last point is home
    dist = np.linalg.norm(pts[:, None] - pts[None], axis=2) ** 1.3  # not a metric of the plane: any costs
    home = 2 * n
    return dist, (lambda i, j: float(dist[i, j])), (lambda i: float(dist[home, i])), (lambda i: float(dist[i, home]))


def _brute(options: list, cost, from_home, to_home) -> float:
    best = np.inf
    for perm in itertools.permutations(range(len(options))):
        for choice in itertools.product(*(range(len(options[k])) for k in perm)):
            ways = [options[k][o] for k, o in zip(perm, choice, strict=True)]
            total = from_home(ways[0][0]) + sum(w[2] for w in ways) + to_home(ways[-1][1])
            total += sum(cost(a[1], b[0]) for a, b in itertools.pairwise(ways))
            best = min(best, total)
    return best


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_best_order_equals_brute_force_over_orders_and_directions(seed: int) -> None:
    n = 5
    _, cost, from_home, to_home = _instance(seed, n)
    options = [[(2 * k, 2 * k + 1, 0.0), (2 * k + 1, 2 * k, 0.0)] for k in range(n)]
    value, order = best_order(options, cost, from_home, to_home)
    assert value == pytest.approx(_brute(options, cost, from_home, to_home), rel=1e-12)
    assert sorted(k for k, _ in order) == list(range(n))  # each stroke once
    ways = [options[k][o] for k, o in order]
    again = from_home(ways[0][0]) + to_home(ways[-1][1]) + sum(cost(a[1], b[0]) for a, b in itertools.pairwise(ways))
    assert again == pytest.approx(value, rel=1e-12)  # the order returned has the value returned


def test_options_with_their_own_cost_count_it() -> None:
    """A closed stroke given as seams (entry = exit), each with its own time: the best pays for the one it takes."""
    _, cost, from_home, to_home = _instance(7, 4)
    options = [[(0, 1, 0.0), (1, 0, 0.0)], [(2, 3, 0.0), (3, 2, 0.0)], [(4, 4, 0.3), (5, 5, 0.0), (6, 6, 0.9)]]
    value, order = best_order(options, cost, from_home, to_home)
    assert value == pytest.approx(_brute(options, cost, from_home, to_home), rel=1e-12)
    ways = [options[k][o] for k, o in order]
    legs = from_home(ways[0][0]) + to_home(ways[-1][1]) + sum(cost(a[1], b[0]) for a, b in itertools.pairwise(ways))
    assert value == pytest.approx(legs + sum(w[2] for w in ways), rel=1e-12)  # the seam taken pays its own cost
    cheap = [[*options[0]], [*options[1]], [(4, 4, 0.0), (5, 5, 0.0), (6, 6, 0.0)]]
    assert best_order(cheap, cost, from_home, to_home)[0] <= value  # own costs only add


def test_too_many_strokes_are_refused() -> None:
    options = [[(0, 0, 0.0)]] * (MAX_STROKES + 1)
    with pytest.raises(ValueError, match="1 to 12 strokes"):
        best_order(options, lambda i, j: 0.0, lambda i: 0.0, lambda i: 0.0)
