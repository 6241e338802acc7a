"""Letter files and the layout of text: every built-in glyph, every malformed glyph, the formula of docs/canvas.md."""

from __future__ import annotations

import math
import string
from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fibo_qp.canvas import Canvas
from fibo_qp.errors import LetterError
from fibo_qp.paths.segments import Arc, Line
from fibo_qp.text.glyphs import LETTERS_DIR, Glyph, GlyphArc, load_glyph, load_glyphs
from fibo_qp.text.layout import layout

LETTER_FILES = sorted(LETTERS_DIR.glob("*.yaml"))
GLYPHS = load_glyphs([LETTERS_DIR])
ROUND = "BCDGJOPQRSU"  # letters drawn with arcs (issue 5, issue 10)
S30, C30 = math.sin(math.radians(30.0)), math.cos(math.radians(30.0))


def make_canvas(u: list[float], normal: list[float], origin: tuple[float, ...] = (0.19, -0.065, 0.0)) -> Canvas:
    return Canvas(origin=np.array(origin), u=np.array(u), normal=np.array(normal), letter_height=0.04,
                  letter_spacing=0.25, lift=0.01)  # fmt: skip


CANVASES = {
    "table": make_canvas([0, 1, 0], [0, 0, 1]),
    "wall+x": make_canvas([0, 1, 0], [1, 0, 0], origin=(0.3, -0.05, 0.2)),
    "wall-x": make_canvas([0, -1, 0], [-1, 0, 0], origin=(-0.3, 0.05, 0.2)),
    "tilted30": make_canvas([1, 0, 0], [0, -S30, C30], origin=(0.1, 0.2, 0.05)),
}


def formula(canvas: Canvas, x: float, y: float, offset: float) -> np.ndarray:
    """docs/canvas.md: origin + letter_height·((x + offset)·u + y·v), v = normal × u (computed here, not by fibo_qp)."""
    v = np.cross(canvas.normal, canvas.u)
    return canvas.origin + canvas.letter_height * ((x + offset) * canvas.u + y * v)


def entry_points(glyph: Glyph) -> list[list[tuple[float, float]]]:
    """Each stroke's end points: the start, each point entry and each arc's ``to``."""
    return [[e.to if isinstance(e, GlyphArc) else e for e in s] for s in glyph.strokes]


# --- the built-in glyphs -------------------------------------------------------------------------------------------


def test_alphabet_and_space_are_there() -> None:
    assert set(string.ascii_uppercase) | {" "} <= set(GLYPHS)
    assert GLYPHS[" "].strokes == []
    assert GLYPHS["I"].advance < min(GLYPHS[c].advance for c in string.ascii_uppercase if c != "I")


@pytest.mark.parametrize("path", LETTER_FILES, ids=lambda p: p.name)
def test_letter_file_loads_validates_and_lays_out(path: Path) -> None:
    glyph = load_glyph(path)
    assert path.stem == ("space" if glyph.name == " " else glyph.name)
    assert 0.1 <= glyph.advance <= 1.2
    if glyph.strokes:
        canvas = CANVASES["tilted30"]
        strokes = layout(glyph.name, {glyph.name: glyph}, canvas)
        assert [ws.stroke for ws in strokes] == list(range(len(glyph.strokes)))
        for ws in strokes:
            pts = ws.sample()
            assert np.max(np.abs(canvas.distance(pts))) < 1e-12
            xy = canvas.to_canvas(pts)[:, :2] / canvas.letter_height  # back in glyph units
            # the ink stays in the glyph's box, x in [0, advance], y from just below the baseline to the cap
            # height (to 1e-3 cap heights, 0.04 mm at 4 cm: coordinates are written to 4 decimals)
            assert xy[:, 0].min() >= -1e-3 and xy[:, 0].max() <= glyph.advance
            assert xy[:, 1].min() >= -0.1 and xy[:, 1].max() <= 1.0 + 1e-3


@pytest.mark.parametrize("name", ROUND)
def test_round_letters_use_arcs(name: str) -> None:
    assert any(isinstance(e, GlyphArc) for s in GLYPHS[name].strokes for e in s)


def test_o_is_a_circle_of_arcs() -> None:
    (stroke,) = GLYPHS["O"].strokes
    assert all(isinstance(e, GlyphArc) for e in stroke[1:])
    (ws,) = layout("O", GLYPHS, CANVASES["table"])
    centre = ws.segments[0].center
    for seg in ws.segments:
        assert isinstance(seg, Arc)
        np.testing.assert_allclose(seg.center, centre, atol=1e-12)
        assert seg.radius == pytest.approx(0.5 * 0.04, abs=1e-12)
    np.testing.assert_allclose(ws.start, ws.end, atol=1e-15)  # closed
    assert sum(seg.sweep for seg in ws.segments) == pytest.approx(2 * math.pi, abs=1e-9)


@pytest.mark.parametrize("name", "BDJOPSU")
def test_smooth_letters_have_continuous_tangents_at_arcs(name: str) -> None:
    """Where a line meets an arc (or an arc an arc) the direction does not jump: a pen draws through it."""
    for ws in layout(name, GLYPHS, CANVASES["table"]):
        for a, b in pairwise(ws.segments):
            if isinstance(a, Arc) or isinstance(b, Arc):
                ta, tb = a.d1(1.0), b.d1(0.0)
                cos = ta @ tb / (np.linalg.norm(ta) * np.linalg.norm(tb))
                assert math.degrees(math.acos(min(1.0, cos))) < 0.1, (name, ws.stroke)


# --- malformed glyph files ------------------------------------------------------------------------------------------

GOOD_STROKE = "[[0, 0], [0, 1]]"
BAD_GLYPHS = {
    "yaml_syntax": ("name: B\nadvance: [0.5\nstrokes: []\n", ["invalid YAML", "line 3", "fix the syntax"]),
    "duplicate_key": (
        'name: "B"\nadvance: 0.5\nadvance: 0.6\nstrokes: []\n',
        ["line 3", "duplicate key 'advance'", "keep one of them"],
    ),
    "empty_file": ("", ["expected a mapping with keys name, advance, strokes; the file is empty"]),
    "not_a_mapping": ("- 1\n- 2\n", ["expected a mapping", "got [1, 2] (list)"]),
    "missing_advance": ('name: "B"\nstrokes: []\n', ["missing key 'advance'", "e.g. advance: 0.7"]),
    "unknown_key": ('name: "B"\nadvanse: 0.5\nstrokes: []\n', ["unknown key 'advanse'", "did you mean 'advance'?"]),
    "name_not_a_string": ("name: 7\nadvance: 0.5\nstrokes: []\n", ["name is 7 (integer)", 'name: "B"']),
    "name_two_characters": ('name: "AB"\nadvance: 0.5\nstrokes: []\n', ["name is 'AB'", "one character"]),
    "advance_text": ('name: "B"\nadvance: wide\nstrokes: []\n', ["advance is 'wide' (string)"]),
    "advance_1e-3": ('name: "B"\nadvance: 1e-3\nstrokes: []\n', ["advance is '1e-3'", "write 1.0e-3"]),
    "advance_nan": ('name: "B"\nadvance: .nan\nstrokes: []\n', ["advance is nan", "e.g. 0.7"]),
    "advance_zero": ('name: "B"\nadvance: 0\nstrokes: []\n', ["advance is 0", "must be > 0"]),
    "advance_negative": ('name: "B"\nadvance: -0.5\nstrokes: []\n', ["advance is -0.5", "must be > 0"]),
    "strokes_null": ('name: "B"\nadvance: 0.5\nstrokes:\n', ["strokes is empty (null)", "strokes: []"]),
    "stroke_empty": (f"strokes: [{GOOD_STROKE}, []]", ["stroke 1: the stroke is empty", "at least two points"]),
    "stroke_one_point": (f"strokes: [{GOOD_STROKE}, [[0, 0]]]", ["stroke 1: the stroke has one entry [0, 0]"]),
    "stroke_not_a_list": ("strokes: [5]", ["stroke 0:", "is 5 (integer)", "[[x, y], [x, y], ...]"]),
    "point_three_numbers": ("strokes: [[[0, 0], [0, 1], [1, 1, 0]]]", ["stroke 0, entry 2:", "point is [1, 1, 0]"]),
    "point_inf": ("strokes: [[[0, 0], [.inf, 1]]]", ["stroke 0, entry 1:", "point's x is inf", "finite"]),
    "point_bool": ("strokes: [[[0, 0], [0, true]]]", ["stroke 0, entry 1:", "point's y is True (boolean)"]),
    "point_text": ("strokes: [[[0, 0], up]]", ["stroke 0, entry 1:", "is 'up' (string)", "{arc: {via"]),
    "duplicate_point": (
        "strokes: [[[0, 0], [0, 1], [0, 1], [1, 1]]]",
        ["stroke 0, entry 2:", "point [0, 1] repeats the previous point"],
    ),
    "starts_with_arc": (
        "strokes: [[{arc: {via: [1, 1], to: [2, 0]}}, [0, 0]]]",
        ["stroke 0, entry 0:", "starts with a point"],
    ),
    "arc_collinear": (
        f"strokes: [{GOOD_STROKE}, [[0, 0], {{arc: {{via: [0.5, 0.5], to: [1, 1]}}}}]]",
        ["stroke 1, entry 1:", "arc via [0.5, 0.5] lies on the line through its start [0, 0] and to [1, 1]"],
    ),
    "arc_collinear_outside": (
        "strokes: [[[0, 0], [0, 1], {arc: {via: [0, 3], to: [0, 2]}}]]",
        ["stroke 0, entry 2:", "lies on the line", "move via off that line"],
    ),
    "arc_via_is_start": (
        "strokes: [[[0, 0], {arc: {via: [0, 0], to: [1, 0]}}]]",
        ["stroke 0, entry 1:", "arc via [0, 0] equals the arc's start"],
    ),
    "arc_to_is_start": (
        "strokes: [[[0, 0], [1, 0], {arc: {via: [2, 1], to: [1, 0]}}]]",
        ["stroke 0, entry 2:", "arc to [1, 0] equals the arc's start", "two arcs"],
    ),
    "arc_to_is_via": (
        "strokes: [[[0, 0], {arc: {via: [1, 1], to: [1, 1]}}]]",
        ["stroke 0, entry 1:", "arc to [1, 1] equals its via [1, 1]"],
    ),
    "arc_unknown_key": (
        "strokes: [[[0, 0], {arc: {vai: [1, 1], to: [2, 0]}}]]",
        ["stroke 0, entry 1:", "unknown key 'vai' (did you mean 'via'?)"],
    ),
    "arc_missing_to": ("strokes: [[[0, 0], {arc: {via: [1, 1]}}]]", ["stroke 0, entry 1:", "missing key 'to'"]),
    "arc_misspelt": (
        "strokes: [[[0, 0], {ark: {via: [1, 1], to: [2, 0]}}]]",
        ["stroke 0, entry 1:", "'ark' (did you mean 'arc'?)"],
    ),
    "arc_via_nan": (
        "strokes: [[[0, 0], {arc: {via: [.nan, 1], to: [2, 0]}}]]",
        ["stroke 0, entry 1:", "arc via's x is nan"],
    ),
}


@pytest.mark.parametrize("case", BAD_GLYPHS, ids=list(BAD_GLYPHS))
def test_malformed_glyph_names_file_stroke_entry_and_fix(tmp_path: Path, case: str) -> None:
    text, expected = BAD_GLYPHS[case]
    if text.startswith("strokes:"):
        text = f'name: "B"\nadvance: 0.5\n{text}\n'
    path = tmp_path / "B.yaml"
    path.write_text(text)
    with pytest.raises(LetterError) as info:
        load_glyph(path)
    message = str(info.value)
    assert message.startswith(f"{path}:")
    assert "\n" not in message
    for part in expected:
        assert part in message, message


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(LetterError, match=r"X.yaml: cannot read the letter file"):
        load_glyph(tmp_path / "X.yaml")


# --- folders of letters ----------------------------------------------------------------------------------------------


def write_glyph(folder: Path, file: str, name: str, advance: float) -> None:
    folder.mkdir(exist_ok=True)
    (folder / f"{file}.yaml").write_text(f'name: "{name}"\nadvance: {advance}\nstrokes: [[[0, 0], [0, 1]]]\n')


def test_later_folders_add_and_replace(tmp_path: Path) -> None:
    write_glyph(tmp_path / "mine", "B", "B", 0.3)  # replaces the built-in B
    write_glyph(tmp_path / "mine", "dollar", "$", 0.5)  # adds a glyph
    (tmp_path / "mine" / ".#B.yaml").write_text("editor lock file, not a glyph")
    glyphs = load_glyphs([LETTERS_DIR, tmp_path / "mine"])
    assert glyphs["B"].advance == 0.3 and glyphs["B"].source == tmp_path / "mine" / "B.yaml"
    assert glyphs["$"].advance == 0.5
    assert glyphs["F"] == GLYPHS["F"]
    assert list(glyphs) == sorted(glyphs)


def test_folder_errors(tmp_path: Path) -> None:
    with pytest.raises(LetterError, match=r"nowhere: not a folder"):
        load_glyphs([tmp_path / "nowhere"])
    (tmp_path / "empty").mkdir()
    with pytest.raises(LetterError, match=r"empty: no letter files"):
        load_glyphs([tmp_path / "empty"])
    write_glyph(tmp_path / "twice", "B", "B", 0.5)
    write_glyph(tmp_path / "twice", "B2", "B", 0.6)
    with pytest.raises(LetterError, match=r"B2.yaml: glyph 'B' is also defined by .*B.yaml"):
        load_glyphs([tmp_path / "twice"])


# --- layout ----------------------------------------------------------------------------------------------------------


def test_a_glyph_point_lands_where_the_formula_puts_it_on_the_default_canvas() -> None:
    """Worked by hand: u = y, v = z × y = −x, h = 0.04, spacing 0.25; F's advance is 0.6."""
    strokes = layout("FI", GLYPHS, CANVASES["table"])
    f0, f1, i0 = strokes
    assert (f0.letter, f0.stroke, f1.stroke, i0.letter, i0.stroke) == ("F", 0, 1, "I", 0)
    # F stroke 0 starts at (0.55, 1): x → 0.19 − 0.04·1, y → −0.065 + 0.04·0.55
    np.testing.assert_allclose(f0.start, [0.15, -0.043, 0.0], atol=1e-15)
    # I stroke 0 starts at (0.05, 1) of glyph 1, offset 0.6 + 0.25 = 0.85: y → −0.065 + 0.04·0.9
    np.testing.assert_allclose(i0.start, [0.15, -0.029, 0.0], atol=1e-15)
    np.testing.assert_allclose(i0.end, [0.19, -0.029, 0.0], atol=1e-15)


@pytest.mark.parametrize("where", CANVASES)
def test_every_point_lands_per_formula_and_on_the_plane(where: str) -> None:
    canvas = CANVASES[where]
    text = "FIBO SQUID"
    strokes = layout(text, GLYPHS, canvas)
    offsets = np.concatenate([[0.0], np.cumsum([GLYPHS[c].advance + 0.25 for c in text])])
    assert len(strokes) == sum(len(GLYPHS[c].strokes) for c in text)
    for ws in strokes:
        glyph = GLYPHS[text[ws.position]]
        assert ws.letter == glyph.name
        ends = [formula(canvas, x, y, offsets[ws.position]) for x, y in entry_points(glyph)[ws.stroke]]
        np.testing.assert_allclose(ws.start, ends[0], atol=1e-15)
        for seg, (a, b) in zip(ws.segments, pairwise(ends), strict=True):
            np.testing.assert_allclose(seg.start, a, atol=1e-15)
            np.testing.assert_allclose(seg.end, b, atol=1e-15)
        np.testing.assert_allclose(ws.end, ends[-1], atol=1e-15)
        pts = ws.sample()
        assert np.max(np.abs(canvas.distance(pts))) < 1e-12
        for seg in ws.segments:
            if isinstance(seg, Arc):
                assert abs(canvas.distance(seg.center)) < 1e-12


@pytest.mark.parametrize("where", CANVASES)
def test_an_arc_entry_is_the_arc_through_its_three_world_points(where: str) -> None:
    canvas = CANVASES[where]
    (upper, lower) = layout("IB", GLYPHS, canvas)[1:]  # B's strokes, glyph 1
    offset = GLYPHS["I"].advance + 0.25
    arc = lower.segments[1]  # [0, 0.54], [0.4, 0.54], {arc: {via: [0.67, 0.27], to: [0.4, 0]}}, [0, 0]
    assert isinstance(lower.segments[0], Line) and isinstance(arc, Arc) and isinstance(lower.segments[2], Line)
    np.testing.assert_allclose(arc.start, formula(canvas, 0.4, 0.54, offset), atol=1e-15)
    np.testing.assert_allclose(arc.via, formula(canvas, 0.67, 0.27, offset), atol=1e-15)
    np.testing.assert_allclose(arc.end, formula(canvas, 0.4, 0.0, offset), atol=1e-15)
    # the arc passes through them: the centre is equidistant, the ends are p(0) and p(1)
    for p in (arc.start, arc.via, arc.end):
        assert np.linalg.norm(p - arc.center) == pytest.approx(arc.radius, abs=1e-12)
    np.testing.assert_allclose(arc.point(0.0), arc.start, atol=1e-12)
    np.testing.assert_allclose(arc.point(1.0), arc.end, atol=1e-12)
    # ... and via is on the drawn part: the sampled arc comes within 0.1 mm of it
    assert np.min(np.linalg.norm(lower.sample(0.0001) - arc.via, axis=1)) < 1e-4
    assert isinstance(upper.segments[-1], Arc)


def test_spacing_between_glyphs() -> None:
    """offset_i = Σ_{j<i} (advance_j + letter_spacing), measured along u on the world points; spaces count."""
    canvas = Canvas(origin=np.zeros(3), u=np.array([0.0, 1.0, 0.0]), normal=np.array([0.0, 0.0, 1.0]),
                    letter_height=0.05, letter_spacing=0.4, lift=0.01)  # fmt: skip
    text = "II I"
    starts = [canvas.to_canvas(ws.start)[0] for ws in layout(text, GLYPHS, canvas)]
    a = GLYPHS["I"].advance
    x0 = GLYPHS["I"].strokes[0][0][0]
    expected = [x0, x0 + (a + 0.4), x0 + 2 * (a + 0.4) + GLYPHS[" "].advance + 0.4]
    np.testing.assert_allclose(np.array(starts) / 0.05, expected, atol=1e-12)


def test_stroke_points_are_close_and_on_the_path() -> None:
    canvas = CANVASES["tilted30"]
    for ws in layout("BOS", GLYPHS, canvas):
        pts = ws.sample()
        steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        assert steps.max() <= 0.001 + 1e-15 and steps.min() > 0.0
        np.testing.assert_allclose(pts[0], ws.start, atol=1e-15)
        np.testing.assert_allclose(pts[-1], ws.end, atol=1e-15)
        assert np.sum(steps) == pytest.approx(ws.length, rel=1e-3)  # chords of ≤ 1 mm on ≥ 5 mm radii
    with pytest.raises(ValueError):
        ws.sample(0.0)


def test_text_errors() -> None:
    canvas = CANVASES["table"]
    with pytest.raises(LetterError, match=r"the text is empty"):
        layout("", GLYPHS, canvas)
    with pytest.raises(LetterError, match=r"draws nothing"):
        layout("   ", GLYPHS, canvas)
    with pytest.raises(LetterError) as info:
        layout("FI~BO", GLYPHS, canvas)
    message = str(info.value)
    assert "no glyph for '~' (character 2 of 'FI~BO')" in message
    assert "available: ' ', 'A', 'B'" in message and "'Z'" in message and "--letters DIR" in message


def test_lower_case_is_drawn_by_capitals_unless_it_has_its_own_glyph() -> None:
    canvas = CANVASES["table"]
    lower = layout("fibo", GLYPHS, canvas)
    upper = layout("FIBO", GLYPHS, canvas)
    assert [ws.letter for ws in lower] == [ws.letter for ws in upper] == ["F", "F", "I", "B", "B", "O"]
    for a, b in zip(lower, upper, strict=True):
        np.testing.assert_array_equal(a.start, b.start)
    own = {**GLYPHS, "i": Glyph("i", 0.2, [[(0.1, 0.0), (0.1, 0.6)]])}
    (ws,) = layout("i", own, canvas)
    assert ws.letter == "i"
    np.testing.assert_allclose(ws.end, formula(canvas, 0.1, 0.6, 0.0), atol=1e-15)


# --- property: random canvases ----------------------------------------------------------------------------------------

unit_normals = st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda n: np.linalg.norm(n) > 0.1)


@settings(max_examples=60, deadline=None)
@given(
    normal=unit_normals,
    angle=st.floats(0.0, 2 * math.pi),
    origin=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    height=st.floats(0.005, 0.2),
    spacing=st.floats(0.0, 1.0),
    text=st.text(alphabet="FIBOSQUAZ ", min_size=1, max_size=6).filter(lambda t: t.strip()),
)
def test_layout_on_random_canvases(
    normal: tuple[float, float, float],
    angle: float,
    origin: tuple[float, float, float],
    height: float,
    spacing: float,
    text: str,
) -> None:
    n = np.array(normal) / np.linalg.norm(normal)
    e1 = np.cross(n, np.eye(3)[int(np.argmin(np.abs(n)))])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    u = math.cos(angle) * e1 + math.sin(angle) * e2  # a random unit vector in the plane
    canvas = Canvas(origin=np.array(origin), u=u, normal=n, letter_height=height, letter_spacing=spacing, lift=0.01)
    strokes = layout(text, GLYPHS, canvas)
    offsets = np.concatenate([[0.0], np.cumsum([GLYPHS[c].advance + spacing for c in text])])
    for ws in strokes:
        assert np.max(np.abs(canvas.distance(ws.sample(0.002)))) < 1e-12
        ends = entry_points(GLYPHS[text[ws.position]])[ws.stroke]
        got = np.array([ws.start, *[seg.end for seg in ws.segments]])
        off = offsets[ws.position]
        want = np.array([origin + height * ((x + off) * u + y * np.cross(n, u)) for x, y in ends])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_glyph_built_in_code_with_a_degenerate_arc_is_refused_by_layout() -> None:
    flat = Glyph("-", 0.5, [[(0.0, 0.5), GlyphArc(via=(0.25, 0.5), to=(0.5, 0.5))]])
    with pytest.raises(LetterError, match=r"glyph '-': stroke 0, entry 1: degenerate arc"):
        layout("-", {"-": flat}, CANVASES["table"])
