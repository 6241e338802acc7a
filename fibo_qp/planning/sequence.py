"""The order of a via-point file's moves, checked before anything moves: the pen must be where each move needs it.

The pen is *up* (off the paper) at the start, at home, and after ``travel``, ``raise`` and ``home``; it is *on the
paper* after ``lower`` and ``draw``. So:

- ``lower`` starts with the pen up and ends on the paper;
- ``draw`` starts where the pen is on the paper (after a ``lower`` or another ``draw``) and stays on it;
- ``raise`` starts on the paper (after a ``draw`` or a ``lower``);
- ``travel`` and ``home`` start with the pen up (after a ``raise``, not on the paper);
- the last move leaves the pen up.

A blended hop (``trajectory.hops: blended``) is a ``travel`` (or ``home``) that starts on the paper at a stroke's end
and (a ``travel``) ends on it at the next stroke's start: it may, when its first (last) piece is a straight line
along the normal at least 1 mm long, so that it leaves (meets) the paper without dragging ink.

"On the paper" is within 1 mm of the canvas plane (the distance at which the pen leaves ink).
"""

from __future__ import annotations

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ConfigError
from fibo_qp.planning.plan import MoveSpec

ON_PAPER = 1e-3
"""The pen is on the paper within this distance of the canvas plane [m]."""

_NEEDS_DOWN = {"draw": "a lower (onto its start)", "raise": "a draw or a lower"}
_NEEDS_UP = {"lower": "a travel or a raise", "travel": "a raise", "home": "a raise"}


def _pieces_points(move: MoveSpec) -> np.ndarray:
    """The via points of a move's path (its start, the ends and arc vias of its pieces), shape (k, 3) [m]."""
    from fibo_qp.planning.viafile import segments_of

    points = [move.start]
    for seg in segments_of(move):
        via = getattr(seg, "via", None)
        if via is not None:
            points.append(np.asarray(via, dtype=float))
        points.append(seg.point(1.0))
    return np.array(points)


def _along_normal(move: MoveSpec, canvas: Canvas, first: bool) -> bool:
    """The move's first (or last) piece is a straight line along the normal, at least ``ON_PAPER`` long."""
    from fibo_qp.paths.segments import Line
    from fibo_qp.planning.viafile import segments_of

    segs = segments_of(move)
    seg = segs[0] if first else segs[-1]
    if not isinstance(seg, Line) or seg.length < ON_PAPER:
        return False
    d = (np.asarray(seg.end) - np.asarray(seg.start)) / seg.length
    return bool(abs(abs(float(d @ canvas.normal)) - 1.0) < 1e-6)


def check_order(moves: list[MoveSpec], canvas: Canvas, source: str) -> None:
    """Check that every move starts with the pen where it needs it (module docstring).

    Args:
        moves: The file's moves, in order (``index`` is each one's index in the file).
        canvas: The drawing plane.
        source: The file, named in errors.

    Raises:
        ConfigError: One line naming the move (``moves[i]``), where the pen is, and what must come before it.
    """
    down = False
    prev = "the start (the pen at home, off the paper)"
    for k, move in enumerate(moves):
        where = f"{source}: moves[{move.index if move.index is not None else k}] ({move.kind})"
        if move.kind in _NEEDS_DOWN and not down:
            raise ConfigError(
                f"{where} follows {prev}, with the pen off the paper: {_NEEDS_DOWN[move.kind]} must come before it"
            )
        hop = move.kind in ("travel", "home") and _along_normal(move, canvas, first=True)
        if move.kind in _NEEDS_UP and down and not hop:
            raise ConfigError(
                f"{where} follows {prev}, with the pen on the paper: {_NEEDS_UP[move.kind]} must come before it"
            )
        off = np.abs(np.asarray(canvas.distance(_pieces_points(move)), dtype=float))
        if move.kind == "draw" and off.max() > ON_PAPER:
            raise ConfigError(
                f"{where}: a point of it is {off.max() * 1e3:.2f} mm off the canvas plane; a draw move lies on the "
                "paper (within 1 mm; config canvas.origin, canvas.normal)"
            )
        if move.kind == "lower" and off[-1] > ON_PAPER:
            raise ConfigError(
                f"{where}: ends {off[-1] * 1e3:.2f} mm off the canvas plane; a lower ends on the paper "
                "(within 1 mm; config canvas.origin, canvas.normal)"
            )
        lands = move.kind == "travel" and off[-1] <= ON_PAPER and _along_normal(move, canvas, first=False)
        down = move.kind in ("lower", "draw") or lands
        prev = f"moves[{move.index if move.index is not None else k}] ({move.kind})"
    if down:
        raise ConfigError(f"{source}: the last move, {prev}, leaves the pen on the paper: end with a raise (and home)")
