"""Writing a run's outputs all at once: into a temporary folder beside ``--out``, moved in when all are written.

A failure (or SIGTERM, or Ctrl-C) while writing never leaves half an output behind. The folder keeps a small
manifest, ``.fibo-qp-outputs``, of the files the last run wrote there: the files of an earlier run that this one
does not write are removed, so that a folder never mixes two runs, and no other file is ever touched (a user's
own ``video.mp4`` in ``--out .`` stays). A temporary folder holds a marker file, so that one left by a killed run
(``kill -9``) is recognised, and removed, by the next run into the same ``--out``.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from fibo_qp.errors import ConfigError

MANIFEST = ".fibo-qp-outputs"
"""The file, in ``--out``, that lists (one name a line) the files the last run wrote there."""
MARKER = ".fibo-qp-partial"
"""The file, in a temporary folder, that marks it as fibo-qp's; it holds the writing process's id."""

OUTPUT_FILES = ("trace.csv", "strokes.json", "report.json", "drawing.png", "plots.png", "video.mp4")
"""The files ``draw`` and ``run`` may write."""


def _nearest_existing(path: Path) -> Path:
    parent = path
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    return parent


def _probe(folder: Path, out_dir: Path) -> None:
    """Create and remove a temporary folder in ``folder``: the only sure test that it can be written."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".fibo-qp-probe.", dir=folder))
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ConfigError(f"--out {out_dir}: cannot write in {folder} ({reason}); choose a writable folder") from None


def check_writable(out_dir: Path) -> None:
    """Fail early (before simulating) when ``out_dir`` cannot be created or written.

    Both places are probed: the folder the outputs are moved into (or, if it does not exist yet, its nearest
    existing ancestor) and the one beside it where they are first written.

    Raises:
        ConfigError: The folder (or its parent) is not writable, or is a file, or the path is empty.
    """
    if not str(out_dir):
        raise ConfigError("--out: an empty path; give a folder, e.g. --out out/fibo")
    out_dir = Path(os.path.abspath(out_dir))
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--out {out_dir}: is a file, not a folder; give a folder path")
    places = [_nearest_existing(out_dir.parent)]
    if out_dir.is_dir():
        places.append(out_dir)
    for place in places:
        if not place.is_dir():
            raise ConfigError(f"--out {out_dir}: {place} is a file, not a folder; give a folder path")
        _probe(place, out_dir)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # someone else's process (or a number we cannot test): leave its folder alone
    return True


def remove_leftovers(out_dir: Path) -> list[Path]:
    """Remove the temporary folders that earlier, killed fibo-qp runs into ``out_dir`` left beside it.

    A folder is removed only when it is named ``.<name of out_dir>.*``, is a real folder (not a link), holds
    :data:`MARKER`, and the process named in it is gone. Returns the folders removed.
    """
    out_dir = Path(os.path.abspath(out_dir))
    removed: list[Path] = []
    if not out_dir.parent.is_dir():
        return removed
    for cand in out_dir.parent.glob(f".{out_dir.name}.*"):
        marker = cand / MARKER
        if cand.is_symlink() or not cand.is_dir() or not marker.is_file() or marker.is_symlink():
            continue
        try:
            pid = int(marker.read_text().split()[-1])
        except (OSError, ValueError, IndexError):
            continue
        if pid == os.getpid() or _alive(pid):
            continue
        shutil.rmtree(cand, ignore_errors=True)
        removed.append(cand)
    return removed


def _manifest(out_dir: Path) -> list[str]:
    try:
        lines = (out_dir / MANIFEST).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return []
    return [n for n in (x.strip() for x in lines) if n and n == Path(n).name and n not in (".", "..", MANIFEST)]


def write_outputs(out_dir: Path, write: Callable[[Path], None]) -> None:
    """Write a run's files into ``out_dir`` all at once: ``write(folder)`` writes them into a temporary folder."""
    out_dir = Path(os.path.abspath(out_dir))
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    remove_leftovers(out_dir)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        (tmp / MARKER).write_text(f"fibo-qp {os.getpid()}\n")
        write(tmp)
        (tmp / MARKER).unlink()
        out_dir.mkdir(exist_ok=True)
        written = sorted(f.name for f in tmp.iterdir())
        for name in _manifest(out_dir):
            stale = out_dir / name
            if name not in written and stale.is_file() and not stale.is_symlink():
                stale.unlink()  # an earlier run's, which would not match this one
        (tmp / MANIFEST).write_text("".join(f"{n}\n" for n in written))
        for f in sorted(tmp.iterdir()):
            os.replace(f, out_dir / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
