"""What a new user broke, fixed for good: signals, --out rules, robots across files, QP limits in the timing,
the order of a hand-written via file. Each bad input is exit 2 with one line ``fibo-qp: error: ...``."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from fibo_qp.cli import main
from fibo_qp.record.outputs import write_outputs

MARKER = ".fibo-qp-partial"  # docs/outputs.md: the marker file of a temporary output folder

REPO = Path(__file__).resolve().parents[1]

# A child that runs `fibo-qp draw I` but blocks while writing trace.csv (inside the temporary folder), so
# that a signal is sure to arrive while the outputs are half written (the pictures are drawn in a worker process
# meanwhile: the trace is what the run's own process writes).
_SLOW_WRITER = textwrap.dedent(
    """
    import sys, time
    import fibo_qp.api as api
    def slow(trace, path):
        (path.parent / "writing").write_text("")
        time.sleep(120)
    api.write_trace_csv = slow
    from fibo_qp.cli import main
    sys.exit(main(["draw", "I", "--ik", "analytic", "--out", sys.argv[1]]))
    """
)


def _start_slow_writer(tmp_path: Path) -> tuple[subprocess.Popen[str], Path]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen(
        [sys.executable, "-c", _SLOW_WRITER, str(tmp_path / "b")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        partial = [d for d in tmp_path.glob(".b.*") if (d / "writing").exists()]
        if partial:
            return proc, partial[0]
        if proc.poll() is not None:
            break
        time.sleep(0.02)
    proc.kill()
    raise AssertionError(f"the child never started writing: {proc.communicate()}")


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("fibo-qp: error: ") and "Traceback" not in err
    return lines[0]


def test_sigterm_while_writing_cleans_up_and_exits_143(tmp_path: Path) -> None:
    proc, partial = _start_slow_writer(tmp_path)
    assert (partial / MARKER).is_file()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "Traceback" not in err and "terminated" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no temporary folder, no half-written --out


def test_a_killed_runs_leftover_is_removed_by_the_next_run(tmp_path: Path) -> None:
    proc, partial = _start_slow_writer(tmp_path)
    proc.kill()  # kill -9: nothing can clean up
    proc.communicate(timeout=60)
    assert partial.is_dir()
    users = tmp_path / ".b.mine"  # the user's own folder with a matching name, no marker: never touched
    users.mkdir()
    (users / "notes.txt").write_text("keep")
    write_outputs(tmp_path / "b", lambda folder: (folder / "report.json").write_text("{}"))
    assert not partial.exists()
    assert (users / "notes.txt").read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".b.mine", "b"]


def test_unwritable_out_fails_before_simulating(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import fibo_qp.api

    def no_simulation(*args: object, **kwargs: object) -> None:
        raise AssertionError("simulated although --out cannot be written")

    monkeypatch.setattr(fibo_qp.api, "run_job", no_simulation)
    assert main(["draw", "I", "--out", "/proc/fibo"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "--out /proc/fibo" in line and "cannot write" in line
    assert not Path("/proc/fibo").exists()


def test_empty_out_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    for argv in (["draw", "I", "--out", ""], ["plan", "I", "--out", ""], ["run", "x.yaml", "--out", " "]):
        assert main(argv) == 2
        line = _one_error_line(capsys.readouterr().err)
        assert "--out" in line and "empty" in line
    assert list(tmp_path.iterdir()) == []


def test_only_files_an_earlier_run_wrote_are_removed(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "video.mp4").write_text("the user's own video")
    (tmp_path / "plots.png").write_text("the user's own plot")

    def run_writing(*names: str) -> None:
        write_outputs(Path("."), lambda folder: [(folder / n).write_text(n) for n in names] and None)

    run_writing("trace.csv", "report.json", "drawing.png")
    assert (tmp_path / "video.mp4").read_text() == "the user's own video"
    assert (tmp_path / "plots.png").read_text() == "the user's own plot"
    run_writing("trace.csv", "report.json")  # no picture this time: the earlier run's drawing.png is stale
    assert not (tmp_path / "drawing.png").exists()
    assert (tmp_path / "video.mp4").read_text() == "the user's own video"
    assert (tmp_path / "plots.png").read_text() == "the user's own plot"
    assert (tmp_path / "trace.csv").read_text() == "trace.csv"
    assert not any(p.name.startswith(f".{tmp_path.name}.") for p in tmp_path.parent.iterdir())


def test_bare_command_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "draw" in line and "--help" in line


def test_video_speed_needs_video(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["draw", "I", "--video-speed", "2", "--out", str(tmp_path / "o")]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "--video-speed" in line and "--video" in line
    assert list(tmp_path.iterdir()) == []


# --- robots across files ---------------------------------------------------------------------------------------
ONE_TRAVEL = """\
format: fibo_qp/via-points/1
text: hop
robot: {robot}
moves:
  - {{kind: travel, to: {to}}}
  - {{kind: home, to: {home}}}
"""


def _ur5e_home() -> list[float]:
    from fibo_qp.kinematics.forward import ForwardKinematics
    from fibo_qp.robot import Robot

    robot = Robot.load("ur5e")
    return [float(x) for x in ForwardKinematics(robot).position(robot.q_home)]


def test_run_uses_the_plans_robot(tmp_path: Path) -> None:
    from fibo_qp.planning.prepare import prepare_plan

    home = _ur5e_home()
    to = [home[0], home[1] + 0.02, home[2] - 0.02]
    plan = tmp_path / "hop.yaml"
    plan.write_text(ONE_TRAVEL.format(robot="ur5e", to=to, home=home))
    job = prepare_plan(plan)
    assert job.robot.name == "ur5e"
    assert job.config["robot"] == "ur5e" and job.config["ik"]["axis_cost"] > 0  # ur5e's own defaults


def test_run_with_a_conflicting_robot_names_both(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    home = _ur5e_home()
    plan = tmp_path / "hop.yaml"
    plan.write_text(ONE_TRAVEL.format(robot="ur5e", to=home, home=home))
    assert main(["run", str(plan), "--robot", "lab_arm", "--out", str(tmp_path / "o")]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "hop.yaml" in line and "'ur5e'" in line and "--robot lab_arm" in line
    assert not (tmp_path / "o").exists()


def test_config_for_another_robot_names_both(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config"]) == 0
    (tmp_path / "c.yaml").write_text(capsys.readouterr().out)  # says robot: lab_arm
    argv = ["draw", "I", "--config", str(tmp_path / "c.yaml"), "--robot", "ur5e", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "c.yaml" in line and "'lab_arm'" in line and "--robot ur5e" in line and "fibo-qp config --robot" in line
    assert not (tmp_path / "o").exists()


def test_config_robot_prints_that_robots_merged_defaults(capsys: pytest.CaptureFixture[str]) -> None:
    import yaml

    assert main(["config", "--robot", "ur5e"]) == 0
    doc = yaml.safe_load(capsys.readouterr().out)
    ur5e = yaml.safe_load((REPO / "models" / "ur5e" / "config.yaml").read_text())
    assert doc["robot"] == "ur5e"
    assert doc["canvas"]["origin"] == ur5e["canvas"]["origin"]
    assert doc["ik"]["axis_cost"] == ur5e["ik"]["axis_cost"] > 0
    assert doc["tracker"] == ur5e["tracker"]


# --- the timing keeps every limit the QP enforces ----------------------------------------------------------------
def test_timing_keeps_the_qps_velocity_scale() -> None:
    from fibo_qp.analysis.report import build_report
    from fibo_qp.kinematics.analytic import AnalyticKinematics
    from fibo_qp.paths.segments import Line
    from fibo_qp.planning.prepare import prepare_segments
    from fibo_qp.sim.runner import simulate

    line = Line(np.array([0.17, -0.04, 0.0]), np.array([0.17, 0.0, 0.0]))
    overrides = {"ik": {"backend": "qp", "velocity_limit_scale": 0.5}}
    job = prepare_segments([[line]], overrides=overrides)
    kin = AnalyticKinematics(job.robot, branch=job.config["ik"]["branch"])
    scaled = 0.5 * job.robot.velocity_limit  # the QP's bound [rad/s]
    for move in job.moves:  # the planned joint speeds, through the closed-form IK, stay within it
        dt = 1e-3
        taus = np.arange(0.0, move.duration, dt)
        q = np.array([kin.ipk(move.reference(t).p) for t in taus])
        speed = np.abs(np.diff(q, axis=0)) / dt
        assert np.all(speed.max(axis=0) <= scaled * 1.01), (move.kind, speed.max(axis=0), scaled)
    report = build_report(job, simulate(job)).to_dict()
    assert report["max_path_error_mm"] <= 0.3, report["max_path_error_mm"]
    assert report["ik_limited_steps"]["velocity"] == 0
    for name, j in report["joints"].items():
        assert j["peak"] <= 0.5 * 1.02 * j["limit"], name


# --- the order of a hand-written via file -----------------------------------------------------------------------
HOME = "[0.1502505723, 0.0, 0.0804021099]"
GOOD = [
    "{kind: travel, to: [0.16, -0.02, 0.01]}",
    "{kind: lower, to: [0.16, -0.02, 0.0]}",
    "{kind: draw, to: [0.16, 0.02, 0.0]}",
    "{kind: raise, to: [0.16, 0.02, 0.01]}",
    f"{{kind: home, to: {HOME}}}",
]


def _via_file(tmp_path: Path, moves: list[str]) -> Path:
    path = tmp_path / "hand.yaml"
    path.write_text("format: fibo_qp/via-points/1\nmoves:\n" + "".join(f"  - {m}\n" for m in moves))
    return path


@pytest.mark.parametrize(
    ("moves", "fragments"),
    [
        ([GOOD[0], "{kind: draw, to: [0.16, 0.02, 0.01]}", GOOD[4]], ["moves[1] (draw)", "a lower", "off the paper"]),
        ([GOOD[0], GOOD[2], *GOOD[3:]], ["moves[1] (draw)", "a lower (onto its start) must come before it"]),
        ([*GOOD[:3], GOOD[4]], ["moves[3] (home)", "on the paper", "a raise must come before it"]),
        (
            [GOOD[0], GOOD[1], "{kind: raise, to: [0.16, -0.02, 0.01]}", "{kind: raise, to: [0.16, -0.02, 0.02]}"],
            ["moves[3] (raise)", "a draw or a lower"],
        ),
        (
            [GOOD[0], GOOD[1], "{kind: lower, to: [0.17, -0.02, 0.0]}", *GOOD[2:]],
            ["moves[2] (lower)", "a travel or a raise"],
        ),
        (GOOD[:3], ["last move", "moves[2] (draw)", "end with a raise"]),
        (
            [GOOD[0], "{kind: lower, to: [0.16, -0.02, 0.005]}", "{kind: draw, to: [0.16, 0.02, 0.005]}", *GOOD[3:]],
            ["moves[1] (lower)", "5.00 mm off the canvas plane"],
        ),
    ],
    ids=[
        "travel_then_draw_in_the_air",
        "travel_then_draw",
        "home_from_paper",
        "raise_twice",
        "lower_twice",
        "ends_on_paper",
        "lower_above_paper",
    ],
)
def test_via_file_order_is_checked(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], moves: list[str], fragments: list[str]
) -> None:
    plan = _via_file(tmp_path, moves)
    assert main(["run", str(plan), "--out", str(tmp_path / "o")]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "hand.yaml" in line
    for fragment in fragments:
        assert fragment in line, (fragment, line)
    assert not (tmp_path / "o").exists()


def test_a_well_ordered_via_file_passes_the_check(tmp_path: Path) -> None:
    from fibo_qp.planning.prepare import prepare_plan

    job = prepare_plan(_via_file(tmp_path, GOOD))
    assert [m.kind for m in job.moves] == ["travel", "lower", "draw", "raise", "home"]


# --- out of reach: the farthest point, and for run the move ------------------------------------------------------
def test_out_of_reach_reports_the_farthest_point(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import re

    from fibo_qp.canvas import Canvas
    from fibo_qp.config import load_config
    from fibo_qp.kinematics.analytic import AnalyticKinematics
    from fibo_qp.robot import Robot
    from fibo_qp.text.layout import LETTERS_DIR, layout, load_glyphs

    (tmp_path / "far.yaml").write_text("canvas:\n  origin: [0.30, -0.065, 0.0]\n  fit: none\n")  # no fitting
    argv = ["draw", "FI", "--config", str(tmp_path / "far.yaml"), "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    line = _one_error_line(capsys.readouterr().err)
    match = re.search(r"off by ([0-9.]+) mm", line)
    assert match is not None and "farthest point" in line and "canvas.origin" in line, line
    # Independently: the shoulder-to-pen distance of every stroke point beyond the arm's reach [mm].
    kin = AnalyticKinematics(Robot.load("lab_arm"))
    canvas = Canvas.from_config(load_config(tmp_path / "far.yaml")["canvas"], "far.yaml")
    strokes = layout("FI", load_glyphs([LETTERS_DIR]), canvas)
    points = np.concatenate([s.sample(0.0005) for s in strokes])
    lifted = points + canvas.lift * canvas.normal  # the travel moves pass above the strokes' ends

    def beyond(p: np.ndarray) -> float:
        return float(np.hypot(np.hypot(p[:, 0], p[:, 1]) - kin.a0, p[:, 2] - kin.h).max() - kin.reach_max) * 1e3

    lo, hi = beyond(points), max(beyond(points), beyond(lifted))
    assert lo > 25  # the text is far out, while the first point found out of reach is only just out
    assert lo - 0.15 <= float(match.group(1)) <= hi + 0.15, (line, lo, hi)
    assert not (tmp_path / "o").exists()


def test_out_of_reach_in_a_via_file_names_the_move(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    moves = [GOOD[0], GOOD[1], "{kind: draw, to: [0.40, -0.02, 0.0]}", "{kind: raise, to: [0.40, -0.02, 0.01]}"]
    plan = _via_file(tmp_path, [*moves, GOOD[4]])
    assert main(["run", str(plan), "--out", str(tmp_path / "o")]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "moves[2] (draw)" in line and "off by" in line and "edit that move" in line, line
    assert "canvas.origin" not in line


# --- smaller: states, solver, lengthened moves, violations that say where, plan durations ------------------------
def test_report_says_solver_which_moves_were_lengthened_and_where_a_violation_is(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from fibo_qp.record.trace import read_trace

    short_draw = "{kind: draw, letter: X, stroke: 0, to: [0.16, 0.02, 0.0], duration: 0.01}"
    plan = _via_file(tmp_path, [GOOD[0], GOOD[1], short_draw, *GOOD[3:]])
    (tmp_path / "strict.yaml").write_text("report:\n  max_path_error_mm: 0.000001\n")
    out = tmp_path / "o"
    argv = ["run", str(plan), "--ik", "qp", "--config", str(tmp_path / "strict.yaml"), "--out", str(out)]
    assert main(argv) == 1
    printed = " ".join(capsys.readouterr().out.split())  # rich wraps long lines
    assert "with qp IK (daqp)" in printed
    assert (
        "1 move(s) lengthened to respect the joint limits: move 2 (letter 'X' stroke 0 draw) 0.010 s asked" in printed
    )
    report = json.loads((out / "report.json").read_text())
    assert report["solver"] == "daqp"
    # The strict budget also makes the ink radius of the clearance rule 1 nm: the lowering's last ticks count as
    # stray ink too. The path-error violation is the one this test reads.
    (violation,) = [v for v in report["violations"] if v.startswith("path error")]
    assert "at t = " in violation and "letter 'X' stroke 0, DRAW" in violation
    assert "tracker.kp" in violation and "report.max_path_error_mm" in violation
    assert f"violation: {violation}" in printed
    trace = read_trace(out / "trace.csv")
    assert {"TRAVEL", "LOWER", "DRAW", "RAISE", "HOME"} <= set(trace.state.tolist())
    np.testing.assert_array_equal(trace.pen_down == 1, trace.state == "DRAW")  # the state names the move


def test_plan_durations_are_written_to_the_nanosecond(tmp_path: Path) -> None:
    import re

    plan = tmp_path / "i.yaml"
    assert main(["plan", "I", "--out", str(plan)]) == 0
    durations = re.findall(r"duration: ([0-9.eE+-]+)", plan.read_text())
    assert durations and all(len(d.split(".")[1]) <= 9 for d in durations), durations
