"""End to end: ``fibo-qp draw`` with both IK backends, outputs consistent with each other and with docs/outputs.md."""

from __future__ import annotations

import csv
import itertools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fibo_qp.cli import main
from fibo_qp.record.trace import read_trace
from fibo_qp.strokes import Strokes

INK = 1e-3  # [m] the pen leaves ink within 1 mm of the plane (docs/canvas.md)


def dense(points: np.ndarray, step: float = 1e-5) -> np.ndarray:
    """Points interpolated along a polyline no more than ``step`` apart."""
    out = [points[:1]]
    for a, b in itertools.pairwise(points):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
    return np.concatenate(out)


def nearest(points: np.ndarray, cloud: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest point of ``cloud`` (brute force, in chunks)."""
    best = np.empty(len(points))
    for i in range(0, len(points), 256):
        d = np.linalg.norm(points[i : i + 256, None, :] - cloud[None, :, :], axis=2)
        best[i : i + 256] = d.min(axis=1)
    return best


@pytest.fixture(scope="module", params=["qp", "analytic"])
def drawn(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple[str, Path, int]:
    out = tmp_path_factory.mktemp(f"fi_{request.param}")
    code = main(["draw", "FI", "--ik", request.param, "--out", str(out)])
    return request.param, out, code


def test_exit_ok_and_files_written(drawn: tuple[str, Path, int]) -> None:
    _, out, code = drawn
    assert code == 0
    for name in ("trace.csv", "strokes.json", "report.json", "drawing.png", "plots.png"):
        assert (out / name).is_file(), name
    assert not any(p.name.startswith(".") for p in out.parent.iterdir() if p.name.startswith(f".{out.name}"))


def test_trace_header_is_the_documented_one(drawn: tuple[str, Path, int]) -> None:
    _, out, _ = drawn
    with (out / "trace.csv").open() as f:
        header = next(csv.reader(f))
    joints = ["joint_1", "joint_2", "joint_3"]
    expected = ["t", "state", "letter", "stroke", "pen_down"]
    for group in ("q", "dq", "dq_cmd", "q_ref", "dq_ref"):
        expected += [f"{group}_{j}" for j in joints]
    expected += ["px", "py", "pz", "px_ref", "py_ref", "pz_ref"]
    assert header == expected


def test_figures_within_budget_and_recomputed_from_trace(drawn: tuple[str, Path, int]) -> None:
    ik, out, _ = drawn
    report = json.loads((out / "report.json").read_text())
    trace = read_trace(out / "trace.csv")
    strokes = Strokes.read(out / "strokes.json")
    canvas = strokes.canvas
    assert report["ik"] == ik and report["text"] == "FI" and report["ok"] is True
    # Recompute the pen-down figures independently: in-plane distance to a densified copy of the intended stroke.
    down = trace.state == "DRAW"
    np.testing.assert_array_equal(down, trace.pen_down)
    errs = []
    for s in strokes.strokes:
        sel = down & (trace.letter == s.letter) & (trace.stroke == s.stroke)
        assert sel.sum() > 10, f"stroke {s.letter}:{s.stroke} was not drawn"
        cloud = dense(canvas.to_plane(s.points))
        errs.append(nearest(canvas.to_plane(trace.p[sel]), cloud))
    err_mm = np.concatenate(errs) * 1e3
    off_mm = np.abs(canvas.distance(trace.p[down])) * 1e3
    assert err_mm.max() == pytest.approx(report["max_path_error_mm"], abs=0.005)
    assert np.sqrt(np.mean(err_mm**2)) == pytest.approx(report["rms_path_error_mm"], abs=0.005)
    assert off_mm.max() == pytest.approx(report["max_off_plane_mm"], abs=1e-9)
    assert report["max_path_error_mm"] <= 0.3
    assert report["max_off_plane_mm"] <= 0.2
    assert report["duration_s"] == pytest.approx(trace.t[-1] - trace.t[0])
    for j, name in enumerate(trace.joint_names):
        peak = np.abs(trace.dq[:, j]).max()
        assert report["joints"][name]["peak"] == pytest.approx(peak)
        assert peak <= 1.02 * strokes.velocity_limits([name])[0]


def test_every_stroke_inked_and_no_ink_elsewhere(drawn: tuple[str, Path, int]) -> None:
    _, out, _ = drawn
    trace = read_trace(out / "trace.csv")
    strokes = Strokes.read(out / "strokes.json")
    canvas = strokes.canvas
    ink = np.abs(canvas.distance(trace.p)) <= INK
    ink_uv = canvas.to_plane(trace.p[ink])
    all_strokes = np.concatenate([dense(canvas.to_plane(s.points), 1e-4) for s in strokes.strokes])
    # No ink outside the strokes: every inked tick lies within 0.5 mm of an intended stroke.
    assert nearest(ink_uv, all_strokes).max() <= 5e-4
    # Every stroke drawn along its whole length: each intended point has ink within 0.5 mm.
    for s in strokes.strokes:
        gap = nearest(canvas.to_plane(s.points), ink_uv).max()
        assert gap <= 5e-4, f"stroke {s.letter}:{s.stroke} has a gap of {gap * 1e3:.2f} mm"


def test_pen_lifted_between_strokes(drawn: tuple[str, Path, int]) -> None:
    """From the first tick to the last the pen stands at least ``lift`` above the plane, except while it draws and
    within ``lift`` (in the plane) of a stroke's ends, where it leaves and meets the paper (tests/test_job_time.py
    checks the rule's exact form: the end just left and the start next)."""
    _, out, _ = drawn
    trace = read_trace(out / "trace.csv")
    strokes = Strokes.read(out / "strokes.json")
    canvas = strokes.canvas
    away = trace.state != "DRAW"
    assert away[0] and away[-1]
    ends = canvas.to_plane(np.array([p for s in strokes.strokes for p in (s.points[0], s.points[-1])]))
    flat = canvas.to_plane(trace.p)
    r = np.linalg.norm(flat[:, None, :] - ends[None, :, :], axis=2).min(axis=1)
    far = away & (r > canvas.lift)
    assert far.sum() > 100  # the pen does travel between strokes
    height = canvas.distance(trace.p[far])
    assert height.min() >= canvas.lift - 2e-4  # [m] within 0.2 mm of the lift (tracking error)


def test_strokes_json_points_spacing(drawn: tuple[str, Path, int]) -> None:
    _, out, _ = drawn
    doc = json.loads((out / "strokes.json").read_text())
    assert set(doc) >= {"text", "model", "pen_site", "joints", "canvas", "strokes"}
    assert Path(doc["model"]).is_file()
    for s in doc["strokes"]:
        pts = np.array(s["points"])
        assert np.linalg.norm(np.diff(pts, axis=0), axis=1).max() <= 1e-3 + 1e-12


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fibo_qp.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=120
    )


def test_unreachable_canvas_exit_2_one_line_no_files(tmp_path: Path) -> None:
    cfg = tmp_path / "far.yaml"
    cfg.write_text("canvas:\n  origin: [0.45, -0.065, 0.0]\n  fit: none\n")  # no fitting into reach
    out = tmp_path / "out"
    proc = run_cli("draw", "FI", "--config", str(cfg), "--out", str(out), cwd=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("fibo-qp: error: letter 'F' stroke ")  # the first stroke drawn, in the order chosen
    assert "out of reach" in lines[0] and "farthest point" in lines[0] and "off by" in lines[0]
    assert "Traceback" not in proc.stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [cfg]


def test_stroke_passing_near_its_end_is_drawn_whole(tmp_path: Path) -> None:
    """An O that stops 0.04 mm short of closing comes within ε of its end at its start: it is still drawn whole."""
    glyphs = tmp_path / "glyphs"
    glyphs.mkdir()
    o = (Path(__file__).resolve().parents[1] / "letters" / "O.yaml").read_text()
    (glyphs / "O.yaml").write_text(o.replace("to: [0.5, 1]", "to: [0.499, 1]"))
    assert "0.499" in (glyphs / "O.yaml").read_text()
    out = tmp_path / "out"
    assert main(["draw", "O", "--letters", str(glyphs), "--ik", "analytic", "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["stroke_time_s"]["O:0"] > 1.0  # [s] the 126 mm loop at up to 0.1 m/s
    trace = read_trace(out / "trace.csv")
    strokes = Strokes.read(out / "strokes.json")
    ink = strokes.canvas.to_plane(trace.p[np.abs(strokes.canvas.distance(trace.p)) <= INK])
    assert nearest(strokes.canvas.to_plane(strokes.strokes[0].points), ink).max() <= 5e-4


def test_letter_needing_csv_quotes_and_no_stale_outputs(tmp_path: Path) -> None:
    """A glyph named "," is quoted in trace.csv (which reads back), and an earlier run's files do not linger."""
    glyphs = tmp_path / "glyphs"
    glyphs.mkdir()
    (glyphs / "comma.yaml").write_text('name: ","\nadvance: 0.3\nstrokes:\n  - [[0.1, 0.1], [0.05, -0.1]]\n')
    out = tmp_path / "out"
    out.mkdir()
    (out / "video.mp4").write_bytes(b"an earlier run's video")
    (out / ".fibo-qp-outputs").write_text("trace.csv\nvideo.mp4\n")  # the earlier run's manifest lists it
    (out / "notes.txt").write_text("the user's own file")
    assert main(["draw", "I,", "--letters", str(glyphs), "--ik", "analytic", "--out", str(out)]) == 0
    trace = read_trace(out / "trace.csv")
    assert "," in set(trace.letter) and "I" in set(trace.letter)
    assert not (out / "video.mp4").exists()
    assert (out / "notes.txt").read_text() == "the user's own file"
    assert "video.mp4" not in (out / ".fibo-qp-outputs").read_text().split()


def test_joint_space_proximity_keeps_the_budgets(tmp_path: Path) -> None:
    cfg = tmp_path / "joint.yaml"
    cfg.write_text("scheduler:\n  proximity: joint\n")
    assert main(["draw", "I", "--config", str(cfg), "--ik", "analytic", "--out", str(tmp_path / "out")]) == 0
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["ok"] and report["max_off_plane_mm"] <= 0.2
