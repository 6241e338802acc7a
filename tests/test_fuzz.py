"""A seeded fuzz of the front door: config files, letter files and via-point files, mutated.

Each case takes a good file, applies a few seeded mutations (a deleted key, a wrong type, NaN or inf, a huge or
negative number, a key moved to the wrong level, a typo, binary junk, a truncated or corrupted text) and runs the
command line in-process on it. Whatever the file holds: no traceback, the exit code is 0, 1 or 2, and exit 2 prints
exactly one line ``fibo-qp: error: ...``. Nothing is simulated: config and letter files go through ``fibo-qp plan``
and ``fibo-qp letters``, via-point files through ``fibo-qp run`` up to the end of its preflight and timing.
"""

from __future__ import annotations

import copy
import functools
import math
import random
import warnings
from pathlib import Path
from typing import Any

import pytest
import yaml

import fibo_qp.api
from fibo_qp.cli import main
from fibo_qp.config import DEFAULTS_PATH
from fibo_qp.robot import Robot
from fibo_qp.text.glyphs import LETTERS_DIR

N_CONFIG, N_LETTERS, N_VIA = 140, 100, 80
"""Cases per kind of file (seeds 0..N-1): a few hundred in all, a few seconds each kind."""

JUNK_VALUES: list[Any] = [
    None,
    True,
    "",
    "fast",
    "1e3",
    [],
    {},
    [1, 2],
    [[1.0]],
    [0.1, "x", 0.3],
    {"a": 1},
    float("nan"),
    float("inf"),
    -float("inf"),
    1e308,
    -1e308,
    1e-308,
    0,
    -1,
    -0.5,
    10**30,
    2**63,
    0.0,
]


class Prepared(Exception):
    """Raised in place of the simulation: the preflight and timing are done, nothing needs to move."""


@pytest.fixture(autouse=True)
def _no_simulation_and_one_model_compile(monkeypatch: pytest.MonkeyPatch) -> None:
    """``run`` stops before simulating; each robot's MJCF is compiled once (it is not what is fuzzed)."""

    def prepared(*args: object, **kwargs: object) -> None:
        raise Prepared

    monkeypatch.setattr(fibo_qp.api, "run_job", prepared)
    monkeypatch.setattr(Robot, "load", classmethod(_cached_robot))


@functools.cache
def _robot(name: str, models_dir: Path) -> Robot:
    return _ORIGINAL_LOAD(name, models_dir)


_ORIGINAL_LOAD = Robot.load


def _cached_robot(cls: type[Robot], name: str = "lab_arm", models_dir: Path | None = None) -> Robot:
    from fibo_qp.robot import MODELS_DIR

    return _robot(name, models_dir or MODELS_DIR)


# --- mutations ----------------------------------------------------------------------------------------------------
def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key / index path into a nested document."""
    out: list[tuple[Any, ...]] = []
    if isinstance(doc, dict):
        items: list[tuple[Any, Any]] = list(doc.items())
    elif isinstance(doc, list):
        items = list(enumerate(doc))
    else:
        return out
    for key, value in items:
        out.append((*prefix, key))
        out.extend(_paths(value, (*prefix, key)))
    return out


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _parent(doc: Any, path: tuple[Any, ...]) -> Any:
    for key in path[:-1]:
        doc = doc[key]
    return doc


def _mutate(doc: Any, rng: random.Random) -> Any:
    """One structural mutation of a parsed document (returns the new document)."""
    paths = _paths(doc)
    if not paths:
        return rng.choice(JUNK_VALUES)
    numbers = [p for p in paths if _is_number(_parent(doc, p)[p[-1]])]
    if numbers and rng.random() < 0.5:  # a bad or extreme number where a number belongs
        path = rng.choice(numbers)
        parent, key = _parent(doc, path), path[-1]
        x = parent[key]
        parent[key] = rng.choice(
            [float("nan"), float("inf"), -float("inf"), -x, 0, x * 1e6, x * 1e300, x * 1e-12, x + 1e-3, x + 0.05]
        )
        return doc
    path = rng.choice(paths)
    parent, key = _parent(doc, path), path[-1]
    op = rng.randrange(7)
    if op == 0:  # delete a key (or a list entry)
        del parent[key]
    elif op == 1:  # a wrong type or a bad number
        parent[key] = copy.deepcopy(rng.choice(JUNK_VALUES))
    elif op == 2 and isinstance(parent, list) and len(parent) > 1:  # a list entry dropped
        del parent[rng.randrange(len(parent))]
    elif op == 3 and isinstance(doc, dict):  # the wrong level: a leaf at the top, or a section inside a section
        doc[str(key)] = copy.deepcopy(parent[key])
    elif op == 4:  # wrap in a list or a mapping
        parent[key] = [parent[key]] if rng.random() < 0.5 else {"value": parent[key]}
    elif op == 5 and isinstance(parent, dict):  # a typo in a key
        parent[f"{key}x"] = parent.pop(key)
    else:  # a list entry repeated, or a number nudged
        if isinstance(parent, list):
            parent.insert(int(key), copy.deepcopy(parent[key]))
        else:
            parent[key] = rng.choice(JUNK_VALUES)
    return doc


def _text_of(doc: Any, rng: random.Random) -> bytes:
    """The document as YAML, sometimes corrupted as bytes (binary junk, truncation, a byte flipped)."""
    text = yaml.safe_dump(doc, sort_keys=False).encode()
    kind = rng.randrange(16)
    if kind == 0:
        return bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200)))
    if kind == 1:
        return text[: rng.randrange(len(text) + 1)]
    if kind == 2 and text:
        i = rng.randrange(len(text))
        return text[:i] + bytes([rng.randrange(256)]) + text[i + 1 :]
    if kind == 3:
        return text.replace(b": ", b":\t", 1)
    return text


def _mutated(base: Any, seed: int) -> bytes:
    rng = random.Random(seed)
    doc = copy.deepcopy(base)
    for _ in range(rng.randint(1, 3)):
        doc = _mutate(doc, rng)
    return _text_of(doc, rng)


_LAST_ERROR = [""]


def _check(argv: list[str], capsys: pytest.CaptureFixture[str]) -> int:
    """Run the command line; the exit code, having checked the promise on what it printed."""
    with warnings.catch_warnings(record=True) as caught:  # a warning would be a second line on stderr
        warnings.simplefilter("always")
        try:
            code = main(argv)
        except Prepared:
            code = 0
    assert not caught, [str(w.message) for w in caught]
    err = capsys.readouterr().err
    _LAST_ERROR[0] = err
    assert "Traceback" not in err
    assert code in (0, 1, 2), (code, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("fibo-qp: error: "), err
    return code


# --- the three kinds of file --------------------------------------------------------------------------------------
def _defaults() -> dict[str, Any]:
    return yaml.safe_load(DEFAULTS_PATH.read_text())


@pytest.mark.parametrize("seed", range(N_CONFIG))
def test_fuzz_config(seed: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = tmp_path / "cfg.yaml"
    cfg.write_bytes(_mutated(_defaults(), seed))
    # A text that draws nothing: the whole config is read, validated and checked against the robot, in milliseconds.
    argv = ["--config", str(cfg), "--out", str(tmp_path / "p.yaml")]
    _check(["plan", " ", *argv], capsys)
    valid = "draws nothing" in _LAST_ERROR[0]
    if valid and seed % 3 == 0:  # a valid config with extreme values: through layout, preflight and timing too
        _check(["plan", "L", *argv], capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) in (["cfg.yaml"], ["cfg.yaml", "p.yaml"])


@pytest.mark.parametrize("seed", range(N_LETTERS))
def test_fuzz_letters(seed: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from fibo_qp.canvas import Canvas
    from fibo_qp.config import default_section
    from fibo_qp.errors import FiboQPError
    from fibo_qp.planning.plan import build_plan
    from fibo_qp.text.layout import layout, load_glyphs

    name = ["B", "O", "I", "space"][seed % 4]
    base = yaml.safe_load((LETTERS_DIR / f"{name}.yaml").read_text())
    folder = tmp_path / "glyphs"
    folder.mkdir()
    (folder / f"{name}.yaml").write_bytes(_mutated(base, seed))
    if _check(["letters", "--letters", str(folder)], capsys) == 0:
        # It loads: laying it out and planning its moves must fail, if at all, with a FiboQPError (exit 2).
        canvas = Canvas.from_config(default_section("canvas"), "defaults")
        char = " " if name == "space" else name
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                strokes = layout(f"{char}I", load_glyphs([LETTERS_DIR, folder]), canvas)
                build_plan(strokes, canvas.normal, canvas.lift, canvas.origin + 0.05 * canvas.normal)
            except FiboQPError as exc:
                assert str(exc) and "\n" not in str(exc)
        assert not caught, [str(w.message) for w in caught]


VIA_BASE: dict[str, Any] = {
    "format": "fibo_qp/via-points/1",
    "text": "fuzz",
    "robot": "lab_arm",
    "moves": [
        {"kind": "travel", "to": [0.16, -0.02, 0.01], "duration": 1.0},
        {"kind": "lower", "to": [0.16, -0.02, 0.0]},
        {
            "kind": "draw",
            "letter": "C",
            "stroke": 0,
            "path": [[0.16, 0.0, 0.0], {"arc": {"via": [0.17, 0.01, 0.0], "to": [0.18, 0.0, 0.0]}}],
            "to": [0.18, 0.0, 0.0],
            "pen_down": True,
        },
        {"kind": "raise", "to": [0.18, 0.0, 0.01], "duration": 0.5},
    ],
}


@pytest.mark.parametrize("seed", range(N_VIA))
def test_fuzz_via_points(seed: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan = tmp_path / "via.yaml"
    plan.write_bytes(_mutated(VIA_BASE, seed))
    _check(["run", str(plan), "--out", str(tmp_path / "out")], capsys)
    assert not (tmp_path / "out").exists()


def test_the_mutator_is_deterministic_and_varied() -> None:
    """The same seed gives the same file; different seeds give many different files, valid and not."""
    assert _mutated(VIA_BASE, 7) == _mutated(VIA_BASE, 7)
    texts = {_mutated(_defaults(), s) for s in range(50)}
    assert len(texts) >= 45
    assert any(b"nan" in t for t in texts) and any(b"inf" in t for t in texts)
    assert not math.isnan(VIA_BASE["moves"][0]["duration"])  # the base is never mutated in place


# Cases the fuzz found (each was a traceback), kept as plain regression tests.
FOUND = [
    ("plan", "canvas:\n  origin: [1.9e+299, -0.065, 0.0]\n", "too large"),  # OverflowError in the grid
    ("plan", "canvas:\n  lift: 1.0e+298\n", "too large"),
    ("plan", "canvas:\n  origin: [1.0e+8, -0.065, 0.0]\n", "out of reach"),
    ("plan", "trajectory:\n  travel_speed: 2.0e-13\n", "over 3600 s"),  # MemoryError: 9 TiB of check times
    ("plan", "trajectory:\n  joint_limit_margin: 9.0e-13\n", "over 3600 s"),
    ("run", "moves:\n  - {kind: travel, to: [1.6e+299, -0.02, 0.01]}\n", "too far"),
    ("run", "moves:\n  - {kind: travel, to: [1.0e+8, -0.02, 0.01]}\n", "out of reach"),
    ("run", "moves:\n  - {kind: travel, to: [0.16, -0.02, 0.01], duration: 1.0e+300}\n", "over 3600 s"),
]


@pytest.mark.parametrize(("command", "text", "fragment"), FOUND)
def test_fuzz_findings(
    command: str, text: str, fragment: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "file.yaml"
    if command == "plan":
        path.write_text(text)
        argv = ["plan", "L", "--config", str(path), "--out", str(tmp_path / "p.yaml")]
    else:
        path.write_text(text + "  - {kind: home, to: [0.1502505723, 0.0, 0.0804021099]}\n")
        argv = ["run", str(path), "--out", str(tmp_path / "o")]
    assert _check(argv, capsys) == 2
    assert fragment in _LAST_ERROR[0], _LAST_ERROR[0]
