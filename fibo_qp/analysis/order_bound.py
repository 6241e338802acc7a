"""The bound of the moves off the paper over every order and direction of the strokes, exactly (Held-Karp).

A drawing leaves home, draws each stroke once (entering it at one end and leaving it at the other) and goes back
home; every move off the paper between two stroke ends, or between home and a stroke end, takes at least a
``cost`` of its two ends (:mod:`fibo_qp.analysis.job_bound`: the joint rest-to-rest time, and the hop bound if
the move must reach lift). The least sum over all orders and directions is a shortest Hamiltonian path, solved by
dynamic programming over the subsets of strokes (Held and Karp): ``best[S, x]`` is the least cost of leaving home,
drawing the strokes of S and leaving the last at its end x. It costs 2ⁿ·(2n)² operations for n strokes, so it is
taken only up to :data:`MAX_STROKES`.

Each stroke is given as its options: the ways it can be drawn, each an (entry, exit) pair of end indices and a
cost of its own [s] (0 for a stroke's two directions; the bench gives a closed stroke one option per seam, with
its own pen-down time). The answer is the least total of the moves off the paper and the options' own costs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

MAX_STROKES = 12
"""Most strokes the exact order bound is taken for (2¹² subsets)."""


def best_order(
    options: Sequence[Sequence[tuple[int, int, float]]],
    cost: Callable[[int, int], float],
    from_home: Callable[[int], float],
    to_home: Callable[[int], float],
) -> tuple[float, list[tuple[int, int]]]:
    """The least cost [s] of drawing every stroke once, over all orders and options, and one order that has it.

    Args:
        options: For each stroke, its options ``(entry, exit, own cost)``: entry and exit are end indices (any
            integers naming points; an open stroke has (a, b, 0) and (b, a, 0)).
        cost: Least time [s] of a move off the paper from end i to end j.
        from_home: Least time [s] from home to end i.
        to_home: Least time [s] from end i back home.

    Returns:
        The least cost, and the order as (stroke, option) pairs.

    Raises:
        ValueError: More than :data:`MAX_STROKES` strokes, or none.
    """
    n = len(options)
    if not 0 < n <= MAX_STROKES:
        raise ValueError(f"the exact order bound takes 1 to {MAX_STROKES} strokes, not {n}")
    states = [(k, o) for k in range(n) for o in range(len(options[k]))]  # (stroke, option)
    m = len(states)
    entry = [options[k][o][0] for k, o in states]
    exit_ = [options[k][o][1] for k, o in states]
    own = np.array([options[k][o][2] for k, o in states])
    stroke_of = np.array([k for k, _ in states])
    step = np.array([[cost(exit_[i], entry[j]) for j in range(m)] for i in range(m)]) + own[None, :]
    best = np.full((1 << n, m), np.inf)
    came = np.full((1 << n, m), -1, dtype=int)
    for j in range(m):
        best[1 << stroke_of[j], j] = from_home(entry[j]) + own[j]
    for subset in range(1, 1 << n):
        row = best[subset]
        live = np.isfinite(row)
        if not live.any():
            continue
        free = ((subset >> stroke_of) & 1) == 0  # the states of strokes not drawn yet
        if not free.any():
            continue
        through = row[live][:, None] + step[np.ix_(live, free)]  # (live states, free states)
        k = np.argmin(through, axis=0)
        value = through[k, np.arange(through.shape[1])]
        targets = np.flatnonzero(free)
        nxt = subset | (1 << stroke_of[targets])
        better = value < best[nxt, targets]
        best[nxt[better], targets[better]] = value[better]
        came[nxt[better], targets[better]] = np.flatnonzero(live)[k[better]]
    full = (1 << n) - 1
    total = best[full] + np.array([to_home(exit_[j]) for j in range(m)])
    j = int(np.argmin(total))
    order, subset = [], full
    while j >= 0:
        order.append(states[j])
        j, subset = int(came[subset, j]), subset & ~(1 << stroke_of[j])
    order.reverse()
    return float(total.min()), order
