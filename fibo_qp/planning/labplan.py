"""Planning a lab via-point file (:mod:`fibo_qp.planning.labfile`): its moves, labelled, checked and timed.

- Each move of the file is a straight line in task space, timed from the joint limits (not the lab's fixed T).
  Moves shorter than :data:`ZERO_LENGTH` (a repeated point) are skipped and counted.
- The arm starts at its home (an arm that holds its pen along the normal first turns it there, as for ``draw``)
  and goes to the file's first point (the approach, move 0): along a line when it can, else in joint space. The
  lab's files start at the arm's zero pose, fully stretched: a singular configuration, which a task-space line cannot
  reach or leave at a finite joint speed (:mod:`fibo_qp.planning.jointpath`).
- A pen-up move that cannot be followed as a line (it starts or ends at a singular configuration, or leaves the
  workspace on its way) is followed in joint space between its ends, and listed; a drawn move that cannot is an error.
- Labels (the trace's ``state``, ``letter``, ``stroke``): consecutive drawn moves are one stroke, numbered from 0 in
  file order (``letter`` is ""); a pen-up move carries the number of the stroke it goes to (-1 after the last).
  Kinds: ``draw``; ``lower`` (a pen-up move onto a stroke's first point), ``raise`` (from a stroke's last point),
  ``travel`` (any other before the last stroke, and the approach), ``home`` (after the last stroke).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ModelError, ReachabilityError
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.paths.segments import Line
from fibo_qp.planning.jointpath import plan_joint_path
from fibo_qp.planning.labfile import LabFile
from fibo_qp.planning.plan import MoveSpec, time_plan
from fibo_qp.planning.timed import Planner, timing_limits
from fibo_qp.robot import Robot
from fibo_qp.timing.settings import TimingSettings
from fibo_qp.trajectory.move import Move

ZERO_LENGTH = 1e-6
"""A move shorter than this [m] (a repeated point) is skipped."""
EDGE = 1e-6
"""A point at most this far [m] beyond the arm's reach is taken at the reach (the stretched pose, rounded)."""


@dataclass
class LabPlan:
    """What planning a lab file found, for the report.

    Attributes:
        moves: The timed moves: the turn at home (an arm that holds its pen axis), the approach, then the file's
            moves that are not skipped.
        file_move: For each of ``moves``, the 1-based index of the file's move (point i to i + 1); 0 for the turn
            and the approach.
        skipped: The 1-based indices of the zero-length moves skipped.
        joint_space: ``{"move", "reason"}`` for each move followed in joint space (move 0: the approach).
        stretched_start: Whether the file's first point is at the edge of the arm's reach (the stretched pose).
        reach: The arm's reach from its shoulder [m].
    """

    moves: list[Move]
    file_move: list[int]
    skipped: list[int] = field(default_factory=list)
    joint_space: list[dict[str, Any]] = field(default_factory=list)
    stretched_start: bool = False
    reach: float = float("nan")


def shoulder_reach(robot: Robot) -> tuple[np.ndarray, float]:
    """The shoulder (the second joint's anchor at q = 0) [m, world] and the pen's distance from it there [m]."""
    data = mujoco.MjData(robot.model)
    mujoco.mj_kinematics(robot.model, data)
    jid = mujoco.mj_name2id(robot.model, mujoco.mjtObj.mjOBJ_JOINT, robot.joint_names[min(1, robot.nq - 1)])
    shoulder = data.xanchor[jid].copy()
    return shoulder, float(np.linalg.norm(data.site_xpos[robot.pen_site_id] - shoulder))


class PointIK:
    """Joint positions for single points: the closed form for the lab arm, the converged QP for any other arm."""

    def __init__(self, config: dict[str, Any], robot: Robot, canvas: Canvas):
        self.robot = robot
        self.kin: AnalyticKinematics | None = None
        try:
            self.kin = AnalyticKinematics(robot, branch=config["ik"]["branch"])
        except ModelError:
            from fibo_qp.ik.qp_ik import IKSettings
            from fibo_qp.kinematics.numeric import NumericIK

            self.nik = NumericIK(robot, IKSettings.from_mapping(config["ik"]), canvas.normal, canvas.origin)
        self.shoulder, self.reach = shoulder_reach(robot)

    def solve(self, p: np.ndarray, q_seed: np.ndarray, where: str) -> tuple[np.ndarray, bool]:
        """q [rad] at ``p`` [m], and whether ``p`` is at the edge of reach (stretched).

        Raises:
            ReachabilityError: ``p`` is out of reach; the message names ``where``, says by how much and the reach.
        """
        kin = self.kin
        if kin is None:
            try:
                return self.nik.solve(p, q_seed), False
            except ReachabilityError as exc:
                off = exc.distance if exc.distance == exc.distance else float("nan")
                raise ReachabilityError(
                    f"{where} {np.round(p, 6).tolist()} m is out of reach: off by {off * 1e3:.1f} mm (the closest "
                    f"the arm gets with its joints in range); the arm reaches {self.reach:.3f} m from its shoulder: "
                    "move the point closer, or set run.offset",
                    off,
                    self.reach,
                ) from None
        radial = np.array([np.hypot(p[0], p[1]) - kin.a0, p[2] - kin.h])
        d = float(np.linalg.norm(radial))
        if kin.reach_max < d <= kin.reach_max + EDGE:  # the stretched pose, as rounded in the file
            r, z = radial * (kin.reach_max / d) * (1.0 - 1e-12)
            yaw = np.arctan2(p[1], p[0])
            p = np.array([(kin.a0 + r) * np.cos(yaw), (kin.a0 + r) * np.sin(yaw), kin.h + z])
        try:
            return kin.ipk(p), abs(d - kin.reach_max) <= EDGE
        except ReachabilityError as exc:
            raise ReachabilityError(f"{where} is out of reach: {exc}; move it closer, or set run.offset") from None


def _labels(lab: LabFile, keep: list[int]) -> list[tuple[str, int]]:
    """(kind, stroke) of each kept move (0-based file indices ``keep``)."""
    drawn = [bool(lab.pen_down[i]) for i in keep]
    stroke_of, k = [], -1
    for j, d in enumerate(drawn):
        if d and (j == 0 or not drawn[j - 1]):
            k += 1
        stroke_of.append(k)
    last = max((j for j, d in enumerate(drawn) if d), default=-1)
    out = []
    for j, d in enumerate(drawn):
        if d:
            out.append(("draw", stroke_of[j]))
            continue
        after = j > 0 and drawn[j - 1]
        before = j + 1 < len(drawn) and drawn[j + 1]
        target = stroke_of[j] + 1 if j <= last else -1
        if j > last:
            out.append(("raise" if after else "home", -1))
        elif before and not after:
            out.append(("lower", target))
        elif after and not before:
            out.append(("raise", target))
        else:
            out.append(("travel", target))
    return out


def plan_lab(
    lab: LabFile,
    config: dict[str, Any],
    robot: Robot,
    planner: Planner,
    timing: TimingSettings,
    travel_speed: float,
) -> LabPlan:
    """Check every point of the file, then time the approach and the file's moves (module docstring).

    Raises:
        ReachabilityError: A point out of reach (named by its 1-based index, with by how much and the reach), or a
            drawn move that cannot be followed as a line.
    """
    src, pts = lab.source, lab.points
    limits = timing_limits(config, robot)  # every limit the QP enforces
    ik = PointIK(config, robot, lab.canvas)
    q_pts, seed = [], planner.q_start
    stretched = False
    for i, p in enumerate(pts):
        q, edge = ik.solve(p, seed, f"{src}: point {i + 1}")
        stretched = stretched or (i == 0 and edge)
        q_pts.append(q)
        seed = q
    lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    keep = [i for i in range(len(lengths)) if lengths[i] >= ZERO_LENGTH]
    skipped = [i + 1 for i in range(len(lengths)) if lengths[i] < ZERO_LENGTH]
    plan = LabPlan([], [], skipped, stretched_start=stretched, reach=ik.reach)
    data = mujoco.MjData(robot.model)
    data.qpos[robot.qpos_adr] = robot.q_home
    mujoco.mj_kinematics(robot.model, data)
    p_home = data.site_xpos[robot.pen_site_id].copy()
    if planner.turns is not None:  # turn the pen onto the normal at home first, as draw does
        from fibo_qp.planning.turn import plan_turn

        nik, axis_home = planner.turns
        down = -lab.canvas.normal
        plan.moves.append(plan_turn("travel", nik, robot, p_home, robot.q_home, axis_home, down, timing, limits))
        plan.file_move.append(0)
    first_stroke = 0 if any(lab.pen_down[i] for i in keep) else -1
    specs = [(0, MoveSpec("travel", Line(p_home, pts[0].copy()), "", first_stroke))]
    specs += [
        (i + 1, MoveSpec(kind, Line(pts[i], pts[i + 1]), "", stroke))
        for i, (kind, stroke) in zip(keep, _labels(lab, keep), strict=True)
    ]
    pen_up = timing.pen_up(travel_speed)
    q_prev = planner.q_start
    for index, spec in specs:
        i = index - 1
        name = (
            f"{src}: move {index} (point {index} to {index + 1}, {'drawn' if spec.pen_down else 'pen up'})"
            if index
            else f"{src}: the approach to point 1"
        )
        try:
            timed: Move = time_plan(
                [spec], planner.sampler, robot, timing, travel_speed, q_start=q_prev, limits=limits
            )[0]
        except ReachabilityError as exc:
            reason = str(exc).split(": ", 1)[-1].removesuffix(": move the stroke away from it")
            if spec.pen_down:
                raise ReachabilityError(f"{name} cannot be drawn as a line: {reason}") from None
            q_end = q_pts[i + 1]
            timed = plan_joint_path(spec.kind, "", spec.stroke, robot, q_prev, q_end, pen_up)
            where = " (the stretched zero pose, a singular configuration)" if index == 0 and stretched else ""
            what = "from home to point 1" if index == 0 else "not followable as a line"
            plan.joint_space.append({"move": index, "reason": f"{what}{where}: {reason}"})
        plan.moves.append(timed)
        plan.file_move.append(index)
        q_prev = timed.q_end
    return plan
