"""The file names of the repository's letter files (``letters/<NAME>.yaml``, docs/fonts.md)."""

from __future__ import annotations

FILE_NAMES: dict[str, str] = {
    " ": "space",
    ".": "period",
    ",": "comma",
    "!": "exclamation",
    "?": "question",
    "-": "hyphen",
    ":": "colon",
    ";": "semicolon",
    "'": "apostrophe",
    '"': "quote",
    "(": "parenleft",
    ")": "parenright",
    "/": "slash",
    "+": "plus",
    "=": "equals",
    "&": "ampersand",
    "#": "hash",
}
"""The file name (without ``.yaml``) of the glyph of a character that is not filesystem-safe; a letter or digit
is its own file name (``B.yaml``, ``0.yaml``). The loader reads the character from ``name:``, not from the file
name: this is the repository's naming convention (:func:`file_stem`)."""


def file_stem(char: str) -> str:
    """The repository's file name (without ``.yaml``) for the glyph of ``char``: see :data:`FILE_NAMES`."""
    return FILE_NAMES.get(char, char)
