"""Polyline glyphs like a Hershey font's: curves approximated by straight segments turning 12-30° at each vertex.

``write_letters(folder)`` writes C, D, O, S and U as letter files (the format of ``letters/``) into ``folder``, to
be passed as ``--letters`` (or ``prepare(..., letters_dirs=[folder])``); they replace the repository's own glyphs of
those letters, which are drawn with true arcs. :data:`TEXT` is the text the benchmark and the tests draw with them.
"""

from __future__ import annotations

import math
from pathlib import Path

import yaml

TEXT = "COUSDC"  # C twice: two strokes share one label (letter, stroke)


def _arc(cx: float, cy: float, r: float, a0: float, a1: float, step_deg: float) -> list[list[float]]:
    """Vertices on a circle from angle a0 to a1 [deg] (either direction), about ``step_deg`` apart."""
    n = max(1, round(abs(a1 - a0) / step_deg))
    return [
        [
            round(cx + r * math.cos(math.radians(a0 + (a1 - a0) * k / n)), 6),
            round(cy + r * math.sin(math.radians(a0 + (a1 - a0) * k / n)), 6),
        ]
        for k in range(n + 1)
    ]


GLYPHS = {
    "C": (0.9, [_arc(0.5, 0.5, 0.5, 45, 315, 20)]),
    "O": (1.05, [_arc(0.5, 0.5, 0.5, 90, 450, 15)]),
    "U": (0.85, [[[0, 1], *_arc(0.375, 0.375, 0.375, 180, 360, 12), [0.75, 1]]]),
    "S": (0.75, [[*_arc(0.36, 0.76, 0.24, 30, 270, 18), *_arc(0.36, 0.24, 0.26, 90, -150, 25)[1:]]]),
    "D": (0.8, [[[0, 0], [0, 1], [0.25, 1], *_arc(0.25, 0.5, 0.5, 90, -90, 30)[1:], [0, 0]]]),
}


def write_letters(folder: Path) -> str:
    """Write the glyphs into ``folder`` (created if needed) and return :data:`TEXT`."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, (advance, strokes) in GLYPHS.items():
        doc = {"name": name, "advance": advance, "strokes": strokes}
        (folder / f"{name}.yaml").write_text(yaml.safe_dump(doc, default_flow_style=None), encoding="utf-8")
    return TEXT
