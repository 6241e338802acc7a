"""Glyph files: the letter files of ``letters/``, their strict loader and the glyphs they describe.

A letter file (``letters/<NAME>.yaml``, format in docs/letters.md) describes one glyph in glyph units: x to the right,
y up, baseline at y = 0, cap height 1.0::

    name: B            # the character this glyph draws
    advance: 0.72      # x distance to the next glyph's origin, before spacing
    strokes:           # each drawn pen-down from its first entry to its last
      - [[0, 0], [0, 1], [0.36, 1], {arc: {via: [0.59, 0.77], to: [0.36, 0.54]}}]
      - [[0, 0.54], [0.4, 0.54], {arc: {via: [0.67, 0.27], to: [0.4, 0]}}, [0, 0]]

A stroke's first entry is a point ``[x, y]``; each later entry is a point (a straight line to it) or
``{arc: {via: [x, y], to: [x, y]}}`` (the circular arc from the current point through ``via`` to ``to``).

:func:`load_glyph` checks a file strictly and raises a one-line :class:`~fibo_qp.errors.LetterError` naming the
file, the stroke index and the entry index (both counted from 0) and how to fix it. Two points count as equal when
they are within ``POINT_TOLERANCE`` (1e-6 cap heights, 40 nm at a 4 cm letter height) of each other, and an arc as
degenerate when ``via`` is within that distance of the line through its start and ``to``.

The layout of glyphs onto the canvas is :mod:`fibo_qp.text.layout`.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fibo_qp.canvas import format_value
from fibo_qp.config import SafeLoader
from fibo_qp.data import data_dir
from fibo_qp.errors import LetterError
from fibo_qp.paths.segments import Arc

LETTERS_DIR = data_dir("letters")  # the built-in glyphs (in the package, or the checkout's letters/)
POINT_TOLERANCE = 1e-6  # glyph points closer than this are the same point [cap heights]

Point = tuple[float, float]  # a glyph-plane point (x, y) [cap heights]

_KEYS = ("name", "advance", "strokes")
_ARC_HINT = "a point [x, y] or {arc: {via: [x, y], to: [x, y]}}"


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


class _UniqueKeyLoader(SafeLoader):
    """A safe YAML loader that refuses a key repeated in one mapping (PyYAML keeps the last silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _got(value: Any) -> str:
    """``value`` for a message about a wrong type, with its YAML type."""
    kind = {bool: "boolean", int: "integer", float: "number", str: "string", list: "list", dict: "mapping"}
    if value is None:
        return "empty (null)"
    text = format_value(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} ({kind.get(type(value), type(value).__name__)})"


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


class _Checker:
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
        if not _is_number(value):
            hint = ""
            if isinstance(value, str):
                try:
                    float(value)
                    hint = " (YAML read it as text: write 1.0e-3, not 1e-3)"
                except ValueError:
                    pass
            raise self.fail(f"{what} is {_got(value)}{hint}: {fix}", stroke, entry)
        x = float(value)
        if not math.isfinite(x):
            raise self.fail(f"{what} is {format_value(x)}: {fix}", stroke, entry)
        if abs(x) > GLYPH_LARGEST:
            raise self.fail(f"{what} is {format_value(x)}: too large; glyph units are cap heights", stroke, entry)
        return x

    def point(self, value: Any, what: str, stroke: int, entry: int) -> Point:
        fix = "write a point as [x, y], two finite numbers in cap heights"
        if not isinstance(value, list) or len(value) != 2:
            raise self.fail(f"{what} is {_got(value)}: {fix}", stroke, entry)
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
            raise self.fail(f"arc is {_got(body)}: write it as {{arc: {{via: [x, y], to: [x, y]}}}}", stroke, entry)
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
            raise self.fail(f"the stroke is {_got(value)}, not a list of entries: write it as [[x, y], [x, y], ...]", i)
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
                if _dist(p, current) <= POINT_TOLERANCE:
                    raise self.fail(
                        f"point {format_value(list(p))} repeats the previous point: remove the entry or move it", i, j
                    )
                entries.append(p)
                current = p
            else:
                raise self.fail(f"is {_got(raw)}: an entry is {_ARC_HINT}", i, j)
        return entries

    def check_arc(self, start: Point, via: Point, to: Point, i: int, j: int) -> None:
        s, b, t = format_value(list(start)), format_value(list(via)), format_value(list(to))
        if _dist(via, start) <= POINT_TOLERANCE:
            raise self.fail(
                f"arc via {b} equals the arc's start (the previous point): move via onto the arc, between "
                "its start and its end",
                i,
                j,
            )
        if _dist(to, start) <= POINT_TOLERANCE:
            raise self.fail(
                f"arc to {t} equals the arc's start (the previous point): a full circle needs two arcs, e.g. "
                "end the first at the point opposite the start",
                i,
                j,
            )
        if _dist(to, via) <= POINT_TOLERANCE:
            raise self.fail(
                f"arc to {t} equals its via {b}: via must be a third point on the arc, between its start and to",
                i,
                j,
            )
        chord = (to[0] - start[0], to[1] - start[1])
        rel = (via[0] - start[0], via[1] - start[1])
        off_line = abs(chord[0] * rel[1] - chord[1] * rel[0]) / math.hypot(*chord)
        bad = off_line <= POINT_TOLERANCE
        if not bad:
            try:
                Arc(np.array([*start, 0.0]), np.array([*via, 0.0]), np.array([*to, 0.0]))
            except ValueError:
                bad = True
        if bad:
            raise self.fail(
                f"arc via {b} lies on the line through its start {s} and to {t} (no circle through them): "
                "move via off that line, or write the point [x, y] for a straight line",
                i,
                j,
            )


def _dist(a: Point, b: Point) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def load_glyph(path: Path | str) -> Glyph:
    """Read and check one letter file.

    Args:
        path: A ``<NAME>.yaml`` file in the format of docs/letters.md.

    Returns:
        The glyph, its points in cap heights.

    Raises:
        LetterError: The file cannot be read, is not valid YAML (a repeated key included), has a missing, unknown
            or mistyped key, a non-finite number, ``advance`` <= 0, a stroke that is empty or has one entry, a point
            equal to the previous one, or a degenerate arc (via or to equal to the current point, to equal to via,
            or via on the line through the current point and to). One line naming the file, the stroke and entry
            (from 0) and the fix.
    """
    path = Path(path)
    where = str(path)
    check = _Checker(where)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        raise LetterError(f"{where}: cannot read the letter file ({reason}): check the path") from None
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        at = f" line {mark.line + 1}, column {mark.column + 1}:" if mark is not None else ""
        problem = (exc.problem or "invalid YAML").replace("\n", " ")
        fix = "keep one of them" if problem.startswith("duplicate key") else "fix the syntax"
        raise LetterError(f"{where}:{at} invalid YAML ({problem}): {fix}") from None
    except yaml.YAMLError as exc:
        problem = str(exc).replace("\n", " ")
        raise LetterError(f"{where}: invalid YAML ({problem}): fix the syntax") from None

    if not isinstance(data, dict):
        got = "the file is empty" if data is None else f"got {_got(data)}"
        raise LetterError(f"{where}: expected a mapping with keys name, advance, strokes; {got}")
    for key in data:
        if key not in _KEYS:
            close = difflib.get_close_matches(str(key), _KEYS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise LetterError(f"{where}: unknown key {key!r}{hint}: a letter file has keys name, advance, strokes")
    for key, example in (("name", 'name: "B"'), ("advance", "advance: 0.7"), ("strokes", "strokes: []")):
        if key not in data:
            raise LetterError(f"{where}: missing key {key!r}: add it, e.g. {example}")

    name = data["name"]
    if not isinstance(name, str) or len(name) != 1:
        raise LetterError(
            f'{where}: name is {_got(name)}: give the one character this glyph draws, in quotes, e.g. name: "B"'
        )
    advance = check.number(
        data["advance"], "advance", "give the x distance to the next glyph's origin, e.g. 0.7", None, None
    )
    if advance <= 0.0:
        raise LetterError(f"{where}: advance is {format_value(advance)}: must be > 0 (e.g. 0.7 cap heights)")
    raw_strokes = data["strokes"]
    if not isinstance(raw_strokes, list):
        raise LetterError(f"{where}: strokes is {_got(raw_strokes)}: give a list of strokes (strokes: [] for none)")
    strokes = [check.stroke(s, i) for i, s in enumerate(raw_strokes)]
    return Glyph(name=name, advance=advance, strokes=strokes, source=path)


def load_glyphs(dirs: Sequence[Path | str] = (LETTERS_DIR,)) -> dict[str, Glyph]:
    """Read every letter file (``*.yaml``) of each folder.

    Args:
        dirs: Folders of letter files, in order: a later folder adds glyphs or replaces those of the same name
            (so ``[LETTERS_DIR, user_dir]`` is the built-in set with a user's additions).

    Returns:
        The glyphs by name, sorted by name.

    Raises:
        LetterError: A folder does not exist or holds no letter file, two files of one folder define the same
            name, or a file is invalid (see :func:`load_glyph`).
    """
    glyphs: dict[str, Glyph] = {}
    for d in dirs:
        folder = Path(d)
        if not folder.is_dir():
            raise LetterError(f"{folder}: not a folder: give a folder of letter files (<NAME>.yaml)")
        files = sorted(p for p in folder.glob("*.yaml") if not p.name.startswith(".") and p.is_file())
        if not files:
            raise LetterError(f"{folder}: no letter files (*.yaml) in this folder: add <NAME>.yaml files to it")
        seen: dict[str, Path] = {}
        for file in files:
            glyph = load_glyph(file)
            if glyph.name in seen:
                raise LetterError(
                    f"{file}: glyph {glyph.name!r} is also defined by {seen[glyph.name]}: keep one of the two"
                )
            seen[glyph.name] = file
            glyphs[glyph.name] = glyph
    return dict(sorted(glyphs.items()))


def glyph_for(char: str, glyphs: dict[str, Glyph]) -> Glyph | None:
    """The glyph that draws ``char``: its own, else (for a lower-case letter) its capital's, else None."""
    if char in glyphs:
        return glyphs[char]
    upper = char.upper()
    if upper != char and len(upper) == 1 and upper in glyphs:
        return glyphs[upper]
    return None
