"""Writing a run's outputs all at once: into a temporary folder beside ``--out``, moved in when all are written.

A failure while writing never leaves half an output behind, and the files of an earlier run that this one does
not write are removed, so that a folder never mixes two runs.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from fibo_qp.errors import ConfigError


def check_writable(out_dir: Path) -> None:
    """Fail early (before simulating) when ``out_dir`` cannot be created or written.

    Raises:
        ConfigError: The folder (or its parent) is not writable, or is a file.
    """
    parent = out_dir if out_dir.exists() else out_dir.parent
    while not parent.exists():
        parent = parent.parent
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--out {out_dir}: is a file, not a folder; give a folder path")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f"--out {out_dir}: cannot write in {parent}; choose a writable folder")


OUTPUT_FILES = ("trace.csv", "strokes.json", "report.json", "drawing.png", "plots.png", "video.mp4")
"""The files ``draw`` and ``run`` write; those an earlier run left and this one does not write are removed."""


def write_outputs(out_dir: Path, write: Callable[[Path], None]) -> None:
    """Write a run's files into ``out_dir`` all at once: ``write(folder)`` writes them into a temporary folder."""
    out_dir = out_dir.resolve()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        write(tmp)
        out_dir.mkdir(exist_ok=True)
        written = {f.name for f in tmp.iterdir()}
        for name in OUTPUT_FILES:
            if name not in written and (out_dir / name).is_file():
                (out_dir / name).unlink()  # an earlier run's, which would not match this one
        for f in sorted(tmp.iterdir()):
            os.replace(f, out_dir / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
