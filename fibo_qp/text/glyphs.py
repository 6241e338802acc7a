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
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from fibo_qp.data import data_dir
from fibo_qp.errors import LetterError
from fibo_qp.text.glyph import GLYPH_LARGEST, POINT_TOLERANCE, Entry, Glyph, GlyphArc, Point
from fibo_qp.text.glyph_check import KEYS, Checker, got
from fibo_qp.values import format_value
from fibo_qp.yaml_text import load_yaml_text

__all__ = ["GLYPH_LARGEST", "LETTERS_DIR", "POINT_TOLERANCE", "Entry", "Glyph", "GlyphArc", "Point"]

LETTERS_DIR = data_dir("letters")  # the built-in glyphs (in the package, or the checkout's letters/)


class _UniqueKeys:
    """A safe YAML loader's mixin that refuses a key repeated in one mapping (PyYAML keeps the last silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)  # type: ignore[attr-defined]
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)  # type: ignore[misc]


class _UniqueKeyLoader(_UniqueKeys, yaml.SafeLoader):
    """The pure-Python parser, whose errors the messages quote."""


class _FastUniqueKeyLoader(_UniqueKeys, getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """The same on libyaml, where PyYAML has it (a file that it refuses is parsed again by the other)."""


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
    check = Checker(where)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        raise LetterError(f"{where}: cannot read the letter file ({reason}): check the path") from None
    try:
        data = load_yaml_text(text, _UniqueKeyLoader, _FastUniqueKeyLoader)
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
        found = "the file is empty" if data is None else f"got {got(data)}"
        raise LetterError(f"{where}: expected a mapping with keys name, advance, strokes; {found}")
    for key in data:
        if key not in KEYS:
            close = difflib.get_close_matches(str(key), KEYS, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise LetterError(f"{where}: unknown key {key!r}{hint}: a letter file has keys name, advance, strokes")
    for key, example in (("name", 'name: "B"'), ("advance", "advance: 0.7"), ("strokes", "strokes: []")):
        if key not in data:
            raise LetterError(f"{where}: missing key {key!r}: add it, e.g. {example}")

    name = data["name"]
    if not isinstance(name, str) or len(name) != 1:
        raise LetterError(
            f'{where}: name is {got(name)}: give the one character this glyph draws, in quotes, e.g. name: "B"'
        )
    advance = check.number(
        data["advance"], "advance", "give the x distance to the next glyph's origin, e.g. 0.7", None, None
    )
    if advance <= 0.0:
        raise LetterError(f"{where}: advance is {format_value(advance)}: must be > 0 (e.g. 0.7 cap heights)")
    raw_strokes = data["strokes"]
    if not isinstance(raw_strokes, list):
        raise LetterError(f"{where}: strokes is {got(raw_strokes)}: give a list of strokes (strokes: [] for none)")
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
