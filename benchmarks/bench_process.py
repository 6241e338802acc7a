"""The whole ``fibo-qp draw`` process against its own simulation loop: how much the rest (start-up, imports,
planning, report, files, pictures) costs.

Each run is a fresh process, ``python -m fibo_qp.cli draw TEXT --out DIR`` (the console script without its
launcher), timed from outside (wall clock, from start to exit). Its simulation loop's wall time is read back from
its own ``report.json``: ``duration_s / real_time_factor`` (the real-time factor is the simulated time over the loop's
wall time). The ratio process / loop is 1 for a process that does nothing but simulate. The same runs with
``--no-pictures`` give what the two PNGs cost; ``fibo-qp --help`` and ``fibo-qp config`` are timed too (start-up
and the imports they need). Medians over the runs, which alternate (with pictures, without, ...) so that both see
the same load.

Run ``python benchmarks/bench_process.py [TEXT] [RUNS]`` (default FIBO, 3); :func:`run` returns the figures.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any


def _timed(args: list[str]) -> float:
    """Wall time [s] of ``python -m fibo_qp.cli ARGS`` (its output discarded); exit 0 or 1 expected."""
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "fibo_qp.cli", *args], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if res.returncode not in (0, 1):
        raise RuntimeError(f"fibo-qp {' '.join(args)} failed ({res.returncode}): {res.stderr.strip()[-300:]}")
    return wall


def _draw(text: str, out: Path, pictures: bool) -> dict[str, float]:
    wall = _timed(["draw", text, "--out", str(out), *([] if pictures else ["--no-pictures"])])
    report = json.loads((out / "report.json").read_text())
    loop = report["duration_s"] / report["real_time_factor"]
    return {"wall_s": wall, "sim_loop_s": loop, "ratio": wall / loop}


def run(text: str = "FIBO", runs: int = 3) -> dict[str, Any]:
    """Time ``runs`` draw processes with pictures and ``runs`` without, alternating (module docstring).

    Returns:
        ``{"text", "runs", "with_pictures": [per run {"wall_s", "sim_loop_s", "ratio"}], "no_pictures": [...],
        "median_ratio", "median_ratio_no_pictures", "pictures_s" (median wall difference), "help_s",
        "config_s"}`` (medians).
    """
    with_pics: list[dict[str, float]] = []
    without: list[dict[str, float]] = []
    with tempfile.TemporaryDirectory(prefix="fibo_qp_bench_") as tmp:
        for i in range(runs):
            with_pics.append(_draw(text, Path(tmp) / f"p{i}", pictures=True))
            without.append(_draw(text, Path(tmp) / f"n{i}", pictures=False))
    help_s = statistics.median(_timed(["--help"]) for _ in range(runs))
    config_s = statistics.median(_timed(["config"]) for _ in range(runs))
    return {
        "text": text,
        "runs": runs,
        "with_pictures": with_pics,
        "no_pictures": without,
        "median_ratio": statistics.median(r["ratio"] for r in with_pics),
        "median_ratio_no_pictures": statistics.median(r["ratio"] for r in without),
        "pictures_s": statistics.median(a["wall_s"] - b["wall_s"] for a, b in zip(with_pics, without, strict=True)),
        "help_s": help_s,
        "config_s": config_s,
    }


def table(result: dict[str, Any]) -> str:
    """The figures of :func:`run` as a Markdown table."""

    def med(rows: list[dict[str, float]], key: str) -> float:
        return statistics.median(r[key] for r in rows)

    lines = [
        f"| `fibo-qp draw {result['text']}` process ({result['runs']} runs, medians) | wall [s] | sim loop [s] "
        "| process / sim loop |",
        "|---|---:|---:|---:|",
    ]
    for label, key, ratio in (
        ("with pictures", "with_pictures", "median_ratio"),
        ("--no-pictures", "no_pictures", "median_ratio_no_pictures"),
    ):
        rows = result[key]
        lines.append(f"| {label} | {med(rows, 'wall_s'):.2f} | {med(rows, 'sim_loop_s'):.2f} | {result[ratio]:.2f} |")
    lines.append("")
    lines.append(
        f"The two PNGs cost {result['pictures_s']:.2f} s of wall time; `fibo-qp --help` takes "
        f"{result['help_s']:.2f} s, `fibo-qp config` {result['config_s']:.2f} s."
    )
    return "\n".join(lines)


if __name__ == "__main__":
    figures = run(sys.argv[1] if len(sys.argv) > 1 else "FIBO", int(sys.argv[2]) if len(sys.argv) > 2 else 3)
    print(table(figures))
