"""Pen-down time against the time-optimal bound (TOPP-RA) on the same pieces, with the same joint limits.

The pieces are the stretches of each stroke between corners (:func:`fibo_qp.paths.chain.smooth_runs`): the pen is at
rest at both ends of each, as the plan has it. For each piece the joint path q(σ) (σ the arc length [m]) is the
analytic IPK sampled every 0.25 mm and interpolated by a cubic spline; TOPP-RA (the optional ``toppra`` package,
``pip install fibo_qp[bench]``) computes the least time from rest to rest under |q̇_j| ≤ v_j and |q̈_j| ≤ a_j.

Three bounds per piece:

- ``bound``: the robot's full joint limits (what the joints can physically do);
- ``bound_margin``: the limits scaled by ``trajectory.joint_limit_margin`` (what our timing allows itself);
- ``bound_pen``: the full joint limits plus the pen speed limit (``trajectory.pen_speed``), as our timing has it.

"ours" is the planned pen-down time: the sum of the durations of the plan's ``draw`` moves (``fibo_qp.planning.prepare.
prepare``, closed loops such as "O" drawn as one move), per letter and in total. Ratios: ours / bound, and ours /
(bound / margin), the second a rough allowance for the margin
(exact for velocity-bound stretches, generous to us for acceleration-bound ones, whose time grows only as
1/√margin); ours / bound_margin is the exact like-for-like figure. "Ruckig pieces" counts the pieces of the chained
α(t) profiles of the letter's draw moves (``ChainedRuckigProfile``); the per-tick cost of
the generator (``profile.at`` and ``LinearMove.reference``, median over every draw move) is printed below the table.

Run ``python benchmarks/bench_timing.py [TEXT]``; :func:`run` returns the same figures as a dict.

Measured on FIBO with the default limits (ours / TOPP-RA, total; the O cut in two where farthest from its end as
the first planner had it, then whole as the plan now has it):

- one Ruckig profile per segment under uniform α limits: 1.436 (F 1.224, I 1.286, B 1.510, O 1.578);
- one smoothed time-optimal profile (moving average, cubic pieces) per smooth stretch, timed along the joint path:
  1.166 (F 1.137, I 1.151, B 1.130, O 1.257), 1.134 with the O whole;
- a chain of Ruckig profiles per smooth stretch, one per piece with its own limits (now): 1.191 (F 1.161, I 1.176,
  B 1.133, O 1.316), 1.153 with the O whole (O 1.166, in 10 pieces); per tick 0.4 µs for ``profile.at``, 2.7 µs
  for ``LinearMove.reference`` (most of it the path).
"""

from __future__ import annotations

import logging
import os
import statistics
import sys
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import bench_job_bound
import numpy as np

from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.paths.chain import smooth_runs
from fibo_qp.planning.prepare import prepare
from fibo_qp.timing.linear import TimingSettings

SPACING = 2.5e-4  # [m] joint-path samples and TOPP-RA grid points along a piece
MISSING = "toppra is not installed (pip install 'fibo_qp[bench]' or pip install toppra): timing benchmark skipped"


def _topp_duration(ss: np.ndarray, qs: np.ndarray, vlim: np.ndarray, alim: np.ndarray, gridpoints: np.ndarray) -> float:
    """TOPP-RA's least rest-to-rest time [s] along the spline through (ss, qs) under |q̇| ≤ vlim, |q̈| ≤ alim."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    path = ta.SplineInterpolator(ss, qs)
    cons = [
        constraint.JointVelocityConstraint(np.column_stack([-vlim, vlim])),
        constraint.JointAccelerationConstraint(np.column_stack([-alim, alim])),
    ]
    inst = algo.TOPPRA(cons, path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise RuntimeError("TOPP-RA found no parameterisation")
    return float(traj.duration)


def piece_bounds(
    segments: list[Any], kin: AnalyticKinematics, vlim: np.ndarray, alim: np.ndarray, margin: float, pen_speed: float
) -> dict[str, float]:
    """The three TOPP-RA bounds [s] (module docstring) of one piece and its length [m]."""
    ss, qs, base = [], [], 0.0
    for i, seg in enumerate(segments):
        n = max(4, int(np.ceil(seg.length / SPACING)))
        for k in range(n + (1 if i == len(segments) - 1 else 0)):
            ss.append(base + seg.length * k / n)
            qs.append(kin.ipk(seg.point(k / n)))
        base += seg.length
    ss_a, qs_a = np.array(ss), np.array(qs)
    grid = np.linspace(0.0, ss_a[-1], max(50, int(np.ceil(base / SPACING))) + 1)  # the spline's own end
    aug = np.column_stack([qs_a, ss_a])  # σ as a fourth coordinate: its rate is the pen speed
    return {
        "length_m": base,
        "bound_s": _topp_duration(ss_a, qs_a, vlim, alim, grid),
        "bound_margin_s": _topp_duration(ss_a, qs_a, margin * vlim, margin * alim, grid),
        "bound_pen_s": _topp_duration(ss_a, aug, np.append(vlim, pen_speed), np.append(alim, 1e6), grid),
    }


def run(
    text: str = "FIBO", overrides: dict[str, Any] | None = None, letters_dirs: list[Any] | None = None
) -> dict[str, Any]:
    """Bounds and our planned times, per letter and in total (see the module docstring).

    Args:
        text: The text to plan.
        overrides: Config overrides passed to :func:`fibo_qp.planning.prepare.prepare`.

    Returns:
        ``{"skipped": reason}`` without toppra; otherwise the margin, the plan's pen-down and total durations [s],
        per-letter and total figures (``ours_s``, ``bound_s``, ``bound_margin_s``, ``bound_pen_s``, ``pieces``,
        ``ruckig_pieces``, ``ratio``, ``ratio_margin``, ``ratio_like_for_like``), the wall time of planning
        and of TOPP-RA [s], and the per-call cost of
        ``profile.at`` and ``LinearMove.reference`` [µs] (``profile_at_us``, ``reference_us``).
    """
    try:
        import toppra  # noqa: F401
    except ImportError:
        return {"skipped": MISSING}
    logging.getLogger("toppra").setLevel(logging.ERROR)
    w0 = time.perf_counter()
    job = prepare(text, letters_dirs=letters_dirs, overrides=overrides)
    plan_s = time.perf_counter() - w0
    settings = TimingSettings.from_mapping(job.config["trajectory"])
    margin = settings.joint_limit_margin
    kin = AnalyticKinematics(job.robot, branch=job.config["ik"]["branch"])
    vlim = np.asarray(job.robot.velocity_limit, dtype=float)
    alim = np.asarray(job.robot.acceleration_limit, dtype=float)
    letters: dict[str, dict[str, float]] = {}
    w1 = time.perf_counter()
    for ws in job.strokes:
        row = letters.setdefault(ws.letter, {"ours_s": 0.0, "bound_s": 0.0, "bound_margin_s": 0.0, "bound_pen_s": 0.0})
        for run_ in smooth_runs(ws.segments):
            b = piece_bounds(run_, kin, vlim, alim, margin, settings.pen_speed)
            for key in ("bound_s", "bound_margin_s", "bound_pen_s"):
                row[key] += b[key]
            row["pieces"] = row.get("pieces", 0) + 1
    topp_s = time.perf_counter() - w1
    for m in job.moves:
        if m.kind == "draw":
            letters[m.letter]["ours_s"] += m.duration
            letters[m.letter]["ruckig_pieces"] = letters[m.letter].get("ruckig_pieces", 0) + _pieces(m.motion)
    keys = ("ours_s", "bound_s", "bound_margin_s", "bound_pen_s")
    total = {k: sum(r[k] for r in letters.values()) for k in keys}
    for k in ("pieces", "ruckig_pieces"):
        total[k] = sum(r.get(k, 0) for r in letters.values())
    for row in [*letters.values(), total]:
        row["ratio"] = row["ours_s"] / row["bound_s"]
        row["ratio_margin"] = row["ours_s"] / (row["bound_s"] / margin)
        row["ratio_like_for_like"] = row["ours_s"] / row["bound_margin_s"]
    draws = [m.motion for m in job.moves if m.kind == "draw"]
    return {
        "text": text,
        "margin": margin,
        "pen_down_s": total["ours_s"],
        "duration_s": sum(m.duration for m in job.moves),
        "draw_moves": sum(1 for m in job.moves if m.kind == "draw"),
        "letters": letters,
        "total": total,
        "plan_wall_s": plan_s,
        "topp_wall_s": topp_s,
        "profile_at_us": statistics.median(_per_call(m.profile.at, m.duration) for m in draws) if draws else 0.0,
        "reference_us": statistics.median(_per_call(m.reference, m.duration) for m in draws) if draws else 0.0,
    }


def _pieces(motion: Any) -> int:
    return len(getattr(motion.profile, "pieces", (motion.profile,)))


def _per_call(f: Any, duration: float, calls: int = 2000, repeats: int = 3) -> float:
    """Least mean time [µs] of ``f(t)`` over ``calls`` times spread over ``duration``, of ``repeats`` runs."""
    ts = [duration * (i + 0.5) / calls for i in range(calls)]
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for t in ts:
            f(t)
        best = min(best, (time.perf_counter() - t0) / calls)
    return best * 1e6


def markdown(res: dict[str, Any]) -> str:
    """The figures of :func:`run` as a Markdown table."""
    if "skipped" in res:
        return res["skipped"]
    m = res["margin"]
    lines = [
        f"Pen-down time of '{res['text']}' against TOPP-RA (full joint limits; our timing uses margin {m:g}).",
        "",
        "| letter | pieces | Ruckig pieces | ours [s] | TOPP-RA [s] | ours / TOPP-RA | ours / (TOPP-RA / margin) "
        "| TOPP-RA at margin [s] | ours / that | TOPP-RA + pen speed [s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    rows = [*res["letters"].items(), ("**total**", res["total"])]
    for name, r in rows:
        lines.append(
            f"| {name} | {r['pieces']} | {r.get('ruckig_pieces', 0)} | {r['ours_s']:.3f} | {r['bound_s']:.3f} | "
            f"{r['ratio']:.3f} | {r['ratio_margin']:.3f} | {r['bound_margin_s']:.3f} | "
            f"{r['ratio_like_for_like']:.3f} | "
            f"{r['bound_pen_s']:.3f} |"
        )
    lines += [
        "",
        f"Plan: {res['draw_moves']} draw moves, pen down {res['pen_down_s']:.3f} s, "
        f"all moves {res['duration_s']:.3f} s (planned; the closed loop ends each move when the pen is within ε "
        "of its end). "
        f"Planning {res['plan_wall_s']:.2f} s, TOPP-RA {res['topp_wall_s']:.2f} s wall. "
        f"Per tick (median over the draw moves): profile.at {res['profile_at_us']:.2f} µs, "
        f"LinearMove.reference {res['reference_us']:.2f} µs.",
    ]
    return "\n".join(lines)


def job_ratios(texts: list[str], polyline: bool = True, hershey: bool = False) -> dict[str, Any]:
    """The whole job's simulated time against the pen-down TOPP-RA bound, per text and per letter.

    Each text is drawn (closed loop, as ``fibo-qp draw``) with the default config: blended hops, cornering within
    ``trajectory.corner_tolerance``. With ``polyline`` the polyline glyphs of ``polyline_letters.py`` (curves as
    12-30° polylines, like a Hershey font's) are drawn too, with ``hershey`` ``bench_job_bound.HERSHEY``. Per letter:
    from the start of its first move (the hop to it) to the end of its last draw, against its pieces' bound.

    Returns:
        ``{"skipped": reason}`` without toppra; else ``{text: {"duration_s", "pen_down_s", "off_paper_s",
        "bound_s", "ratio", "max_path_error_mm", "min_travel_clearance_mm", "ok", "letters": {letter: {"time_s",
        "bound_s", "ratio"}}, "lower_bound": {...}}}`` (``lower_bound``: ``bench_job_bound.attach``).
    """
    try:
        import toppra  # noqa: F401
    except ImportError:
        return {"skipped": MISSING}
    import tempfile
    from pathlib import Path

    from polyline_letters import write_letters

    from fibo_qp.analysis.report import build_report
    from fibo_qp.sim.runner import simulate

    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        jobs: list[tuple[str, Any, Any]] = [(t, None, None) for t in texts]
        if polyline:
            folder = Path(tmp) / "letters"
            jobs.append((write_letters(folder), [folder], None))
        if hershey:
            jobs.append((bench_job_bound.HERSHEY[0], None, bench_job_bound.HERSHEY[1]))
        for text, letters, overrides in jobs:
            bound = run(text, overrides, letters_dirs=letters)
            job = prepare(text, letters_dirs=letters, overrides=overrides)
            result = simulate(job)
            report = build_report(job, result)
            per: dict[str, float] = {}
            for _, _kind, letter, _stroke, t0, t1 in result.move_times:
                if letter:
                    per[letter] = per.get(letter, 0.0) + (t1 - t0)
            key = f"{text} (polyline glyphs)" if letters else f"{text} (futural, 20 mm)" if overrides else text
            out[key] = {
                "duration_s": report.duration_s,
                "pen_down_s": report.pen_down_s,
                "off_paper_s": report.off_paper_s,
                "bound_s": bound["total"]["bound_s"],
                "ratio": report.duration_s / bound["total"]["bound_s"],
                "max_path_error_mm": report.max_path_error_mm,
                "min_travel_clearance_mm": report.min_travel_clearance_mm,
                "ok": report.ok,
                "letters": {
                    k: {"time_s": per.get(k, 0.0), "bound_s": r["bound_s"], "ratio": per.get(k, 0.0) / r["bound_s"]}
                    for k, r in bound["letters"].items()
                },
            }
            bench_job_bound.attach(out[key], job, bound["total"]["bound_s"])
    return out


def job_markdown(res: dict[str, Any]) -> str:
    """The figures of :func:`job_ratios` as a Markdown table."""
    if "skipped" in res:
        return res["skipped"]
    lines = [
        "Whole job (simulated) against the pen-down TOPP-RA bound (full joint limits, rest at the glyphs' corners):",
        "",
        "| text | job [s] | pen down [s] | off paper [s] | bound [s] | job / bound "
        "| per letter (hop + strokes) / bound | path error [mm] | clearance [mm] | ok |",
        "|---|---:|---:|---:|---:|---:|---|---:|---:|---|",
    ]
    for text, r in res.items():
        per = ", ".join(f"{k} {v['ratio']:.2f}" for k, v in r["letters"].items())
        lines.append(
            f"| {text} | {r['duration_s']:.2f} | {r['pen_down_s']:.2f} | {r['off_paper_s']:.2f} | {r['bound_s']:.2f} "
            f"| **{r['ratio']:.2f}** | {per} | {r['max_path_error_mm']:.3f} | {r['min_travel_clearance_mm']:.2f} "
            f"| {'yes' if r['ok'] else 'no'} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    text = sys.argv[1] if len(sys.argv) > 1 else "FIBO"
    print(markdown(run(text)))
    print()
    jobs = job_ratios([text])
    print(job_markdown(jobs) + "\n\n" + bench_job_bound.markdown(jobs))
