"""Preparing a drawing: from text (or strokes, or a via-point file) to a checked, timed plan, nothing moved yet.

:func:`prepare` loads the config, the robot and the glyphs, lays the text out on the canvas, plans the moves and
preflights and times them (:mod:`fibo_qp.planning.timed`); :func:`prepare_segments` does the same for given lines
and arcs, :func:`prepare_plan` for a via-point file. The :class:`Job` that comes out is what the simulation runs
(:func:`fibo_qp.sim.runner.simulate`) and the report describes (:func:`fibo_qp.analysis.report.build_report`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.config import load_config
from fibo_qp.control.faults import Faults
from fibo_qp.control.tracker import per_joint
from fibo_qp.errors import ConfigError
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.paths.segments import Segment
from fibo_qp.planning.plan import build_plan, plan_options
from fibo_qp.planning.timed import timed_plan
from fibo_qp.robot import PEN_SITE, Robot
from fibo_qp.strokes import Stroke, Strokes
from fibo_qp.text.layout import layout
from fibo_qp.trajectory.move import Move

ConfigSource = Path | Mapping[str, Any] | None
"""A user's config: the path of a YAML file (``--config``), a mapping merged the same way, or None."""


@dataclass
class Job:
    """A prepared drawing: everything checked and timed, nothing moved yet.

    Attributes:
        text: The text to draw.
        config: The merged, validated config.
        robot: The arm.
        canvas: The drawing plane.
        strokes: The strokes laid out on the canvas (world coordinates).
        moves: The timed plan (:class:`~fibo_qp.trajectory.move.Move`: the linear moves of
            :mod:`fibo_qp.planning.plan`, and the turns of :mod:`fibo_qp.planning.turn` for an arm that holds its
            pen axis).
        ik_name: ``"qp"`` or ``"analytic"``.
        extra: Further entries of ``strokes.json`` and facts about the preparation (e.g. how the text was fitted).
        report_extras: Further entries of ``report.json`` (``fit``, ``travel_length_m``: docs/fitting.md,
            docs/fonts.md).
    """

    text: str
    config: dict[str, Any]
    robot: Robot
    canvas: Canvas
    strokes: list[Stroke]
    moves: list[Move]
    ik_name: str
    extra: dict[str, Any] = field(default_factory=dict)
    report_extras: dict[str, Any] = field(default_factory=dict)

    def extend_report(self, result: Any, data: dict[str, Any]) -> None:
        """Add to the report's mapping what this kind of job reports beyond the limit report (here
        :attr:`report_extras`; a run of one of the lab's via-point files adds its own:
        :class:`~fibo_qp.planning.labjob.LabJob`)."""
        data.update(self.report_extras)

    def drawing_strokes(self) -> Strokes:
        """What is meant to be drawn, as ``strokes.json`` holds it."""
        return Strokes(
            text=self.text,
            model=str(self.robot.scene_path),
            pen_site=PEN_SITE,
            joints=self.robot.limits,
            canvas=self.canvas,
            strokes=self.strokes,
            extra=dict(self.extra),
        )


def setup(
    config_path: ConfigSource, overrides: dict[str, Any] | None, robot_from: str = "--robot"
) -> tuple[dict[str, Any], Robot, Canvas]:
    """The merged config, the robot and the canvas, with what needs the robot checked (gains, faults).

    Raises:
        FiboQPError: Bad config or robot; the message names the config file.
    """
    config = load_config(config_path, overrides, robot_from)
    source = str(config_path) if isinstance(config_path, Path) else "config"
    robot = Robot.load(config["robot"])
    canvas = Canvas.from_config(config["canvas"], source)
    for key in ("kp", "ki"):
        per_joint(config["tracker"][key], robot.nq, f"tracker.{key}", source)
    Faults.from_mapping(config["faults"]).check(robot.joint_names, config["ik"]["backend"], source)
    return config, robot, canvas


def prepare(
    text: str,
    config_path: ConfigSource = None,
    letters_dirs: list[Path] | None = None,
    overrides: dict[str, Any] | None = None,
    font: str | None = None,
) -> Job:
    """Load, lay out, order, plan, preflight and time a drawing, fitted to the reach (docs/fitting.md).

    Args:
        font: The font (``--font``, docs/fonts.md); None: the config's ``text.font``.

    Raises:
        FiboQPError: Bad config, letters, font or robot, or a point of the plan out of reach (exit 2 on the command
            line).
    """
    from fibo_qp.text.fonts import load_font

    config, robot, canvas = setup(config_path, overrides)
    font = font or config["text"]["font"]
    glyphs = load_font(font, letters_dirs or [])

    def make(c: Canvas, height: float) -> list[Stroke]:
        return layout(text, glyphs, c.replace(letter_height=height), font)

    job, height = planned_job(text, config, robot, canvas, make, canvas.letter_height)
    job.canvas = job.canvas.replace(letter_height=height)
    if "fit" in job.report_extras:
        fit = job.report_extras["fit"]
        job.report_extras["fit"] = {"letter_height": fit["scale"], "origin": fit["origin"], "reason": fit["reason"]}
    return job


def planned_job(
    text: str,
    config: dict[str, Any],
    robot: Robot,
    canvas: Canvas,
    make: Callable[[Canvas, float], list[Stroke]],
    scale: float,
) -> tuple[Job, float]:
    """The job of a drawing laid out by ``make`` at size ``scale`` [m], ordered, planned and fitted to the reach
    (:func:`fibo_qp.planning.fit.plan_drawing`); and the size used [m]."""
    from fibo_qp.planning.fit import plan_drawing
    from fibo_qp.planning.reachtest import reach_test
    from fibo_qp.planning.timed import planner

    p_home = ForwardKinematics(robot).position(robot.q_home)
    planned = plan_drawing(
        make,
        scale,
        canvas,
        robot,
        lambda moves, c: timed_plan(moves, config, robot, c),
        lambda: reach_test(config, robot, canvas, planner(config, robot, canvas).q_start),
        p_home,
        order=config["text"]["stroke_order"] == "shortest",
        plan_options=plan_options(config),
    )
    job = Job(text, config, robot, planned.canvas, planned.strokes, planned.moves, config["ik"]["backend"])
    job.report_extras["travel_length_m"] = planned.travel
    if planned.fit is not None:
        job.report_extras["fit"] = planned.fit
    return job, planned.scale


def prepare_segments(
    strokes: list[list[Segment]],
    config_path: ConfigSource = None,
    overrides: dict[str, Any] | None = None,
    text: str = "",
) -> Job:
    """Plan given strokes (each a list of :class:`~fibo_qp.paths.Line` / :class:`~fibo_qp.paths.Arc` on the canvas
    plane, in world coordinates [m]) as :func:`prepare` plans laid-out text: the small API to draw any path.

    Example::

        line = Line(np.array([0.15, -0.02, 0.0]), np.array([0.15, 0.02, 0.0]))
        job = prepare_segments([[line]])
        result = simulate(job)                       # fibo_qp.sim.runner
        report = build_report(job, result)           # fibo_qp.analysis.report

    Raises:
        FiboQPError: Bad config, a stroke off the canvas plane, or a point out of reach.
    """
    config, robot, canvas = setup(config_path, overrides)
    world = [Stroke("", i, list(segs)) for i, segs in enumerate(strokes)]
    for ws in world:
        off = np.abs(np.asarray(canvas.distance(ws.sample(0.001)))).max()
        if off > 1e-9:
            raise ConfigError(f"stroke {ws.stroke} is {off * 1e3:.3f} mm off the canvas plane; strokes lie on it")
    p_home = ForwardKinematics(robot).position(robot.q_home)
    moves = build_plan(world, canvas.normal, canvas.lift, p_home, **plan_options(config))
    timed = timed_plan(moves, config, robot, canvas)
    return Job(text, config, robot, canvas, world, timed, config["ik"]["backend"])


def prepare_plan(
    plan_path: Path,
    config_path: ConfigSource = None,
    overrides: dict[str, Any] | None = None,
) -> Job:
    """Load a via-point file (``fibo-qp run``), preflight and time its moves (durations honoured when feasible).

    The file's ``robot`` (if it names one) is the robot it runs on; an ``overrides`` robot that differs is an error.

    Raises:
        FiboQPError: Bad config, robot or file, or a point out of reach.
    """
    from fibo_qp.planning.sequence import check_order
    from fibo_qp.planning.viafile import plan_robot, read_plan, strokes_of

    overrides = dict(overrides or {})
    robot_from = "--robot"
    file_robot = plan_robot(plan_path)
    if file_robot is not None:
        if overrides.get("robot", file_robot) != file_robot:
            raise ConfigError(
                f"{plan_path}: robot = {file_robot!r}, but --robot {overrides['robot']}: the plan was made for "
                f"{file_robot}; drop --robot, or plan again with 'fibo-qp plan ... --robot {overrides['robot']}'"
            )
        overrides["robot"], robot_from = file_robot, f"{plan_path}'s robot"
    config, robot, canvas = setup(config_path, overrides, robot_from)
    p_home = ForwardKinematics(robot).position(robot.q_home)
    text, moves = read_plan(plan_path, p_home)
    check_order(moves, canvas, str(plan_path))
    timed = timed_plan(moves, config, robot, canvas)
    return Job(text, config, robot, canvas, strokes_of(moves), timed, config["ik"]["backend"])
