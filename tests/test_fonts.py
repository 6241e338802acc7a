"""Fonts and lines: Hershey glyphs placed where the Hershey-Fonts package puts them, several lines, the errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from HersheyFonts import HersheyFonts

from fibo_qp.canvas import Canvas
from fibo_qp.cli import main
from fibo_qp.errors import LetterError
from fibo_qp.paths.segments import Line
from fibo_qp.text.fonts import font_names, load_font
from fibo_qp.text.layout import layout

S30, C30 = math.sin(math.radians(30.0)), math.cos(math.radians(30.0))
TILTED = Canvas(origin=np.array([0.1, 0.2, 0.05]), u=np.array([1.0, 0.0, 0.0]), normal=np.array([0.0, -S30, C30]),
                letter_height=0.03, letter_spacing=0.25, lift=0.01)  # fmt: skip


def vertices(strokes: list) -> list[np.ndarray]:
    """Each laid-out polyline stroke's vertices [m, world]."""
    out = []
    for ws in strokes:
        assert all(isinstance(s, Line) for s in ws.segments)  # Hershey strokes are polylines
        out.append(np.array([ws.segments[0].start, *[s.end for s in ws.segments]]))
    return out


def package_strokes(font: str, text: str, canvas: Canvas) -> list[np.ndarray]:
    """The same text rendered by the package's own ``strokes_for_text``, mapped onto the canvas plane.

    With H = base_line − cap_line, the package's output (X, Y) = (xofs + (x − left)·scalex, yofs + y·scaley), its
    x offset growing by spacing + scalex·char_width per glyph: scalex = h/H, scaley = −h/H, yofs = base_line·h/H and
    spacing = letter_spacing·h give the plane coordinates along (u, v) [m].
    """
    hf = HersheyFonts()
    hf.load_default_font(font)
    glyph = next(iter(hf.glyphs_for_text("A")))
    big_h = glyph.base_line - glyph.cap_line
    h = canvas.letter_height
    opts = hf.render_options
    opts.scalex, opts.scaley, opts.yofs, opts.spacing = h / big_h, -h / big_h, glyph.base_line * h / big_h, 0.25 * h
    v = np.cross(canvas.normal, canvas.u)
    out = []
    for stroke in hf.strokes_for_text(text):
        pts = [p for i, p in enumerate(stroke) if i == 0 or p != stroke[i - 1]]  # repeated points dropped
        if len(pts) >= 2:
            out.append(np.array([canvas.origin + x * canvas.u + y * v for x, y in pts]))
    return out


@pytest.mark.parametrize("font", ["futural", "scripts", "rowmans"])
def test_hershey_glyphs_land_where_the_package_puts_them(font: str) -> None:
    text = "Fab9?"
    ours = vertices(layout(text, load_font(font), TILTED, font))
    theirs = package_strokes(font, text, TILTED)
    assert len(ours) == len(theirs) > 5
    for a, b in zip(ours, theirs, strict=True):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, atol=1e-12)
        assert np.max(np.abs(TILTED.distance(a))) < 1e-12


def test_hershey_normalisation_puts_capitals_on_baseline_and_cap_line() -> None:
    glyphs = load_font("futural")
    ys = np.concatenate([np.array(s)[:, 1] for s in glyphs["H"].strokes])
    assert ys.min() == pytest.approx(0.0, abs=1e-12) and ys.max() == pytest.approx(1.0, abs=1e-12)
    assert glyphs["A"].advance == pytest.approx(18 / 21)  # char_width / (base_line − cap_line) for futural
    assert min(np.array(s)[:, 1].min() for s in glyphs["g"].strokes) < -0.2  # a descender


def test_several_lines_follow_the_formula() -> None:
    glyphs = load_font("fibo")
    canvas = TILTED.replace(line_spacing=1.7)
    strokes = layout("IL\nT", glyphs, canvas)
    v = np.cross(canvas.normal, canvas.u)
    h = canvas.letter_height

    def at(x: float, y: float, offset: float, k: int) -> np.ndarray:
        return canvas.origin + h * ((x + offset) * canvas.u + (y - k * 1.7) * v)

    by = {(ws.letter, ws.stroke): ws for ws in strokes}
    assert [ws.position for ws in strokes] == [0, 1, 3, 3]  # the newline is character 2
    np.testing.assert_allclose(by["I", 0].start, at(*glyphs["I"].strokes[0][0], 0.0, 0), atol=1e-15)
    offset_l = glyphs["I"].advance + canvas.letter_spacing
    np.testing.assert_allclose(by["L", 0].start, at(*glyphs["L"].strokes[0][0], offset_l, 0), atol=1e-15)
    for s, stroke in enumerate(glyphs["T"].strokes):  # the second line starts again at offset 0, 1.7 lower
        np.testing.assert_allclose(by["T", s].start, at(*stroke[0], 0.0, 1), atol=1e-15)
        np.testing.assert_allclose(by["T", s].end, at(*stroke[-1], 0.0, 1), atol=1e-15)


def test_letter_is_the_texts_own_character() -> None:
    strokes = layout("Ee", load_font("futural"), TILTED, "futural")
    assert {ws.letter for ws in strokes} == {"E", "e"}
    assert [ws.letter for ws in layout("e", load_font("fibo"), TILTED)] == ["e"] * len(
        load_font("fibo")["E"].strokes
    )  # drawn by the capital E


def test_a_missing_character_names_it_its_position_and_a_font_that_has_it() -> None:
    with pytest.raises(LetterError) as info:
        layout("AB~C", load_font("fibo"), TILTED, "fibo")
    msg = str(info.value)
    assert "'~'" in msg and "character 3 of 'AB~C'" in msg and "font 'fibo'" in msg and "--font futural" in msg
    with pytest.raises(LetterError, match=r"'☃' \(character 2 of 'e☃'\) in font 'futural': no font has it"):
        layout("e☃", load_font("futural"), TILTED, "futural")


def test_letters_dir_adds_over_a_hershey_font(tmp_path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "tilde.yaml").write_text('name: "~"\nadvance: 0.5\nstrokes:\n  - [[0, 0.5], [0.4, 0.6]]\n')
    glyphs = load_font("futural", [tmp_path])
    assert glyphs["~"].strokes == [[(0.0, 0.5), (0.4, 0.6)]] and "a" in glyphs


def test_fonts_listed_and_unknown_font(capsys: pytest.CaptureFixture[str]) -> None:
    assert font_names()[0] == "fibo" and {"futural", "scripts", "rowmans"} <= set(font_names())
    assert main(["letters", "--font", "futural"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("96 glyphs in font 'futural'") and " a " in out and " 9 " in out
    with pytest.raises(LetterError, match=r"unknown font \(did you mean 'futural'\?\)"):
        load_font("futurl")
