"""``plots.png``: per joint, velocity and acceleration against their limits; below, the joints' range use, the
joint and pen tracking errors, the pen-axis error of an arm that holds its pen's axis, and the scheduler's state,
all against time [s], with grey spans where the pen is down and red marks where faults struck.

Accelerations are finite differences of the trace's velocities: the reference's (what the timing planned, bounded by
the limit) and the measured one. Long series are drawn as their min/max per pixel column (the same picture).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator

from fibo_qp.analysis.ink import runs
from fibo_qp.analysis.metrics import AT_LIMIT
from fibo_qp.record.trace import Trace
from fibo_qp.strokes import Strokes
from fibo_qp.viz.figure import RED, decimate, fault_moments, label_letters, time_grid
from fibo_qp.viz.plots_layout import PlotsLayout, plots_layout

STATE_COLORS = ["C0", "C1", "C2", "C4", "C5", "C6", "C7", "C8", "C9"]  # no red: red marks limits and faults


def _marks(t: np.ndarray, y: np.ndarray, columns: int, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
    """At most one marker per pixel column and sign of ``y``: those that would overlap are dropped."""
    col = ((t - t0) / max(t1 - t0, 1e-12) * columns).astype(int) * 2 + (y > 0)
    _, first = np.unique(col, return_index=True)
    return t[first], y[first]


def _line(ax: Axes, t: np.ndarray, y: np.ndarray, columns: int, **kw: Any) -> None:
    ax.plot(*decimate(t, y, columns), **kw)


def _note(ax: Axes, text: str, bad: bool) -> None:
    ax.set_title(text, loc="right", fontsize=8, pad=2, y=1.0, color=RED if bad else "0.3")  # y: no auto placing


def plots_figure(
    trace: Trace,
    strokes: Strokes,
    report: Mapping[str, Any] | None = None,
    pen_axis_deg: np.ndarray | None = None,
    layout: PlotsLayout | None = None,
) -> Figure:
    """The figure of :func:`render_plots`.

    Args:
        trace: The run's trace.
        strokes: What was meant to be drawn (and the joint limits).
        report: The run's ``report.json``, if at hand: faults and push window, the pen-axis budget.
        pen_axis_deg: Angle between the pen axis and the canvas normal at each tick [deg], shape (T,) (NaN where
            not computed), for an arm that holds its pen's axis; None for no such panel.
        layout: The figure without data, built beforehand (:func:`~fibo_qp.viz.plots_layout.plots_layout`); used
            when it was built for these joints, pen-axis panel and text, and not used again.
    """
    limits = strokes.joints.select(trace.joint_names)
    t = trace.t
    t0, t1 = float(t[0]), float(t[-1])
    key = (tuple(trace.joint_names), pen_axis_deg is not None, strokes.text)
    if layout is None or layout.key != key:
        layout = plots_layout(list(trace.joint_names), pen_axis_deg is not None, strokes.text)
    fig, vel, acc, full, ax_s = layout.fig, layout.vel, layout.acc, layout.full, layout.state
    n, height, columns, full_columns = len(vel), layout.height, layout.columns, layout.full_columns
    time_axes = layout.time_axes
    ticks = MaxNLocator(nbins=10).tick_values(t0, t1)
    for ax in time_axes:
        ax.set_xlim(t0, t1)
        time_grid(ax, ticks, labels=ax in (vel[-1], acc[-1], ax_s))

    ddq_ref, ddq = np.gradient(trace.dq_ref, t, axis=0), np.gradient(trace.dq, t, axis=0)
    for j in range(n):
        ax, lim = vel[j], float(limits.velocity_limit[j])
        at_limit = np.abs(trace.dq_cmd[:, j]) >= lim * (1.0 - AT_LIMIT)
        over = np.abs(trace.dq[:, j]) > lim
        _line(ax, t, trace.dq_ref[:, j], columns, color="C1", lw=0.9, ls="--")
        _line(ax, t, trace.dq[:, j], columns, color="C0", lw=1.0)
        for s in (1, -1):
            ax.axhline(s * lim, color=RED, lw=0.9, ls=":")
        if at_limit.any():
            ax.scatter(*_marks(t[at_limit], trace.dq_cmd[at_limit, j], columns, t0, t1), s=8, color=RED, zorder=3)
        if over.any():
            ax.scatter(*_marks(t[over], trace.dq[over, j], columns, t0, t1), s=14, marker="x", color="black", zorder=4)
        note = f"limit {lim:.2f} rad/s \u00b7 command at it {100 * at_limit.mean():.1f} % of ticks"
        _note(
            ax,
            note + (f" \u00b7 measured over it {over.sum()} ticks" if over.any() else ""),
            bool(at_limit.any() or over.any()),
        )
        top_v = max(1.3 * lim, 1.05 * float(np.abs(trace.dq[:, j]).max()))
        ax.set_ylim(-top_v, top_v)

        ax, alim = acc[j], float(limits.acceleration_limit[j])
        _line(ax, t, ddq[:, j], columns, color="C0", lw=0.7, alpha=0.6)
        _line(ax, t, ddq_ref[:, j], columns, color="C1", lw=0.9)
        for s in (1, -1):
            ax.axhline(s * alim, color=RED, lw=0.9, ls=":")
        peak = float(np.abs(ddq_ref[:, j]).max())
        _note(
            ax,
            f"limit {alim:.2f} rad/s\u00b2 \u00b7 reference peak {100 * peak / alim:.0f} % of it",
            peak > 1.02 * alim,
        )
        ax.set_ylim(-1.4 * alim, 1.4 * alim)

    ax_r, ax_q, ax_p = full[0], full[1], full[2]
    use = 100.0 * (trace.q - limits.q_lower) / (limits.q_upper - limits.q_lower)
    for j, name in enumerate(trace.joint_names):
        _line(ax_r, t, use[:, j], full_columns, lw=1.0, label=name)
    for level in (0.0, 100.0):
        ax_r.axhline(level, color=RED, lw=0.9, ls=":")
    span = ", ".join(
        f"{nm} {use[:, j].min():.0f}\u2013{use[:, j].max():.0f} %" for j, nm in enumerate(trace.joint_names)
    )
    _note(ax_r, f"range used: {span}", bool((use <= 0.5).any() or (use >= 99.5).any()))
    ax_r.set_ylim(-8.0, 108.0)
    ax_r.legend(loc="upper left", fontsize=7, ncol=n, frameon=False)
    for j, name in enumerate(trace.joint_names):
        _line(ax_q, t, 1000.0 * np.abs(trace.q_ref[:, j] - trace.q[:, j]), full_columns, lw=1.0, label=name)
    _note(ax_q, "joint tracking error (colours as in the range panel)", False)
    _line(ax_p, t, 1000.0 * np.linalg.norm(trace.p - trace.p_ref, axis=1), full_columns, color="C2", lw=1.0)
    if pen_axis_deg is not None:
        ax_a = full[3]
        _line(ax_a, t, pen_axis_deg, full_columns, color="C4", lw=1.0)
        budget = float(((report or {}).get("budgets") or {}).get("max_pen_axis_error_deg", np.nan))
        worst = float(np.nanmax(pen_axis_deg)) if np.isfinite(pen_axis_deg).any() else 0.0
        if np.isfinite(budget):
            ax_a.axhline(budget, color=RED, lw=0.9, ls=":")
            ax_a.set_ylim(0.0, max(1.15 * worst, 1.2 * budget))
        _note(ax_a, f"pen axis off the normal while drawing: at most {worst:.2f} deg", worst > budget)
    for ax in full:
        ax.set_ylim(bottom=min(ax.get_ylim()[0], 0.0))

    bars = [(t[a], t[b - 1] - t[a]) for a, b in runs(trace.pen_down)]
    moments, push = fault_moments(trace, report)
    for ax in [*vel, *acc, *full]:
        ax.grid(True, axis="y", color="0.9", lw=0.6)
        ax.broken_barh(bars, (0.0, 1.0), transform=ax.get_xaxis_transform(), color="0.94", lw=0, zorder=0)
    for ax in time_axes:
        if push is not None:
            ax.axvspan(*push, color=RED, alpha=0.18, lw=0, zorder=0)
        for when, _ in moments:
            ax.axvline(when, color=RED, lw=1.4, zorder=5)
    for k, (when, what) in enumerate(moments):
        near_end = when > t0 + 0.75 * (t1 - t0)  # written to the left of the mark there, not off the edge
        full[0].annotate(
            what,
            (when, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(-3 if near_end else 3, -3 - 10 * k),  # one under the other
            textcoords="offset points",
            ha="right" if near_end else "left",
            va="top",
            fontsize=8,
            color=RED,
        )

    states = list(dict.fromkeys(trace.state.tolist()))  # in order of first appearance
    colors = {s: STATE_COLORS[i % len(STATE_COLORS)] for i, s in enumerate(states)}
    change = np.flatnonzero(trace.state[1:] != trace.state[:-1]) + 1
    starts, stops = np.concatenate([[0], change]), np.concatenate([change, [len(t) - 1]])
    for s in states:
        sel = [(t[a], t[b] - t[a]) for a, b in zip(starts, stops, strict=True) if trace.state[a] == s]
        ax_s.broken_barh(sel, (0.0, 1.0), color=colors[s], lw=0)
    ax_s.set_ylim(0.0, 1.0)
    label_letters(ax_s, trace, 0.5, va="center", color="white")
    handles = [Patch(color=colors[s], label=s) for s in states]
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=9, fontsize=8, frameon=False)

    legend = [
        Line2D([], [], color="C1", lw=0.9, ls="--", label="reference (velocity dashed, acceleration solid)"),
        Line2D([], [], color="C0", lw=1.0, label="measured"),
        Line2D([], [], color=RED, lw=0.9, ls=":", label="\u00b1 limit"),
        Line2D([], [], color=RED, marker="o", ms=3, lw=0, label="command at the limit"),
        Line2D([], [], color="black", marker="x", ms=4, lw=0, label="measured over the limit"),
        Patch(color="0.94", label="pen down"),
    ]
    if moments or push is not None:
        legend.append(Patch(color=RED, alpha=0.5, label="fault / push"))
    fig.legend(
        handles=legend,
        loc="upper center",
        bbox_to_anchor=(0.5, 1.0 - 0.42 / height),
        ncol=len(legend),
        fontsize=8,
        frameon=False,
    )
    return fig
