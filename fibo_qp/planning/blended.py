"""The plan with blended hops: raise, travel and lower joined into one move wherever the clearance rule allows.

See :mod:`fibo_qp.planning.hops` for the hops' shapes and :func:`fibo_qp.planning.plan.build_plan` for the plan.
"""

from __future__ import annotations

import numpy as np

from fibo_qp.paths.chain import as_path, smooth_runs
from fibo_qp.paths.corners import round_corners
from fibo_qp.paths.segments import Line
from fibo_qp.planning.hops import JOIN_DISTANCE, NORMAL_LEG, home_candidates, hop_candidates
from fibo_qp.planning.spec import MoveSpec
from fibo_qp.strokes import Stroke
from fibo_qp.trajectory.moves import PathLike


def draw_moves(
    ws: Stroke, tangent_tolerance: float, corner_tolerance: float, corner_max_angle: float
) -> list[MoveSpec]:
    """One stroke's draw moves: one per smooth run, its gentle corners rounded first (:mod:`fibo_qp.paths.corners`)."""
    letter, stroke, segments = ws.letter, ws.stroke, ws.segments
    rounded = round_corners(segments, corner_tolerance, corner_max_angle, tangent_tolerance)
    return [MoveSpec("draw", as_path(run), letter, stroke) for run in smooth_runs(rounded, tangent_tolerance)]


def _hop(kind: str, paths: list[PathLike], letter: str = "", stroke: int = -1) -> MoveSpec:
    return MoveSpec(kind, paths[0], letter, stroke, alternatives=tuple(paths[1:]))


def blended_plan(
    strokes: list,
    normal: np.ndarray,
    lift: float,
    p_home: np.ndarray,
    tangent_tolerance: float,
    corner_tolerance: float = 0.0,
    corner_max_angle: float = 0.0,
) -> list[MoveSpec]:
    """:func:`build_plan` with blended hops; a hop without a candidate that keeps the rule stays three moves."""
    n = np.asarray(normal, dtype=float)
    up = lift * n
    home = np.asarray(p_home, dtype=float)
    moves: list[MoveSpec] = []
    last: np.ndarray | None = None  # the end of the stroke just drawn (None: at home)
    for ws in strokes:
        first = ws.segments[0].point(0.0)
        joined = last is not None and float(np.linalg.norm(first - last)) <= JOIN_DISTANCE
        if joined:  # it starts where the last stroke ended: drawn on with the pen down, no hop
            paths = []
        elif last is None:
            paths = home_candidates(home, first, n, lift, arrive=True)
        else:
            paths = hop_candidates(last, first, n, lift)
        if paths:
            moves.append(_hop("travel", paths, ws.letter, ws.stroke))
        elif not joined:
            # Straight moves; between stroke ends closer than 2·NORMAL_LEG only 2·NORMAL_LEG up: all of it within
            # lift of both ends, clear of the ink distance.
            close = last is not None and float(np.linalg.norm(first - last)) < 2.0 * NORMAL_LEG
            rise = min(lift, 2.0 * NORMAL_LEG) * n if close else up
            here = home if last is None else last + rise
            if last is not None:
                moves.append(MoveSpec("raise", Line(last, here), *moves[-1].label))
            if np.linalg.norm(first + rise - here) > 1e-9:
                moves.append(MoveSpec("travel", Line(here, first + rise), ws.letter, ws.stroke))
            moves.append(MoveSpec("lower", Line(first + rise, first), ws.letter, ws.stroke))
        moves.extend(draw_moves(ws, tangent_tolerance, corner_tolerance, corner_max_angle))
        last = ws.segments[-1].point(1.0)
    if last is not None:
        paths = home_candidates(home, last, n, lift, arrive=False)
        if paths:
            moves.append(_hop("home", paths))
        else:
            moves.append(MoveSpec("raise", Line(last, last + up), *moves[-1].label))
            if np.linalg.norm(last + up - home) > 1e-9:
                moves.append(MoveSpec("home", Line(last + up, home)))
    return moves
