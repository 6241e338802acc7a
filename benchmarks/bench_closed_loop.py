"""Closed loop: the whole drawing simulated (``fibo_qp.planning.prepare.prepare`` + ``run``), with each IK backend.

At the default rates (500 Hz control, 2 kHz physics) and the default config:

- ``drawing``: TEXT (FIBO) on the default canvas, with each backend: wall time of the loop, simulated time, real-time
  factor (simulated / wall, as ``report.json`` has it), wall time per control tick, the IK step's median and p95, and
  the limit report's verdict and path error (so that a fast run is also a correct one);
- ``scaling``: TEXT and TEXT × 4 on one smaller canvas (letters ``SCALED_CANVAS['letter_height']`` high, so that the
  long text fits the reachable canvas; the same canvas for both): wall time per letter and per simulated second,
  for each backend, and the ratios long / short. Per letter includes the fixed travel from and back to home, so the
  marginal cost of a letter, (wall_long − wall_short) / (letters_long − letters_short), is given too. Planning
  (``prepare``: layout, plan, timing) is timed apart, per letter as well.

Each figure is the median of ``repeats`` runs, the backends and texts interleaved.

Usage::

    python benchmarks/bench_closed_loop.py [TEXT] [--repeats 3] [--profile qp|analytic] [--breakdown]
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import io
import os
import pstats
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from fibo_qp.analysis.report import build_report
from fibo_qp.planning.prepare import Job, prepare
from fibo_qp.sim.runner import simulate as run_drawing

BACKENDS = ("qp", "analytic")
SCALED_CANVAS: dict[str, Any] = {"letter_height": 0.02, "origin": [0.19, -0.138, 0.0]}
"""Canvas of the scaling runs: FIBO × 4 at 2 cm fits the reachable canvas, centred in front of the arm."""
LONG_FACTOR = 4


def letters(text: str) -> int:
    """Characters of ``text`` that are not spaces."""
    return sum(1 for c in text if not c.isspace())


def measure(job: Job, backend: str) -> dict[str, Any]:
    """Simulate ``job`` with ``backend``; the loop's figures and the limit report's verdict."""
    job = dataclasses.replace(job, ik_name=backend)
    result = run_drawing(job)
    report = build_report(job, result).to_dict()
    ik_us = result.ik_step_s * 1e6
    ticks = len(result.trace.t)
    return {
        "wall_s": result.wall_time,
        "duration_s": result.duration,
        "ticks": ticks,
        "real_time_factor": result.duration / result.wall_time,
        "tick_us": 1e6 * result.wall_time / ticks,
        "ik_step_us": {"median": float(np.median(ik_us)), "p95": float(np.percentile(ik_us, 95))},
        "final_state": result.final_state.name,
        "ok": bool(report["ok"]),
        "max_path_error_mm": float(report["max_path_error_mm"]),
    }


def _median_runs(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The median over runs of each number (the IK step's too); the last run's verdicts."""
    out = dict(runs[-1])
    for key in ("wall_s", "duration_s", "real_time_factor", "tick_us", "max_path_error_mm"):
        out[key] = float(np.median([r[key] for r in runs]))
    out["ik_step_us"] = {k: float(np.median([r["ik_step_us"][k] for r in runs])) for k in ("median", "p95")}
    out["ok"] = all(r["ok"] for r in runs)
    return out


def run(text: str = "FIBO", repeats: int = 3, scaled_canvas: dict[str, Any] | None = None) -> dict[str, Any]:
    """The closed-loop figures (module docstring).

    Returns:
        ``{"text", "repeats", "drawing": {"prepare_s", "qp": {...}, "analytic": {...}}, "scaling": {"canvas",
        "short": {...}, "long": {...}, "ratio": {...}}}``; each backend's entry has ``wall_s``, ``duration_s``,
        ``ticks``, ``real_time_factor``, ``tick_us``, ``ik_step_us`` ({"median", "p95"}), ``final_state``, ``ok``,
        ``max_path_error_mm``, and in ``scaling`` also ``wall_ms_per_letter`` and ``wall_ms_per_sim_s``.
    """
    canvas = SCALED_CANVAS if scaled_canvas is None else scaled_canvas
    cases = {
        "drawing": (text, None),
        "short": (text, {"canvas": canvas}),
        "long": (text * LONG_FACTOR, {"canvas": canvas}),
    }
    prepare(text)  # warm-up: imports, glyph files, caches
    prep: dict[str, list[float]] = {c: [] for c in cases}
    runs: dict[str, dict[str, list[dict[str, Any]]]] = {c: {b: [] for b in BACKENDS} for c in cases}
    for rep in range(repeats):
        for case, (case_text, overrides) in cases.items():
            t0 = time.perf_counter()
            job = prepare(case_text, overrides=overrides)
            prep[case].append(time.perf_counter() - t0)
            for backend in BACKENDS if rep % 2 == 0 else BACKENDS[::-1]:
                runs[case][backend].append(measure(job, backend))

    res: dict[str, Any] = {"text": text, "repeats": repeats}
    for case, (case_text, _) in cases.items():
        entry: dict[str, Any] = {"text": case_text, "letters": letters(case_text), "prepare_s": np.median(prep[case])}
        for backend in BACKENDS:
            fig = _median_runs(runs[case][backend])
            if case != "drawing":
                fig["wall_ms_per_letter"] = 1e3 * fig["wall_s"] / entry["letters"]
                fig["wall_ms_per_sim_s"] = 1e3 * fig["wall_s"] / fig["duration_s"]
            entry[backend] = fig
        entry["prepare_s"] = float(entry["prepare_s"])
        res[case] = entry
    short, long = res.pop("short"), res.pop("long")
    extra_letters = long["letters"] - short["letters"]
    ratio: dict[str, Any] = {
        "prepare_per_letter": (long["prepare_s"] / long["letters"]) / (short["prepare_s"] / short["letters"]),
    }
    for backend in BACKENDS:
        s, lg = short[backend], long[backend]
        ratio[backend] = {
            "per_letter": lg["wall_ms_per_letter"] / s["wall_ms_per_letter"],
            "per_sim_s": lg["wall_ms_per_sim_s"] / s["wall_ms_per_sim_s"],
            "marginal_ms_per_letter": 1e3 * (lg["wall_s"] - s["wall_s"]) / extra_letters,
        }
    res["scaling"] = {"canvas": canvas, "short": short, "long": long, "ratio": ratio}
    return res


def table(res: dict[str, Any]) -> str:
    """The figures as Markdown tables."""
    d = res["drawing"]
    lines = [
        f"| {res['text']} (default canvas) | real time × | wall [s] | simulated [s] | per tick [µs] | "
        "IK step median / p95 [µs] | report ok | path error max [mm] |",
        "|---|---:|---:|---:|---:|---:|---|---:|",
    ]
    for b in BACKENDS:
        f = d[b]
        lines.append(
            f"| {b} | {f['real_time_factor']:.1f} | {f['wall_s']:.2f} | {f['duration_s']:.2f} | {f['tick_us']:.1f} | "
            f"{f['ik_step_us']['median']:.1f} / {f['ik_step_us']['p95']:.1f} | {'yes' if f['ok'] else 'no'} | "
            f"{f['max_path_error_mm']:.3f} |"
        )
    sc = res["scaling"]
    h = 1e3 * sc["canvas"]["letter_height"]
    lines += [
        "",
        f"Scaling with text length (letters {h:g} mm high; planning {d['prepare_s']:.2f} s for {res['text']} on the "
        f"default canvas):",
        "",
        "| text | backend | letters | wall [s] | simulated [s] | wall per letter [ms] | wall per simulated s [ms] | "
        "planning per letter [ms] |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for case in ("short", "long"):
        c = sc[case]
        for b in BACKENDS:
            f = c[b]
            lines.append(
                f"| {c['text']} | {b} | {c['letters']} | {f['wall_s']:.2f} | {f['duration_s']:.2f} | "
                f"{f['wall_ms_per_letter']:.1f} | {f['wall_ms_per_sim_s']:.1f} | "
                f"{1e3 * c['prepare_s'] / c['letters']:.1f} |"
            )
    r = sc["ratio"]
    for b in BACKENDS:
        lines.append(
            f"| long / short | {b} | | | | {r[b]['per_letter']:.2f}× (marginal {r[b]['marginal_ms_per_letter']:.1f} "
            f"ms/letter) | {r[b]['per_sim_s']:.2f}× | {r['prepare_per_letter']:.2f}× |"
        )
    return "\n".join(lines)


def _pieces() -> dict[str, tuple[Any, str]]:
    """The parts of a control tick that :func:`breakdown` times: name → (owner, attribute).

    They are the loop's own stages (:class:`~fibo_qp.sim.loop.Simulation`: one method per stage of a tick).
    """
    from fibo_qp.sim.loop import Simulation

    return {
        "sense (sensors, forward kinematics)": (Simulation, "sense"),
        "detect (proximity, scheduler)": (Simulation, "detect"),
        "generate (reference)": (Simulation, "generate"),
        "solve_ik": (Simulation, "solve_ik"),
        "track (tracker)": (Simulation, "track"),
        "actuate": (Simulation, "actuate"),
        "record (trace row)": (Simulation, "record"),
        "physics (substeps)": (Simulation, "physics"),
    }


def breakdown(text: str = "FIBO", backend: str = "qp") -> dict[str, Any]:
    """Where one control tick's time goes: each piece of the loop timed by a wrapper, over one drawing.

    Returns:
        ``{"ticks", "tick_us" (with the timers), "timer_us" (one timer's own cost, subtracted below), "pieces":
        {name: {"calls_per_tick", "us_per_call", "us_per_tick"}}, "loop_rest_us"}``: ``loop_rest_us`` is what is
        left per tick for the loop's own code (scheduler queries, references cached, bookkeeping).
    """
    job = dataclasses.replace(prepare(text), ik_name=backend)
    clock = time.perf_counter_ns
    total = dict.fromkeys(_pieces(), 0)
    calls = dict.fromkeys(_pieces(), 0)

    def wrap(name: str, fn: Any) -> Any:
        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = clock()
            try:
                return fn(*args, **kwargs)
            finally:
                total[name] += clock() - t0
                calls[name] += 1

        return timed

    def noop() -> None:
        return None

    probe, n_probe = wrap("record (trace row)", noop), 100_000  # the cost of a timer around nothing
    t0 = clock()
    for _ in range(n_probe):
        probe()
    timer_ns = (clock() - t0) / n_probe
    total["record (trace row)"] = calls["record (trace row)"] = 0
    originals = {name: getattr(owner, attr) for name, (owner, attr) in _pieces().items()}
    try:
        for name, (owner, attr) in _pieces().items():
            setattr(owner, attr, wrap(name, originals[name]))
        result = run_drawing(job)
    finally:
        for name, (owner, attr) in _pieces().items():
            setattr(owner, attr, originals[name])
    ticks = len(result.trace.t)
    pieces = {
        name: {
            "calls_per_tick": calls[name] / ticks,
            "us_per_call": (total[name] / calls[name] - timer_ns / 2) / 1e3,
            "us_per_tick": (total[name] - calls[name] * timer_ns / 2) / 1e3 / ticks,
        }
        for name in total
        if calls[name]
    }
    tick_us = 1e6 * result.wall_time / ticks
    timers_us = sum(calls.values()) * timer_ns / 1e3 / ticks
    rest = tick_us - sum(p["us_per_tick"] for p in pieces.values()) - timers_us
    return {"ticks": ticks, "tick_us": tick_us, "timer_us": timer_ns / 1e3, "pieces": pieces, "loop_rest_us": rest}


def breakdown_table(res: dict[str, dict[str, Any]]) -> str:
    """:func:`breakdown` for each backend (``{backend: breakdown}``) as a Markdown table [µs per tick]."""
    names = list(dict.fromkeys(n for r in res.values() for n in r["pieces"]))
    backends = list(res)
    lines = [
        "| per control tick [µs] | " + " | ".join(f"{b}: calls/tick × µs/call = µs/tick" for b in backends) + " |",
        "|---|" + "---:|" * len(backends),
    ]
    for n in names:
        cells = []
        for b in backends:
            p = res[b]["pieces"].get(n)
            cells.append(f"{p['calls_per_tick']:.2f} × {p['us_per_call']:.1f} = {p['us_per_tick']:.1f}" if p else "")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    lines.append("| loop's own code | " + " | ".join(f"{res[b]['loop_rest_us']:.1f}" for b in backends) + " |")
    lines.append("| whole tick (timers included) | " + " | ".join(f"{res[b]['tick_us']:.1f}" for b in backends) + " |")
    return "\n".join(lines)


def profile(text: str = "FIBO", backend: str = "qp", top: int = 25) -> str:
    """cProfile of one simulated drawing (``sim.runner.simulate`` only): the ``top`` functions by internal time."""
    job = dataclasses.replace(prepare(text), ik_name=backend)
    profiler = cProfile.Profile()
    profiler.enable()
    result = run_drawing(job)
    profiler.disable()
    out = io.StringIO()
    out.write(f"{len(result.trace.t)} ticks\n")
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(top)
    return out.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("text", nargs="?", default="FIBO")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--profile", choices=BACKENDS, help="print a cProfile of one drawing with this backend")
    parser.add_argument("--breakdown", action="store_true", help="print where a control tick's time goes")
    args = parser.parse_args()
    if args.profile:
        print(profile(args.text, args.profile))
        return
    if args.breakdown:
        print(breakdown_table({b: breakdown(args.text, b) for b in BACKENDS}))
        return
    print(table(run(args.text, args.repeats)))


if __name__ == "__main__":
    main()
