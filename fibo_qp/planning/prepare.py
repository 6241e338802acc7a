"""``fibo-qp draw``: from text to a drawing, its trace, its limit report and its pictures.

:func:`prepare` builds everything before anything moves (config, robot, glyphs, layout, plan, preflight and
timing); :func:`run` simulates it; :func:`write_outputs` writes the files into a temporary folder beside ``--out``
and moves them in only when all are written, so that a failure never leaves half an output behind.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fibo_qp.analysis.report import ReportLimits, build_report
from fibo_qp.canvas import Canvas
from fibo_qp.config import load_config
from fibo_qp.control.faults import Faults, push_recovery
from fibo_qp.control.tracker import Tracker, per_joint
from fibo_qp.errors import ConfigError, ModelError
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.kinematics.server import AnalyticBackend, InverseBackend
from fibo_qp.paths.segments import Segment
from fibo_qp.planning.plan import Move, Sampler, analytic_sampler, build_plan, time_plan
from fibo_qp.record.trace import write_trace_csv
from fibo_qp.robot import Robot
from fibo_qp.scheduling.proximity import ProximityDetector
from fibo_qp.sim.loop import SimResult, SimSettings, Simulation
from fibo_qp.text.layout import WorldStroke, layout, stroke_points
from fibo_qp.timing.linear import TimingSettings

STROKE_SPACING = 2e-4
"""Spacing [m] of the points of ``strokes.json`` (the contract allows up to 1 mm): the chord of an arc then strays
from it by at most spacing²/(8·radius), 0.25 µm on a 20 mm radius, so path errors measured against these points
are the pen's, not the polyline's (at 1 mm spacing the chords alone would add up to 6 µm)."""


@dataclass
class Job:
    """A prepared drawing: everything checked and timed, nothing moved yet.

    Attributes:
        text: The text to draw.
        config: The merged, validated config.
        robot: The arm.
        canvas: The drawing plane.
        strokes: The strokes laid out on the canvas (world coordinates).
        moves: The timed plan (:class:`~fibo_qp.planning.plan.TimedMove`, and the turns of
            :mod:`fibo_qp.planning.turn` for an arm that holds its pen axis).
        ik_name: ``"qp"`` or ``"analytic"``.
        report_extras: Fields added to ``report.json`` (``fit``, ``travel_length_m``).
        strokes_extras: Fields added to ``strokes.json`` (``svg``).
    """

    text: str
    config: dict[str, Any]
    robot: Robot
    canvas: Canvas
    strokes: list[Any]
    moves: list[Any]
    ik_name: str
    report_extras: dict[str, Any] = field(default_factory=dict)
    strokes_extras: dict[str, Any] = field(default_factory=dict)

    def strokes_doc(self) -> dict[str, Any]:
        """The ``strokes.json`` content (CONTRACT.md)."""
        r = self.robot
        return {
            "text": self.text,
            "model": str(r.scene_path),
            "pen_site": "pen_tip",
            "joints": {
                name: {
                    "velocity_limit": float(r.velocity_limit[j]),
                    "acceleration_limit": float(r.acceleration_limit[j]),
                    "range": [float(r.q_lower[j]), float(r.q_upper[j])],
                }
                for j, name in enumerate(r.joint_names)
            },
            "canvas": self.canvas.as_dict(),
            **self.strokes_extras,
            "strokes": [
                {"letter": ws.letter, "stroke": ws.stroke, "points": stroke_points(ws, STROKE_SPACING).tolist()}
                for ws in self.strokes
            ],
        }


def timing_settings(config: dict[str, Any]) -> tuple[TimingSettings, float]:
    """The timing settings of the config's ``trajectory`` section, and its travel speed [m/s]."""
    section = config["trajectory"]
    return TimingSettings.from_mapping(section), float(section["travel_speed"])


@dataclass
class Planner:
    """How the plan is mapped to joint space, and the pose its linear moves start from.

    Attributes:
        sampler: Maps a path to joint space (:data:`~fibo_qp.planning.plan.Sampler`).
        q_start: The configuration the first linear move starts from [rad]: home, or home turned (below).
        turns: For an arm that holds its pen along the normal: the numeric IK and home's pen axis (world), to plan
            the turns from and back to home (:mod:`fibo_qp.planning.turn`); None otherwise.
    """

    sampler: Sampler
    q_start: np.ndarray
    turns: tuple[Any, np.ndarray] | None = None


def planner(config: dict[str, Any], robot: Robot, canvas: Canvas) -> Planner:
    """How to map the plan to joint space, and where it starts.

    The lab arm uses its closed form; any other arm (the analytic backend refuses it) converges the QP itself
    (:class:`~fibo_qp.kinematics.numeric.NumericIK`). An arm that keeps its pen along the canvas normal
    (``ik.axis_cost`` > 0) first turns its pen onto the normal in place at home's pen position, and turns it back
    at the end (:func:`timed_plan` adds those moves).
    """
    try:
        kin = AnalyticKinematics(robot, branch=config["ik"]["branch"])
    except ModelError:
        if config["ik"]["backend"] == "analytic":
            raise
    else:
        return Planner(analytic_sampler(kin), robot.q_home.copy())
    from fibo_qp.ik.qp_ik import PEN_AXIS, IKSettings
    from fibo_qp.kinematics.numeric import NumericIK

    nik = NumericIK(robot, IKSettings.from_mapping(config["ik"]), canvas.normal, canvas.origin)
    if config["ik"]["axis_cost"] <= 0:
        return Planner(nik.sample_joint_path, robot.q_home.copy())
    fk = ForwardKinematics(robot)
    fk.position(robot.q_home)
    axis_home = fk.data.site_xmat[robot.pen_site_id].reshape(3, 3) @ np.asarray(PEN_AXIS, dtype=float)
    q_start = nik.solve(fk.position(robot.q_home), robot.q_home)
    return Planner(nik.sample_joint_path, q_start, (nik, axis_home))


def timed_plan(moves: list[Move], config: dict[str, Any], robot: Robot, canvas: Canvas) -> list[Any]:
    """Preflight and time a plan's moves; for an arm that holds its pen axis, with the turns from and back to home."""
    plan = planner(config, robot, canvas)
    timing, travel_speed = timing_settings(config)
    timed: list[Any] = time_plan(moves, plan.sampler, robot, timing, travel_speed, q_start=plan.q_start)
    if plan.turns is not None:
        from fibo_qp.planning.turn import plan_turn

        nik, axis_home = plan.turns
        p_home = ForwardKinematics(robot).position(robot.q_home)
        down = -canvas.normal
        first = plan_turn("travel", nik, robot, p_home, robot.q_home, axis_home, down, timing)
        last = plan_turn("home", nik, robot, p_home, timed[-1].q_end, down, axis_home, timing)
        timed = [first, *timed, last]
    return timed


def setup(config_path: Path | None, overrides: dict[str, Any] | None) -> tuple[dict[str, Any], Robot, Canvas]:
    """The merged config, the robot and the canvas, with what needs the robot checked (gains, faults).

    Raises:
        FiboQPError: Bad config or robot; the message names the config file.
    """
    config = load_config(config_path, overrides)
    source = str(config_path or "config")
    robot = Robot.load(config["robot"])
    canvas = Canvas.from_config(config["canvas"], source)
    for key in ("kp", "ki"):
        per_joint(config["tracker"][key], robot.nq, f"tracker.{key}", source)
    Faults.from_mapping(config["faults"]).check(robot.joint_names, config["ik"]["backend"], source)
    return config, robot, canvas


def prepare(
    text: str,
    config_path: Path | None = None,
    letters_dirs: list[Path] | None = None,
    overrides: dict[str, Any] | None = None,
    font: str | None = None,
) -> Job:
    """Load, lay out, plan, preflight and time a drawing (fitted to the reach: :mod:`fibo_qp.planning.fit`).

    Args:
        font: The font (``--font``); None: the config's ``text.font``.

    Raises:
        FiboQPError: Bad config, letters, font or robot, or a point of the plan out of reach (exit 2 on the command
            line).
    """
    from fibo_qp.text.fonts import load_font

    config, robot, canvas = setup(config_path, overrides)
    font = font or config["text"]["font"]
    glyphs = load_font(font, letters_dirs or [])

    def make(c: Canvas, height: float) -> list[WorldStroke]:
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
    make: Callable[[Canvas, float], list[Any]],
    scale: float,
) -> tuple[Job, float]:
    """The job of a drawing laid out by ``make`` at size ``scale`` [m], ordered, planned and fitted to the reach;
    and the size used [m]."""
    from fibo_qp.planning.fit import plan_drawing
    from fibo_qp.planning.reach import reach_test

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
    )
    job = Job(text, config, robot, planned.canvas, planned.strokes, planned.moves, config["ik"]["backend"])
    job.report_extras["travel_length_m"] = planned.travel
    if planned.fit is not None:
        job.report_extras["fit"] = planned.fit
    return job, planned.scale


def prepare_segments(
    strokes: list[list[Segment]],
    config_path: Path | None = None,
    overrides: dict[str, Any] | None = None,
    text: str = "",
) -> Job:
    """Plan given strokes (each a list of :class:`~fibo_qp.paths.Line` / :class:`~fibo_qp.paths.Arc` on the canvas
    plane, in world coordinates [m]) as :func:`prepare` plans laid-out text: the small API to draw any path.

    Example::

        line = Line(np.array([0.15, -0.02, 0.0]), np.array([0.15, 0.02, 0.0]))
        job = prepare_segments([[line]])
        result = run(job)
        report = report_for(job, result, job.strokes_doc())

    Raises:
        FiboQPError: Bad config, a stroke off the canvas plane, or a point out of reach.
    """
    config, robot, canvas = setup(config_path, overrides)
    world = [WorldStroke("", i, list(segs)) for i, segs in enumerate(strokes)]
    for ws in world:
        off = np.abs(np.asarray(canvas.distance(stroke_points(ws, 0.001)))).max()
        if off > 1e-9:
            raise ConfigError(f"stroke {ws.stroke} is {off * 1e3:.3f} mm off the canvas plane; strokes lie on it")
    p_home = ForwardKinematics(robot).position(robot.q_home)
    moves = build_plan(world, canvas.normal, canvas.lift, p_home)
    timed = timed_plan(moves, config, robot, canvas)
    return Job(text, config, robot, canvas, world, timed, config["ik"]["backend"])


def prepare_plan(
    plan_path: Path,
    config_path: Path | None = None,
    overrides: dict[str, Any] | None = None,
) -> Job:
    """Load a via-point file (``fibo-qp run``), preflight and time its moves (durations honoured when feasible).

    Raises:
        FiboQPError: Bad config, robot or file, or a point out of reach.
    """
    from fibo_qp.planning.viafile import read_plan, strokes_of

    config, robot, canvas = setup(config_path, overrides)
    p_home = ForwardKinematics(robot).position(robot.q_home)
    text, moves = read_plan(plan_path, p_home)
    timed = timed_plan(moves, config, robot, canvas)
    return Job(text, config, robot, canvas, strokes_of(moves), timed, config["ik"]["backend"])


def make_ik(job: Job) -> InverseBackend:
    """The inverse kinematics backend the config asks for."""
    cfg = job.config["ik"]
    if job.ik_name == "analytic":
        return AnalyticBackend(job.robot, branch=cfg["branch"])
    from fibo_qp.ik.qp_ik import IKSettings, QPInverseKinematics

    ik = QPInverseKinematics(job.robot, IKSettings.from_mapping(cfg))
    ik.set_plane(job.canvas.origin, job.canvas.normal)
    return ik


def run(job: Job, progress: Callable[[float], None] | None = None) -> SimResult:
    """Simulate the prepared drawing."""
    cfg = job.config
    sim_settings = SimSettings(
        control_rate=cfg["sim"]["control_rate"],
        physics_rate=cfg["sim"]["physics_rate"],
        timeout=cfg["scheduler"]["timeout"],
    )
    n = job.robot.nq
    tracker = Tracker(
        per_joint(cfg["tracker"]["kp"], n, "tracker.kp"),
        per_joint(cfg["tracker"]["ki"], n, "tracker.ki"),
        job.robot.velocity_limit,
        sim_settings.dt,
    )
    sched = cfg["scheduler"]
    proximity = ProximityDetector(sched["proximity"], sched["epsilon"], sched["epsilon_joint"])
    faults = Faults.from_mapping(cfg["faults"])
    sim = Simulation(
        job.robot,
        job.moves,
        make_ik(job),
        tracker,
        proximity,
        sim_settings,
        canvas=job.canvas,
        canvas_extent=text_extent(job),
        faults=faults,
    )
    return sim.run(progress)


def text_extent(job: Job) -> np.ndarray:
    """Bounding box of the strokes in canvas coordinates [[u_min, v_min], [u_max, v_max]] [m]."""
    if not job.strokes:
        return np.array([[0.0, 0.0], [job.canvas.letter_height, job.canvas.letter_height]])
    pts = np.concatenate([stroke_points(ws, 0.002) for ws in job.strokes])
    uv = job.canvas.to_plane(pts)
    return np.array([uv.min(axis=0), uv.max(axis=0)])


def report_for(job: Job, result: SimResult, strokes_doc: dict[str, Any]) -> dict[str, Any]:
    """The limit report of a run."""
    r = job.robot
    lengthened = [
        {
            "move": i,
            "kind": m.kind,
            "letter": m.letter,
            "stroke": m.stroke,
            "requested_s": m.motion.requested_duration,
            "duration_s": m.duration,
        }
        for i, m in enumerate(job.moves)
        if m.motion.lengthened
    ]
    report = build_report(
        text=job.text,
        ik=job.ik_name,
        trace=result.trace,
        strokes=strokes_doc["strokes"],
        canvas=job.canvas,
        velocity_limit=r.velocity_limit,
        q_lower=r.q_lower,
        q_upper=r.q_upper,
        final_state=result.final_state.name,
        fault_reason=result.fault_reason,
        wall_time=result.wall_time,
        ik_step_s=result.ik_step_s,
        clipped_ticks=result.clipped_ticks,
        move_times=result.move_times,
        lengthened=lengthened,
        limits=ReportLimits(**job.config["report"]),
    )
    report.update(job.report_extras)
    report["ik_limited_steps"] = result.ik_limited_steps
    report["max_pen_axis_error_deg"] = None
    if job.config["ik"]["axis_cost"] > 0:
        from fibo_qp.kinematics.numeric import pen_axis_errors

        down = result.trace.state == "DRAW"
        axis = pen_axis_errors(job.robot, result.trace.q[down], job.canvas.normal)
        worst = float(axis.max()) if len(axis) else 0.0
        report["max_pen_axis_error_deg"] = worst
        budget = job.config["report"]["max_pen_axis_error_deg"]
        if worst > budget:
            report["violations"].append(f"pen axis {worst:.2f} deg off the canvas normal, over {budget:g} deg")
            report["ok"] = False
    faults = Faults.from_mapping(job.config["faults"])
    report["faults"] = {k: v for k, v in job.config["faults"].items() if getattr(Faults(), k) != v}
    if faults.push_active:
        tr = result.trace
        error = np.linalg.norm(tr.p - tr.p_ref, axis=1)
        report["push"] = push_recovery(tr.t, error, faults, job.config["report"]["max_path_error_mm"] * 1e-3)
    return report


def check_writable(out_dir: Path) -> None:
    """Fail early (before simulating) when ``out_dir`` cannot be created or written.

    Raises:
        ConfigError: The folder (or its parent) is not writable, or is a file.
    """
    parent = out_dir if out_dir.exists() else out_dir.parent
    while not parent.exists():
        parent = parent.parent
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--out {out_dir}: is a file, not a folder; give a folder path")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f"--out {out_dir}: cannot write in {parent}; choose a writable folder")


OUTPUT_FILES = ("trace.csv", "strokes.json", "report.json", "drawing.png", "plots.png", "video.mp4")
"""The files ``draw`` and ``run`` write; those an earlier run left and this one does not write are removed."""


def write_outputs(
    out_dir: Path,
    job: Job,
    result: SimResult,
    report: dict[str, Any],
    strokes_doc: dict[str, Any],
    extra: Callable[[Path], None] | None = None,
) -> None:
    """Write trace.csv, strokes.json, report.json (and what ``extra`` adds) into ``out_dir`` all at once."""
    out_dir = out_dir.resolve()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        write_trace_csv(result.trace, tmp / "trace.csv")
        (tmp / "strokes.json").write_text(json.dumps(strokes_doc, indent=1) + "\n")
        (tmp / "report.json").write_text(json.dumps(report, indent=2) + "\n")
        if extra is not None:
            extra(tmp)
        out_dir.mkdir(exist_ok=True)
        written = {f.name for f in tmp.iterdir()}
        for name in OUTPUT_FILES:
            if name not in written and (out_dir / name).is_file():
                (out_dir / name).unlink()  # an earlier run's, which would not match this one
        for f in sorted(tmp.iterdir()):
            os.replace(f, out_dir / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
