"""What ``report.json`` adds for a run of one of the lab's via-point files (``docs/via-points.md``).

- ``lab_file``: the file's form, its point and move counts, ``run.offset`` and the plane used;
- ``skipped_moves`` (how many zero-length moves were skipped) and ``skipped_move_indices`` (1-based);
- ``joint_space_moves``: ``{"move", "reason"}`` for each move followed in joint space (move 0: the approach from
  home to the file's first point); ``stretched_start``: the first point is the stretched zero pose;
- ``min_travel_clearance_mm`` is the contract's, between the first and the last drawn move: the least height of the
  pen above the plane over the ticks that are not drawing, leaving out those within ``lift`` (in the plane) of the
  end of the stroke just left or of the start of the stroke ahead. The file's moves before its first and after its
  last drawn move are the user's and are not judged;
- ``low_pen_up_moves``: the file's pen-up moves on which the pen came within 1 mm of the paper more than 1 mm (in the
  plane) from every stroke's ends: ``{"move", "points", "kind", "closest_mm", "ink_mm"}``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.planning.labfile import ON_PAPER, LabFile
from fibo_qp.planning.labplan import LabPlan
from fibo_qp.sim.result import SimResult
from fibo_qp.trajectory.move import Move


def _stroke_ends(moves: list[Move]) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    ends: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for m in moves:
        if m.kind == "draw":
            first = ends.get(m.stroke, (m.start, m.end))[0]
            ends[m.stroke] = (first, m.end)
    return ends


def _clearance(moves: list[Move], canvas: Canvas, result: SimResult) -> float:
    """The contract's travel clearance [m] between the first and the last drawn move (module docstring)."""
    tr = result.trace
    ends = _stroke_ends(moves)
    draws = [(t0, t1) for _, kind, _, _, t0, t1 in result.move_times if kind == "draw"]
    if not draws:
        return float("inf")
    height = np.asarray(canvas.distance(tr.p))
    plane = canvas.to_plane(tr.p)
    best = float("inf")
    for _, kind, _, stroke, t0, t1 in result.move_times:
        if kind == "draw" or t0 < draws[0][0] or t1 > draws[-1][1] or stroke < 1:
            continue
        sel = (tr.t >= t0) & (tr.t < t1)
        near = np.zeros(int(sel.sum()), dtype=bool)
        for point in (ends[stroke - 1][1], ends[stroke][0]):
            near |= np.linalg.norm(plane[sel] - canvas.to_plane(point), axis=1) <= canvas.lift
        if np.any(~near):
            best = min(best, float(height[sel][~near].min()))
    return best


def _low_moves(plan: LabPlan, moves: list[Move], canvas: Canvas, result: SimResult) -> list[dict[str, Any]]:
    tr = result.trace
    ends = np.array([p for pair in _stroke_ends(moves).values() for p in pair]).reshape(-1, 3)
    height = np.abs(np.asarray(canvas.distance(tr.p)))
    plane = canvas.to_plane(tr.p)
    ends_uv = canvas.to_plane(ends) if len(ends) else np.zeros((0, 2))
    out = []
    for index, kind, _, _, t0, t1 in result.move_times:
        file_move = plan.file_move[index]
        if kind == "draw" or file_move == 0:
            continue
        sel = np.flatnonzero((tr.t >= t0) & (tr.t <= t1) & (height <= ON_PAPER))
        if len(ends_uv) and len(sel):
            gap = np.linalg.norm(plane[sel, None, :] - ends_uv[None, :, :], axis=2).min(axis=1)
            sel = sel[gap > ON_PAPER]
        if len(sel):
            path = float(np.linalg.norm(np.diff(tr.p[sel], axis=0), axis=1).sum()) if len(sel) > 1 else 0.0
            out.append(
                {
                    "move": file_move,
                    "points": [file_move, file_move + 1],
                    "kind": kind,
                    "closest_mm": float(height[sel].min() * 1e3),
                    "ink_mm": path * 1e3,
                }
            )
    return out


def add_lab_report(
    lab: LabFile,
    plan: LabPlan,
    moves: list[Move],
    canvas: Canvas,
    config: dict[str, Any],
    result: SimResult,
    report: dict[str, Any],
) -> None:
    """Add the lab file's figures to ``report``, the report's mapping (module docstring)."""
    report["lab_file"] = {
        "file": lab.source,
        "format": lab.style,
        "points": len(lab.points),
        "moves": len(lab.points) - 1,
        "offset": lab.offset.tolist(),
        "plane": {"origin": canvas.origin.tolist(), "normal": canvas.normal.tolist()},
        "projected_mm": lab.projected_mm,
        "drawn_moves": int(lab.pen_down.sum()),
    }
    report["skipped_moves"] = len(plan.skipped)
    report["skipped_move_indices"] = plan.skipped
    report["joint_space_moves"] = plan.joint_space
    report["stretched_start"] = plan.stretched_start
    clearance = _clearance(moves, canvas, result)
    report["min_travel_clearance_mm"] = clearance * 1e3
    # Clearance and stray ink are judged here, on the file's own moves (low_pen_up_moves lists the low ones).
    violations = [v for v in report["violations"] if not v.startswith(("travel clearance", "stray ink"))]
    tol = config["report"]["clearance_tolerance_mm"]
    if clearance * 1e3 < canvas.lift * 1e3 - tol:
        violations.append(
            f"travel clearance {clearance * 1e3:.2f} mm between the first and the last drawn move is below lift "
            f"{canvas.lift * 1e3:.2f} mm (tolerance {tol:g} mm)"
        )
    report["violations"] = violations
    report["low_pen_up_moves"] = _low_moves(plan, moves, canvas, result)


def lab_notes(report: dict[str, Any]) -> list[str]:
    """What the terminal says about a lab file's run (nothing for other runs), from its report."""
    lab = report.get("lab_file")
    if lab is None:
        return []
    skipped = ", ".join(str(i) for i in report["skipped_move_indices"])
    notes = [
        f"lab via-point file ({lab['format']}): {lab['points']} points, {lab['moves']} moves; "
        f"{report['skipped_moves']} zero-length move(s) skipped{f' (moves {skipped})' if skipped else ''}"
    ]
    if not lab["drawn_moves"]:
        notes.append(
            "no move of the file is drawn: no two consecutive points lie on the canvas plane (within 1 mm); give the "
            "plane in --config (canvas.origin, canvas.normal) or move the file onto it (run.offset)"
        )
    for js in report["joint_space_moves"]:
        what = "the approach" if js["move"] == 0 else f"move {js['move']}"
        notes.append(f"{what} followed in joint space: {js['reason']}")
    for low in report["low_pen_up_moves"]:
        notes.append(
            f"pen-up move {low['move']} ({low['kind']}) comes {low['closest_mm']:.2f} mm from the paper away from a "
            f"stroke end ({low['ink_mm']:.1f} mm of its path within 1 mm)"
        )
    return notes
