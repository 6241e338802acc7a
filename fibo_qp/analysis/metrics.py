"""The limit report's figures, computed from the trace and the intended strokes, checked against the budgets.

Definitions (all from ``trace.csv`` and ``strokes.json``, so that anyone can recompute them):

- **path error** [mm]: at each pen-down tick (state ``DRAW``), the in-plane distance from the measured pen tip to
  the intended stroke (the polyline through its points, ≤ 1 mm apart) of that letter and stroke index;
- **off-plane** [mm]: at each pen-down tick, |n·(p − origin)|, the distance of the pen tip from the plane;
- **travel clearance** [mm]: the least height of the pen above the plane over the ticks off the strokes (every
  state but ``DRAW``) that are farther than ``lift``, in the plane, from both the end of the stroke last drawn and
  the start of the stroke drawn next (docs/canvas.md, :mod:`fibo_qp.analysis.clearance`): the rule asks for at
  least ``lift`` there; nearer those two points the pen may be lower, but a tick within 1 mm of the plane farther
  than the path error budget from them is **stray ink** (a violation). The two points are the ends of the intended
  strokes (``strokes.json``) nearest to the pen where its ``DRAW`` ticks end and begin, so that a stroke drawn in
  either direction is judged alike;
- **off paper** [s]: the time not drawing (travel, lifts and the proximity waits): ``duration_s − pen_down_s``;
- per joint: the peak measured |q̇| against the velocity limit, and the share of ticks at the limit (the command
  within 0.1 % of it).

A run is ``ok`` when it reached ``DONE``, no joint's peak |q̇| exceeds ``velocity_tolerance`` × its limit, no joint
leaves its range, the travel clearance holds (within ``clearance_tolerance_mm``), and the path and off-plane
errors are within their budgets.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from fibo_qp.analysis.clearance import clearance_deficit
from fibo_qp.analysis.ink import runs
from fibo_qp.analysis.nearest import distance_to_polylines
from fibo_qp.canvas import Canvas
from fibo_qp.record.trace import Trace
from fibo_qp.strokes import Strokes

TRAVEL_STATES = ("TRAVEL", "HOME", "IDLE", "DONE")
AT_LIMIT = 1e-3
"""A joint is at its velocity limit when its command is within this fraction of the limit (0.1 %)."""


@dataclass(frozen=True)
class ReportLimits:
    """Budgets a run is judged against (config section ``report``).

    Attributes:
        max_path_error_mm: Pen-down in-plane path error budget [mm].
        max_off_plane_mm: Pen-down off-plane budget [mm].
        velocity_tolerance: Allowed peak |q̇| as a multiple of the velocity limit.
        clearance_tolerance_mm: How far below ``lift`` the pen may dip while travelling [mm].
        max_pen_axis_error_deg: Pen-down budget of the angle between the pen axis and the normal [deg].
    """

    max_path_error_mm: float = 0.3
    max_off_plane_mm: float = 0.2
    velocity_tolerance: float = 1.02
    clearance_tolerance_mm: float = 0.2
    max_pen_axis_error_deg: float = 2.0


def path_errors(trace: Trace, strokes: Strokes) -> np.ndarray:
    """In-plane path error [m] at every pen-down tick, in trace order (see the module docstring)."""
    down = np.flatnonzero(trace.state == "DRAW")
    err = np.full(len(down), np.inf)
    if not len(down):
        return err
    canvas = strokes.canvas
    plane = canvas.to_plane(trace.p[down])
    for s in strokes.strokes:
        sel = (trace.letter[down] == s.letter) & (trace.stroke[down] == s.stroke)
        if np.any(sel):
            line = canvas.to_plane(s.points)
            err[sel] = np.minimum(err[sel], distance_to_polylines(plane[sel], [line]))
    return err


def _stroke_ends(trace: Trace, strokes: Strokes) -> list[tuple[int, int, np.ndarray, np.ndarray]]:
    """Per run of ``DRAW`` ticks: its [start, stop) ticks and the intended stroke ends where it begins and ends.

    A run may go on over several strokes (one starting where the last ended is drawn without a lift); its first and
    last ticks are labelled with the strokes they draw. A label (letter, stroke) may name several strokes (a letter
    that appears twice): the end taken is the nearest to the pen among the ends of every stroke with that label.
    """
    canvas = strokes.canvas

    def nearest(k: int) -> np.ndarray:
        match = [s for s in strokes.strokes if s.letter == trace.letter[k] and s.stroke == trace.stroke[k]]
        if not match:
            return trace.p[k]
        ends = np.array([p for s in match for p in (s.points[0], s.points[-1])])
        d = np.linalg.norm(canvas.to_plane(ends) - canvas.to_plane(trace.p[k : k + 1]), axis=1)
        return ends[int(np.argmin(d))]

    return [(a, b, nearest(a), nearest(b - 1)) for a, b in runs(trace.state == "DRAW")]


def clearance_check(trace: Trace, strokes: Strokes, ink_radius: float) -> tuple[float, np.ndarray, np.ndarray]:
    """The clearance rule on every tick off the strokes (module docstring).

    Args:
        trace: The run's trace.
        strokes: The intended strokes and the canvas.
        ink_radius: In-plane distance [m] from a stroke end within which ink counts as on the stroke.

    Returns:
        The least height [m] where the rule asks for ``lift`` (inf when nowhere), the deficit below ``lift`` at
        each tick [m] (0 where the rule holds or while drawing), and the stray-ink mask, shape (T,).
    """
    canvas = strokes.canvas
    n = len(trace.t)
    height = np.asarray(canvas.distance(trace.p), dtype=float)
    deficit, stray = np.zeros(n), np.zeros(n, dtype=bool)
    least = np.inf
    draws = _stroke_ends(trace, strokes)
    gaps = []  # (start, stop, anchors) of every stretch off the strokes
    prev_end: np.ndarray | None = None
    cursor = 0
    for a, b, start, end in draws:
        gaps.append((cursor, a, [x for x in (prev_end, start) if x is not None]))
        cursor, prev_end = b, end
    gaps.append((cursor, n, [prev_end] if prev_end is not None else []))
    for a, b, anchors in gaps:
        if b <= a:
            continue
        d, s = clearance_deficit(trace.p[a:b], canvas.normal, anchors, canvas.lift, ink_radius, height[a:b])
        deficit[a:b], stray[a:b] = d, s
        far = _far(trace.p[a:b], canvas, anchors)
        if np.any(far):
            least = min(least, float(height[a:b][far].min()))
    return least, deficit, stray


def _far(points: np.ndarray, canvas: Canvas, anchors: list[np.ndarray]) -> np.ndarray:
    """Points farther than ``lift`` in the plane from every anchor."""
    if not anchors:
        return np.ones(len(points), dtype=bool)
    flat = canvas.to_plane(points)
    d = np.min([np.linalg.norm(flat - canvas.to_plane(np.atleast_2d(a)), axis=1) for a in anchors], axis=0)
    return d > canvas.lift


def where(trace: Trace, k: int) -> str:
    """Where tick ``k`` of the trace is: its time [s], the letter and stroke, and the scheduler state."""
    letter, stroke = str(trace.letter[k]), int(trace.stroke[k])
    what = f"letter '{letter}' stroke {stroke}, " if letter else ""
    return f"at t = {float(trace.t[k]):.3f} s ({what}{trace.state[k]})"


SLOWER = "slow the motion (trajectory.joint_limit_margin, trajectory.pen_speed) or stiffen the tracker (tracker.kp)"
"""The settings that bring a tracking error down."""


def limit_figures(
    *,
    text: str,
    ik: str,
    trace: Trace,
    strokes: Strokes,
    velocity_limit: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    final_state: str,
    fault_reason: str,
    wall_time: float,
    ik_step_s: np.ndarray,
    clipped_ticks: np.ndarray,
    move_times: list[tuple[int, str, str, int, float, float]],
    lengthened: list[dict[str, Any]],
    limits: ReportLimits,
) -> dict[str, Any]:
    """The figures of ``report.json`` that come from the trace (docs/outputs.md), and the violations found."""
    canvas = strokes.canvas
    duration = float(trace.t[-1] - trace.t[0]) if len(trace.t) else 0.0
    err = path_errors(trace, strokes)
    down = trace.state == "DRAW"
    height = np.asarray(canvas.distance(trace.p))  # (T,) [m]
    off = np.abs(height[down])
    clearance, deficit, stray = clearance_check(trace, strokes, limits.max_path_error_mm * 1e-3)
    at_limit = np.abs(trace.dq_cmd) >= velocity_limit * (1 - AT_LIMIT)
    joints: dict[str, Any] = {}
    violations: list[str] = []
    for j, name in enumerate(trace.joint_names):
        peak = float(np.abs(trace.dq[:, j]).max())
        joints[name] = {
            "limit": float(velocity_limit[j]),
            "peak": peak,
            "peak_ratio": peak / float(velocity_limit[j]),
            "time_at_limit_pct": 100.0 * float(at_limit[:, j].mean()),
            "clipped_ticks": int(clipped_ticks[j]),
            "range": [float(q_lower[j]), float(q_upper[j])],
            "q_min": float(trace.q[:, j].min()),
            "q_max": float(trace.q[:, j].max()),
        }
        if peak > limits.velocity_tolerance * velocity_limit[j]:
            violations.append(
                f"{name}: peak |dq| {peak:.3f} rad/s exceeds {limits.velocity_tolerance:g} x its limit "
                f"{velocity_limit[j]:.3f} rad/s {where(trace, int(np.argmax(np.abs(trace.dq[:, j]))))}; "
                "lower trajectory.joint_limit_margin (or budget: report.velocity_tolerance)"
            )
        outside = np.flatnonzero((trace.q[:, j] < q_lower[j]) | (trace.q[:, j] > q_upper[j]))
        if len(outside):
            violations.append(
                f"{name}: left its range [{q_lower[j]:.3f}, {q_upper[j]:.3f}] rad {where(trace, int(outside[0]))}; "
                "move the canvas (canvas.origin) so that the text lies well inside the joint ranges"
            )
    max_err = float(err.max() * 1e3) if len(err) else 0.0
    rms_err = float(np.sqrt(np.mean(err**2)) * 1e3) if len(err) else 0.0
    max_off = float(off.max() * 1e3) if len(off) else 0.0
    down_ticks = np.flatnonzero(down)
    if max_err > limits.max_path_error_mm:
        violations.append(
            f"path error {max_err:.3f} mm exceeds {limits.max_path_error_mm:g} mm "
            f"{where(trace, int(down_ticks[np.argmax(err)]))}; {SLOWER} (budget: report.max_path_error_mm)"
        )
    if max_off > limits.max_off_plane_mm:
        violations.append(
            f"off-plane distance {max_off:.3f} mm exceeds {limits.max_off_plane_mm:g} mm "
            f"{where(trace, int(down_ticks[np.argmax(off)]))}; {SLOWER}, or raise ik.plane_cost "
            "(budget: report.max_off_plane_mm)"
        )
    if clearance * 1e3 < canvas.lift * 1e3 - limits.clearance_tolerance_mm:
        violations.append(
            f"travel clearance {clearance * 1e3:.2f} mm is below lift {canvas.lift * 1e3:.2f} mm "
            f"(tolerance {limits.clearance_tolerance_mm:g} mm) farther than lift from the stroke ends "
            f"{where(trace, int(np.argmax(deficit)))}; "
            "slow the travel (trajectory.travel_speed) or stiffen the tracker (tracker.kp)"
        )
    if np.any(stray):
        k = int(np.flatnonzero(stray)[0])
        violations.append(
            f"stray ink: the pen is within 1 mm of the plane off the strokes on {int(stray.sum())} ticks, first "
            f"{where(trace, k)}"
        )
    if final_state != "DONE":
        violations.append(f"the drawing did not finish: {final_state}: {fault_reason}")
    pen_down_s = sum(t1 - t0 for _, kind, *_rest, t0, t1 in move_times if kind == "draw")
    strokes_time: dict[str, float] = {}
    for _, kind, letter, stroke, t0, t1 in move_times:
        if kind == "draw":
            key = f"{letter}:{stroke}"
            strokes_time[key] = strokes_time.get(key, 0.0) + (t1 - t0)
    ik_us = np.asarray(ik_step_s) * 1e6
    return {
        "ok": not violations,
        "violations": violations,
        "text": text,
        "ik": ik,
        "final_state": final_state,
        "fault_reason": fault_reason,
        "duration_s": duration,
        "pen_down_s": float(pen_down_s),
        "travel_s": float(duration - pen_down_s),
        "off_paper_s": float(duration - pen_down_s),
        "stroke_time_s": strokes_time,
        "max_path_error_mm": max_err,
        "rms_path_error_mm": rms_err,
        "max_off_plane_mm": max_off,
        "min_travel_clearance_mm": clearance * 1e3,
        "real_time_factor": duration / wall_time if wall_time > 0 else float("inf"),
        "wall_time_s": wall_time,
        "ik_step_us": {
            "median": float(np.median(ik_us)) if len(ik_us) else 0.0,
            "p95": float(np.percentile(ik_us, 95)) if len(ik_us) else 0.0,
        },
        "lengthened_moves": lengthened,
        "budgets": asdict(limits),
        "joints": joints,
    }
