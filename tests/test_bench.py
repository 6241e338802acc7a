"""Smoke test of ``fibo-qp bench``: every benchmark on the tiny budget, the JSON's shape (docs/bench.md) and sanity.

No timing thresholds: times depend on the machine. What is asserted are the JSON keys, that the figures are finite
and positive, and the behaviour the benchmarks exist to show (the QP holds the velocity limit, the analytic IK
raises beyond reach, both backends agree on the drawing's reference).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from fibo_qp import bench
from fibo_qp.ik.box_qp import installed_solvers


@pytest.fixture(scope="module")
def result() -> dict[str, Any]:
    return bench.run_bench("tiny")


def _positive(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0


def _numbers(x: Any) -> list[float]:
    if isinstance(x, dict):
        return [n for v in x.values() for n in _numbers(v)]
    if isinstance(x, list):
        return [n for v in x for n in _numbers(v)]
    return [x] if isinstance(x, (int, float)) and not isinstance(x, bool) else []


def test_documented_keys(result: dict[str, Any]) -> None:
    for key in ("machine", "step_us", "qp_speedup_vs_mink", "real_time_factor"):
        assert key in result
    for key in ("accuracy", "limits", "closed_loop", "scaling", "tick_breakdown_us", "goals"):
        assert key in result
    m = result["machine"]
    for key in ("cores", "cpu", "python", "numpy", "mujoco", "mink", "daqp", "date"):
        assert m[key], key
    expected = {"analytic", "mink_solve_ik", *(f"qp_{s}" for s in installed_solvers())}
    assert expected <= set(result["step_us"])
    assert set(result["real_time_factor"]) == {"qp", "analytic"}
    assert set(result["goals"]) == set(bench.GOALS)
    for backend in ("qp", "analytic"):
        assert "solve_ik" in result["tick_breakdown_us"][backend]["pieces"]


def test_figures_finite_and_positive(result: dict[str, Any]) -> None:
    for key, r in result["step_us"].items():
        assert set(r) == {"median", "p95"}, key
        assert _positive(r["median"]) and _positive(r["p95"]), key
        assert r["p95"] >= r["median"], key
    assert _positive(result["qp_speedup_vs_mink"])
    ratio = result["step_us"]["mink_solve_ik"]["median"] / result["step_us"]["qp_daqp"]["median"]
    assert result["qp_speedup_vs_mink"] == pytest.approx(ratio)
    for backend in ("qp", "analytic"):
        assert _positive(result["real_time_factor"][backend])
        for case in ("short", "long"):
            entry = result["scaling"][case][backend]
            assert _positive(entry["wall_ms_per_letter"]) and _positive(entry["wall_ms_per_sim_s"])
        assert _positive(result["scaling"]["ratio"][backend]["per_letter"])
    assert all(math.isfinite(x) for x in _numbers(result))
    json.dumps(result, allow_nan=False)  # strict JSON


def test_accuracy_backends_agree(result: dict[str, Any]) -> None:
    acc = result["accuracy"]["all"]
    assert acc["ticks"] > 100
    assert acc["qp_path_error_mm"]["max"] < 0.05  # [mm]: the QP follows the reference within 50 µm open loop
    assert acc["analytic_path_error_mm"]["max"] < 1e-6  # [mm]: the closed form is exact
    assert acc["q_ref_diff_rad"]["max"] < 1e-3  # [rad]
    assert acc["qp_path_error_mm"]["rms"] <= acc["qp_path_error_mm"]["max"]


def test_limits_behaviour(result: dict[str, Any]) -> None:
    lim = result["limits"]
    fast = lim["fast_line"]
    assert fast["analytic"]["peak_velocity_ratio"] > 1.5  # the careless timing asks ~3× the limit
    assert fast["qp"]["peak_velocity_ratio"] <= 1 + 1e-6
    assert fast["qp"]["max_off_line_mm"] > 0.1  # and so the QP leaves the line
    assert fast["timed"]["qp"]["peak_velocity_ratio"] <= 1.0
    far = lim["beyond_reach"]
    assert far["analytic"]["raised"] and "reach" in far["analytic"]["error"]
    assert far["qp"]["within_limits"] and not far["qp"]["error"]
    assert far["qp"]["remaining_mm"] == pytest.approx(far["qp"]["least_on_plane_mm"], abs=1.0)  # as far as it can
    sing = lim["near_singular"]
    assert sing["analytic"]["damped_ticks"] > 0
    assert sing["qp"]["peak_velocity_ratio"] <= 1 + 1e-6


def test_closed_loop_draws(result: dict[str, Any]) -> None:
    for backend in ("qp", "analytic"):
        run = result["closed_loop"]["drawing"][backend]
        assert run["final_state"] == "DONE" and run["ok"]
    assert result["scaling"]["long"]["letters"] == 4 * result["scaling"]["short"]["letters"]


def test_markdown_and_main_bench(result: dict[str, Any], tmp_path: Path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(bench, "run_bench", lambda budget="full": result)
    out = tmp_path / "sub" / "bench.json"
    assert bench.main_bench(out) == 0
    loaded = json.loads(out.read_text())
    assert loaded["step_us"] == result["step_us"]
    printed = capsys.readouterr().out
    assert printed == bench.markdown_table(loaded)  # the table from the JSON file is the one printed
    for label in ("fibo_qp QP step (daqp)", "stock mink.solve_ik (daqp)", "analytic IPK + IVK", "| goal |"):
        assert label in printed
    with pytest.raises(bench.FiboQPError, match="is a folder"):
        bench.main_bench(tmp_path)


def test_timing_against_toppra(result: dict[str, Any]) -> None:
    """With toppra the pen-down time is compared with the time-optimal bound; without it the section says so."""
    timing = result["timing_vs_toppra"]
    if "skipped" in timing:
        assert "toppra is not installed" in timing["skipped"]
        return
    total = timing["total"]
    assert _positive(total["ours_s"]) and _positive(total["bound_s"])
    assert total["ratio"] == pytest.approx(total["ours_s"] / total["bound_s"])
    assert total["ratio"] >= 1.0 - 1e-6  # nothing beats the time-optimal bound with the same limits
