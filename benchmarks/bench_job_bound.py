"""A lower bound of the whole job from the joint limits and the clearance rule, next to what the simulation takes.

For each text of :func:`bench_timing.job_ratios`: the pen-down TOPP-RA bound, plus for every move off the paper a
bound from the joint limits (:mod:`fibo_qp.analysis.job_bound`): the least time of the hops that must climb to
``lift`` (a certified bound of the pen's normal acceleration, :mod:`fibo_qp.analysis.normal_accel`), the joint
distance of every hop and of the start and home legs. ``lower_bound_ratio`` is the least job / pen-down bound that
any plan with this stroke order can reach (resting at the bound's corners and at the stroke ends, as the plan
does); ``any_order_ratio`` holds for every order. ``off_paper_lower_s`` bounds the time off the paper of any plan
whose strokes start and end at rest, even one that rounds corners the pen-down bound rests at (and so draws in less
than that bound); ``pen_down_budget_s`` = 1.6 × pen-down bound − it is the most pen-down time the goal leaves.
``lift_for_goal_m``: the canvas's lift if the bound does not exclude the goal there; else the largest lift at which
it would not (null: excluded at any lift, the joint distances alone exceed the goal). ``best_order_ratio``: the
least bound over every order and direction of the strokes, exactly (null above 12 strokes). ``seams``: the same
over every seam of the closed strokes too (:func:`seam_sweep`), whose pen-down bound moves with the seam.

Run ``python benchmarks/bench_job_bound.py [TEXT]`` (it simulates the text once; needs toppra).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from fibo_qp.analysis.job_bound import JobBound, job_lower_bound, leg_costs, lift_for_ratio
from fibo_qp.analysis.order_bound import MAX_STROKES, best_order
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.paths.chain import smooth_runs
from fibo_qp.paths.segments import Arc
from fibo_qp.planning.seams import is_closed

GOAL = 1.6
HERSHEY = ("FRA333 LAB4", {"text": {"font": "futural"}, "canvas": {"letter_height": 0.02}})
"""The Hershey text of the job-time figures: futural glyphs, 20 mm letters."""


def attach(row: dict[str, Any], job: Any, pen_down_bound_s: float) -> dict[str, Any]:
    """Add ``lower_bound`` (the bound's figures, docs/bench.md) to a row of :func:`bench_timing.job_ratios`."""
    bound = job_lower_bound(job, pen_down_bound_s)
    figures = bound.as_dict()
    figures["achieved_over_bound"] = row["duration_s"] / bound.total_s
    figures["pen_down_budget_s"] = GOAL * pen_down_bound_s - figures["off_paper_lower_s"]
    figures["lift_for_goal_m"] = lift_for_ratio(job, pen_down_bound_s, GOAL, bound)
    figures["seams"] = seam_sweep(job, pen_down_bound_s, bound)
    row["lower_bound"] = figures
    return row


def _from(segments: list[Any], k: int, u: float) -> list[Any]:
    """A closed stroke of Lines and Arcs drawn from the point at fraction u of its segment k."""
    if u == 0.0:
        return segments[k:] + segments[:k]
    seg = segments[k]
    p = seg.point(u)
    if isinstance(seg, Arc):
        head, tail = Arc(p, seg.point((1 + u) / 2), seg.end), Arc(seg.start, seg.point(u / 2), p)
    else:
        head, tail = type(seg)(p, seg.end), type(seg)(seg.start, p)
    return [head, *segments[k + 1 :], *segments[:k], tail]


def seam_sweep(job: Any, pen_down_bound_s: float, bound: JobBound, per_segment: int = 12) -> dict[str, Any] | None:
    """The least job bound over every order, direction and seam of the strokes (None above 12 strokes).

    A closed stroke may start anywhere along it (the plan picks among its joints and arc middles,
    :mod:`fibo_qp.planning.seams`); here it is tried from ``per_segment`` points of each of its segments, each
    seam with its own pen-down bound (TOPP-RA, :func:`bench_timing.piece_bounds` on each of its smooth runs: the
    seam is a rest, and so is every corner). The goal holds for a plan only
    if its moves off the paper take at most (GOAL − 1) × its pen-down bound, so the exact order search
    (:func:`~fibo_qp.analysis.order_bound.best_order`) gives each seam the own cost −(GOAL − 1) × its stroke's
    bound: ``goal_margin_s`` > 0 is by how much even the best order, directions and seams exceed the goal [s];
    ``ratio`` is that plan's bound over its own pen-down bound.
    """
    import bench_timing

    strokes = list(job.strokes)
    if len(strokes) > MAX_STROKES:
        return None
    robot, canvas = job.robot, job.canvas
    kin = AnalyticKinematics(robot, branch=job.config["ik"]["branch"])
    v, a = np.asarray(robot.velocity_limit, float), np.asarray(robot.acceleration_limit, float)
    margin, pen_speed = job.config["trajectory"]["joint_limit_margin"], job.config["trajectory"]["pen_speed"]

    def stroke_bound(segments: list[Any]) -> float:
        return sum(bench_timing.piece_bounds(r, kin, v, a, margin, pen_speed)["bound_s"] for r in smooth_runs(segments))

    points: list[np.ndarray] = []
    options: list[list[tuple[int, int, float]]] = []
    fixed = pen_down_bound_s  # the pen-down bound of the strokes whose ends do not move
    swept = 0
    for ws in strokes:
        segs = list(ws.segments)
        if is_closed(ws):
            fixed -= stroke_bound(segs)
            ways = []
            for k in range(len(segs)):
                for u in np.arange(per_segment) / per_segment:
                    seam = _from(segs, k, float(u))
                    points.append(np.asarray(seam[0].point(0.0), float))
                    ways.append((len(points) - 1, len(points) - 1, -(GOAL - 1) * stroke_bound(seam)))
            options.append(ways)
            swept += 1
            continue
        points += [np.asarray(ws.start, float), np.asarray(ws.end, float)]
        options.append([(len(points) - 2, len(points) - 1, 0.0), (len(points) - 1, len(points) - 2, 0.0)])
    configs = [kin.ipk(p) for p in points]
    costs = leg_costs(points, configs, np.asarray(robot.q_home, float), v, a, canvas.normal, bound.lift, bound.hop_s)
    value, order = best_order(options, *costs)
    chosen = [options[k][o] for k, o in order]
    own = sum(w[2] for w in chosen)  # −(GOAL − 1) × the pen-down bound of the seams chosen
    pen_down, legs = fixed - own / (GOAL - 1), value - own
    return {
        "closed_strokes_swept": swept,
        "seams_tried": sum(len(o) for o, ws in zip(options, strokes, strict=True) if is_closed(ws)),
        "goal_margin_s": value - (GOAL - 1) * fixed,
        "ratio": (pen_down + legs) / pen_down,
        "pen_down_bound_s": pen_down,
    }


def markdown(res: dict[str, Any]) -> str:
    """The lower bounds of :func:`bench_timing.job_ratios`'s rows as a Markdown table."""
    if "skipped" in res:
        return res["skipped"]
    lines = [
        f"Lower bound of the whole job (joint limits, clearance rule; goal {GOAL:g}× the pen-down bound):",
        "",
        "| text | pen-down bound [s] | hops (reach lift) | least hop [s] | a_n at rest / max [m/s²] | start + home [s] "
        "| off paper: bound / achieved [s] | lower bound [s] | bound / pen-down | best order | any seam "
        "| any order (relaxed) | achieved | pen-down the goal leaves / achieved [s] | lift for the goal [mm] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for text, r in res.items():
        b = r.get("lower_bound")
        if b is None:
            continue
        a = b["normal_accel"]
        lift = b["lift_for_goal_m"]
        best = "-" if b["best_order_ratio"] is None else f"{b['best_order_ratio']:.3f}"
        seams = "-" if b["seams"] is None else f"{b['seams']['ratio']:.3f}"
        lines.append(
            f"| {text} | {b['pen_down_bound_s']:.2f} | {b['hops']} ({b['far_hops']}) | {b['hop_s']:.3f} "
            f"| {a['at_rest']:.2f} / {a['up']:.2f} | {b['start_s'] + b['home_s']:.2f} "
            f"| {b['off_paper_lower_s']:.2f} / {r['off_paper_s']:.2f} | {b['lower_bound_s']:.2f} "
            f"| **{b['lower_bound_ratio']:.2f}** | {best} | {seams} | {b['any_order_ratio']:.2f} | {r['ratio']:.2f} "
            f"| {b['pen_down_budget_s']:.2f} / {r['pen_down_s']:.2f} "
            f"| {'none' if lift is None else f'{lift * 1e3:.1f}'} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    import bench_timing

    print(markdown(bench_timing.job_ratios([sys.argv[1] if len(sys.argv) > 1 else "FIBO"], polyline=False)))
