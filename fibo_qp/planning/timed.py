"""Mapping a plan to joint space and timing it: the preflight that runs before anything moves.

:func:`planner` chooses how paths are mapped to joint space (the lab arm's closed form, or the QP converged for any
other arm) and where the plan starts; :func:`timed_plan` preflights and times every move, and adds the turns of the
pen axis from and back to home for an arm that holds its pen along the canvas normal.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ModelError
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.limits import JointLimits
from fibo_qp.planning.plan import MoveSpec, Sampler, analytic_sampler, time_plan
from fibo_qp.planning.reach import Overshoot
from fibo_qp.robot import Robot
from fibo_qp.timing.settings import TimingSettings
from fibo_qp.trajectory.move import Move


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
        overshoot: How far a point is out of reach, and at how many points per move to ask (what an out-of-reach
            error reports: the farthest point).
    """

    sampler: Sampler
    q_start: np.ndarray
    turns: tuple[Any, np.ndarray] | None = None
    overshoot: Overshoot | None = None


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
        return Planner(analytic_sampler(kin), robot.q_home.copy(), overshoot=Overshoot(kin.overshoot, 65))
    from fibo_qp.ik.qp_ik import PEN_AXIS, IKSettings
    from fibo_qp.kinematics.numeric import NumericIK

    nik = NumericIK(robot, IKSettings.from_mapping(config["ik"]), canvas.normal, canvas.origin)
    q_home = robot.q_home.copy()
    far = Overshoot(lambda p: nik.overshoot(p, q_home), 3)  # each point costs a converged QP: ends and middle
    if config["ik"]["axis_cost"] <= 0:
        return Planner(nik.sample_joint_path, q_home, overshoot=far)
    fk = ForwardKinematics(robot)
    fk.position(robot.q_home)
    axis_home = fk.data.site_xmat[robot.pen_site_id].reshape(3, 3) @ np.asarray(PEN_AXIS, dtype=float)
    q_start = nik.solve(fk.position(robot.q_home), robot.q_home)
    return Planner(nik.sample_joint_path, q_start, (nik, axis_home), far)


def timing_limits(config: dict[str, Any], robot: Robot) -> JointLimits:
    """The joint limits the timing must keep: every limit that the inverse kinematics will enforce.

    The robot's own limits; with the QP backend, its joint velocity bound is ``ik.velocity_limit_scale`` × the
    robot's limit [rad/s], so the timing keeps that (timing faster than the QP's bound would pull the pen off its
    path wherever the bound binds).
    """
    limits = robot.limits
    if config["ik"]["backend"] == "qp":
        scale = float(config["ik"]["velocity_limit_scale"])
        limits = dataclasses.replace(limits, velocity_limit=scale * np.asarray(limits.velocity_limit, dtype=float))
    return limits


def timed_plan(moves: list[MoveSpec], config: dict[str, Any], robot: Robot, canvas: Canvas) -> list[Move]:
    """Preflight and time a plan's moves; for an arm that holds its pen axis, with the turns from and back to home."""
    plan = planner(config, robot, canvas)
    timing, travel_speed = timing_settings(config)
    limits = timing_limits(config, robot)
    timed: list[Move] = list(
        time_plan(
            moves, plan.sampler, robot, timing, travel_speed, q_start=plan.q_start, limits=limits, far=plan.overshoot
        )
    )
    if plan.turns is None and config["trajectory"]["home_legs"] == "joint":
        from fibo_qp.planning.joint_legs import joint_space_legs

        timed = joint_space_legs(timed, robot, canvas, timing, travel_speed)
    if plan.turns is not None:
        from fibo_qp.planning.turn import plan_turn

        nik, axis_home = plan.turns
        p_home = ForwardKinematics(robot).position(robot.q_home)
        down = -canvas.normal
        first = plan_turn("travel", nik, robot, p_home, robot.q_home, axis_home, down, timing, limits)
        last = plan_turn("home", nik, robot, p_home, timed[-1].q_end, down, axis_home, timing, limits)
        timed = [first, *timed, last]
    return timed
