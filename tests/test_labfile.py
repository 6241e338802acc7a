"""``fibo-qp run`` of the lab's via-point files: both forms, on the lab arm (a table at the shoulder height) and the
ur5e (a wall, placed with ``run.offset``); repeated points, the stretched start, bad planes and points out of reach."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fibo_qp.canvas import Canvas
from fibo_qp.cli import main
from fibo_qp.planning.labfile import read_lab_file
from fibo_qp.planning.labplan import _labels
from fibo_qp.record.trace import read_trace
from fibo_qp.strokes import Strokes

SHOULDER_CANVAS = """\
canvas:
  origin: [0.19, -0.065, 0.135]
  u: [0.0, 1.0, 0.0]
  normal: [0.0, 0.0, 1.0]
"""
# Two strokes on the plane z = 0.135, from the zero pose (the stretched arm), with repeated points.
LAB_VIA = """\
via_point:
- [0.31, 0.0, 0.135]          # 1: the zero pose, fully stretched
- [0.31, 0.0, 0.135]          # 2: repeated
- [0.20, 0.02, 0.16]          # 3
- [0.20, 0.02, 0.1349999]     # 4: onto the paper
- [0.23, 0.02, 0.1349999]     # 5: drawn
- [0.23, 0.02, 0.1349999]     # 6: repeated
- [0.23, -0.01, 0.1354]       # 7: drawn (0.4 mm above the plane: on the paper)
- [0.23, -0.01, 0.16]         # 8: up
- [0.195, -0.01, 0.16]        # 9
- [0.20, -0.01, 0.135]        # 10: a diagonal descent, within lift of the stroke's start
- [0.22, -0.03, 0.135]        # 11: drawn
- [0.24, 0.0, 0.18]           # 12: up and away, diagonally
"""
UR5E_WALL = """\
- {Pentype: PenUp, Position: [0.15, 0.0, 0.40]}
- {Pentype: PenUp, Position: [0.18, -0.10, 0.35]}
- {Pentype: PenDown, Position: [0.20, -0.10, 0.35]}
- {Pentype: PenDown, Position: [0.20, -0.10, 0.35]}
- {Pentype: PenDown, Position: [0.20, -0.10, 0.38]}
- {Pentype: PenUp, Position: [0.20, -0.07, 0.38]}
- {Pentype: PenUp, Position: [0.17, -0.07, 0.38]}
"""


def _write(tmp: Path, name: str, text: str) -> Path:
    path = tmp / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def lab_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The lab arm runs LAB_VIA on its shoulder-height table, with a bag (tests/test_bag.py reads it too)."""
    tmp = tmp_path_factory.mktemp("lab")
    plan, cfg = _write(tmp, "lab.yaml", LAB_VIA), _write(tmp, "cfg.yaml", SHOULDER_CANVAS)
    code = main(["run", str(plan), "--config", str(cfg), "--out", str(tmp / "out"), "--bag", str(tmp / "bag")])
    assert code == 0
    return tmp


def test_via_point_file_on_the_lab_arm(lab_run: Path) -> None:
    report = json.loads((lab_run / "out" / "report.json").read_text())
    assert report["ok"] and report["final_state"] == "DONE"
    assert report["max_path_error_mm"] <= 0.3 and report["max_off_plane_mm"] <= 0.2
    assert report["skipped_moves"] == 2 and report["skipped_move_indices"] == [1, 5]
    assert report["stretched_start"] is True
    # The approach (move 0) and move 2, which leaves the stretched pose, are followed in joint space.
    assert [m["move"] for m in report["joint_space_moves"]] == [0, 2]
    assert report["lab_file"]["format"] == "via_point" and report["lab_file"]["points"] == 12
    assert report["lab_file"]["projected_mm"] == pytest.approx(0.4, abs=1e-6)
    # Between the strokes the pen stays 25 mm up, but for the descent within lift (10 mm) of the second stroke.
    assert report["min_travel_clearance_mm"] == pytest.approx(25.0, abs=0.3)
    # Move 2 starts on the paper (the zero pose lies on the plane) away from any stroke end: listed.
    assert [m["move"] for m in report["low_pen_up_moves"]] == [2]

    trace = read_trace(lab_run / "out" / "trace.csv")
    strokes = Strokes.read(lab_run / "out" / "strokes.json")
    assert [(s.letter, s.stroke) for s in strokes.strokes] == [("", 0), ("", 1)]
    np.testing.assert_allclose(strokes.strokes[0].points[0], [0.20, 0.02, 0.135], atol=1e-9)
    np.testing.assert_allclose(strokes.strokes[0].points[-1], [0.23, -0.01, 0.135], atol=1e-9)  # projected
    assert set(trace.letter) == {""}
    assert set(trace.stroke[trace.state == "DRAW"]) == {0, 1}
    # The run starts at home, reaches the zero pose (the stretched arm, q = 0) and ends at the file's last point.
    assert float(np.linalg.norm(trace.q, axis=1).min()) <= 1e-3  # the proximity detector's ε_q is 0.5 mrad
    np.testing.assert_allclose(trace.p[-1], [0.24, 0.0, 0.18], atol=2e-4)
    states = [s for i, s in enumerate(trace.state) if i == 0 or s != trace.state[i - 1]]
    assert states == ["TRAVEL", "LOWER", "DRAW", "RAISE", "TRAVEL", "LOWER", "DRAW", "RAISE", "DONE"]


def test_pentype_file_on_the_ur5e_wall(tmp_path: Path) -> None:
    """A file written for an arm with its wall 0.2 m out; the ur5e runs it 0.3 m farther out (run.offset)."""
    plan = _write(tmp_path, "wall.yaml", UR5E_WALL)
    cfg = _write(tmp_path, "cfg.yaml", "robot: ur5e\nrun:\n  offset: [0.3, 0.1, -0.1]\n")
    assert main(["run", str(plan), "--config", str(cfg), "--out", str(tmp_path / "out")]) == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["ok"] and report["skipped_moves"] == 1 and report["skipped_move_indices"] == [3]
    plane = report["lab_file"]["plane"]
    np.testing.assert_allclose(plane["normal"], [-1.0, 0.0, 0.0], atol=1e-9)  # toward the PenUp points
    assert plane["origin"][0] == pytest.approx(0.5, abs=1e-9)
    assert report["max_path_error_mm"] <= 0.3 and report["max_pen_axis_error_deg"] <= 2.0
    strokes = Strokes.read(tmp_path / "out" / "strokes.json")
    assert len(strokes.strokes) == 1
    np.testing.assert_allclose(strokes.strokes[0].points[[0, -1]], [[0.5, 0.0, 0.25], [0.5, 0.03, 0.28]], atol=1e-9)


@pytest.fixture
def table() -> Canvas:
    return Canvas(np.zeros(3), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), 0.04, 0.25, 0.01)


def test_pentype_plane_and_pen_states(tmp_path: Path, table: Canvas) -> None:
    doc = [
        {"Pentype": "PenUp", "Position": [0.1, 0.0, 0.45]},
        {"Pentype": "PenDown", "Position": [0.2, 0.0, 0.35]},
        {"Pentype": "PenDown", "Position": [0.2, 0.05, 0.35]},
        {"Pentype": "PenUp", "Position": [0.2005, 0.05, 0.40]},  # ends a drawn move: on the paper, 0.5 mm off
        {"Pentype": "PenUp", "Position": [0.25, 0.05, 0.40]},  # behind the wall: the minority side
        {"Pentype": "PenUp", "Position": [0.15, 0.05, 0.40]},
    ]
    lab = read_lab_file(tmp_path / "f.yaml", doc, table, [0.0, 0.0, 0.0])
    assert lab.pen_down.tolist() == [False, True, True, False, False]
    assert lab.canvas.normal[0] < -0.999  # two of three off-plane points lie at x < 0.2
    assert abs(float(lab.canvas.distance(lab.points[3]))) < 1e-12  # projected onto the plane
    assert 0.0 < lab.projected_mm < 0.5


def test_labels_of_moves(tmp_path: Path, table: Canvas) -> None:
    pts = [[0.3, 0, 0.1], [0.2, 0, 0.02], [0.2, 0, 0], [0.22, 0, 0], [0.22, 0.02, 0], [0.22, 0.02, 0.02]]
    pts += [[0.2, 0.05, 0.02], [0.2, 0.05, 0], [0.21, 0.05, 0], [0.21, 0.05, 0.03], [0.3, 0, 0.1]]
    lab = read_lab_file(tmp_path / "f.yaml", {"via_point": pts}, table, [0.0, 0.0, 0.0])
    kinds = _labels(lab, list(range(len(pts) - 1)))
    assert kinds == [
        ("travel", 0),
        ("lower", 0),
        ("draw", 0),
        ("draw", 0),
        ("raise", 1),
        ("travel", 1),
        ("lower", 1),
        ("draw", 1),
        ("raise", -1),
        ("home", -1),
    ]


def _run_error(tmp: Path, text: str, capsys: pytest.CaptureFixture[str], config: str = SHOULDER_CANVAS) -> str:
    plan, cfg = _write(tmp, "bad.yaml", text), _write(tmp, "cfg.yaml", config)
    assert main(["run", str(plan), "--config", str(cfg), "--out", str(tmp / "out")]) == 2
    assert not (tmp / "out").exists()
    err = capsys.readouterr().err.strip()
    assert err.startswith("fibo-qp: error: ") and "\n" not in err
    return err


def test_non_planar_pendown_points(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    square = [[0.20, -0.10, 0.35], [0.20, -0.10, 0.38], [0.20, -0.07, 0.38], [0.20, -0.07, 0.35]]
    square += [[0.20, -0.085, 0.35], [0.204, -0.085, 0.365], [0.20, -0.10, 0.35]]  # point 7: 4 mm off the wall
    lines = ["- {Pentype: PenUp, Position: [0.15, 0.0, 0.40]}"]
    lines += [f"- {{Pentype: PenDown, Position: {p}}}" for p in square[:-1]]
    lines += [f"- {{Pentype: PenUp, Position: {square[-1]}}}", "- {Pentype: PenUp, Position: [0.17, -0.1, 0.35]}"]
    err = _run_error(tmp_path, "\n".join(lines) + "\n", capsys, "robot: ur5e\nrun:\n  offset: [0.3, 0.1, -0.1]\n")
    assert str(tmp_path / "bad.yaml") in err and "do not lie on one plane" in err
    assert "point 7 " in err and "mm from the best-fit plane (at most 1 mm)" in err


def test_point_out_of_reach(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _run_error(tmp_path, LAB_VIA.replace("[0.195, -0.01, 0.16]", "[0.36, -0.01, 0.16]"), capsys)
    off = np.hypot(np.hypot(0.36, 0.01) - 0.04, 0.16 - 0.135) - 0.27  # from the shoulder, beyond l1 + l2 [m]
    assert "point 9 is out of reach" in err and f"off by {off * 1e3:.1f} mm" in err and "reach is 0.2700 m" in err


def test_point_out_of_reach_ur5e(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = "robot: ur5e\nrun:\n  offset: [0.3, 0.1, -0.1]\n"
    err = _run_error(tmp_path, UR5E_WALL.replace("[0.17, -0.07, 0.38]", "[1.2, -0.07, 0.38]"), capsys, cfg)
    assert "point 7 [1.5, 0.03, 0.28] m" in err and "out of reach: off by" in err
    assert "the arm reaches 0.846 m from its shoulder" in err and "run.offset" in err


def test_drawn_move_onto_the_stretched_pose(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _run_error(tmp_path, LAB_VIA.replace("[0.22, -0.03, 0.135]", "[0.31, 0.0, 0.135]"), capsys)
    assert "move 10 (point 10 to 11, drawn) cannot be drawn as a line" in err and "singular" in err


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("via_point: [[0.2, 0.0, 0.2], [0.2, 0.1]]\n", "point 2 = [0.2, 0.1]: must be a point [x, y, z]"),
        ("via_point: [[0.2, 0.0, 0.2], [0.2, 0.1, .nan]]\n", "point 2 = [0.2, 0.1, nan]: must be finite"),
        ("via_point: [[0.2, 0.0, 0.2]]\nspeed: 3\n", "unknown key 'speed'"),
        ("via_point: [[0.2, 0.0, 0.2]]\n", "has 1 point(s)"),
        ("- {Pentype: PenUp, Position: [0.2, 0, 0.2]}\n- {Pentype: Up, Position: [0.2, 0, 0.3]}\n", "point 2: Pentype"),
        ("- {Pentype: PenUp, Position: [0.2, 0, 0.2]}\n- [0.2, 0, 0.3]\n", "point 2 = [0.2, 0, 0.3]: write it"),
    ],
)
def test_malformed_lab_files(tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, fragment: str) -> None:
    assert fragment in _run_error(tmp_path, text, capsys)


def test_bad_offset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _run_error(tmp_path, LAB_VIA, capsys, SHOULDER_CANVAS + "run:\n  offset: [0.1, 0.0]\n")
    assert str(tmp_path / "cfg.yaml") in err and "run.offset = [0.1, 0.0]: must be a list of 3 numbers" in err
