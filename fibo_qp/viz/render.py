"""Pictures of a run, built from its ``trace.csv`` and ``strokes.json`` after the simulation has finished.

- :func:`render_drawing` writes ``drawing.png``: the ink over the intended strokes in the canvas frame [mm],
  coloured by path error, and the path error along the drawing.
- :func:`render_plots` writes ``plots.png``: joint velocities against their limits, joint and pen tracking errors,
  and the scheduler's state, over time.

Ink is what docs/canvas.md calls ink: every tick at which the pen tip is within 1 mm of the plane. The path error of an
ink mark is its distance, in the plane, to the nearest point of the intended strokes (the polylines through the
points of ``strokes.json``). Figures are drawn on matplotlib's Agg canvas without pyplot, so no display is needed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import LinearSegmentedColormap, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from fibo_qp.analysis.ink import ink_mask, runs
from fibo_qp.analysis.metrics import AT_LIMIT, point_to_polyline
from fibo_qp.record.trace import Trace
from fibo_qp.strokes import Strokes

DPI = 120  # pixels per inch of the saved pictures
_RED = "#d2261e"
_ERROR_CMAP = LinearSegmentedColormap.from_list(
    "ink_error", ["#14307a", "#2a7ab8", "#2aa15a", "#e0a000", _RED]
)  # dark blue ink for a good drawing, red where it leaves the path
_ERROR_SCALE_MM = 1.0  # the colour scale spans at least 0..1 mm, so small errors look small
_ERROR_PANEL_MIN_MM = 0.05  # the error-over-time panel spans at least 0..0.05 mm
_STATE_COLORS = ["C0", "C1", "C2", "C4", "C5", "C6", "C7", "C8", "C9"]  # no red: red marks the limits
_LABEL = {"ha": "center", "fontsize": 10, "fontweight": "bold"}  # letter labels over time


def path_errors(points: np.ndarray, strokes: Strokes) -> np.ndarray:
    """In-plane distance [m] from each world point, shape (k, 3), to the nearest of the intended strokes.

    The strokes are the polylines through their points; the points are projected onto the canvas plane first.
    """
    canvas = strokes.canvas
    pts = canvas.to_plane(points)  # (k, 2) [m]
    out = np.full(len(pts), np.inf)
    for s in strokes.strokes:
        out = np.minimum(out, point_to_polyline(pts, canvas.to_plane(s.points)))
    return out


def _mm(x: float) -> str:
    """A length [mm] with 3 decimals below 1 mm, 2 above."""
    return f"{x:.3f}" if x < 1.0 else f"{x:.2f}"


def _labelled_runs(labels: np.ndarray) -> list[tuple[int, int, str]]:
    """[start, stop) index ranges of constant ``labels``, with the label."""
    change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate([[0], change])
    stops = np.concatenate([change, [len(labels)]])
    return [(int(a), int(b), str(labels[a])) for a, b in zip(starts, stops, strict=True)]


def drawing_figure(trace: Trace, strokes: Strokes) -> Figure:
    """The figure of :func:`render_drawing`; its first axes hold the drawing in canvas coordinates [mm]."""
    canvas = strokes.canvas
    ink = ink_mask(trace, canvas)
    err_mm = np.full(len(trace.t), np.nan)
    err_mm[ink] = path_errors(trace.p[ink], strokes) * 1000.0
    uv = canvas.to_plane(trace.p) * 1000.0  # (T, 2) [mm]
    intended = [canvas.to_plane(s.points) * 1000.0 for s in strokes.strokes]

    pts = np.concatenate([*intended, uv[ink]]) if intended or ink.any() else np.zeros((1, 2))
    margin = 0.25 * canvas.letter_height * 1000.0
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    span = hi - lo
    width_in = round(float(np.clip(6.5 * span[0] / span[1] + 2.4, 8.0, 11.0)), 1)  # narrower for short texts [in]
    draw_h = round(float(np.clip((width_in - 2.4) * span[1] / span[0], 2.0, 6.5)), 1)  # whole pixels at DPI
    fig = Figure(figsize=(width_in, draw_h + 3.3), dpi=DPI, layout="constrained")
    ax, ax_err = fig.subplots(2, 1, height_ratios=[draw_h, 2.2])

    for s in intended:
        ax.plot(s[:, 0], s[:, 1], color="0.6", lw=0.8, solid_capstyle="round", zorder=1)
    vmax = max(_ERROR_SCALE_MM, float(np.nanmax(err_mm)) if ink.any() else 0.0)
    norm = Normalize(0.0, vmax)
    segs: list[np.ndarray] = []
    seg_err: list[float] = []
    for a, b in runs(ink):
        if b - a == 1:
            ax.scatter(uv[a, 0], uv[a, 1], s=6, color=_ERROR_CMAP(norm(err_mm[a])), zorder=2)
        segs.extend(np.stack([uv[a : b - 1], uv[a + 1 : b]], axis=1))
        seg_err.extend(np.maximum(err_mm[a : b - 1], err_mm[a + 1 : b]))
    lc = LineCollection(segs, cmap=_ERROR_CMAP, norm=norm, lw=2.2, capstyle="round", zorder=2)
    lc.set_array(np.asarray(seg_err))
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="path error [mm]", shrink=0.9, pad=0.01)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("along u, the writing direction [mm]")
    ax.set_ylabel("along v [mm]")
    ax.grid(True, color="0.92", lw=0.6, zorder=0)
    ax.plot([], [], color="0.6", lw=0.8, label="intended strokes")
    ax.plot([], [], color=_ERROR_CMAP(0.05), lw=2.2, label="ink (pen within 1 mm of the canvas)")
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=2, fontsize=8, frameon=False)

    e = err_mm[ink]
    top, rms = (float(e.max()), float(np.sqrt(np.mean(e**2)))) if ink.any() else (0.0, 0.0)
    if ink.any():
        stats, title_color = f"max path error {_mm(top)} mm, RMS {_mm(rms)} mm", "black"
        ax_err.axhline(rms, color="0.4", lw=0.8, ls="--")
    else:
        stats, title_color = "no ink: the pen never came within 1 mm of the canvas", _RED
    fig.suptitle(f"\u201c{strokes.text}\u201d   \u2014   {stats}", fontsize=13, color=title_color)
    for a, b in runs(ink):
        ax_err.plot(trace.t[a:b], err_mm[a:b], color="#14307a", lw=1.0)
    drawing = trace.pen_down | ink
    for a, b, letter in _labelled_runs(trace.letter):  # one label per letter, over the spans it is drawn
        spans = [(a + c, a + d) for c, d in runs(drawing[a:b])]
        if letter and spans:
            for c, d in spans:
                ax_err.axvspan(trace.t[c], trace.t[d - 1], color="0.93", lw=0, zorder=0)
            mid = (trace.t[spans[0][0]] + trace.t[spans[-1][1] - 1]) / 2
            ax_err.annotate(letter, (mid, 1.0), xycoords=("data", "axes fraction"), va="bottom", color="0.35", **_LABEL)
    ax_err.set_xlim(trace.t[0], trace.t[-1])
    ax_err.set_ylim(0.0, max(1.15 * top, _ERROR_PANEL_MIN_MM))
    ax_err.set_xlabel("time [s]")
    ax_err.set_ylabel("path error [mm]")
    title = "path error of the ink along the drawing (grey: the letter being drawn; dashed: RMS)"
    ax_err.set_title(title, fontsize=9, loc="left", pad=14)
    ax_err.grid(True, color="0.9", lw=0.6)
    return fig


def render_drawing(trace: Trace, strokes: Strokes, out_path: str | Path) -> Path:
    """Write ``drawing.png``: the ink against the intended strokes, coloured by path error [mm].

    Returns:
        The path written.
    """
    out_path = Path(out_path)
    drawing_figure(trace, strokes).savefig(out_path, dpi=DPI)
    return out_path


def plots_figure(trace: Trace, strokes: Strokes) -> Figure:
    """The figure of :func:`render_plots`."""
    n = len(trace.joint_names)
    limits = strokes.velocity_limits(trace.joint_names)  # (n,) [rad/s]
    fig = Figure(figsize=(11, 2.0 * n + 5.6), dpi=DPI, layout="constrained")
    ax_legend, *axes = fig.subplots(n + 4, 1, height_ratios=[0.15] + [2.0] * n + [2.0, 2.0, 0.7])
    for ax in axes[1:]:
        ax.sharex(axes[0])
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    t = trace.t
    drawing_spans = [(t[a], t[b - 1]) for a, b in runs(trace.pen_down)]

    for j, (ax, name) in enumerate(zip(axes[:n], trace.joint_names, strict=True)):
        lim = limits[j]
        at_limit = np.abs(trace.dq_cmd[:, j]) >= lim * (1.0 - AT_LIMIT)
        over = np.abs(trace.dq[:, j]) > lim
        ax.plot(t, trace.dq_ref[:, j], color="C1", lw=0.9, ls="--", label=r"reference $\dot q_r$")
        ax.plot(t, trace.dq[:, j], color="C0", lw=1.1, label=r"measured $\dot q$")
        ax.axhline(lim, color=_RED, lw=0.9, ls=":", label="\u00b1 velocity limit")
        ax.axhline(-lim, color=_RED, lw=0.9, ls=":")
        ax.scatter(
            t[at_limit], trace.dq_cmd[at_limit, j], s=8, color=_RED, zorder=3, label="command at the limit (saturated)"
        )
        ax.scatter(
            t[over], trace.dq[over, j], s=14, marker="x", color="black", zorder=4, label="measured over the limit"
        )
        note = f"limit {lim:.2f} rad/s \u00b7 command at the limit {100 * at_limit.mean():.1f} % of ticks"
        if over.any():
            note += f" \u00b7 measured over it {over.sum()} ticks"
        bad = at_limit.any() or over.any()
        ax.set_title(note, loc="right", fontsize=8, pad=2, color=_RED if bad else "0.3")
        top = max(1.3 * lim, 1.05 * float(np.abs(trace.dq[:, j]).max()))
        ax.set_ylim(-top, top)
        ax.set_ylabel(f"{name}\n" + r"$\dot q$ [rad/s]")
    ax_legend.axis("off")
    ax_legend.legend(*axes[0].get_legend_handles_labels(), loc="center", ncol=5, fontsize=8, frameon=False)

    ax_q, ax_p, ax_s = axes[n], axes[n + 1], axes[n + 2]
    for j, name in enumerate(trace.joint_names):
        ax_q.plot(t, 1000.0 * np.abs(trace.q_ref[:, j] - trace.q[:, j]), lw=1.0, label=name)
    ax_q.set_ylabel(r"$|q_r - q|$ [mrad]")
    ax_q.legend(loc="upper right", fontsize=7, ncol=n)
    pen_err = 1000.0 * np.linalg.norm(trace.p - trace.p_ref, axis=1)
    ax_p.plot(t, pen_err, color="C2", lw=1.0, label=r"$|p - p_{ref}|$")
    ax_p.set_ylabel("pen error [mm]")
    ax_p.legend(loc="upper right", fontsize=7)
    for ax in axes[: n + 2]:
        ax.grid(True, color="0.9", lw=0.6)
        ax.set_ylim(bottom=min(ax.get_ylim()[0], 0.0))
        for a, b in drawing_spans:
            ax.axvspan(a, b, color="0.94", lw=0, zorder=0)

    states = list(dict.fromkeys(trace.state.tolist()))  # in order of first appearance
    colors = {s: _STATE_COLORS[i % len(_STATE_COLORS)] for i, s in enumerate(states)}
    for a, b, state in _labelled_runs(trace.state):
        end = t[b] if b < len(t) else t[-1]
        ax_s.axvspan(t[a], end, color=colors[state], lw=0)
    for a, b, letter in _labelled_runs(trace.letter):
        if letter:
            mid = (t[a] + t[b - 1]) / 2
            ax_s.text(mid, 0.5, letter, transform=ax_s.get_xaxis_transform(), va="center", color="white", **_LABEL)
    handles = [Patch(color=colors[s], label=s) for s in states]
    ax_s.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.9), ncol=8, fontsize=8, frameon=False)
    ax_s.set_yticks([])
    ax_s.set_ylabel("state\n(letter)", rotation=0, ha="right", va="center")
    ax_s.set_xlim(t[0], t[-1])
    ax_s.set_xlabel("time [s]")
    fig.suptitle(
        f"\u201c{strokes.text}\u201d \u2014 joint velocities, tracking and scheduler state (grey: pen down)",
        fontsize=12,
    )
    return fig


def render_plots(trace: Trace, strokes: Strokes, out_path: str | Path) -> Path:
    """Write ``plots.png``: per joint q̇ [rad/s] against ±limit (ticks at the limit marked), |q_r − q| [mrad],
    pen error |p − p_ref| [mm] and the scheduler's state as a coloured band, all against time [s].

    Returns:
        The path written.
    """
    out_path = Path(out_path)
    plots_figure(trace, strokes).savefig(out_path, dpi=DPI)
    return out_path
