"""The catalogue of bad inputs: each gives exit 2, one line ``fibo-qp: error: ...`` naming what is wrong and how
to fix it, no traceback, and no output files."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fibo_qp.cli import main

GOOD_B = "name: B\nadvance: 0.75\nstrokes:\n  - [[0, 0], [0, 1]]\n"

# (id, config YAML or None, glyph files {name: text} or None, extra argv, text, expected fragments of the message)
CASES = [
    ("malformed_yaml", "tracker: {kp: [1, 2\n", None, [], "FI", ["cfg.yaml", "malformed YAML", "line"]),
    ("unknown_key", "tracker:\n  kpp: 3\n", None, [], "FI", ["unknown key 'tracker.kpp'", "did you mean 'kp'"]),
    ("unknown_section", "trackr:\n  kp: 3\n", None, [], "FI", ["unknown key 'trackr'", "did you mean 'tracker'"]),
    ("wrong_type", "tracker:\n  kp: fast\n", None, [], "FI", ["tracker.kp = 'fast'", "must be a number"]),
    ("nan", "ik:\n  position_cost: .nan\n", None, [], "FI", ["ik.position_cost", "finite (no NaN or inf)"]),
    ("inf", "canvas:\n  origin: [.inf, 0, 0]\n", None, [], "FI", ["canvas.origin", "finite"]),
    ("zero_gain", "tracker:\n  kp: 0\n", None, [], "FI", ["tracker.kp = 0", "must be > 0"]),
    ("negative_gain", "tracker:\n  ki: -1\n", None, [], "FI", ["tracker.ki = -1", "must be >= 0"]),
    ("zero_limit", "trajectory:\n  pen_speed: 0.0\n", None, [], "FI", ["trajectory.pen_speed = 0.0", "> 0"]),
    ("bad_scale", "ik:\n  velocity_limit_scale: 1.5\n", None, [], "FI", ["ik.velocity_limit_scale", "(0, 1]"]),
    ("negative_rate", "sim:\n  control_rate: -500\n", None, [], "FI", ["sim.control_rate = -500", "> 0"]),
    ("rates_not_multiple", "sim:\n  physics_rate: 1234\n", None, [], "FI", ["sim.physics_rate", "multiple"]),
    ("zero_size", "canvas:\n  letter_height: 0\n", None, [], "FI", ["canvas.letter_height = 0", "> 0"]),
    ("gains_per_joint", "tracker:\n  kp: [1, 2]\n", None, [], "FI", ["cfg.yaml: tracker.kp = [1, 2]", "3 values"]),
    ("unknown_solver", "ik:\n  solver: gurobi\n", None, [], "FI", ["ik.solver = 'gurobi'", "daqp", "osqp"]),
    ("unknown_robot", None, None, ["--robot", "ur99"], "FI", ["robot = 'ur99'", "unknown robot", "lab_arm"]),
    ("unknown_glyph", None, None, [], "F~", ["'~'", "character 2 of 'F~'", "font 'fibo'", "--font futural"]),
    ("unknown_font", None, None, ["--font", "futurall"], "F", ["futurall", "unknown font", "did you mean 'futural'"]),
    ("empty_text", None, None, [], "", ["text", "empty"]),
    ("empty_stroke", None, {"B": "name: B\nadvance: 0.75\nstrokes:\n  - []\n"}, [], "B", ["B.yaml", "stroke 0"]),
    ("one_point_stroke", None, {"B": "name: B\nadvance: 0.7\nstrokes:\n  - [[0, 0]]\n"}, [], "B", ["stroke 0"]),
    (
        "duplicate_points",
        None,
        {"B": "name: B\nadvance: 0.75\nstrokes:\n  - [[0, 0], [0, 1], [0, 1]]\n"},
        [],
        "B",
        ["B.yaml", "stroke 0", "entry 2"],
    ),
    (
        "arc_via_on_line",
        None,
        {"B": "name: B\nadvance: 0.75\nstrokes:\n  - [[0, 0], {arc: {via: [0.5, 0.5], to: [1, 1]}}]\n"},
        [],
        "B",
        ["B.yaml", "stroke 0", "entry 1", "via"],
    ),
    (
        "arc_via_equals_end",
        None,
        {"B": "name: B\nadvance: 0.75\nstrokes:\n  - [[0, 0], {arc: {via: [1, 1], to: [1, 1]}}]\n"},
        [],
        "B",
        ["B.yaml", "stroke 0", "entry 1"],
    ),
    ("u_not_in_plane", "canvas:\n  u: [0.0, 0.6, 0.8]\n", None, [], "FI", ["canvas.u", "not in the canvas plane"]),
    ("u_not_unit", "canvas:\n  u: [0.0, 2.0, 0.0]\n", None, [], "FI", ["canvas.u", "not a unit vector"]),
    (
        "u_parallel_normal",
        "canvas:\n  u: [0.0, 0.0, 1.0]\n",
        None,
        [],
        "FI",
        ["canvas.u", "parallel to canvas.normal"],
    ),
    (
        "out_of_reach",
        "canvas:\n  origin: [0.40, -0.065, 0.0]\n  fit: none\n",
        None,
        [],
        "FI",
        ["out of reach", "letter 'F'", "farthest point", "off by"],
    ),
    ("bad_usage", None, None, ["--ik", "magic"], "FI", ["--ik", "invalid choice"]),
]


@pytest.mark.parametrize(
    ("config", "glyphs", "argv", "text", "fragments"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_input(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    config: str | None,
    glyphs: dict[str, str] | None,
    argv: list[str],
    text: str,
    fragments: list[str],
) -> None:
    args = ["draw", text, "--out", str(tmp_path / "out"), *argv]
    if config is not None:
        (tmp_path / "cfg.yaml").write_text(config)
        args += ["--config", str(tmp_path / "cfg.yaml")]
    if glyphs is not None:
        (tmp_path / "glyphs").mkdir()
        for name, body in glyphs.items():
            (tmp_path / "glyphs" / f"{name}.yaml").write_text(body)
        args += ["--letters", str(tmp_path / "glyphs")]
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(args) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("fibo-qp: error: ")
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    assert not (tmp_path / "out").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing left behind, no temporary folder


def test_out_not_writable(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["draw", "FI", "--out", str(blocker)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0] and "is a file" in err[0]
    assert blocker.read_text() == "not a folder"


def test_no_traceback_from_the_console_script(tmp_path: Path) -> None:
    (tmp_path / "cfg.yaml").write_text("tracker:\n  kp: .inf\n")
    proc = subprocess.run(
        [sys.executable, "-m", "fibo_qp.cli", "draw", "FI", "--config", "cfg.yaml", "--out", "out"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cfg.yaml"]


def test_viewer_without_display(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["draw", "I", "--viewer", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--viewer needs a display" in err[0] and "--video" in err[0]
    assert not (tmp_path / "out").exists()


def test_config_not_utf8(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = tmp_path / "latin1.yaml"
    cfg.write_bytes("# caf\xe9\ntracker:\n  kp: 20\n".encode("latin-1"))
    assert main(["draw", "I", "--config", str(cfg), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "latin1.yaml: not UTF-8 text" in err[0]
    assert not (tmp_path / "out").exists()
