"""``drawing.png``: the ink over the intended strokes in the canvas frame [mm], coloured by path error on a scale
that fits the run, and the path error along the drawing.

The intended strokes are a wide light band (at least the path-error budget's width, ±budget, to scale); the ink is
a thin line on it. Ink is every tick at which the pen tip is within 1 mm of the plane; the path error of an ink
mark is its distance, in the plane, to the nearest point of the intended strokes (the polylines through the points
of ``strokes.json``). Colours run from dark blue (no error) to olive up to the budget, red to dark red above it;
the colour bar spans 0 to the run's largest error and marks the budget when it is on the scale.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import LinearSegmentedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from fibo_qp.analysis.ink import ink_mask, runs
from fibo_qp.analysis.nearest import distance_to_polylines
from fibo_qp.record.trace import Trace
from fibo_qp.strokes import Strokes
from fibo_qp.viz.figure import DPI, RED, add_axes, decimate, figure, label_letters, letter_spans, time_grid

INK = ["#14307a", "#2a7ab8", "#2aa15a", "#a89a00"]  # ink colours from no error up to the budget
OVER = [RED, "#6b0a0a"]  # ink colours above the budget, up to the run's largest error
BAND = "#d5dde9"  # the intended strokes
BAND_MIN_PT = 5.0  # the band is at least this wide [pt], wider than ±budget when that is thinner
INK_PT = 1.0  # the ink line's width [pt]
INK_STEP_PX = 0.5  # the ink is drawn as segments about this long [px], each coloured by its largest error
DEFAULT_BUDGET_MM = 0.3  # the path-error budget when no report is given [mm]
_ERROR_PANEL_MIN_MM = 0.05  # the error-over-time panel spans at least 0..0.05 mm


def path_errors(points: np.ndarray, strokes: Strokes) -> np.ndarray:
    """In-plane distance [m] from each world point, shape (k, 3), to the nearest of the intended strokes.

    The strokes are the polylines through their points; the points are projected onto the canvas plane first.
    """
    canvas = strokes.canvas
    lines = [canvas.to_plane(s.points) for s in strokes.strokes]
    return distance_to_polylines(canvas.to_plane(points), lines)


def error_colormap(vmax: float, budget: float) -> LinearSegmentedColormap:
    """The ink's colours over 0..``vmax`` [mm]: :data:`INK` up to ``budget`` [mm], :data:`OVER` above it."""
    f = min(1.0, budget / vmax)
    stops = [(f * (i / (len(INK) - 1)), c) for i, c in enumerate(INK)]  # the last exactly f: f·3/3 may exceed f
    if f < 1.0:
        stops += [(f, OVER[0]), (1.0, OVER[1])]
    return LinearSegmentedColormap.from_list("ink_error", stops)


def _mm(x: float) -> str:
    """A length [mm] with 3 decimals below 1 mm, 2 above."""
    return f"{x:.3f}" if x < 1.0 else f"{x:.2f}"


def _ink_segments(uv: np.ndarray, err: np.ndarray, ink: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The ink as segments about ``step`` [mm] long, shape (m, 2, 2) [mm], and each one's largest error, (m,)."""
    segs, seg_err = [], []
    for a, b in runs(ink):
        if b - a < 2:
            continue
        p = uv[a:b]
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        keep = np.flatnonzero(np.diff(np.floor(s / step), prepend=-1.0) > 0)  # first sample of each step
        keep = np.unique(np.concatenate([keep, [b - a - 1]]))
        e = np.fmax.reduceat(err[a:b], keep)  # largest error from each kept sample to the next
        segs.append(np.stack([p[keep[:-1]], p[keep[1:]]], axis=1))
        seg_err.append(np.maximum(e[:-1], err[a:b][keep[1:]]))
    if not segs:
        return np.zeros((0, 2, 2)), np.zeros(0)
    return np.concatenate(segs), np.concatenate(seg_err)


def drawing_figure(trace: Trace, strokes: Strokes, report: Mapping[str, Any] | None = None) -> Figure:
    """The figure of :func:`render_drawing`; its first axes hold the drawing in canvas coordinates [mm].

    Args:
        trace: The run's trace.
        strokes: What was meant to be drawn.
        report: The run's ``report.json`` (for the budget ``budgets.max_path_error_mm``), if at hand.
    """
    canvas = strokes.canvas
    budget = float(((report or {}).get("budgets") or {}).get("max_path_error_mm", DEFAULT_BUDGET_MM))
    ink = ink_mask(trace, canvas)
    err_mm = np.full(len(trace.t), np.nan)
    err_mm[ink] = path_errors(trace.p[ink], strokes) * 1000.0
    uv = canvas.to_plane(trace.p) * 1000.0  # (T, 2) [mm]
    intended = [canvas.to_plane(s.points) * 1000.0 for s in strokes.strokes]

    # Layout [in]: the drawing's box has the data's aspect, so 1 mm is the same length along u and v.
    pts = np.concatenate([*intended, uv[ink]]) if intended or ink.any() else np.zeros((1, 2))
    margin = 0.25 * canvas.letter_height * 1000.0
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    span = hi - lo
    left, right, top, gap, err_h, bottom = 0.85, 1.35, 0.75, 0.95, 1.75, 0.55
    width_in = round(float(np.clip(6.5 * span[0] / span[1] + 2.4, 8.0, 11.0)), 1)  # narrower for short texts
    box_w = width_in - left - right
    box_h = round(float(np.clip(box_w * span[1] / span[0], 2.0, 6.5)), 1)
    scale = min(box_w / span[0], box_h / span[1])  # [in/mm]
    mid = (lo + hi) / 2
    lo, hi = mid - 0.5 * np.array([box_w, box_h]) / scale, mid + 0.5 * np.array([box_w, box_h]) / scale
    fig = figure(width_in, bottom + err_h + gap + box_h + top)
    ax = add_axes(fig, left, bottom + err_h + gap, box_w, box_h)
    cax = add_axes(fig, left + box_w + 0.15, bottom + err_h + gap + 0.05 * box_h, 0.16, 0.9 * box_h, None)
    ax_err = add_axes(fig, left, bottom, box_w, err_h)

    pt_per_mm = 72.0 * scale
    band_pt = max(2.0 * budget * pt_per_mm, BAND_MIN_PT)
    band = LineCollection(list(intended), color=BAND, lw=band_pt, capstyle="round", joinstyle="round", zorder=1)
    ax.add_collection(band)
    top_err = float(np.nanmax(err_mm)) if ink.any() else 0.0
    vmax = max(1.05 * top_err, 1e-3)
    cmap, norm = error_colormap(vmax, budget), Normalize(0.0, vmax)
    segs, seg_err = _ink_segments(uv, err_mm, ink, INK_STEP_PX / (DPI * scale))
    lc = LineCollection(list(segs), cmap=cmap, norm=norm, lw=INK_PT, capstyle="round", joinstyle="round", zorder=2)
    lc.set_array(seg_err)
    ax.add_collection(lc)
    dots = [a for a, b in runs(ink) if b - a == 1]  # a touch of the pen: one tick of ink
    if dots:
        ax.scatter(uv[dots, 0], uv[dots, 1], s=4, c=err_mm[dots], cmap=cmap, norm=norm, lw=0, zorder=2)
    cbar = fig.colorbar(lc, cax=cax)
    if budget <= vmax:
        cax.axhline(budget, color="black", lw=1.2)
        cax.text(2.6, budget, "budget", transform=cax.get_yaxis_transform(), va="center", fontsize=8)
        cbar.set_label("path error [mm]", labelpad=30)
    else:
        cbar.set_label("path error [mm]")
        cax.text(
            0.5, 1.02, f"budget\n{budget:g} mm\nabove", transform=cax.transAxes, ha="center", va="bottom", fontsize=7
        )
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("along u, the writing direction [mm]", labelpad=2)
    ax.set_ylabel("along v [mm]")
    ax.grid(True, color="0.93", lw=0.6, zorder=0)
    to_scale = 2.0 * budget * pt_per_mm >= BAND_MIN_PT
    band_label = (
        f"intended strokes, band \u00b1{budget:g} mm"
        if to_scale
        else f"intended strokes, band {band_pt / pt_per_mm:.2g} mm wide"
    )
    handles = [
        Line2D([], [], color=BAND, lw=6, label=band_label),
        Line2D([], [], color=INK[0], lw=1.5, label="ink (pen within 1 mm of the canvas), coloured by path error"),
    ]
    ax.legend(handles=handles, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=2, fontsize=8, frameon=False)

    e = err_mm[ink]
    rms = float(np.sqrt(np.mean(e**2))) if ink.any() else 0.0
    if ink.any():
        over = top_err > budget
        stats = f"ink's path error: max {_mm(top_err)} mm, RMS {_mm(rms)} mm (budget {budget:g} mm)"
        title_color = RED if over else "black"
        ax_err.axhline(rms, color="0.4", lw=0.8, ls="--")
    else:
        stats, title_color = "no ink: the pen never came within 1 mm of the canvas", RED
    fig.text(
        0.5,
        1.0 - 0.12 / fig.get_size_inches()[1],
        f"\u201c{strokes.text}\u201d   \u2014   {stats}",
        ha="center",
        va="top",
        fontsize=13,
        color=title_color,
    )
    columns = int(box_w * DPI)
    ax_err.plot(*decimate(trace.t, err_mm, columns), color=INK[0], lw=1.0)
    bars = [(trace.t[a], trace.t[b - 1] - trace.t[a]) for _, spans in letter_spans(trace) for a, b in spans]
    ax_err.broken_barh(bars, (0.0, 1.0), transform=ax_err.get_xaxis_transform(), color="0.93", lw=0, zorder=0)
    label_letters(ax_err, trace, 1.01, va="bottom", color="0.35")
    ylim = max(1.15 * top_err, _ERROR_PANEL_MIN_MM)
    if budget <= ylim:
        ax_err.axhline(budget, color=RED, lw=0.9, ls=":")
    ax_err.set_xlim(trace.t[0], trace.t[-1])
    ax_err.set_ylim(0.0, ylim)
    ax_err.set_xlabel("time [s]", labelpad=2)
    ax_err.set_ylabel("path error [mm]")
    title = "path error of the ink along the drawing (grey: the letter being drawn; dashed: RMS"
    title += "; red dotted: budget)" if budget <= ylim else ")"
    ax_err.set_title(title, fontsize=9, loc="left", pad=16, y=1.0)  # y: no automatic placing
    ax_err.grid(True, axis="y", color="0.9", lw=0.6)
    time_grid(ax_err, MaxNLocator(nbins=10).tick_values(trace.t[0], trace.t[-1]), labels=True)
    return fig
