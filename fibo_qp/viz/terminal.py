"""What ``fibo-qp draw`` prints: a progress bar while it simulates, and the limit report as a table (rich)."""

from __future__ import annotations

import sys
from pathlib import Path
from types import TracebackType
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, TextColumn, TimeElapsedColumn
from rich.progress import Progress as RichProgress
from rich.table import Table


class Progress:
    """A progress bar over simulated time, shown only when stderr is a terminal.

    Args:
        total: Planned duration of the drawing [s].
        label: What is being done.
    """

    def __init__(self, total: float, label: str):
        self.total = total
        self._bar: RichProgress | None = None
        if sys.stderr.isatty():
            self._bar = RichProgress(
                TextColumn("{task.description}"),
                BarColumn(),
                TextColumn("{task.completed:.1f}/{task.total:.1f} s simulated"),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self._task = self._bar.add_task(label, total=total)

    def __enter__(self) -> Progress:
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._bar is not None:
            self._bar.stop()

    def update(self, t: float) -> None:
        """Simulated time reached [s]."""
        if self._bar is not None:
            self._bar.update(self._task, completed=min(t, self.total))


def print_report(report: dict[str, Any], out_dir: Path, console: Console | None = None) -> None:
    """Print the limit report: per joint, then the pen figures, then timing; violations in red."""
    console = console or Console(highlight=False)
    bad, good = "[bold red]", "[green]"
    budgets = report["budgets"]
    solver = f" ({report['solver']})" if report.get("solver") else ""
    title = f"Limit report: {report['text']!r} with {report['ik']} IK{solver}"
    joints = Table(title=escape(title), title_justify="left")
    for col in ("joint", "peak |dq| [rad/s]", "limit [rad/s]", "peak/limit", "at limit [%]", "clipped ticks"):
        joints.add_column(escape(col), justify="right" if col != "joint" else "left", no_wrap=col == "joint")
    for name, j in report["joints"].items():
        style = bad if j["peak_ratio"] > budgets["velocity_tolerance"] else ""
        joints.add_row(
            name,
            f"{style}{j['peak']:.3f}",
            f"{j['limit']:.3f}",
            f"{style}{j['peak_ratio']:.3f}",
            f"{j['time_at_limit_pct']:.1f}",
            str(j["clipped_ticks"]),
        )
    console.print(joints)
    pen = Table(show_header=True)
    pen.add_column("figure")
    pen.add_column("value", justify="right")
    pen.add_column("budget", justify="right")
    rows = [
        ("max path error [mm]", report["max_path_error_mm"], budgets["max_path_error_mm"]),
        ("RMS path error [mm]", report["rms_path_error_mm"], None),
        ("max off-plane [mm]", report["max_off_plane_mm"], budgets["max_off_plane_mm"]),
        ("min travel clearance [mm]", report["min_travel_clearance_mm"], None),
    ]
    for label, value, budget in rows:
        style = bad if budget is not None and value > budget else ""
        pen.add_row(escape(label), f"{style}{value:.3f}", "" if budget is None else f"<= {budget:g}")
    if report.get("max_pen_axis_error_deg") is not None:
        axis, axis_budget = report["max_pen_axis_error_deg"], budgets["max_pen_axis_error_deg"]
        pen.add_row(
            escape("max pen axis error [deg]"), f"{bad if axis > axis_budget else ''}{axis:.3f}", f"<= {axis_budget:g}"
        )
    pen.add_row(escape("duration [s]"), f"{report['duration_s']:.2f}", "")
    pen.add_row(escape("  pen down / travel [s]"), f"{report['pen_down_s']:.2f} / {report['travel_s']:.2f}", "")
    pen.add_row("real-time factor", f"{report['real_time_factor']:.1f}x", "")
    ik = report["ik_step_us"]
    pen.add_row(escape("IK step median / p95 [µs]"), f"{ik['median']:.1f} / {ik['p95']:.1f}", "")
    console.print(pen)
    for line in report["violations"]:
        console.print(f"{bad}violation:[/] {escape(line)}")
    limited = report.get("ik_limited_steps", {})
    if limited.get("velocity", 0) or limited.get("range", 0):
        console.print(
            f"the QP's joint velocity bound was active on {limited['velocity']} IK step(s), its range bound on "
            f"{limited['range']}: the timing asked more than the joints give"
        )
    if report["lengthened_moves"]:
        which = "; ".join(_lengthened(m) for m in report["lengthened_moves"])
        console.print(
            escape(f"{len(report['lengthened_moves'])} move(s) lengthened to respect the joint limits: {which}")
        )
    verdict = f"{good}ok[/]" if report["ok"] else f"{bad}violations found[/]"
    console.print(f"{verdict} - outputs in {out_dir}/")


def _lengthened(move: dict[str, Any]) -> str:
    """One lengthened move: its index, letter, stroke and kind, and its durations [s] asked and taken."""
    what = f"letter '{move['letter']}' stroke {move['stroke']} " if move.get("letter") else ""
    asked, taken = move["requested_s"], move["duration_s"]
    return f"move {move['move']} ({what}{move['kind']}) {asked:.3f} s asked, {taken:.3f} s taken"
