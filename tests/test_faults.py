"""Injected faults (config section ``faults``): the arm stops safely, the report stays honest; and determinism."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from fibo_qp.analysis.metrics import path_errors
from fibo_qp.cli import main
from fibo_qp.kinematics import ForwardKinematics
from fibo_qp.record.trace import read_trace
from fibo_qp.robot import Robot
from fibo_qp.strokes import Strokes


def draw(tmp_path: Path, name: str, faults: str, *argv: str, text: str = "I") -> tuple[int, dict, Path]:
    cfg = tmp_path / f"{name}.yaml"
    cfg.write_text(f"faults:\n{faults}" if faults else "")
    out = tmp_path / name
    code = main(["draw", text, "--config", str(cfg), "--out", str(out), *argv])
    return code, json.loads((out / "report.json").read_text()), out


def draw_runs(out: Path) -> list[tuple[str, int]]:
    """The (letter, stroke) of each DRAW run in the trace, in order."""
    tr = read_trace(out / "trace.csv")
    runs, prev = [], False
    for i, down in enumerate(tr.state == "DRAW"):
        if down and not prev:
            runs.append((str(tr.letter[i]), int(tr.stroke[i])))
        prev = down
    return runs


@pytest.fixture(scope="module")
def nominal(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    code, report, out = draw(tmp_path_factory.mktemp("nominal"), "nominal", "", "--ik", "analytic", text="FI")
    assert code == 0
    return report, out


def test_push_mid_stroke_deviation_recovery_and_no_skipped_strokes(tmp_path: Path, nominal: tuple[dict, Path]) -> None:
    _, out0 = nominal
    tr = read_trace(out0 / "trace.csv")
    drawing_f0 = tr.t[(tr.state == "DRAW") & (tr.letter == "F") & (tr.stroke == 0)]
    t_push = float(drawing_f0[len(drawing_f0) // 2])  # mid-stroke
    faults = f"  push_force: [0.0, 0.0, 10.0]\n  push_start: {t_push}\n  push_duration: 0.1\n"
    code, report, out = draw(tmp_path, "push", faults, "--ik", "analytic", text="FI")
    push = report["push"]
    assert push["max_deviation_mm"] > 0.5  # a 10 N push for 0.1 s lifts the pen visibly
    assert 0.0 < push["recovery_time_s"] < 1.0  # and the PI tracker brings it back within a second
    assert report["max_off_plane_mm"] > 0.2 and code == 1  # the report says the drawing suffered
    assert report["final_state"] == "DONE"
    assert draw_runs(out) == draw_runs(out0)  # every stroke once, in order: none skipped, none redrawn


def test_joint_noise_path_error_from_the_true_pen(tmp_path: Path, lab_arm: Robot) -> None:
    sigma = 2e-4  # [rad]
    faults = f"  joint_noise: {sigma}\n  noise_seed: 3\n"
    _, report, out = draw(tmp_path, "noise", faults, "--ik", "analytic", text="FI")
    assert report["final_state"] == "DONE"
    tr = read_trace(out / "trace.csv")
    strokes = Strokes.read(out / "strokes.json")
    fk = ForwardKinematics(lab_arm)
    # The trace's q is what the noisy sensors said; its p is the true pen: they disagree by the noise.
    p_sensed = np.array([fk.position(q) for q in tr.q])
    gap = np.linalg.norm(p_sensed - tr.p, axis=1)
    assert 1e-5 < np.median(gap) < 1e-4  # [m]: about σ times the arm's lever (0.1–0.2 m)
    # The report's path error is the true pen's, not what the sensors would make of it (which is larger).
    true_err = path_errors(tr, strokes)
    sensed = dataclasses.replace(tr, p=p_sensed)
    sensed_err = path_errors(sensed, strokes)
    assert report["max_path_error_mm"] == pytest.approx(true_err.max() * 1e3)
    assert sensed_err.max() > 1.5 * true_err.max()


def test_weak_actuator_is_reported(tmp_path: Path) -> None:
    code, report, _ = draw(tmp_path, "weak", "  actuator_limit: 0.5\n", "--ik", "analytic")
    peaks = [j["peak"] for j in report["joints"].values()]
    # The joints go no faster than the weak actuators allow, give or take what gravity adds through the actuator's
    # finite gain (at most ~0.05 rad/s on the lab arm, see test_models).
    assert max(peaks) <= 0.5 * 1.0 + 0.05
    assert report["final_state"] == "DONE"
    assert report["max_path_error_mm"] > 0.3 or report["max_off_plane_mm"] > 0.2  # so the pen lags the path
    assert code == 1 and not report["ok"]


def test_lagging_actuator_path_error_grows(tmp_path: Path, nominal: tuple[dict, Path]) -> None:
    _, report, _ = draw(tmp_path, "lag", "  actuator_lag: 0.02\n", "--ik", "analytic", text="FI")
    report0, _ = nominal
    assert report["final_state"] == "DONE"
    assert report["max_path_error_mm"] > 2 * report0["max_path_error_mm"]


def assert_safe_stop(out: Path) -> np.ndarray:
    tr = read_trace(out / "trace.csv")
    fault = np.flatnonzero(tr.state == "FAULT")
    assert len(fault) >= 1
    first = fault[0]
    assert np.all(tr.dq_cmd[first + 1 :] == 0.0) and len(tr.t) > first + 1  # zero sent, and it stays so
    assert np.any(tr.dq_cmd[first - 1] != 0.0)  # it was moving before
    return tr.t[first]


def test_ik_failure_safe_stop(tmp_path: Path) -> None:
    code, report, out = draw(tmp_path, "ikfail", "  ik_failure_at: 1.0\n", "--ik", "qp")
    assert code == 1
    assert report["final_state"] == "FAULT"
    assert "inverse kinematics failed at t = 1.000 s" in report["fault_reason"]
    assert assert_safe_stop(out) == pytest.approx(1.0)


def test_ik_failure_needs_qp(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text("faults:\n  ik_failure_at: 1.0\n")
    assert main(["draw", "I", "--ik", "analytic", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 2
    assert "use --ik qp" in capsys.readouterr().err


def test_via_point_never_reached_times_out(tmp_path: Path) -> None:
    code, report, out = draw(tmp_path, "stall", "  stall_joint: joint_2\n  stall_at: 0.3\n", "--ik", "analytic")
    assert code == 1
    assert report["final_state"] == "FAULT"
    assert "not reached after" in report["fault_reason"]
    t_fault = assert_safe_stop(out)
    assert t_fault > 1.0  # the timeout (1 s) had to pass first


def test_trace_is_byte_identical_across_runs(tmp_path: Path) -> None:
    faults = "  joint_noise: 1.0e-5\n  noise_seed: 7\n"
    _, _, a = draw(tmp_path, "a", faults, "--ik", "qp")
    _, _, b = draw(tmp_path, "b", faults, "--ik", "qp")
    assert (a / "trace.csv").read_bytes() == (b / "trace.csv").read_bytes()
