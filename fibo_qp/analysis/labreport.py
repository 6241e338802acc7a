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

from fibo_qp.planning.labfile import ON_PAPER
from fibo_qp.planning.labjob import LabJob
from fibo_qp.sim.loop import SimResult


def _stroke_ends(job: LabJob) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    ends: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for m in job.moves:
        if m.kind == "draw":
            first = ends.get(m.stroke, (m.start, m.end))[0]
            ends[m.stroke] = (first, m.end)
    return ends


def _clearance(job: LabJob, result: SimResult) -> float:
    """The contract's travel clearance [m] between the first and the last drawn move (module docstring)."""
    tr, canvas = result.trace, job.canvas
    ends = _stroke_ends(job)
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


def _low_moves(job: LabJob, result: SimResult) -> list[dict[str, Any]]:
    assert job.plan is not None
    tr, canvas = result.trace, job.canvas
    ends = np.array([p for pair in _stroke_ends(job).values() for p in pair]).reshape(-1, 3)
    height = np.abs(np.asarray(canvas.distance(tr.p)))
    plane = canvas.to_plane(tr.p)
    ends_uv = canvas.to_plane(ends) if len(ends) else np.zeros((0, 2))
    out = []
    for index, kind, _, _, t0, t1 in result.move_times:
        file_move = job.plan.file_move[index]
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


def add_lab_report(job: Any, result: SimResult, report: dict[str, Any]) -> list[str]:
    """Add the lab file's figures to ``report`` (module docstring); returns the lines to print. No-op for others."""
    if not isinstance(job, LabJob) or job.lab is None or job.plan is None:
        return []
    lab, plan = job.lab, job.plan
    report["lab_file"] = {
        "file": lab.source,
        "format": lab.style,
        "points": len(lab.points),
        "moves": len(lab.points) - 1,
        "offset": lab.offset.tolist(),
        "plane": {"origin": job.canvas.origin.tolist(), "normal": job.canvas.normal.tolist()},
        "projected_mm": lab.projected_mm,
    }
    report["skipped_moves"] = len(plan.skipped)
    report["skipped_move_indices"] = plan.skipped
    report["joint_space_moves"] = plan.joint_space
    report["stretched_start"] = plan.stretched_start
    clearance = _clearance(job, result)
    report["min_travel_clearance_mm"] = clearance * 1e3
    violations = [v for v in report["violations"] if not v.startswith("travel clearance")]
    tol = job.config["report"]["clearance_tolerance_mm"]
    if clearance * 1e3 < job.canvas.lift * 1e3 - tol:
        violations.append(
            f"travel clearance {clearance * 1e3:.2f} mm between the first and the last drawn move is below lift "
            f"{job.canvas.lift * 1e3:.2f} mm (tolerance {tol:g} mm)"
        )
    report["violations"] = violations
    report["ok"] = not violations
    report["low_pen_up_moves"] = _low_moves(job, result)
    skipped = ", ".join(str(i) for i in plan.skipped)
    notes = [
        f"lab via-point file ({lab.style}): {len(lab.points)} points, {len(lab.points) - 1} moves; "
        f"{len(plan.skipped)} zero-length move(s) skipped{f' (moves {skipped})' if skipped else ''}"
    ]
    if not lab.pen_down.any():
        notes.append(
            "no move of the file is drawn: no two consecutive points lie on the canvas plane (within 1 mm); give the "
            "plane in --config (canvas.origin, canvas.normal) or move the file onto it (run.offset)"
        )
    for js in plan.joint_space:
        what = "the approach" if js["move"] == 0 else f"move {js['move']}"
        notes.append(f"{what} followed in joint space: {js['reason']}")
    for low in report["low_pen_up_moves"]:
        notes.append(
            f"pen-up move {low['move']} ({low['kind']}) comes {low['closest_mm']:.2f} mm from the paper away from a "
            f"stroke end ({low['ink_mm']:.1f} mm of its path within 1 mm)"
        )
    return notes
