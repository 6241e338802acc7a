"""``fibo-qp bench``: all the benchmarks in one run, as one JSON document and a Markdown summary.

The benchmarks themselves are the scripts in the repository's ``benchmarks/`` folder (each also runs alone; see
``benchmarks/README.md``): ``bench_ik_step`` (time of one IK step: analytic, our QP step per solver, stock
``mink.solve_ik``), ``bench_accuracy`` (the backends on the same reference, open loop), ``bench_limits`` (what
each does at the joint-velocity limit, beyond reach and near the stretched singular pose) and
``bench_closed_loop`` (real-time factor of the whole drawing, and its scaling with the text's length) and
``bench_process`` (the whole ``fibo-qp draw`` process against its own simulation loop, three processes). Like the
robot models, they travel in the wheel (``fibo_qp/benchmarks``) and are read from the checkout in an editable
install (:func:`fibo_qp.data.data_dir`).

The JSON (docs/bench.md) holds at least ``machine``, ``step_us`` (``analytic``,
``qp_<solver>`` for each solver run, ``mink_solve_ik``: stock mink with daqp; each ``{"median", "p95"}`` [µs]),
``qp_speedup_vs_mink`` (mink median / our daqp median), ``qp_speedup_vs_mink_p95`` (the same for the p95s),
``step_us_ur5e`` (our daqp step and stock mink on the 6-joint arm) and ``real_time_factor`` (``qp``,
``analytic``), all from the same run; and the sections ``accuracy``, ``limits``, ``closed_loop``, ``scaling``,
``tick_breakdown_us``, ``process`` and ``goals``.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import json
import os
import platform
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from types import ModuleType
from typing import Any

from fibo_qp.data import data_dir
from fibo_qp.errors import FiboQPError

BENCH_DIR = data_dir("benchmarks")  # the benchmark scripts (in the package, or the checkout's benchmarks/)
PACKAGES = ("numpy", "mujoco", "mink", "daqp", "qpsolvers", "osqp", "proxsuite", "quadprog", "ruckig", "pin-pink")


@dataclass(frozen=True)
class Budget:
    """How much each benchmark measures.

    Attributes:
        steps: Timed IK steps per method (after ``warmup`` more).
        warmup: IK steps per method run first and dropped.
        text: Text of the accuracy and closed-loop runs (its × 4 for the scaling run).
        repeats: Closed-loop runs per backend and text (medians are reported).
        processes: ``fibo-qp draw`` processes timed with pictures, and as many without (medians reported).
    """

    steps: int
    warmup: int
    text: str
    repeats: int
    processes: int = 3


BUDGETS = {"full": Budget(20000, 1000, "FIBO", 5), "tiny": Budget(300, 50, "I", 1, 1)}

#: The issue's goals: (JSON path, comparison, value). Reported, not asserted.
GOALS = {
    "qp_step_median_us": (("step_us", "qp_daqp", "median"), "<=", 15.0),
    "qp_speedup_vs_mink": (("qp_speedup_vs_mink",), ">=", 5.0),
    "qp_speedup_vs_mink_p95": (("qp_speedup_vs_mink_p95",), ">=", 4.0),
    "real_time_factor_qp": (("real_time_factor", "qp"), ">=", 20.0),
    "real_time_factor_analytic": (("real_time_factor", "analytic"), ">=", 50.0),
    "process_over_sim_loop": (("process", "median_ratio"), "<=", 2.5),
}


def load_benchmark(name: str) -> ModuleType:
    """Import ``benchmarks/<name>.py`` (the folder goes on ``sys.path``: the scripts import each other).

    Raises:
        FiboQPError: The script is not there (an installation built without ``benchmarks/``).
    """
    if not (BENCH_DIR / f"{name}.py").is_file():
        raise FiboQPError(
            f"bench: {BENCH_DIR / (name + '.py')} not found; reinstall fibo_qp from a wheel built by its "
            "pyproject.toml, or from a checkout (pip install -e '.[bench]')"
        )
    if str(BENCH_DIR) not in sys.path:
        sys.path.insert(0, str(BENCH_DIR))
    return importlib.import_module(name)


def machine() -> dict[str, Any]:
    """Where and when the benchmarks ran: cores, CPU model, OS, Python, package versions, date, load average."""
    cpu = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        models = [ln.split(":", 1)[1].strip() for ln in cpuinfo.read_text().splitlines() if ln.startswith("model name")]
        cpu = models[0] if models else cpu
    versions: dict[str, str | None] = {}
    for pkg in PACKAGES:
        try:
            versions[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            versions[pkg] = None
    load = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    return {
        "cores": os.cpu_count(),
        "cpu": cpu,
        "platform": platform.platform(),
        "python": platform.python_version(),
        **versions,
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "load_average": load,
    }


def _log(message: str) -> None:
    print(f"bench: {message}", file=sys.stderr, flush=True)


def run_bench(budget: str = "full") -> dict[str, Any]:
    """Run every benchmark once and gather the figures (module docstring).

    Args:
        budget: ``"full"`` (20 000 timed steps per IK method, FIBO, 5 closed-loop repeats: about a minute) or
            ``"tiny"`` (300 steps, the text "I", one repeat: seconds, for the smoke test).

    Raises:
        ValueError: Unknown budget.
        FiboQPError: The benchmark scripts are not found.
    """
    if budget not in BUDGETS:
        raise ValueError(f"budget must be one of {sorted(BUDGETS)}, not {budget!r}")
    b = BUDGETS[budget]
    t_start = time.perf_counter()
    result: dict[str, Any] = {"budget": budget, "machine": machine()}

    _log(f"IK step time, {b.steps} steps per method after {b.warmup} of warm-up ...")
    steps = load_benchmark("bench_ik_step").run(b.steps, warmup=b.warmup)
    # Keys of docs/bench.md: qp_<solver>, mink_solve_ik (stock mink with daqp, as our headline step), analytic.
    keys = {k: "mink_solve_ik" if k == "mink_solve_ik_daqp" else k for k in steps}
    order = sorted(steps, key=lambda k: (not k.startswith("qp_"), k != "mink_solve_ik_daqp", k == "analytic", k))
    step_us = {keys[k]: {"median": steps[k]["median_us"], "p95": steps[k]["p95_us"]} for k in order}
    result["step_us"] = step_us
    result["step_count"] = b.steps
    result["qp_speedup_vs_mink"] = step_us["mink_solve_ik"]["median"] / step_us["qp_daqp"]["median"]
    result["qp_speedup_vs_mink_p95"] = step_us["mink_solve_ik"]["p95"] / step_us["qp_daqp"]["p95"]
    result["qp_vs_mink_by_solver"] = {k[3:]: r["vs_mink"] for k, r in steps.items() if "vs_mink" in r}
    if "pink" not in step_us:
        result["pink_skipped"] = "pink is not installed (pip install 'fibo_qp[bench]' or pip install pin-pink)"
    _log(f"IK step time on the 6-joint ur5e (pen axis task), {b.steps} steps per method ...")
    arm6 = load_benchmark("bench_ik_step").run(b.steps, ["daqp"], warmup=b.warmup, robot_name="ur5e", peers=False)
    result["step_us_ur5e"] = {
        "qp_daqp": {"median": arm6["qp_daqp"]["median_us"], "p95": arm6["qp_daqp"]["p95_us"]},
        "mink_solve_ik": {
            "median": arm6["mink_solve_ik_daqp"]["median_us"],
            "p95": arm6["mink_solve_ik_daqp"]["p95_us"],
        },
    }
    result["qp_speedup_vs_mink_ur5e"] = arm6["qp_daqp"]["vs_mink"]

    _log(f"accuracy, open loop on the {b.text!r} plan ...")
    result["accuracy"] = load_benchmark("bench_accuracy").run(b.text)
    _log("behaviour at the limits ...")
    result["limits"] = load_benchmark("bench_limits").run()
    _log(f"closed loop, {b.text!r} and {b.text * 4!r}, {b.repeats} repeat(s) ...")
    closed_loop = load_benchmark("bench_closed_loop")
    loop = closed_loop.run(b.text, b.repeats)
    result["scaling"] = loop.pop("scaling")
    result["closed_loop"] = loop
    _log(f"where a control tick's time goes, {b.text!r} ...")
    result["tick_breakdown_us"] = {k: closed_loop.breakdown(b.text, k) for k in ("qp", "analytic")}
    result["real_time_factor"] = {k: loop["drawing"][k]["real_time_factor"] for k in ("qp", "analytic")}
    _log(f"pen-down time against TOPP-RA, {b.text!r} (needs the optional toppra) ...")
    result["timing_vs_toppra"] = load_benchmark("bench_timing").run(b.text)
    result["process"] = process_section(b)
    _log(f"whole job against the pen-down TOPP-RA bound and its lower bound, {b.text!r}, polyline glyphs, Hershey ...")
    full = budget == "full"
    result["job_vs_toppra"] = load_benchmark("bench_timing").job_ratios([b.text], polyline=full, hershey=full)
    result["goals"] = goals(result)
    result["elapsed_s"] = time.perf_counter() - t_start
    return result


def process_section(b: Budget) -> dict[str, Any]:
    """The whole ``fibo-qp draw`` process against its simulation loop (``benchmarks/bench_process.py``)."""
    _log(f"{b.processes} 'fibo-qp draw {b.text}' processes with pictures and {b.processes} without ...")
    return dict(load_benchmark("bench_process").run(b.text, b.processes))


def goals(result: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Each goal of the issue with its measured value and whether it is met."""
    out = {}
    for name, (path, op, target) in GOALS.items():
        value: Any = result
        for key in path:
            value = value[key]
        met = value <= target if op == "<=" else value >= target
        out[name] = {"goal": f"{op} {target:g}", "value": float(value), "met": bool(met)}
    return out


def _step_label(key: str) -> str:
    if key == "analytic":
        return "analytic IPK + IVK"
    if key == "mink_solve_ik":
        return "stock mink.solve_ik (daqp)"
    if key == "pink":
        return "pink.solve_ik (daqp; pen and posture tasks, no plane task)"
    if key.startswith("mink_solve_ik_"):
        return f"stock mink.solve_ik ({key[len('mink_solve_ik_') :]})"
    return f"fibo_qp QP step ({key[3:]})"


def step_table(result: dict[str, Any]) -> str:
    """The step times as a Markdown table, with ratios to our daqp step and to stock mink (same solver)."""
    step = result["step_us"]
    base = step["qp_daqp"]["median"]
    lines = [
        f"| IK step ({result['step_count']} steps each) | median [µs] | p95 [µs] | × fibo_qp daqp | vs stock mink |",
        "|---|---:|---:|---:|---:|",
    ]
    for key, r in step.items():
        vs = result["qp_vs_mink_by_solver"].get(key[3:]) if key.startswith("qp_") else None
        cell = f"{vs:.1f}× faster" if vs is not None else ""
        lines.append(f"| {_step_label(key)} | {r['median']:.1f} | {r['p95']:.1f} | {r['median'] / base:.2f} | {cell} |")
    arm6 = result.get("step_us_ur5e")
    if arm6:
        ratio = result["qp_speedup_vs_mink_ur5e"]
        for key, label in (("qp_daqp", "ur5e: fibo_qp QP step (daqp)"), ("mink_solve_ik", "ur5e: stock mink.solve_ik")):
            r = arm6[key]
            cell = f"{ratio:.1f}× faster" if key == "qp_daqp" else ""
            lines.append(f"| {label} | {r['median']:.1f} | {r['p95']:.1f} | {r['median'] / base:.2f} | {cell} |")
    return "\n".join(lines)


def markdown_table(result: dict[str, Any]) -> str:
    """The figures of :func:`run_bench` (or of its JSON, loaded back) as Markdown: a header and one table per part."""
    m = result["machine"]
    goal_rows = [
        f"| {name} | {g['goal']} | {g['value']:.1f} | {'yes' if g['met'] else 'no'} |"
        for name, g in result["goals"].items()
    ]
    loop = {**result["closed_loop"], "scaling": result["scaling"]}
    parts = [
        f"fibo-qp bench ({result['budget']}), {m['date']}: {m['cores']} cores, {m['cpu']}, Python {m['python']}, "
        f"mujoco {m['mujoco']}, mink {m['mink']}, daqp {m['daqp']}, numpy {m['numpy']}",
        step_table(result),
        f"fibo_qp QP step (daqp) vs stock mink.solve_ik (daqp): **{result['qp_speedup_vs_mink']:.1f}× faster** "
        f"(p95: {result.get('qp_speedup_vs_mink_p95', float('nan')):.1f}×); "
        f"real time with QP **{result['real_time_factor']['qp']:.1f}×**, with analytic "
        f"**{result['real_time_factor']['analytic']:.1f}×**",
        load_benchmark("bench_closed_loop").table(loop),
        "Where a control tick's time goes (each piece timed by a wrapper, its own cost subtracted):\n\n"
        + load_benchmark("bench_closed_loop").breakdown_table(result["tick_breakdown_us"]),
        load_benchmark("bench_accuracy").table(result["accuracy"]),
        "Behaviour at the limits (open loop):\n\n" + load_benchmark("bench_limits").table(result["limits"]),
        load_benchmark("bench_timing").markdown(result["timing_vs_toppra"]),
        load_benchmark("bench_process").table(result["process"]),
        load_benchmark("bench_timing").job_markdown(result.get("job_vs_toppra", {})),
        load_benchmark("bench_job_bound").markdown(result.get("job_vs_toppra", {})),
        "\n".join(["| goal | target | measured | met |", "|---|---|---:|---|", *goal_rows]),
    ]
    return "\n\n".join(parts) + "\n"


def main_bench(out: Path | None = None, budget: str = "full") -> int:
    """``fibo-qp bench [--out FILE]``: run the benchmarks, write the JSON to ``out`` (if given), print the table.

    Returns:
        Exit code 0 (goals are reported, not enforced).

    Raises:
        FiboQPError: ``out`` is a folder, or the benchmark scripts are not found.
    """
    if out is not None:
        if out.is_dir():
            raise FiboQPError(f"--out {out}: is a folder; give a file path, e.g. {out / 'bench.json'}")
        out.parent.mkdir(parents=True, exist_ok=True)
    result = run_bench(budget)
    if out is not None:
        out.write_text(json.dumps(result, indent=2) + "\n")
        _log(f"wrote {out}")
    sys.stdout.write(markdown_table(result))
    return 0
