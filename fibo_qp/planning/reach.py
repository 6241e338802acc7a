"""How far a plan is out of reach: the farthest point, for the message of an out-of-reach error.

The first sampled point found out of reach is nearly always just past the reach, however far the text is; the
message reports instead the point of the whole plan farthest out, and by how much.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol, TypeVar

import numpy as np

from fibo_qp.trajectory.moves import PathLike


class _HasPath(Protocol):
    @property
    def segment(self) -> PathLike: ...


M = TypeVar("M", bound=_HasPath)


@dataclass(frozen=True)
class Overshoot:
    """How far points are out of reach, for the message of an out-of-reach plan.

    Attributes:
        distance: p [m, world] ↦ how far it lies out of reach [m] (0 when reachable).
        samples: Points asked per move (evenly spaced along its path, both ends included).
    """

    distance: Callable[[np.ndarray], float]
    samples: int


def farthest_out(moves: Sequence[M], far: Overshoot) -> tuple[M, np.ndarray, float]:
    """The move and point [m, world] of the plan farthest out of reach, and by how much [m] (moves not empty)."""
    best: tuple[M, np.ndarray, float] = (moves[0], moves[0].segment.point(0.0), -1.0)
    for move in moves:
        for s in np.linspace(0.0, 1.0, max(far.samples, 2)):
            p = move.segment.point(float(s))
            d = far.distance(p)
            if d > best[2]:
                best = (move, p, d)
    return best
