"""``fibo-qp run FILE``: a project plan file or one of the lab's via-point files, told apart by content.

A file whose top level is a list (``{Pentype, Position}`` entries) or a mapping with ``via_point`` is the lab's
(:mod:`fibo_qp.planning.labfile`); any other is the project's plan format (:mod:`fibo_qp.planning.viafile`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fibo_qp.analysis.labreport import add_lab_report
from fibo_qp.canvas import Canvas
from fibo_qp.planning import prepare as drawing
from fibo_qp.planning.labfile import LabFile, is_lab_document, load_document, read_lab_file
from fibo_qp.planning.labplan import LabPlan, PointIK, plan_lab
from fibo_qp.planning.timed import planner, timing_settings
from fibo_qp.planning.viafile import strokes_of


@dataclass
class LabJob(drawing.Job):
    """A prepared run of a lab via-point file: a :class:`~fibo_qp.planning.prepare.Job` and what planning found.

    Attributes:
        lab: The file as read (points, pen states, plane).
        plan: The moves' origin in the file, the skipped and joint-space moves.
    """

    lab: LabFile | None = None
    plan: LabPlan | None = None

    def extend_report(self, result: Any, data: dict[str, Any]) -> None:
        """Add the lab file's figures to the report's mapping (:mod:`fibo_qp.analysis.labreport`)."""
        if self.lab is not None and self.plan is not None:
            add_lab_report(self.lab, self.plan, self.moves, self.canvas, self.config, result, data)


def prepare_file(
    path: Path, config_path: drawing.ConfigSource = None, overrides: dict[str, Any] | None = None
) -> drawing.Job:
    """Prepare ``fibo-qp run FILE``: the lab's formats or the project's (module docstring).

    Raises:
        FiboQPError: Bad config, robot or file, or a point out of reach (exit 2 on the command line).
    """
    doc = load_document(path)
    if not is_lab_document(doc):
        return drawing.prepare_plan(path, config_path, overrides)
    config, robot, config_canvas = drawing.setup(config_path, overrides)
    lab = read_lab_file(path, doc, config_canvas, config["run"]["offset"])
    return prepare_lab(lab, config, robot)


def prepare_lab(lab: LabFile, config: dict[str, Any], robot: Any) -> LabJob:
    """Plan, check and time a lab file read by :func:`~fibo_qp.planning.labfile.read_lab_file`."""
    canvas: Canvas = lab.canvas
    timing, travel_speed = timing_settings(config)
    plan = plan_lab(lab, config, robot, planner(config, robot, canvas), timing, travel_speed)
    drawn = [m.move for m in plan.moves if m.kind == "draw"]  # type: ignore[attr-defined]
    return LabJob(
        Path(lab.source).stem,
        config,
        robot,
        canvas,
        strokes_of(drawn),
        plan.moves,
        config["ik"]["backend"],
        lab=lab,
        plan=plan,
    )


__all__ = ["LabJob", "PointIK", "prepare_file", "prepare_lab"]
