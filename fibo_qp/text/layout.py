"""The layout of text onto the canvas: the world strokes that draw it, from the glyphs of its characters.

:func:`layout` places text on a :class:`~fibo_qp.canvas.Canvas` by the formula of docs/fonts.md: with
v = normal × u, glyph i of line k lands at ``origin + letter_height·((x + offset_k,i)·u + (y − k·line_spacing)·v)``,
where ``offset_k,i`` sums ``advance_j + letter_spacing`` over the glyphs before it on its line. The glyphs come
from the letter files, read and checked by
:mod:`fibo_qp.text.glyphs`; its public names are re-exported here.
"""

from __future__ import annotations

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import LetterError
from fibo_qp.paths.segments import Arc, Line, Segment
from fibo_qp.strokes import Stroke
from fibo_qp.text.glyphs import (
    LETTERS_DIR,
    POINT_TOLERANCE,
    Entry,
    Glyph,
    GlyphArc,
    Point,
    glyph_for,
    load_glyph,
    load_glyphs,
)

__all__ = [
    "LETTERS_DIR",
    "POINT_TOLERANCE",
    "Entry",
    "Glyph",
    "GlyphArc",
    "Point",
    "glyph_for",
    "layout",
    "load_glyph",
    "load_glyphs",
]


def _names(glyphs: dict[str, Glyph]) -> str:
    return ", ".join(repr(n) for n in sorted(glyphs))


def layout(text: str, glyphs: dict[str, Glyph], canvas: Canvas, font: str = "fibo") -> list[Stroke]:
    """Place ``text`` on the canvas: the world strokes that draw it, in writing order.

    Glyph i of line k (a newline in ``text`` starts a new line; k = 0 for the first) lands at
    ``origin + letter_height·((x + offset_k,i)·u + (y − k·line_spacing)·v)`` with v = normal × u and
    ``offset_k,i`` the sum of (advance + letter_spacing) over the glyphs before it on its own line; an arc entry
    becomes the :class:`~fibo_qp.paths.segments.Arc` through the images of its three points.

    Lower case: a character with a glyph of its own uses it; a lower-case letter without one is drawn by its
    capital's glyph, with no error. ``letter`` of each stroke is the text's own character (``"e"`` drawn with the
    glyph ``E`` is ``"e"``).

    Args:
        text: The characters to draw, in writing order; ``"\\n"`` starts a new line.
        glyphs: Glyphs by name (see :func:`fibo_qp.text.fonts.load_font`).
        canvas: Where and how large to write.
        font: The font's name, for the message about a missing glyph.

    Returns:
        The strokes, character by character and stroke by stroke (none for a glyph without strokes, e.g. a space).

    Raises:
        LetterError: The text is empty or draws nothing (spaces only), or a character has no glyph (the message
            names it, its position in the text from 1, and a font that has it).
    """
    if not text:
        raise LetterError("the text is empty: give at least one character to draw, e.g. fibo-qp draw FIBO")
    chosen: list[Glyph | None] = []
    for k, char in enumerate(text):
        glyph = None if char == "\n" else glyph_for(char, glyphs)
        if glyph is None and char != "\n":
            raise _missing(text, k, char, font)
        chosen.append(glyph)

    strokes: list[Stroke] = []
    offset, line = 0.0, 0  # offset_k,i [cap heights], k
    for k, glyph in enumerate(chosen):
        if glyph is None:  # a newline
            offset, line = 0.0, line + 1
            continue
        shift = (offset, -line * canvas.line_spacing)
        for s, entries in enumerate(glyph.strokes):
            segments = _place_stroke(glyph, s, entries, shift, canvas)
            strokes.append(Stroke(letter=text[k], stroke=s, segments=segments, position=k))
        offset += glyph.advance + canvas.letter_spacing
    if not strokes:
        raise LetterError(f"the text {text!r} draws nothing (no glyph in it has strokes): give a letter to draw")
    return strokes


def _missing(text: str, k: int, char: str, font: str) -> LetterError:
    """The error for character ``k`` (from 0) of ``text`` that font ``font`` has no glyph for."""
    from fibo_qp.text.fonts import font_having

    other = font_having(char, exclude=font)
    where = f"no glyph for {char!r} (character {k + 1} of {text!r}) in font {font!r}"
    fix = f"font {other!r} has it (--font {other})" if other else "no font has it"
    return LetterError(f"{where}: {fix}; or add a letter file for it with --letters DIR, or change the text")


def _place_stroke(
    glyph: Glyph, s: int, entries: list[Entry], shift: tuple[float, float], canvas: Canvas
) -> list[Segment]:
    """Stroke ``s`` of ``glyph`` as world segments [m], the glyph's origin at ``shift`` [cap heights] along (u, v)."""
    h, origin, u, v = canvas.letter_height, canvas.origin, canvas.u, canvas.v

    def place(p: Point) -> np.ndarray:
        return origin + h * ((p[0] + shift[0]) * u + (p[1] + shift[1]) * v)

    start = entries[0]
    if isinstance(start, GlyphArc):
        raise LetterError(f"glyph {glyph.name!r}: stroke {s}, entry 0: a stroke starts with a point [x, y]")
    current = place(start)
    segments: list[Segment] = []
    for j, entry in enumerate(entries[1:], start=1):
        if isinstance(entry, GlyphArc):
            end = place(entry.to)
            try:
                segments.append(Arc(current, place(entry.via), end))
            except ValueError:
                raise LetterError(
                    f"glyph {glyph.name!r}: stroke {s}, entry {j}: degenerate arc (its three points are collinear "
                    "or coincide): move via off the line through the others"
                ) from None
        else:
            end = place(entry)
            segments.append(Line(current, end))
        current = end
    if not segments:
        raise LetterError(f"glyph {glyph.name!r}: stroke {s}: the stroke has one point: give it at least two")
    return segments
