"""The layout of text onto the canvas: the world strokes that draw it, from the glyphs of its characters.

:func:`layout` places text on a :class:`~fibo_qp.canvas.Canvas` by the formula of docs/canvas.md: with v = normal × u,
glyph i's point (x, y) lands at ``origin + letter_height·((x + offset_i)·u + y·v)``, where
``offset_i = Σ_{j<i} (advance_j + letter_spacing)``. The glyphs come from the letter files, read and checked by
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


def layout(text: str, glyphs: dict[str, Glyph], canvas: Canvas) -> list[Stroke]:
    """Place ``text`` on the canvas: the world strokes that draw it, in drawing order.

    Glyph i's point (x, y) lands at ``origin + letter_height·((x + offset_i)·u + y·v)`` with v = normal × u and
    ``offset_i = Σ_{j<i} (advance_j + letter_spacing)``; an arc entry becomes the :class:`~fibo_qp.paths.segments.Arc`
    through the images of its three points.

    Lower case: a character with a glyph of its own uses it; a lower-case letter without one is drawn by its
    capital's glyph (``"fibo"`` draws like ``"FIBO"``, with ``letter`` "F", "I", ...), with no error.

    Args:
        text: The characters to draw, in writing order.
        glyphs: Glyphs by name (see :func:`~fibo_qp.text.glyphs.load_glyphs`).
        canvas: Where and how large to write.

    Returns:
        The strokes, letter by letter and stroke by stroke (none for a glyph without strokes, e.g. a space).

    Raises:
        LetterError: The text is empty or draws nothing (spaces only), or a character has no glyph (the message
            lists the available ones).
    """
    if not text:
        raise LetterError("the text is empty: give at least one character to draw, e.g. fibo-qp draw FIBO")
    chosen: list[Glyph] = []
    for k, char in enumerate(text):
        glyph = glyph_for(char, glyphs)
        if glyph is None:
            raise LetterError(
                f"no glyph for {char!r} (character {k} of {text!r}): available: {_names(glyphs)}; "
                "add a letter file for it with --letters DIR, or change the text"
            )
        chosen.append(glyph)

    strokes: list[Stroke] = []
    offset = 0.0  # offset_i [cap heights]
    for k, glyph in enumerate(chosen):
        for s, entries in enumerate(glyph.strokes):
            segments = _place_stroke(glyph, s, entries, offset, canvas)
            strokes.append(Stroke(letter=glyph.name, stroke=s, segments=segments, position=k))
        offset += glyph.advance + canvas.letter_spacing
    if not strokes:
        raise LetterError(f"the text {text!r} draws nothing (no glyph in it has strokes): give a letter to draw")
    return strokes


def _place_stroke(glyph: Glyph, s: int, entries: list[Entry], offset: float, canvas: Canvas) -> list[Segment]:
    """Stroke ``s`` of ``glyph`` as world segments [m], the glyph's origin ``offset`` [cap heights] along u."""
    h, origin, u, v = canvas.letter_height, canvas.origin, canvas.u, canvas.v

    def place(p: Point) -> np.ndarray:
        return origin + h * ((p[0] + offset) * u + p[1] * v)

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
