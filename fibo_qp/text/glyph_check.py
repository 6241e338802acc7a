"""The strict check of a letter file's data: one-line errors naming the file, stroke and entry (docs/letters.md)."""

from __future__ import annotations

import difflib
import math
from typing import Any

import numpy as np

from fibo_qp.errors import LetterError
from fibo_qp.paths.segments import Arc
from fibo_qp.text.glyph import GLYPH_LARGEST, POINT_TOLERANCE, Entry, GlyphArc, Point
from fibo_qp.values import format_value

KEYS = ("name", "advance", "strokes")
_ARC_HINT = "a point [x, y] or {arc: {via: [x, y], to: [x, y]}}"


def got(value: Any) -> str:
    """``value`` for a message about a wrong type, with its YAML type."""
    kind = {bool: "boolean", int: "integer", float: "number", str: "string", list: "list", dict: "mapping"}
    if value is None:
        return "empty (null)"
    text = format_value(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} ({kind.get(type(value), type(value).__name__)})"


def is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


class Checker:
    """Parses one glyph file's data, raising LetterError with the file, stroke and entry named."""

    def __init__(self, where: str) -> None:
        self.where = where

    def fail(self, what: str, stroke: int | None = None, entry: int | None = None) -> LetterError:
        at = ""
        if stroke is not None:
            at += f" stroke {stroke},"
        if entry is not None:
            at += f" entry {entry}:"
        elif stroke is not None:
            at = at[:-1] + ":"
        return LetterError(f"{self.where}:{at} {what}")

    def number(self, value: Any, what: str, fix: str, stroke: int | None, entry: int | None) -> float:
        if not is_number(value):
            hint = ""
            if isinstance(value, str):
                try:
                    float(value)
                    hint = " (YAML read it as text: write 1.0e-3, not 1e-3)"
                except ValueError:
                    pass
            raise self.fail(f"{what} is {got(value)}{hint}: {fix}", stroke, entry)
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(f"{what} is {format_value(x)}: {fix}", stroke, entry)
        if abs(x) > GLYPH_LARGEST:
            raise self.fail(f"{what} is {format_value(x)}: too large; glyph units are cap heights", stroke, entry)
        return x

    def point(self, value: Any, what: str, stroke: int, entry: int) -> Point:
        fix = "write a point as [x, y], two finite numbers in cap heights"
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(f"{what} is {got(value)}: {fix}", stroke, entry)
        x = self.number(value[0], f"{what}'s x", fix, stroke, entry)
        y = self.number(value[1], f"{what}'s y", fix, stroke, entry)
        return (x, y)

    def arc(self, value: dict[Any, Any], stroke: int, entry: int) -> tuple[Point, Point]:
        if list(value) != ["arc"]:
            keys = ", ".join(repr(k) for k in value)
            close = difflib.get_close_matches(str(next(iter(value), "")), ["arc"], n=1)
            hint = " (did you mean 'arc'?)" if close and len(value) == 1 else ""
            raise self.fail(
                f"a mapping with key(s) {keys}{hint} is not an entry: an arc is {{arc: {{via: [x, y], to: [x, y]}}}}",
                stroke,
                entry,
            )
        body = value["arc"]
        if not isinstance(body, dict):
            raise self.fail(f"arc is {got(body)}: write it as {{arc: {{via: [x, y], to: [x, y]}}}}", stroke, entry)
        for key in body:
            if key not in ("via", "to"):
                close = difflib.get_close_matches(str(key), ["via", "to"], n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise self.fail(f"arc has unknown key {key!r}{hint}: an arc has keys via and to", stroke, entry)
        for key in ("via", "to"):
            if key not in body:
                raise self.fail(
                    f"arc is missing key {key!r}: write {{arc: {{via: [x, y], to: [x, y]}}}}", stroke, entry
                )
        return self.point(body["via"], "arc via", stroke, entry), self.point(body["to"], "arc to", stroke, entry)

    def stroke(self, value: Any, i: int) -> list[Entry]:
        if not isinstance(value, list):
            raise self.fail(f"the stroke is {got(value)}, not a list of entries: write it as [[x, y], [x, y], ...]", i)
        if not value:
            raise self.fail("the stroke is empty: give it at least two points, e.g. [[0, 0], [0, 1]], or remove it", i)
        if len(value) == 1:
            raise self.fail(
                f"the stroke has one entry {format_value(value[0])}: a stroke needs a second point or an arc to draw, "
                "e.g. [[0, 0], [0, 1]]",
                i,
            )
        if isinstance(value[0], dict):
            raise self.fail("a stroke starts with a point [x, y], not an arc: put its start point first", i, 0)
        current = self.point(value[0], "start point", i, 0)
        entries: list[Entry] = [current]
        for j, raw in enumerate(value[1:], start=1):
            if isinstance(raw, dict):
                via, to = self.arc(raw, i, j)
                self.check_arc(current, via, to, i, j)
                entries.append(GlyphArc(via, to))
                current = to
            elif isinstance(raw, list):
                p = self.point(raw, "point", i, j)
                if dist(p, current) <= POINT_TOLERANCE:
                    raise self.fail(
                        f"point {format_value(list(p))} repeats the previous point: remove the entry or move it", i, j
                    )
                entries.append(p)
                current = p
            else:
                raise self.fail(f"is {got(raw)}: an entry is {_ARC_HINT}", i, j)
        return entries

    def check_arc(self, start: Point, via: Point, to: Point, i: int, j: int) -> None:
        if dist(via, start) <= POINT_TOLERANCE:
            raise self.fail(
                f"arc via {format_value(list(via))} equals the arc's start (the previous point): move via onto the "
                "arc, between its start and its end",
                i,
                j,
            )
        if dist(to, start) <= POINT_TOLERANCE:
            raise self.fail(
                f"arc to {format_value(list(to))} equals the arc's start (the previous point): a full circle needs "
                "two arcs, e.g. end the first at the point opposite the start",
                i,
                j,
            )
        if dist(to, via) <= POINT_TOLERANCE:
            raise self.fail(
                f"arc to {format_value(list(to))} equals its via {format_value(list(via))}: via must be a third "
                "point on the arc, between its start and to",
                i,
                j,
            )
        chord = (to[0] - start[0], to[1] - start[1])
        rel = (via[0] - start[0], via[1] - start[1])
        off_line = abs(chord[0] * rel[1] - chord[1] * rel[0]) / math.hypot(*chord)
        if off_line <= POINT_TOLERANCE or (not _surely_a_circle(rel, chord) and not _arc_builds(start, via, to)):
            s, b, t = format_value(list(start)), format_value(list(via)), format_value(list(to))
            raise self.fail(
                f"arc via {b} lies on the line through its start {s} and to {t} (no circle through them): "
                "move via off that line, or write the point [x, y] for a straight line",
                i,
                j,
            )


def _surely_a_circle(ab: Point, ac: Point) -> bool:
    """True where :class:`~fibo_qp.paths.segments.Arc` surely finds the circle through a, b, c (ab = b − a,
    ac = c − a): its test, |ab × ac|² > 1e-18·max(|ab|², |ac|²)², with a factor 2 of margin for rounding, on
    Python floats (an Arc is built from small numpy calls, hundreds of times slower); cases near the limit are left
    to the Arc itself."""
    n = ab[0] * ac[1] - ab[1] * ac[0]
    scale = max(ab[0] * ab[0] + ab[1] * ab[1], ac[0] * ac[0] + ac[1] * ac[1], 1e-300)
    return n * n > 2e-18 * scale * scale


def _arc_builds(start: Point, via: Point, to: Point) -> bool:
    try:
        Arc(np.array([*start, 0.0]), np.array([*via, 0.0]), np.array([*to, 0.0]))
    except ValueError:
        return False
    return True


def dist(a: Point, b: Point) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
