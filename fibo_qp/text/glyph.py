"""A glyph: one character's strokes in glyph units (x right, y up, baseline y = 0, cap height 1.0; docs/letters.md)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

POINT_TOLERANCE = 1e-6  # glyph points closer than this are the same point [cap heights]

Point = tuple[float, float]  # a glyph-plane point (x, y) [cap heights]


@dataclass(frozen=True)
class GlyphArc:
    """A stroke entry: the circular arc from the current point through ``via`` to ``to``.

    Attributes:
        via: A point on the arc between its start and its end [cap heights].
        to: The arc's last point [cap heights].
    """

    via: Point
    to: Point


Entry = Point | GlyphArc


@dataclass(frozen=True)
class Glyph:
    """One character's strokes in glyph units (cap height 1.0, baseline y = 0).

    Attributes:
        name: The character this glyph draws.
        advance: x distance from this glyph's origin to the next one's, before spacing [cap heights].
        strokes: Each stroke a list of entries: first a point, then points (straight lines) and
            :class:`GlyphArc` entries. Empty for a glyph that draws nothing (a space).
        source: The file the glyph was read from (None if built in code).
    """

    name: str
    advance: float
    strokes: list[list[Entry]]
    source: Path | None = None


GLYPH_LARGEST = 1e3
"""The largest magnitude of a glyph number [cap heights]: a glyph is about 1 wide and tall."""
