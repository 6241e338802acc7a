"""The limit report of a run (``report.json``, docs/outputs.md), built once, in one place.

:func:`build_report` gathers every figure of a run: those computed from the trace against the intended strokes
(:func:`fibo_qp.analysis.metrics.limit_figures`: path and off-plane errors, clearance, joint peaks, timing), the
plan's lengthened moves, the QP's active bounds, the pen-axis error of an arm that holds its pen along the normal,
and the faults injected. :class:`Report` holds them with every key of ``report.json`` as an attribute.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np

from fibo_qp.analysis.metrics import ReportLimits, limit_figures, where
from fibo_qp.control.faults import Faults, push_recovery

if TYPE_CHECKING:
    from fibo_qp.planning.prepare import Job
    from fibo_qp.sim.loop import SimResult


class Report:
    """``report.json`` as an object: ``report.max_path_error_mm``, ``report.joints["joint_1"]["peak"]``, ...

    Args:
        data: The report's mapping (JSON-compatible values).
    """

    def __init__(self, data: dict[str, Any]):
        object.__setattr__(self, "_data", data)

    def __getattr__(self, name: str) -> Any:
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(f"report has no field {name!r}; fields: {', '.join(self._data)}") from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("a report is built once; read it, or copy it with to_dict()")

    def __dir__(self) -> list[str]:
        return [*self._data, "to_dict", "keys"]

    def __contains__(self, key: object) -> bool:
        return key in self._data

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def keys(self) -> list[str]:
        """The fields, in ``report.json``'s order."""
        return list(self._data)

    def to_dict(self) -> dict[str, Any]:
        """A deep copy of the report's mapping, as ``report.json`` holds it."""
        return copy.deepcopy(self._data)

    def __repr__(self) -> str:
        ok = "ok" if self._data.get("ok") else "NOT ok"
        return f"Report({self._data.get('text')!r}, {ok}, path error {self._data.get('max_path_error_mm', 0):.3f} mm)"


def build_report(job: Job, result: SimResult) -> Report:
    """The limit report of ``result``, a run of ``job``."""
    cfg = job.config
    robot = job.robot
    strokes = job.drawing_strokes()
    lengthened = [
        {
            "move": i,
            "kind": m.kind,
            "letter": m.letter,
            "stroke": m.stroke,
            "requested_s": m.requested_duration,
            "duration_s": m.duration,
        }
        for i, m in enumerate(job.moves)
        if m.lengthened
    ]
    limits = ReportLimits(**cfg["report"])
    data = limit_figures(
        text=job.text,
        ik=job.ik_name,
        trace=result.trace,
        strokes=strokes,
        velocity_limit=robot.velocity_limit,
        q_lower=robot.q_lower,
        q_upper=robot.q_upper,
        final_state=result.final_state.name,
        fault_reason=result.fault_reason,
        wall_time=result.wall_time,
        ik_step_s=result.ik_step_s,
        clipped_ticks=result.clipped_ticks,
        move_times=result.move_times,
        lengthened=lengthened,
        limits=limits,
    )
    data["solver"] = cfg["ik"]["solver"] if job.ik_name == "qp" else None
    data["ik_limited_steps"] = result.ik_limited_steps
    data["max_pen_axis_error_deg"] = _pen_axis_error(job, result, limits, data["violations"])
    faults = Faults.from_mapping(cfg["faults"])
    data["faults"] = {k: v for k, v in cfg["faults"].items() if getattr(Faults(), k) != v}
    if faults.push_active:
        tr = result.trace
        error = np.linalg.norm(tr.p - tr.p_ref, axis=1)
        data["push"] = push_recovery(tr.t, error, faults, cfg["report"]["max_path_error_mm"] * 1e-3)
    job.extend_report(result, data)
    data["ok"] = not data["violations"]
    return Report(data)


def _pen_axis_error(job: Job, result: SimResult, limits: ReportLimits, violations: list[str]) -> float | None:
    """The largest angle [deg] between the pen axis and the normal while drawing (None: the arm holds no axis)."""
    if job.config["ik"]["axis_cost"] <= 0:
        return None
    from fibo_qp.kinematics.numeric import pen_axis_errors

    down = np.flatnonzero(result.trace.state == "DRAW")
    axis = pen_axis_errors(job.robot, result.trace.q[down], job.canvas.normal)
    worst = float(axis.max()) if len(axis) else 0.0
    if worst > limits.max_pen_axis_error_deg:
        violations.append(
            f"pen axis {worst:.2f} deg off the canvas normal, over {limits.max_pen_axis_error_deg:g} deg "
            f"{where(result.trace, int(down[np.argmax(axis)]))}; raise ik.axis_cost or slow the motion "
            "(trajectory.joint_limit_margin) (budget: report.max_pen_axis_error_deg)"
        )
    return worst
