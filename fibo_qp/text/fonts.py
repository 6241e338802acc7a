"""Fonts: the repository's ``letters/`` (``fibo``, the default) or any Hershey font, with the user's letter files.

``--font NAME`` (config ``text.font``) picks the font; ``--letters DIR`` adds or replaces glyphs over it
(docs/fonts.md). :func:`font_having` names a font that has a character, for the error about a missing one.
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from pathlib import Path

from fibo_qp.errors import LetterError
from fibo_qp.text.glyphs import LETTERS_DIR, Glyph, glyph_for, load_glyphs
from fibo_qp.text.hershey import hershey_font_names, hershey_glyphs

FIBO = "fibo"
"""The repository's own font, the letter files of ``letters/``."""
SUGGESTED = (FIBO, "futural", "rowmans", "timesr", "scripts", "greek", "cyrillic", "symbolic", "mathlow")
"""The order in which fonts are suggested for a character the chosen font lacks."""


def font_names() -> list[str]:
    """Every font that ``--font`` accepts: ``fibo``, then the Hershey fonts."""
    return [FIBO, *hershey_font_names()]


def load_font(name: str = FIBO, letters_dirs: Sequence[Path | str] = ()) -> dict[str, Glyph]:
    """The glyphs of font ``name``, with those of ``letters_dirs`` added or replacing them.

    Args:
        name: ``fibo`` or the name of a Hershey font (:func:`font_names`).
        letters_dirs: Folders of letter files (``--letters DIR``), in order.

    Raises:
        LetterError: An unknown font (the message lists them), or a bad letter folder or file.
    """
    if name == FIBO:
        return load_glyphs([LETTERS_DIR, *letters_dirs])
    names = font_names()
    if name not in names:
        close = difflib.get_close_matches(name, names, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise LetterError(f"--font {name!r}: unknown font{hint}; the fonts are: {', '.join(names)}")
    glyphs = dict(hershey_glyphs(name))
    if letters_dirs:
        glyphs.update(load_glyphs(list(letters_dirs)))
    return dict(sorted(glyphs.items()))


def font_having(char: str, exclude: str = "") -> str | None:
    """A font other than ``exclude`` that has a glyph for ``char`` (suggested fonts first), or None."""
    others = [f for f in font_names() if f not in SUGGESTED]
    for name in [*SUGGESTED, *others]:
        if name == exclude:
            continue
        try:
            if glyph_for(char, load_font(name)) is not None:
                return name
        except LetterError:
            continue
    return None
