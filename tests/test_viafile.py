"""Via-point files (``fibo-qp plan`` / ``fibo-qp run``) and ``fibo-qp config``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from fibo_qp.cli import main
from fibo_qp.config import load_config
from fibo_qp.record.trace import read_trace

SQUARE = """\
format: fibo_qp/via-points/1
text: square
moves:
  - {kind: travel, to: [0.16, -0.02, 0.01]}
  - {kind: lower, to: [0.16, -0.02, 0.0]}
  - {kind: draw, to: [0.16, 0.02, 0.0]}
  - {kind: draw, to: [0.20, 0.02, 0.0]}
  - {kind: draw, to: [0.20, -0.02, 0.0], duration: 3.0}
  - {kind: draw, to: [0.16, -0.02, 0.0]}
  - {kind: raise, to: [0.16, -0.02, 0.01], duration: 0.01}
  - {kind: home, to: [0.1502505723, 0.0, 0.0804021099]}
"""


def test_plan_then_run_reproduces_draw(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan = tmp_path / "fi.yaml"
    assert main(["plan", "FI", "--out", str(plan)]) == 0
    assert "written to" in capsys.readouterr().out
    doc = yaml.safe_load(plan.read_text())
    kinds = [m["kind"] for m in doc["moves"]]
    assert kinds[0] == "travel" and kinds[-1] == "home" and "draw" in kinds
    assert all(m["pen_down"] == (m["kind"] == "draw") for m in doc["moves"])
    assert all(m["duration"] > 0 for m in doc["moves"])
    assert main(["draw", "FI", "--ik", "analytic", "--out", str(tmp_path / "draw")]) == 0
    assert main(["run", str(plan), "--ik", "analytic", "--out", str(tmp_path / "run")]) == 0
    a, b = read_trace(tmp_path / "draw" / "trace.csv"), read_trace(tmp_path / "run" / "trace.csv")
    assert len(a.t) == len(b.t)
    np.testing.assert_array_equal(a.state, b.state)
    np.testing.assert_array_equal(a.letter, b.letter)
    np.testing.assert_array_equal(a.stroke, b.stroke)
    np.testing.assert_allclose(b.q, a.q, atol=1e-9)  # [rad]: the file holds every number to the last bit
    np.testing.assert_allclose(b.p_ref, a.p_ref, atol=1e-9)  # [m]
    strokes_a = json.loads((tmp_path / "draw" / "strokes.json").read_text())["strokes"]
    strokes_b = json.loads((tmp_path / "run" / "strokes.json").read_text())["strokes"]
    assert [(s["letter"], s["stroke"]) for s in strokes_a] == [(s["letter"], s["stroke"]) for s in strokes_b]


def test_hand_written_square(tmp_path: Path) -> None:
    plan = tmp_path / "square.yaml"
    plan.write_text(SQUARE)
    out = tmp_path / "out"
    assert main(["run", str(plan), "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["max_path_error_mm"] <= 0.3 and report["max_off_plane_mm"] <= 0.2
    strokes = json.loads((out / "strokes.json").read_text())["strokes"]
    assert len(strokes) == 1 and strokes[0]["letter"] == "" and strokes[0]["stroke"] == 0
    assert np.linalg.norm(np.diff(np.array(strokes[0]["points"]), axis=0), axis=1).sum() == pytest.approx(0.16)
    # The 3 s side is honoured (longer than the limits need); the 10 ms raise is lengthened, and reported.
    lengthened = [m["kind"] for m in report["lengthened_moves"]]
    assert lengthened == ["raise"]
    assert report["stroke_time_s"][":0"] > 3.0


@pytest.mark.parametrize(
    ("edit", "fragment"),
    [
        (lambda s: s.replace("{kind: lower, to: [0.16, -0.02, 0.0]}", "{kind: lower}"), "moves[1]: missing key 'to'"),
        (lambda s: s.replace("kind: lower", "kind: hover"), "moves[1].kind = 'hover': choose one of"),
        (lambda s: s.replace("[0.20, 0.02, 0.0]", "[0.20, .nan, 0.0]"), "moves[3].to"),
        (lambda s: s.replace("[0.20, 0.02, 0.0]", "[0.60, 0.02, 0.0]"), "out of reach"),
        (lambda s: s.replace("duration: 3.0", "duration: -1"), "moves[4].duration = -1"),
        (
            lambda s: s.replace("{kind: draw, to: [0.16, 0.02, 0.0]}", "{kind: draw, to: [0.16, 0.02, 0.0], x: 1}"),
            "moves[2]: unknown key 'x'",
        ),
        (lambda s: s.replace("moves:", "movez:"), "unknown key 'movez'"),
    ],
    ids=["missing_key", "bad_kind", "nan", "unreachable", "negative_duration", "unknown_move_key", "unknown_key"],
)
def test_malformed_via_files(tmp_path: Path, capsys: pytest.CaptureFixture[str], edit, fragment: str) -> None:  # type: ignore[no-untyped-def]
    plan = tmp_path / "bad.yaml"
    plan.write_text(edit(SQUARE))
    assert main(["run", str(plan), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("fibo-qp: error: ")
    assert fragment in err[0], err[0]
    assert not (tmp_path / "out").exists()


def test_config_output_loads_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config"]) == 0
    text = capsys.readouterr().out
    assert "merged over these defaults" in text
    assert "kp: 20.0" in text and "[1/s]" in text
    cfg = tmp_path / "full.yaml"
    cfg.write_text(text)
    assert load_config(cfg) == load_config()


def test_plan_into_a_new_folder(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "i.yaml"
    assert main(["plan", "I", "--out", str(out)]) == 0
    assert yaml.safe_load(out.read_text())["moves"]
    assert sorted(p.name for p in out.parent.iterdir()) == ["i.yaml"]  # no temporary file left
