"""Pictures of a run, built from its trace and strokes after the simulation has finished.

- :func:`render_drawing` writes ``drawing.png`` (:mod:`fibo_qp.viz.drawing`): the ink over the intended strokes in
  the canvas frame [mm], coloured by path error on a scale that fits the run, and the path error along the drawing.
- :func:`render_plots` writes ``plots.png`` (:mod:`fibo_qp.viz.plots`): joint velocities and accelerations against
  their limits, range use, joint, pen and pen-axis errors, and the scheduler's state, over time.

Figures are laid out by hand (no layout engine) and drawn on matplotlib's Agg canvas without pyplot, so no display
is needed; long time series are drawn as their min/max per pixel column.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from fibo_qp.record.trace import Trace
from fibo_qp.strokes import Strokes
from fibo_qp.viz.drawing import drawing_figure, path_errors
from fibo_qp.viz.figure import DPI, save_png
from fibo_qp.viz.plots import plots_figure
from fibo_qp.viz.plots_layout import PlotsLayout

__all__ = ["DPI", "drawing_figure", "path_errors", "plots_figure", "render_drawing", "render_plots"]


def render_drawing(
    trace: Trace, strokes: Strokes, out_path: str | Path, report: Mapping[str, Any] | None = None
) -> Path:
    """Write ``drawing.png``: the ink against the intended strokes, coloured by path error [mm].

    Args:
        trace: The run's trace.
        strokes: What was meant to be drawn.
        out_path: Where to write the PNG.
        report: The run's ``report.json`` (its path-error budget is marked), if at hand.

    Returns:
        The path written.
    """
    return save_png(drawing_figure(trace, strokes, report), out_path)


def render_plots(
    trace: Trace,
    strokes: Strokes,
    out_path: str | Path,
    report: Mapping[str, Any] | None = None,
    pen_axis_deg: np.ndarray | None = None,
    layout: PlotsLayout | None = None,
) -> Path:
    """Write ``plots.png``: per joint q̇ [rad/s] and q̈ [rad/s²] against ±limit, range use [%], |q_r − q| [mrad],
    |p − p_ref| [mm], the pen-axis error [deg] when given, the scheduler's state, and the faults' moments.

    Args:
        trace: The run's trace.
        strokes: What was meant to be drawn (and the joint limits).
        out_path: Where to write the PNG.
        report: The run's ``report.json`` (faults, push window, budgets), if at hand.
        pen_axis_deg: The pen axis's angle from the canvas normal at each tick [deg], shape (T,), NaN where not
            computed; for an arm that holds its pen's axis.
        layout: The figure laid out beforehand (:func:`~fibo_qp.viz.plots_layout.plots_layout`), if at hand.

    Returns:
        The path written.
    """
    return save_png(plots_figure(trace, strokes, report, pen_axis_deg, layout), out_path)
