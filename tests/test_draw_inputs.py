"""End to end: a Hershey text, an SVG drawing and a fitted text drawn by ``fibo-qp draw``; the report's figures
recomputed from trace.csv and strokes.json."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from test_draw import dense, nearest

from fibo_qp.cli import main
from fibo_qp.record.trace import read_trace
from fibo_qp.strokes import Strokes
from fibo_qp.text.fonts import load_font
from fibo_qp.text.layout import layout

SMALL_SVG = """<svg xmlns="http://www.w3.org/2000/svg" width="40" height="30">
  <path id="wave" d="M 2 20 C 10 2 20 2 24 14 Q 28 24 36 8"/>
  <circle cx="12" cy="22" r="5"/>
</svg>
"""
CASES = {
    "hershey": lambda tmp: ["Hi", "--font", "futural"],
    "svg": lambda tmp: ["--svg", str(tmp / "small.svg")],
    "fitted": lambda tmp: ["FI", "--config", str(tmp / "far.yaml")],
}


@pytest.fixture(scope="module", params=list(CASES))
def drawn(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple[str, Path, int]:
    tmp = tmp_path_factory.mktemp(request.param)
    (tmp / "small.svg").write_text(SMALL_SVG)
    (tmp / "far.yaml").write_text("canvas:\n  origin: [0.40, -0.065, 0.0]\n")  # out of reach as configured
    code = main(["draw", *CASES[request.param](tmp), "--out", str(tmp / "out")])
    return request.param, tmp / "out", code


def test_figures_recomputed_from_the_trace(drawn: tuple[str, Path, int]) -> None:
    _, out, code = drawn
    assert code == 0
    report = json.loads((out / "report.json").read_text())
    trace = read_trace(out / "trace.csv")
    strokes = Strokes.read(out / "strokes.json")
    canvas = strokes.canvas
    down = trace.state == "DRAW"
    errs = []
    for s in strokes.strokes:
        sel = down & (trace.letter == s.letter) & (trace.stroke == s.stroke)
        assert sel.sum() > 10, f"stroke {s.letter}:{s.stroke} was not drawn"
        errs.append(nearest(canvas.to_plane(trace.p[sel]), dense(canvas.to_plane(s.points))))
    err_mm = np.concatenate(errs) * 1e3
    assert err_mm.max() == pytest.approx(report["max_path_error_mm"], abs=0.005)
    assert np.sqrt(np.mean(err_mm**2)) == pytest.approx(report["rms_path_error_mm"], abs=0.005)
    off_mm = np.abs(canvas.distance(trace.p[down])) * 1e3
    assert off_mm.max() == pytest.approx(report["max_off_plane_mm"], abs=1e-9)
    assert report["ok"] is True and report["max_path_error_mm"] <= 0.3 and report["max_off_plane_mm"] <= 0.2
    assert report["duration_s"] == pytest.approx(trace.t[-1] - trace.t[0])
    travel = report["travel_length_m"]
    assert travel["after"] <= travel["before"] + 1e-12
    ends = [(np.array(s.points[0]), np.array(s.points[-1])) for s in strokes.strokes]
    hops = sum(np.linalg.norm(b[0] - a[1]) for a, b in itertools.pairwise(ends))
    home = trace.p[0]  # the run starts at rest at home
    legs = np.linalg.norm(ends[0][0] - home) + np.linalg.norm(home - ends[-1][1])
    assert travel["after"] == pytest.approx(hops + legs, abs=1e-9)  # from home, the strokes as drawn, back home


def test_labels_and_documents(drawn: tuple[str, Path, int]) -> None:
    kind, out, _ = drawn
    doc = json.loads((out / "strokes.json").read_text())
    report = json.loads((out / "report.json").read_text())
    trace = read_trace(out / "trace.csv")
    labels = {(s["letter"], s["stroke"]) for s in doc["strokes"]}
    drawn_labels = set(zip(trace.letter[trace.pen_down == 1], trace.stroke[trace.pen_down == 1], strict=True))
    assert drawn_labels == labels
    if kind == "hershey":
        assert {s["letter"] for s in doc["strokes"]} == {"H", "i"}  # the text's own characters
        assert "fit" not in report and "svg" not in doc
    elif kind == "svg":
        assert {s["letter"] for s in doc["strokes"]} == {"wave", "svg1"}
        assert doc["svg"]["height"] == pytest.approx(0.04) and doc["svg"]["file"].endswith("small.svg")
        uv = np.concatenate([np.array(s["points"]) for s in doc["strokes"]])
        v = (uv - np.array(doc["canvas"]["origin"])) @ np.cross(doc["canvas"]["normal"], doc["canvas"]["u"])
        assert v.max() - v.min() == pytest.approx(0.04, abs=1e-5) and v.min() == pytest.approx(0.0, abs=1e-5)
    else:
        fit = report["fit"]
        assert "out of reach" in fit["reason"]
        assert doc["canvas"]["origin"] == fit["origin"] and doc["canvas"]["letter_height"] == fit["letter_height"]
        assert fit["origin"] != [0.40, -0.065, 0.0]
        # strokes.json's canvas reproduces its strokes by the layout formula
        strokes = Strokes.read(out / "strokes.json")
        expected = {(ws.letter, ws.stroke): ws for ws in layout("FI", load_font("fibo"), strokes.canvas)}
        for s in strokes.strokes:
            pts = expected[s.letter, s.stroke].sample(2e-4)
            ours = np.array(s.points)
            assert np.allclose(ours, pts, atol=1e-12) or np.allclose(ours, pts[::-1], atol=1e-12)
