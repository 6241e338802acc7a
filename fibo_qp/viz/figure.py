"""What the pictures share: a figure laid out in inches (no layout engine), min/max decimation of long time series,
the letters' occurrences along the trace, the fault moments, and writing a PNG straight from the Agg canvas."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from fibo_qp.analysis.ink import runs
from fibo_qp.record.trace import Trace

DPI = 120  # pixels per inch of the saved pictures
RED = "#d2261e"  # limits, budgets and faults
PNG_COMPRESSION = 3  # zlib level of the PNGs: nearly the size of level 6 in a fraction of the time
LABEL = {"ha": "center", "fontsize": 10, "fontweight": "bold"}  # letter labels over time


def figure(width: float, height: float) -> Figure:
    """A figure of ``width`` x ``height`` [in] on an Agg canvas, laid out by hand (no layout engine)."""
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


YLABEL_OFFSET = 0.55  # the y label's centre, left of the axes [in]
XLABEL_OFFSET = 0.38  # the x label's centre, below the axes [in]


def add_axes(
    fig: Figure, left: float, bottom: float, width: float, height: float, ylabel_at: float | None = YLABEL_OFFSET
) -> Axes:
    """Axes at a box given in inches from the figure's lower left corner [in]; the x label ``XLABEL_OFFSET`` below
    them and the y label ``ylabel_at`` [in] left of them (None: placed by matplotlib), so that drawing them needs no
    measuring of the tick labels."""
    w, h = fig.get_size_inches()
    ax = fig.add_axes((left / w, bottom / h, width / w, height / h))
    if ylabel_at is not None:
        ax.yaxis.set_label_coords(-ylabel_at / width, 0.5)
    ax.xaxis.set_label_coords(0.5, -XLABEL_OFFSET / height)
    return ax


def save_png(fig: Figure, out_path: str | Path) -> Path:
    """Draw ``fig`` on its Agg canvas and write it as a PNG; returns the path."""
    out_path = Path(out_path)
    fig.savefig(out_path, dpi=DPI, pil_kwargs={"compress_level": PNG_COMPRESSION})
    return out_path


def decimate(t: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Per each of ``columns`` equal spans of ``t`` (sorted): the first sample, the min and the max of ``y`` (in the
    order of the trend from first to last) and the last sample.

    A line through them covers, in every pixel column, the same pixels as the line through all the samples when
    ``columns`` is at least the plot's width in pixels, and joins its neighbours where the full line does. A NaN
    sample is a gap, and stays one. Series shorter than ``8·columns`` are returned as they are.

    Returns:
        ``(t, y)``: at most ``4·columns`` samples each.
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if len(t) < 8 * columns or t[-1] <= t[0]:
        return t, y
    if np.isnan(y).any():  # each stretch between gaps on its own, a NaN between them
        ts: list[np.ndarray] = []
        ys: list[np.ndarray] = []
        per_s = columns / (t[-1] - t[0])
        for a, b in runs(~np.isnan(y)):
            part = decimate(t[a:b], y[a:b], max(1, int(np.ceil(per_s * (t[b - 1] - t[a])))))
            ts += [part[0], t[b - 1 : b]]
            ys += [part[1], np.array([np.nan])]
        return (np.concatenate(ts), np.concatenate(ys)) if ts else (t[:0], y[:0])
    col = np.minimum(((t - t[0]) / (t[-1] - t[0]) * columns).astype(int), columns - 1)
    starts = np.flatnonzero(np.diff(col, prepend=-1))
    stops = np.append(starts[1:], len(t)) - 1
    lo, hi = np.minimum.reduceat(y, starts), np.maximum.reduceat(y, starts)
    first, last = y[starts], y[stops]
    rising = last >= first
    t_mid = 0.5 * (t[starts] + t[stops])
    t_out = np.column_stack([t[starts], t_mid, t_mid, t[stops]]).ravel()
    y_out = np.column_stack([first, np.where(rising, lo, hi), np.where(rising, hi, lo), last]).ravel()
    return t_out, y_out


def time_grid(ax: Axes, ticks: Sequence[float] | np.ndarray, labels: bool) -> None:
    """Vertical grid lines at ``ticks`` [s] (those within the x limits) as one collection; tick marks and labels
    only where ``labels``."""
    lo, hi = ax.get_xlim()
    ticks = np.asarray(ticks, dtype=float)
    ticks = ticks[(ticks >= lo) & (ticks <= hi)]
    ax.vlines(ticks, 0.0, 1.0, transform=ax.get_xaxis_transform(), color="0.9", lw=0.6, zorder=0)
    if labels:
        ax.set_xticks(ticks)
    else:
        ax.set_xticks([])


def letter_spans(trace: Trace) -> list[tuple[str, list[tuple[int, int]]]]:
    """Each occurrence of a letter in the drawing, with its pen-down spans [start, stop) of tick indices.

    A pen-down span starts a new occurrence when its letter differs from the previous span's or its stroke index
    does not increase (so "333" is three occurrences of "3", and a letter's second stroke stays with its first).
    """
    out: list[tuple[str, list[tuple[int, int]]]] = []
    last: tuple[str, int] | None = None
    for a, b in runs(trace.pen_down):
        letter, stroke = str(trace.letter[a]), int(trace.stroke[a])
        if not letter:
            continue
        if last is None or letter != last[0] or stroke <= last[1]:
            out.append((letter, []))
        out[-1][1].append((a, b))
        last = (letter, stroke)
    return out


def label_letters(ax: Axes, trace: Trace, y: float, **kw: Any) -> None:
    """One label per occurrence of a letter, centred over its pen-down spans, at ``y`` [axes fraction]."""
    t = trace.t
    for letter, spans in letter_spans(trace):
        mid = 0.5 * (t[spans[0][0]] + t[spans[-1][1] - 1])
        ax.text(mid, y, letter, transform=ax.get_xaxis_transform(), **{**LABEL, **kw})


def fault_moments(
    trace: Trace, report: Mapping[str, Any] | None
) -> tuple[list[tuple[float, str]], tuple[float, float] | None]:
    """When faults struck: ``([(time [s], what)], push window (start, end) [s] or None)``.

    From the trace, the first tick in state ``FAULT``; from the report (``report.json``), the configured IK failure
    and joint stall times and the push window.
    """
    moments: list[tuple[float, str]] = []
    fault = np.flatnonzero(trace.state == "FAULT")
    if len(fault):
        reason = str((report or {}).get("fault_reason", "")).split(";")[0][:60]
        moments.append((float(trace.t[fault[0]]), f"FAULT{': ' + reason if reason else ''}"))
    faults = (report or {}).get("faults") or {}
    if float(faults.get("ik_failure_at", -1.0)) >= 0:
        moments.append((float(faults["ik_failure_at"]), "IK failure injected"))
    if faults.get("stall_joint"):
        moments.append((float(faults.get("stall_at", 0.0)), f"{faults['stall_joint']} stalled"))
    push = (report or {}).get("push")
    window = None
    if push and "start_s" in push:
        window = (float(push["start_s"]), float(push["start_s"]) + float(push["duration_s"]))
    return moments, window
