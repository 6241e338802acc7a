"""SVG drawings: strokes against an independent dense sampling of the same SVG, labels, placement, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import svgelements as se
from scipy.spatial import cKDTree

from fibo_qp.canvas import Canvas
from fibo_qp.cli import main
from fibo_qp.paths.segments import Arc, Line
from fibo_qp.text.svg import SvgError, read_svg, svg_strokes

ALL_KINDS = """<svg xmlns="http://www.w3.org/2000/svg" width="200" height="160">
  <g transform="translate(20 10) rotate(15)">
    <g transform="scale(1.5) translate(4 2)">
      <path id="cubic" d="M 0 0 C 20 -30 50 30 70 0"/>
      <path d="M 0 40 Q 35 80 70 40 M 0 60 A 30 30 0 0 1 60 60"/>
    </g>
    <line x1="0" y1="100" x2="60" y2="120"/>
    <polyline id="zig" points="80,100 90,110 100,100 110,110"/>
  </g>
  <polygon points="150,10 190,30 170,60"/>
  <rect id="box" x="120" y="80" width="40" height="25" transform="skewX(10)"/>
  <circle cx="150" cy="130" r="15"/>
  <ellipse cx="60" cy="140" rx="25" ry="8" transform="rotate(-20 60 140)"/>
  <path d="M 100 150 h 20 v -10 Z"/>
</svg>
"""
HEIGHT = 0.04  # [m]
CANVAS = Canvas(origin=np.array([0.19, -0.065, 0.0]), u=np.array([0.0, 1.0, 0.0]), normal=np.array([0.0, 0.0, 1.0]),
                letter_height=0.04, letter_spacing=0.25, lift=0.01)  # fmt: skip


def dense_svg(path: Path, n: int = 4000) -> list[tuple[str, np.ndarray]]:
    """Each drawn subpath of the SVG sampled by svgelements' own ``point(t)``, n points per segment [user units]."""
    out: list[tuple[str, np.ndarray]] = []
    svg = se.SVG.parse(str(path))
    for shape in (e for e in svg.elements() if isinstance(e, se.Shape)):
        p = se.Path(shape)
        p.reify()
        for sub in p.as_subpaths():
            segs = [s for s in sub if not isinstance(s, se.Move) and s.start is not None and s.end is not None]
            pts = [np.array([[s.point(t).x, s.point(t).y] for t in np.linspace(0, 1, n)]) for s in segs]
            if pts:
                out.append((shape.id or "", np.concatenate(pts)))
    return out


def to_world(uv: np.ndarray, box: tuple[float, float, float, float]) -> np.ndarray:
    """The placement of docs/svg.md, written out here: origin + k((x − x0)u + (y1 − y)v), k = height/(y1 − y0)."""
    x0, y0, _, y1 = box
    k = HEIGHT / (y1 - y0)
    v = np.cross(CANVAS.normal, CANVAS.u)
    return CANVAS.origin + k * ((uv[:, :1] - x0) * CANVAS.u + (y1 - uv[:, 1:]) * v)


@pytest.fixture(scope="module")
def svg_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("svg") / "kinds.svg"
    path.write_text(ALL_KINDS)
    return path


def test_strokes_follow_an_independent_dense_sampling_within_10_um(svg_file: Path) -> None:
    drawing = read_svg(svg_file, HEIGHT)
    strokes = svg_strokes(drawing, CANVAS, HEIGHT)
    samples = dense_svg(svg_file)
    cloud_uv = np.concatenate([pts for _, pts in samples])
    box = (*cloud_uv.min(axis=0), *cloud_uv.max(axis=0))  # the bounding box from the samples alone
    np.testing.assert_allclose(drawing.box, box, atol=1e-6)
    assert len(strokes) == len(samples) == 10  # one stroke per subpath (the second path has two)
    for ws, (_, pts) in zip(strokes, samples, strict=True):
        truth = to_world(pts, box)
        ours = ws.sample(2e-6)  # our lines and arcs, densely
        # both ways: the SVG's curve is within 10 µm of our stroke, and our stroke within 10 µm of the curve
        # (sample spacings: ours 2 µm, the SVG's < 1 µm per segment)
        d_truth = cKDTree(ours).query(truth)[0]
        d_ours = cKDTree(truth).query(ours)[0]
        assert d_truth.max() < 1e-5, (ws.letter, ws.stroke, d_truth.max())
        assert d_ours.max() < 1e-5, (ws.letter, ws.stroke, d_ours.max())
        np.testing.assert_allclose(ws.start, truth[0], atol=1e-9)
        np.testing.assert_allclose(ws.end, truth[-1], atol=1e-9)


def test_cubic_against_bernstein_with_the_transforms_multiplied_out(svg_file: Path) -> None:
    """The cubic with its control points mapped by the nested transforms computed here, sampled by its formula."""
    c, s = np.cos(np.radians(15)), np.sin(np.radians(15))
    outer = np.array([[c, -s, 20.0], [s, c, 10.0], [0, 0, 1]])
    inner = np.array([[1.5, 0, 6.0], [0, 1.5, 3.0], [0, 0, 1]])  # scale(1.5) translate(4 2)
    ctrl = np.array([[0, 0, 1], [20, -30, 1], [50, 30, 1], [70, 0, 1]], dtype=float) @ (outer @ inner).T
    t = np.linspace(0, 1, 20001)[:, None]
    curve = (1 - t) ** 3 * ctrl[0] + 3 * (1 - t) ** 2 * t * ctrl[1] + 3 * (1 - t) * t**2 * ctrl[2] + t**3 * ctrl[3]
    drawing = read_svg(svg_file, HEIGHT)
    (cubic,) = [ws for ws in svg_strokes(drawing, CANVAS, HEIGHT) if ws.letter == "cubic"]
    assert all(isinstance(seg, Arc) for seg in cubic.segments) and len(cubic.segments) > 4
    d = cKDTree(cubic.sample(2e-6)).query(to_world(curve[:, :2], drawing.box))[0]
    assert d.max() < 1e-5


def test_labels_lines_and_circles(svg_file: Path) -> None:
    strokes = svg_strokes(read_svg(svg_file, HEIGHT), CANVAS, HEIGHT)
    labels = [(ws.letter, ws.stroke) for ws in strokes]
    # the element's id, else svg<k> with k its index among the drawn elements; stroke = the subpath's index
    assert labels == [("cubic", 0), ("svg1", 0), ("svg1", 1), ("svg2", 0), ("zig", 0), ("svg4", 0), ("box", 0),
                      ("svg6", 0), ("svg7", 0), ("svg8", 0)]  # fmt: skip
    by = {lab: ws for lab, ws in zip(labels, strokes, strict=True)}
    for name in ("zig", "box"):  # lines stay lines: one straight segment per side
        assert all(isinstance(seg, Line) for seg in by[name, 0].segments)
    assert len(by["zig", 0].segments) == 3 and len(by["box", 0].segments) == 4
    circle = by["svg6", 0]  # r = 15 user units, drawn as arcs of that radius
    k = HEIGHT / (read_svg(svg_file, HEIGHT).box[3] - read_svg(svg_file, HEIGHT).box[1])
    assert all(isinstance(seg, Arc) for seg in circle.segments)
    for seg in circle.segments:
        assert seg.radius == pytest.approx(15 * k, rel=1e-9)
    assert all(isinstance(seg, Line) for seg in by["svg8", 0].segments)  # h, v and Z


def test_height_and_bottom_left_corner(svg_file: Path) -> None:
    strokes = svg_strokes(read_svg(svg_file, HEIGHT), CANVAS, 0.025)
    uv = CANVAS.to_plane(np.concatenate([ws.sample(1e-4) for ws in strokes]))
    assert uv[:, 1].max() - uv[:, 1].min() == pytest.approx(0.025, abs=2e-6)
    assert uv[:, 0].min() == pytest.approx(0.0, abs=2e-6) and uv[:, 1].min() == pytest.approx(0.0, abs=2e-6)


@pytest.mark.parametrize(
    ("body", "fragment"),
    [
        ("hello, not a drawing", "not an SVG file"),
        ("<html><body/></html>", "not an SVG file"),
        ('<svg xmlns="http://www.w3.org/2000/svg"><text x="1" y="2">hi</text></svg>', "nothing drawable"),
        ('<svg xmlns="http://www.w3.org/2000/svg"><line x1="0" y1="5" x2="10" y2="5"/></svg>', "zero height"),
    ],
    ids=["not_xml", "not_svg", "nothing_drawable", "zero_height"],
)
def test_bad_svg_is_exit_2_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body: str, fragment: str
) -> None:
    path = tmp_path / "bad.svg"
    path.write_text(body)
    assert main(["draw", "--svg", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("fibo-qp: error: --svg ") and fragment in err[0], err
    assert not (tmp_path / "out").exists()
    with pytest.raises(SvgError, match=fragment):
        read_svg(path, HEIGHT)


def test_text_and_svg_together_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["draw", "FI", "--svg", "x.svg", "--out", str(tmp_path / "o")]) == 2
    assert "either TEXT or --svg" in capsys.readouterr().err
