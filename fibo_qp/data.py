"""Where the package's data folders are: the robot models, the letter files and the benchmark scripts.

The repository keeps them at its top (``models/``, ``letters/``, ``benchmarks/``). A wheel carries them inside the
package (``fibo_qp/models``, ``fibo_qp/letters``, ``fibo_qp/benchmarks``: the build maps them there, see
``hatch_build.py``); an editable install or a checkout on ``PYTHONPATH`` reads the repository's own folders.
:func:`data_dir` looks in the package first, then beside it.
"""

from __future__ import annotations

from pathlib import Path

FOLDERS = ("models", "letters", "benchmarks")
"""The data folders the package looks up."""

PACKAGE_DIR = Path(__file__).resolve().parent
"""The folder of the imported ``fibo_qp`` package."""


def candidates(name: str) -> tuple[Path, Path]:
    """The places looked at for the data folder ``name``, in order: inside the package, then beside it.

    Raises:
        ValueError: ``name`` is not one of :data:`FOLDERS`.
    """
    if name not in FOLDERS:
        raise ValueError(f"data folder must be one of {FOLDERS}, not {name!r}")
    return PACKAGE_DIR / name, PACKAGE_DIR.parent / name


def data_dir(name: str) -> Path:
    """The data folder ``name`` (``"models"``, ``"letters"`` or ``"benchmarks"``) of this installation.

    Returns:
        The first of :func:`candidates` that is a folder; if neither is (a broken installation), the one inside the
        package, so that the error raised where it is read names the place it was expected.
    """
    inside, beside = candidates(name)
    if inside.is_dir():
        return inside
    if beside.is_dir():
        return beside
    return inside
