"""The Python API: what ``fibo-qp draw`` and ``fibo-qp run`` do, from a script or a notebook.

::

    import fibo_qp

    drawing = fibo_qp.draw("FIBO", config={"tracker": {"kp": 30.0}})
    drawing.report.max_path_error_mm        # every key of report.json is an attribute
    drawing.trace["q_joint_1"]              # every column of trace.csv, as a numpy array
    drawing.save("out/fibo")                # trace.csv, strokes.json, report.json, drawing.png, plots.png

The command line is a thin layer over these functions (docs/python-api.md).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fibo_qp.analysis.report import Report, build_report
from fibo_qp.planning.prepare import Job, prepare
from fibo_qp.record.outputs import check_writable, write_outputs
from fibo_qp.record.recorder import write_trace_csv
from fibo_qp.record.trace import Trace
from fibo_qp.sim.loop import SimResult
from fibo_qp.sim.runner import simulate
from fibo_qp.strokes import Strokes

ConfigArg = str | Path | Mapping[str, Any] | None
"""A config: the path of a YAML file merged over the defaults (like ``--config``), or a mapping merged alike."""


class Drawing:
    """A finished run: the job that was prepared, what the simulation recorded, and its limit report.

    Attributes:
        job: The prepared job (config, robot, canvas, strokes, timed moves).
        result: The simulation's result (the trace as a :class:`~fibo_qp.record.trace.Trace`, timings, state).
        report: The limit report (``report.json``'s keys as attributes; ``to_dict()``).
        strokes: What was meant to be drawn (``strokes.json``).
    """

    def __init__(self, job: Job, result: SimResult):
        self.job = job
        self.result = result
        self.strokes: Strokes = job.drawing_strokes()
        self.report: Report = build_report(job, result)
        self._columns: dict[str, np.ndarray] | None = None

    @property
    def trace(self) -> dict[str, np.ndarray]:
        """Every column of ``trace.csv`` by name (``t``, ``state``, ``q_<joint>``, ``px``, ...), 1-D arrays."""
        if self._columns is None:
            self._columns = self.result.trace.columns()
        return self._columns

    @property
    def ok(self) -> bool:
        """True when the drawing finished with no violation of the report's budgets."""
        return bool(self.report.ok)

    def save(
        self,
        out_dir: str | Path,
        *,
        pictures: bool = True,
        video: bool = False,
        video_speed: float = 1.0,
        progress: Callable[[str], None] | None = None,
    ) -> Path:
        """Write the outputs into ``out_dir`` (docs/outputs.md), all at once; returns the folder.

        Args:
            out_dir: The folder (created if needed; the files of an earlier run there are replaced).
            pictures: Also write ``drawing.png`` and ``plots.png``.
            video: Also write ``video.mp4`` (needs offscreen OpenGL: EGL or OSMesa).
            video_speed: The video plays this many times faster than real time.
            progress: Called with the name of each file as it is written.

        Raises:
            FiboQPError: The folder cannot be written, or the video cannot be rendered.
        """
        out = Path(out_dir)
        check_writable(out)
        trace, strokes = self.result.trace, self.strokes

        def write(folder: Path) -> None:
            write_trace_csv(trace, folder / "trace.csv")
            strokes.write(folder / "strokes.json")
            (folder / "report.json").write_text(json.dumps(self.report.to_dict(), indent=2) + "\n")
            if pictures:
                from fibo_qp.viz.render import render_drawing, render_plots

                render_drawing(trace, strokes, folder / "drawing.png")
                render_plots(trace, strokes, folder / "plots.png")
            if video:
                from fibo_qp.viz.video import render_video

                render_video(self.job.robot, trace, strokes, folder / "video.mp4", speed=video_speed)

        write_outputs(out, write)
        return out

    def __repr__(self) -> str:
        return f"Drawing({self.job.text!r}, {self.report!r})"


def _overrides(robot: str | None, ik: str | None, font: str | None) -> dict[str, Any]:
    overrides: dict[str, Any] = {}
    if robot is not None:
        overrides["robot"] = robot
    if ik is not None:
        overrides["ik"] = {"backend": ik}
    if font is not None:
        overrides["text"] = {"font": font}
    return overrides


def _config(config: ConfigArg) -> Path | Mapping[str, Any] | None:
    return Path(config) if isinstance(config, (str, Path)) else config


def _letters(letters: str | Path | Sequence[str | Path] | None) -> list[Path] | None:
    if letters is None:
        return None
    if isinstance(letters, (str, Path)):
        return [Path(letters)]
    return [Path(p) for p in letters]


def run_job(job: Job, progress: Callable[[float], None] | None = None) -> Drawing:
    """Simulate a prepared job and report on it."""
    return Drawing(job, simulate(job, progress))


def draw(
    text: str,
    *,
    config: ConfigArg = None,
    robot: str | None = None,
    ik: str | None = None,
    font: str | None = None,
    letters: str | Path | Sequence[str | Path] | None = None,
    progress: Callable[[float], None] | None = None,
) -> Drawing:
    """Draw ``text``, as ``fibo-qp draw TEXT`` does.

    Args:
        text: The text (a newline starts a new line where the font and canvas allow it).
        config: A YAML file or a mapping merged over the defaults (and the robot's own config).
        robot: A model folder's name (default: the config's, ``lab_arm``).
        ik: ``"qp"`` or ``"analytic"`` (default: the config's, ``qp``).
        font: A font name (default: the config's ``text.font``).
        letters: Folders of glyph files that add or replace glyphs.
        progress: Called now and then with the simulated time [s].

    Raises:
        FiboQPError: Bad config, letters or robot, or text out of reach (all before anything moves).
    """
    job = prepare(text, _config(config), _letters(letters), _overrides(robot, ik, font))
    return run_job(job, progress)


def run_file(
    path: str | Path,
    *,
    config: ConfigArg = None,
    robot: str | None = None,
    ik: str | None = None,
    progress: Callable[[float], None] | None = None,
) -> Drawing:
    """Execute a via-point file (the project's or one of the lab's), as ``fibo-qp run FILE`` does
    (docs/via-points.md)."""
    from fibo_qp.planning.labjob import prepare_file

    job = prepare_file(Path(path), _config(config), _overrides(robot, ik, None))
    return run_job(job, progress)


__all__ = ["Drawing", "Report", "Trace", "draw", "run_file", "run_job"]
