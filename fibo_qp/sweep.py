"""``fibo-qp sweep``: draw one text under every combination of some config values, in parallel processes.

Each ``--set KEY=V1,V2,...`` names a config key in dotted form (``tracker.kp``, ``ik.plane_cost``) and its values in
YAML (``--set tracker.kp=[5,5,5],[10,10,10]`` sweeps per-joint gains). Every combination of the values is drawn as
:func:`fibo_qp.draw` draws it (the same config layers: defaults, the robot's, ``--config``, then the swept values on
top), in worker processes (:class:`concurrent.futures.ProcessPoolExecutor`), without pictures. Every combination's
config is checked before any worker starts: an unknown key or a bad value is one error naming the key.

``DIR/sweep.csv`` has one row per combination (in the order of the product of the values): the swept keys, then
:data:`FIGURES`, floats written as ``repr`` (full precision); a combination that cannot be drawn (its text out of
reach, say) has ``ok`` False and empty figures. ``DIR/sweep.png`` plots every figure against the swept values
(:mod:`fibo_qp.viz.sweep_plot`). Formats: docs/sweep.md.
"""

from __future__ import annotations

import csv
import difflib
import itertools
import json
import multiprocessing
import os
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from fibo_qp.config import SPEC, load_config, merge, read_yaml, validate
from fibo_qp.errors import ConfigError

FIGURES = (
    "ok",
    "duration_s",
    "pen_down_s",
    "max_path_error_mm",
    "rms_path_error_mm",
    "max_off_plane_mm",
    "ik_step_us_median",
    "real_time_factor",
)
"""The columns after the swept keys: figures of ``report.json`` (``ik_step_us_median`` is its ``ik_step_us.median``)."""
DETERMINISTIC = FIGURES[:6]
"""The figures that repeat exactly from run to run (the others are timings of this machine)."""


@dataclass(frozen=True)
class Sweep:
    """What to sweep.

    Attributes:
        text: The text drawn.
        keys: The swept config keys, dotted (``tracker.kp``), in the order given.
        values: Each key's values, parsed YAML.
        config: The user's config: a YAML file (``--config``), a mapping, or None.
        robot: A model folder's name, or None (the config's).
    """

    text: str
    keys: tuple[str, ...]
    values: tuple[tuple[Any, ...], ...]
    config: Path | Mapping[str, Any] | None = None
    robot: str | None = None

    def combinations(self) -> list[tuple[Any, ...]]:
        """Every combination of the values, the last key varying fastest."""
        return list(itertools.product(*self.values))

    def overrides(self, combination: Sequence[Any]) -> dict[str, Any]:
        """One combination as a nested config mapping, e.g. ``{"tracker": {"kp": 5.0}}``."""
        out: dict[str, Any] = {}
        for key, value in zip(self.keys, combination, strict=True):
            *sections, leaf = key.split(".")
            node = out
            for section in sections:
                node = node.setdefault(section, {})
            node[leaf] = value
        return out

    def user_config(self, combination: Sequence[Any]) -> dict[str, Any]:
        """The config mapping a single ``draw`` of this combination takes: ``--config``'s, the swept values over it."""
        base = read_yaml(self.config) if isinstance(self.config, Path) else dict(self.config or {})
        return merge(base, self.overrides(combination))


def parse_set(spec: str) -> tuple[str, tuple[Any, ...]]:
    """Parse one ``--set KEY=V1,V2,...``: the dotted key and its values (YAML, as a flow sequence).

    Raises:
        ConfigError: No ``=``, an unknown key (the closest one suggested), or values that are not YAML.
    """
    key, sep, text = spec.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"--set {spec}: give KEY=V1,V2,... (e.g. --set tracker.kp=5,10,20)")
    if key not in SPEC:
        near = difflib.get_close_matches(key, sorted(SPEC), n=1, cutoff=0.5)
        hint = f"; did you mean '{near[0]}'?" if near else "; fibo-qp config lists the keys"
        raise ConfigError(f"--set {key}: unknown config key{hint}")
    try:
        values = yaml.safe_load(f"[{text}]")
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(f"--set {key}={text}: values are not YAML ({problem}); write them as V1,V2,...") from None
    if not values or any(v is None for v in values):
        raise ConfigError(f"--set {key}={text}: give one value or more, separated by commas")
    return key, tuple(values)


def make_sweep(
    text: str, sets: Sequence[str], config: Path | Mapping[str, Any] | None = None, robot: str | None = None
) -> Sweep:
    """A :class:`Sweep` from ``--set`` arguments, every combination's config checked.

    Raises:
        ConfigError: A ``--set`` is malformed, names an unknown key or one twice, or a combination's config is not
            valid (the message names the key and the value); also the ``--config`` file's own errors.
    """
    from fibo_qp.planning.prepare import setup

    parsed = [parse_set(s) for s in sets]
    if not parsed:
        raise ConfigError("sweep: give at least one --set KEY=V1,V2,...")
    keys = [k for k, _ in parsed]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise ConfigError(f"--set {twice[0]}: given twice; give all its values in one --set")
    sweep = Sweep(text, tuple(keys), tuple(v for _, v in parsed), config, robot)
    cli = {"robot": robot} if robot is not None else {}
    load_config(config, cli)  # the --config file's own errors name the file
    for combination in sweep.combinations():
        overrides = sweep.overrides(combination)
        validate(overrides, "--set")
        try:
            setup(sweep.user_config(combination), cli)  # what needs the robot too (per-joint gains, faults)
        except ConfigError as exc:
            shown = ", ".join(f"{k}={_text(v)}" for k, v in zip(keys, combination, strict=True))
            raise ConfigError(f"--set {shown}: {exc}") from None
    return sweep


def _text(value: Any) -> str:
    """A swept value as a CSV cell: strings as they are, anything else as JSON (floats at full precision)."""
    return value if isinstance(value, str) else json.dumps(value)


def _draw_one(text: str, config: dict[str, Any], robot: str | None) -> dict[str, Any] | str:
    """One combination, in a worker: its figures, or the error that stopped it (one line)."""
    from fibo_qp.api import draw
    from fibo_qp.errors import FiboQPError

    try:
        report = draw(text, config=config, robot=robot).report
    except FiboQPError as exc:
        return str(exc).replace("\n", " ")
    out = {name: report[name] for name in FIGURES if name in report}
    out["ok"] = bool(report.ok)
    out["ik_step_us_median"] = report.ik_step_us["median"]
    out["final_state"] = report.final_state  # for the plot: a run that did not finish has no figures to show
    return out


def _init_worker() -> None:
    from fibo_qp.viz.gl import import_mujoco_without_gl

    import_mujoco_without_gl()  # workers draw no pictures


def run_sweep(
    sweep: Sweep, workers: int | None = None, progress: Callable[[int], None] | None = None
) -> list[dict[str, Any] | str]:
    """Draw every combination in ``workers`` processes (default: the number of cores).

    Args:
        sweep: What to sweep (from :func:`make_sweep`, which checked it).
        workers: Worker processes (at most the number of combinations).
        progress: Called with the number of combinations done, as each finishes.

    Returns:
        Per combination, in order: its figures (:data:`FIGURES`), or the error that stopped it.
    """
    combos = sweep.combinations()
    n = max(1, min(workers or os.cpu_count() or 1, len(combos)))
    results: list[dict[str, Any] | str] = [""] * len(combos)
    context = multiprocessing.get_context("spawn")  # a fresh interpreter: no state or threads forked along
    with ProcessPoolExecutor(max_workers=n, mp_context=context, initializer=_init_worker) as pool:
        futures = {
            pool.submit(_draw_one, sweep.text, sweep.user_config(c), sweep.robot): i for i, c in enumerate(combos)
        }
        for done, future in enumerate(as_completed(futures), start=1):
            results[futures[future]] = future.result()
            if progress is not None:
                progress(done)
    return results


def write_csv(sweep: Sweep, results: Sequence[dict[str, Any] | str], path: Path) -> None:
    """``sweep.csv``: the swept keys, then :data:`FIGURES`; floats as ``repr``, a failed combination's figures empty."""
    with Path(path).open("w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow([*sweep.keys, *FIGURES])
        for combination, result in zip(sweep.combinations(), results, strict=True):
            cells = [_text(v) for v in combination]
            if isinstance(result, str):
                cells += ["False", *([""] * (len(FIGURES) - 1))]
            else:
                cells += [
                    repr(result[name]) if isinstance(result[name], float) else str(result[name]) for name in FIGURES
                ]
            writer.writerow(cells)


def save(sweep: Sweep, results: Sequence[dict[str, Any] | str], out_dir: Path) -> Path:
    """Write ``sweep.csv`` and ``sweep.png`` into ``out_dir`` all at once (a temporary folder beside it, moved in)."""
    from fibo_qp.record.outputs import check_writable
    from fibo_qp.viz.sweep_plot import render_sweep

    check_writable(out_dir)
    out_dir = out_dir.resolve()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        write_csv(sweep, results, tmp / "sweep.csv")
        render_sweep(sweep.keys, sweep.combinations(), results, tmp / "sweep.png")
        out_dir.mkdir(exist_ok=True)
        for f in sorted(tmp.iterdir()):
            os.replace(f, out_dir / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out_dir
