"""A move between two via points, before it is timed: its kind, path and labels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fibo_qp.trajectory.moves import PathLike

KINDS = ("travel", "lower", "draw", "raise", "home")
"""The kinds of move, in the order a stroke's moves come; ``home`` ends the plan (docs/via-points.md). A blended hop
(raise, travel and lower in one) is a ``travel`` (or, back to home, a ``home``)."""


@dataclass
class MoveSpec:
    """One move between two via points, in linear mode: its geometry, before it is timed (then a :class:`TimedMove`).

    Attributes:
        kind: ``"travel"``, ``"lower"``, ``"draw"``, ``"raise"`` or ``"home"``.
        segment: The pen's path [m, world]: a :class:`~fibo_qp.paths.Line`, an :class:`~fibo_qp.paths.Arc`, or a
            :class:`~fibo_qp.paths.chain.PathChain` of tangent-continuous segments (one smooth run of a stroke).
        letter: The character drawn or approached ("" for the way home).
        stroke: The stroke index within the letter (-1 for the way home).
        requested_duration: A duration asked for [s] (None: as fast as the limits allow).
        index: The move's index in the via-point file it was read from (None: planned from text).
        alternatives: Other paths between the same via points (blended hops, :mod:`fibo_qp.planning.hops`):
            :func:`time_plan` times ``segment`` and each of them and keeps the fastest.
    """

    kind: str
    segment: PathLike
    letter: str = ""
    stroke: int = -1
    requested_duration: float | None = None
    index: int | None = None
    alternatives: tuple[PathLike, ...] = ()

    @property
    def pen_down(self) -> bool:
        """True while a stroke is drawn."""
        return self.kind == "draw"

    @property
    def label(self) -> tuple[str, int]:
        """(letter, stroke)."""
        return self.letter, self.stroke

    @property
    def start(self) -> np.ndarray:
        """First via point p_i [m, world]."""
        return self.segment.point(0.0)

    @property
    def end(self) -> np.ndarray:
        """Last via point p_f [m, world]."""
        return self.segment.point(1.0)
