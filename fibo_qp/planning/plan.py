"""The plan: the moves that draw laid-out strokes, from home and back.

With ``trajectory.hops: blended`` (the default) the pen goes from home down onto the first stroke, from each
stroke's end to the next stroke's start, and from the last stroke home, each in ONE smooth move that leaves and
meets the paper along the normal and stays at ``lift`` wherever it is farther than ``lift`` from those two stroke
ends (:mod:`fibo_qp.planning.blended`, :mod:`fibo_qp.planning.hops`). With ``hops: straight``, for each stroke:
travel at ``lift`` to above its first point, lower straight along the normal onto it, draw it, raise straight along
the normal; after the last stroke, return home.

A stroke is drawn as one move per smooth run (:func:`fibo_qp.paths.chain.smooth_runs`): consecutive segments whose
tangents agree within ``tangent_tolerance`` (0.5° by default) form one :class:`~fibo_qp.paths.chain.PathChain`
followed with one α profile, so the pen does not stop at their joins. Gentle corners are rounded within
``trajectory.corner_tolerance`` first (:mod:`fibo_qp.paths.corners`); at a sharper corner it stops: every move ends
at rest on its via point. A closed loop such as "O" is one move too: the proximity detector reports its end only once
the pen has left it (:class:`~fibo_qp.scheduling.proximity.ProximityDetector`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from fibo_qp.errors import FiboQPError, ReachabilityError
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.limits import JointLimits
from fibo_qp.paths.chain import TANGENT_TOLERANCE
from fibo_qp.paths.segments import Line
from fibo_qp.planning.blended import blended_plan, draw_moves
from fibo_qp.planning.hops import JOIN_DISTANCE
from fibo_qp.planning.reach import Overshoot, farthest_out
from fibo_qp.planning.spec import KINDS, MoveSpec
from fibo_qp.planning.timed_move import TimedMove
from fibo_qp.robot import Robot
from fibo_qp.timing.linear import JointPathSamples, TimingSettings, path_grid, sample_joint_path, time_samples
from fibo_qp.trajectory.moves import LinearMove, PathLike, TrajectoryError

__all__ = ["KINDS", "MoveSpec", "TimedMove", "analytic_sampler", "build_plan", "plan_options", "time_plan"]

MAX_PATH_LENGTH = 100.0
"""A move longer than this [m] is out of reach of any arm; it is refused before its path is sampled."""


def plan_options(config: dict[str, Any]) -> dict[str, Any]:
    """The keyword arguments of :func:`build_plan` that the config's ``trajectory`` section sets."""
    section = config["trajectory"]
    return {
        "blend_hops": section["hops"] == "blended",
        "corner_tolerance": float(section["corner_tolerance"]),
        "corner_max_angle": math.radians(float(section["corner_max_angle"])),
    }


def build_plan(
    strokes: list,
    normal: np.ndarray,
    lift: float,
    p_home: np.ndarray,
    *,
    tangent_tolerance: float = TANGENT_TOLERANCE,
    blend_hops: bool = False,
    corner_tolerance: float = 0.0,
    corner_max_angle: float = 0.0,
) -> list[MoveSpec]:
    """The moves that draw ``strokes`` (laid out on the canvas, see :func:`fibo_qp.text.layout.layout`).

    Args:
        strokes: World strokes, each with ``letter``, ``stroke`` and ``segments`` (Lines and Arcs on the plane).
        normal: Canvas normal (unit), pointing toward the pen.
        lift: Pen retreat from the plane between strokes [m].
        p_home: Pen position at home [m, world]; the plan starts and ends there.
        tangent_tolerance: Largest tangent angle [rad] at a join drawn without a stop.
        blend_hops: Join raise, travel and lower into one blended move (:mod:`fibo_qp.planning.hops`) wherever a
            candidate keeps the clearance rule; otherwise three straight moves.
        corner_tolerance: Round a stroke's corners by tangent arcs within this distance [m] of them (0: never).
        corner_max_angle: Only corners turning by at most this angle [rad] are rounded.
    """
    if _far(strokes, p_home):  # out of any arm's reach: the preflight refuses it, without geometry at 1e8 m scales
        blend_hops, corner_tolerance = False, 0.0
    if blend_hops:
        return blended_plan(strokes, normal, lift, p_home, tangent_tolerance, corner_tolerance, corner_max_angle)
    up = lift * np.asarray(normal, dtype=float)
    moves: list[MoveSpec] = []
    here = np.asarray(p_home, dtype=float)
    last: np.ndarray | None = None  # the end of the stroke just drawn (None: at home)
    for ws in strokes:
        first = ws.segments[0].point(0.0)
        if last is None or float(np.linalg.norm(first - last)) > JOIN_DISTANCE:  # else drawn on, the pen down
            if last is not None:
                here = last + up
                moves.append(MoveSpec("raise", Line(last, here), *moves[-1].label))
            above = first + up
            if np.linalg.norm(above - here) > 1e-9:
                moves.append(MoveSpec("travel", Line(here, above), ws.letter, ws.stroke))
            moves.append(MoveSpec("lower", Line(above, first), ws.letter, ws.stroke))
        moves.extend(draw_moves(ws, tangent_tolerance, corner_tolerance, corner_max_angle))
        last = ws.segments[-1].point(1.0)
    if last is not None:
        here = last + up
        moves.append(MoveSpec("raise", Line(last, here), *moves[-1].label))
    if np.linalg.norm(here - p_home) > 1e-9:
        moves.append(MoveSpec("home", Line(here, np.asarray(p_home, dtype=float))))
    return moves


def _far(strokes: list, p_home: np.ndarray) -> bool:
    """Whether a stroke end lies farther than :data:`MAX_PATH_LENGTH` from home."""
    ends = [p for ws in strokes for p in (ws.segments[0].point(0.0), ws.segments[-1].point(1.0))]
    return any(not float(np.linalg.norm(p - p_home)) <= MAX_PATH_LENGTH for p in ends)


def _describe(move: MoveSpec) -> str:
    if move.index is not None:
        return f"moves[{move.index}] ({move.kind})"
    if move.letter:
        return f"letter '{move.letter}' stroke {move.stroke} ({move.kind})"
    return f"the way {move.kind}"


Sampler = Callable[[PathLike, np.ndarray, np.ndarray], JointPathSamples]
"""Maps a path's samples s (k,) to joint space, from a seed configuration [rad]: ``sampler(path, s, q_seed)``."""


def _out_of_reach(
    move: MoveSpec, exc: ReachabilityError, moves: list[MoveSpec], far: Overshoot | None
) -> tuple[str, str]:
    """What is out of reach in a plan (its farthest point, when ``far`` is known), and how to fix it."""
    worst, p, d = farthest_out(moves, far) if far is not None else (move, move.start, 0.0)
    if worst.index is not None:  # a via-point file's move
        fix = "edit that move's points (or run the file on another robot)"
    else:
        fix = "move the canvas closer (canvas.origin) or make the letters smaller (canvas.letter_height)"
    if d <= 0:  # not known: what the first point found out of reach says
        return f"{_describe(move)} is out of reach: {exc}", fix
    where = ", ".join(f"{x:.4g}" if abs(x) >= 1e3 else f"{x:.4f}" for x in p)
    by = f"{d * 1e3:.1f}" if d < 1e3 else f"{d * 1e3:.3g}"
    return f"{_describe(worst)} is out of reach: its farthest point [{where}] m is off by {by} mm", fix


def analytic_sampler(kin: AnalyticKinematics) -> Sampler:
    """The lab arm's sampler: closed-form IPK and its Jacobian (the seed is not needed)."""

    def sampler(path: PathLike, s: np.ndarray, q_seed: np.ndarray) -> JointPathSamples:
        return sample_joint_path(path, kin.ipk, kin.jacobian, s)

    return sampler


def time_plan(
    moves: list[MoveSpec],
    sampler: Sampler,
    robot: Robot,
    settings: TimingSettings,
    travel_speed: float | None = None,
    q_start: np.ndarray | None = None,
    limits: JointLimits | None = None,
    far: Overshoot | None = None,
) -> list[TimedMove]:
    """Preflight and time every move before anything moves.

    ``sampler`` maps each move's path to joint space: :func:`analytic_sampler` for the lab arm, or
    :meth:`fibo_qp.kinematics.numeric.NumericIK.sample_joint_path` for any arm; each move is seeded with the
    configuration the previous one ends at (the first with ``q_start``, default the robot's home).

    Pen-up moves across the canvas (``travel`` and ``home``) may use their own pen speed limit ``travel_speed``
    [m/s] and then ``settings.travel_jerk`` (:meth:`TimingSettings.pen_up`); the pen-down, lower and raise moves
    keep ``settings.pen_speed`` and ``settings.pen_jerk``. ``limits`` are the joint limits the
    timing keeps (default the robot's; :func:`fibo_qp.planning.timed.timing_limits` gives those the QP enforces).
    With ``far``, an out-of-reach plan is reported at its farthest point out of reach (not the first one found).

    Each move's path is sampled on a fine grid (:func:`fibo_qp.timing.linear.path_grid`), mapped to joint space (which
    checks every sample reachable) and checked inside the joint ranges; its α(t) is the fastest that keeps every
    joint and pen limit along those samples, slower only where the path needs it
    (:func:`fibo_qp.timing.path.time_path`).

    Raises:
        ReachabilityError: A point of the plan is out of reach or outside the joint ranges; the message names the
            letter, the stroke, the point and by how much.
    """
    timed: list[TimedMove] = []
    fast = settings if travel_speed is None else settings.pen_up(travel_speed)
    q_seed = robot.q_home if q_start is None else np.asarray(q_start, dtype=float)
    joint_limits = robot.limits if limits is None else limits
    for move in moves:
        move_settings = fast if move.kind in ("travel", "home") else settings
        best: tuple[MoveSpec, LinearMove, np.ndarray] | None = None
        error: ReachabilityError | None = None
        for path in (move.segment, *move.alternatives):
            option = dataclasses.replace(move, segment=path, alternatives=())
            try:
                motion, q = _time_move(option, sampler, robot, move_settings, q_seed, joint_limits, (moves, far))
            except ReachabilityError as exc:
                error = error or exc
                continue
            if best is None or motion.duration < best[1].duration:
                best = (option, motion, q)
        if best is None:
            assert error is not None
            raise error
        option, motion, q = best
        timed.append(TimedMove(option, motion, q[0], q[-1]))
        q_seed = q[-1]
    return timed


def _time_move(
    move: MoveSpec,
    sampler: Sampler,
    robot: Robot,
    move_settings: TimingSettings,
    q_seed: np.ndarray,
    joint_limits: JointLimits,
    context: tuple[list[MoveSpec], Overshoot | None],
) -> tuple[LinearMove, np.ndarray]:
    """Map one move's path to joint space, check it within the ranges, and time it (see :func:`time_plan`)."""
    moves, far = context
    try:
        length = float(move.segment.length)
        if not length <= MAX_PATH_LENGTH:  # no arm spans it (and its grid would not fit in memory)
            raise ReachabilityError(f"its path is {length:.3g} m long")
        samples = sampler(move.segment, path_grid(move.segment, move_settings), q_seed)
    except ReachabilityError as exc:
        finding, fix = _out_of_reach(move, exc, moves, far)
        raise ReachabilityError(finding, exc.distance, exc.reach, fix=fix) from None
    except TrajectoryError as exc:
        raise ReachabilityError(f"{_describe(move)}: {exc}") from None
    q = samples.q
    worst = np.maximum(robot.q_lower - q, q - robot.q_upper)
    if np.any(worst > 0):
        k, j = np.unravel_index(int(np.argmax(worst)), worst.shape)
        p = ", ".join(f"{x:.4f}" for x in move.segment.point(float(samples.s[k])))
        raise ReachabilityError(
            f"{_describe(move)} at [{p}] m needs {robot.joint_names[j]} = {q[k, j]:.3f} rad, outside its range "
            f"[{robot.q_lower[j]:.3f}, {robot.q_upper[j]:.3f}] rad by {worst[k, j]:.3f} rad"
        )
    try:
        motion = time_samples(move.segment, samples, joint_limits, move_settings, move.requested_duration)
    except FiboQPError as exc:
        raise ReachabilityError(f"{_describe(move)}: cannot be timed: {exc}") from None
    return motion, q
