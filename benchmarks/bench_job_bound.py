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
it would not (null: excluded at any lift, the joint distances alone exceed the goal).

Run ``python benchmarks/bench_job_bound.py [TEXT]`` (it simulates the text once; needs toppra).
"""

from __future__ import annotations

import sys
from typing import Any

from fibo_qp.analysis.job_bound import job_lower_bound, lift_for_ratio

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
    row["lower_bound"] = figures
    return row


def markdown(res: dict[str, Any]) -> str:
    """The lower bounds of :func:`bench_timing.job_ratios`'s rows as a Markdown table."""
    if "skipped" in res:
        return res["skipped"]
    lines = [
        f"Lower bound of the whole job (joint limits, clearance rule; goal {GOAL:g}× the pen-down bound):",
        "",
        "| text | pen-down bound [s] | hops (reach lift) | least hop [s] | a_n at rest / max [m/s²] | start + home [s] "
        "| off paper: bound / achieved [s] | lower bound [s] | bound / pen-down | any order | achieved "
        "| pen-down the goal leaves / achieved [s] | lift for the goal [mm] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for text, r in res.items():
        b = r.get("lower_bound")
        if b is None:
            continue
        a = b["normal_accel"]
        lift = b["lift_for_goal_m"]
        lines.append(
            f"| {text} | {b['pen_down_bound_s']:.2f} | {b['hops']} ({b['far_hops']}) | {b['hop_s']:.3f} "
            f"| {a['at_rest']:.2f} / {a['up']:.2f} | {b['start_s'] + b['home_s']:.2f} "
            f"| {b['off_paper_lower_s']:.2f} / {r['off_paper_s']:.2f} | {b['lower_bound_s']:.2f} "
            f"| **{b['lower_bound_ratio']:.2f}** | {b['any_order_ratio']:.2f} | {r['ratio']:.2f} "
            f"| {b['pen_down_budget_s']:.2f} / {r['pen_down_s']:.2f} "
            f"| {'none' if lift is None else f'{lift * 1e3:.1f}'} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    import bench_timing

    print(markdown(bench_timing.job_ratios([sys.argv[1] if len(sys.argv) > 1 else "FIBO"], polyline=False)))
