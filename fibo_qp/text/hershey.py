"""Hershey fonts (the Hershey-Fonts package) as glyphs: single-stroke polylines in the repository's glyph units.

A Hershey glyph is given in font units with y pointing down, ``left_offset`` its left edge, ``char_width`` its
width, and per glyph a ``cap_line`` and a ``base_line`` (for ``futural``: -12 and 9). With h = base_line − cap_line,
its point (x_h, y_h) becomes, in cap heights (docs/fonts.md)::

    x = (x_h − left_offset) / h,    y = (base_line − y_h) / h,    advance = char_width / h

so that the baseline lands at y = 0 and the cap line at y = 1, as for the letter files. Consecutive repeated points
are dropped; a stroke left with fewer than two points draws nothing and is dropped too. Hershey strokes are
polylines: every entry is a point (a straight line).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from fibo_qp.text.glyphs import Glyph, Point


def hershey_font_names() -> list[str]:
    """The names of the fonts the Hershey-Fonts package carries (``futural``, ``rowmans``, ``scripts``, ...)."""
    return list(_font_names())


@lru_cache(maxsize=1)
def _font_names() -> tuple[str, ...]:
    """The package lists its fonts by opening its compressed archive: once per process (the config check asks)."""
    from HersheyFonts import HersheyFonts

    return tuple(HersheyFonts().default_font_names)


def convert_glyph(char: str, glyph: Any) -> Glyph:
    """One Hershey-Fonts glyph as a :class:`~fibo_qp.text.glyphs.Glyph` in cap heights (module docstring).

    Args:
        char: The character it draws.
        glyph: The package's glyph (attributes ``strokes``, ``left_offset``, ``char_width``, ``cap_line``,
            ``base_line``).
    """
    h = float(glyph.base_line - glyph.cap_line)
    left, base = float(glyph.left_offset), float(glyph.base_line)
    strokes: list[list[Point | Any]] = []
    for raw in glyph.strokes:
        points: list[Point] = []
        for x_h, y_h in raw:
            p = ((float(x_h) - left) / h, (base - float(y_h)) / h)
            if not points or p != points[-1]:
                points.append(p)
        if len(points) >= 2:
            strokes.append(list(points))
    return Glyph(name=char, advance=float(glyph.char_width) / h, strokes=strokes, source=None)


@lru_cache(maxsize=8)
def hershey_glyphs(name: str) -> dict[str, Glyph]:
    """Every glyph of the Hershey font ``name``, by character (the caller checks that the name exists)."""
    from HersheyFonts import HersheyFonts

    font = HersheyFonts()
    font.load_default_font(name)
    glyphs = {}
    for char, glyph in font.all_glyphs.items():
        if isinstance(char, str) and len(char) == 1 and glyph.char_width > 0:
            glyphs[char] = convert_glyph(char, glyph)
    return dict(sorted(glyphs.items()))
