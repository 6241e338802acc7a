"""The plan: the moves that draw laid-out strokes, from home and back.

For each stroke: travel with the pen up (``lift`` from the plane) to above its first point, lower straight along
the normal onto it, draw it in linear mode, raise straight along the normal; after the last stroke, return home.
Travel moves run at constant height ``lift`` above the plane (or, the first one, from home down to that height on a
straight line), so the clearance is kept along the whole move.

A stroke is drawn as one move per smooth run (:func:`fibo_qp.paths.chain.smooth_runs`): consecutive segments whose
tangents agree within ``tangent_tolerance`` (0.5° by default) form one :class:`~fibo_qp.paths.chain.PathChain`
followed with one α profile, so the pen does not stop at their joins. At a corner it stops: every move ends at
rest on its via point. A closed loop such as "O" is one move too: the proximity detector reports its end only once
the pen has left it (:class:`~fibo_qp.scheduling.proximity.ProximityDetector`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fibo_qp.errors import FiboQPError, ReachabilityError
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.limits import JointLimits
from fibo_qp.messages import TaskState
from fibo_qp.paths.chain import TANGENT_TOLERANCE, as_path, smooth_runs
from fibo_qp.paths.segments import Line
from fibo_qp.planning.reach import Overshoot, farthest_out
from fibo_qp.robot import Robot
from fibo_qp.timing.linear import JointPathSamples, TimingSettings, path_grid, sample_joint_path, time_samples
from fibo_qp.trajectory.moves import LinearMove, PathLike, TrajectoryError

KINDS = ("travel", "lower", "draw", "raise", "home")
"""The kinds of move, in the order a stroke's moves come; ``home`` ends the plan (docs/via-points.md)."""
MAX_PATH_LENGTH = 100.0
"""A move longer than this [m] is out of reach of any arm; it is refused before its path is sampled."""


@dataclass
class MoveSpec:
    """One move between two via points, in linear mode: its geometry, before it is timed (then a :class:`TimedMove`).

    Attributes:
        kind: ``"travel"``, ``"lower"``, ``"draw"``, ``"raise"`` or ``"home"``.
        segment: The pen's path [m, world]: a :class:`~fibo_qp.paths.Line`, an :class:`~fibo_qp.paths.Arc`, or a
            :class:`~fibo_qp.paths.chain.PathChain` of tangent-continuous segments (one smooth run of a stroke).
        letter: The character drawn or approached ("" for the way home).
        stroke: The stroke index within the letter (-1 for the way home).
        requested_duration: A duration asked for [s] (None: as fast as the limits allow).
        index: The move's index in the via-point file it was read from (None: planned from text).
    """

    kind: str
    segment: PathLike
    letter: str = ""
    stroke: int = -1
    requested_duration: float | None = None
    index: int | None = None

    @property
    def pen_down(self) -> bool:
        """True while a stroke is drawn."""
        return self.kind == "draw"

    @property
    def start(self) -> np.ndarray:
        """First via point p_i [m, world]."""
        return self.segment.point(0.0)

    @property
    def end(self) -> np.ndarray:
        """Last via point p_f [m, world]."""
        return self.segment.point(1.0)


def build_plan(
    strokes: list,
    normal: np.ndarray,
    lift: float,
    p_home: np.ndarray,
    *,
    tangent_tolerance: float = TANGENT_TOLERANCE,
) -> list[MoveSpec]:
    """The moves that draw ``strokes`` (laid out on the canvas, see :func:`fibo_qp.text.layout.layout`).

    Args:
        strokes: World strokes, each with ``letter``, ``stroke`` and ``segments`` (Lines and Arcs on the plane).
        normal: Canvas normal (unit), pointing toward the pen.
        lift: Pen retreat from the plane between strokes [m].
        p_home: Pen position at home [m, world]; the plan starts and ends there.
        tangent_tolerance: Largest tangent angle [rad] at a join drawn without a stop.
    """
    up = lift * np.asarray(normal, dtype=float)
    moves: list[MoveSpec] = []
    here = np.asarray(p_home, dtype=float)
    for ws in strokes:
        first = ws.segments[0].point(0.0)
        last = ws.segments[-1].point(1.0)
        above = first + up
        if np.linalg.norm(above - here) > 1e-9:
            moves.append(MoveSpec("travel", Line(here, above), ws.letter, ws.stroke))
        moves.append(MoveSpec("lower", Line(above, first), ws.letter, ws.stroke))
        moves.extend(
            MoveSpec("draw", as_path(run), ws.letter, ws.stroke) for run in smooth_runs(ws.segments, tangent_tolerance)
        )
        here = last + up
        moves.append(MoveSpec("raise", Line(last, here), ws.letter, ws.stroke))
    if np.linalg.norm(here - p_home) > 1e-9:
        moves.append(MoveSpec("home", Line(here, np.asarray(p_home, dtype=float))))
    return moves


@dataclass
class TimedMove:
    """A :class:`MoveSpec` with its motion profile and its joint configurations at both ends.

    Attributes:
        move: The geometric move.
        motion: The generator's move (a :class:`~fibo_qp.trajectory.moves.LinearMove`).
        q_start: Joint configuration at the first via point [rad] (from the IPK used to time it).
        q_end: Joint configuration at the last via point [rad]; joint-space proximity compares against it.
    """

    move: MoveSpec
    motion: LinearMove
    q_start: np.ndarray
    q_end: np.ndarray

    @property
    def kind(self) -> str:
        return self.move.kind

    @property
    def letter(self) -> str:
        return self.move.letter

    @property
    def stroke(self) -> int:
        return self.move.stroke

    @property
    def pen_down(self) -> bool:
        return self.move.pen_down

    @property
    def start(self) -> np.ndarray:
        return self.move.start

    @property
    def end(self) -> np.ndarray:
        return self.move.end

    @property
    def duration(self) -> float:
        """The move's duration T [s]."""
        return self.motion.duration

    @property
    def requested_duration(self) -> float | None:
        """The duration asked for [s] (None: as fast as the limits allow)."""
        return self.motion.requested_duration

    @property
    def lengthened(self) -> bool:
        """True when the limits needed longer than the requested duration."""
        return self.motion.lengthened

    reached_in_joint_space = False
    """The pen moves: its end is judged in task space (or in joint space if the config asks)."""

    def reference(self, tau: float) -> TaskState:
        """The generator's pen reference at ``tau`` [s] since the move started."""
        return self.motion.reference(tau)

    def pen_axis(self, tau: float) -> np.ndarray | None:
        """No axis target of its own: the IK keeps the one it holds (the canvas normal, if any)."""
        return None

    def joint_reference(self, tau: float) -> None:
        """None: the IK maps the pen reference."""
        return None


def _describe(move: MoveSpec) -> str:
    if move.index is not None:
        return f"moves[{move.index}] ({move.kind})"
    if move.letter:
        return f"letter '{move.letter}' stroke {move.stroke} ({move.kind})"
    return f"the way {move.kind}"


Sampler = Callable[[PathLike, np.ndarray, np.ndarray], JointPathSamples]
"""Maps a path's samples s (k,) to joint space, from a seed configuration [rad]: ``sampler(path, s, q_seed)``."""


def _out_of_reach(move: MoveSpec, exc: ReachabilityError, moves: list[MoveSpec], far: Overshoot | None) -> str:
    """The message of an out-of-reach plan: its farthest point out of reach when ``far`` is known."""
    worst, p, d = farthest_out(moves, far) if far is not None else (move, move.start, 0.0)
    if worst.index is not None:  # a via-point file's move
        fix = "edit that move's points (or run the file on another robot)"
    else:
        fix = "move the canvas closer (canvas.origin) or make the letters smaller (canvas.letter_height)"
    if d <= 0:  # not known: what the first point found out of reach says
        return f"{_describe(move)} is out of reach: {exc}; {fix}"
    where = ", ".join(f"{x:.4g}" if abs(x) >= 1e3 else f"{x:.4f}" for x in p)
    by = f"{d * 1e3:.1f}" if d < 1e3 else f"{d * 1e3:.3g}"
    return f"{_describe(worst)} is out of reach: its farthest point [{where}] m is off by {by} mm; {fix}"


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
    [m/s]; the pen-down, lower and raise moves keep ``settings.pen_speed``. ``limits`` are the joint limits the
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
    fast = settings if travel_speed is None else dataclasses.replace(settings, pen_speed=travel_speed)
    q_seed = robot.q_home if q_start is None else np.asarray(q_start, dtype=float)
    joint_limits = robot.limits if limits is None else limits
    for move in moves:
        move_settings = fast if move.kind in ("travel", "home") else settings
        try:
            length = float(move.segment.length)
            if not length <= MAX_PATH_LENGTH:  # no arm spans it (and its grid would not fit in memory)
                raise ReachabilityError(f"its path is {length:.3g} m long")
            samples = sampler(move.segment, path_grid(move.segment, move_settings), q_seed)
        except ReachabilityError as exc:
            raise ReachabilityError(_out_of_reach(move, exc, moves, far), exc.distance, exc.reach) from None
        except TrajectoryError as exc:
            raise ReachabilityError(f"{_describe(move)}: {exc}") from None
        q = samples.q
        below = robot.q_lower - q
        above = q - robot.q_upper
        worst = np.maximum(below, above)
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
        timed.append(TimedMove(move, motion, q[0], q[-1]))
        q_seed = q[-1]
    return timed
