"""The legs from and back to home in joint space, where that is faster (the lab's "joint mode").

The first move (home → onto the first stroke) and the last (off the last stroke → home) of a blended plan are
task-space paths that climb to ``lift`` along the normal and turn into a straight travel. A straight line in joint
space between the same two configurations (:class:`~fibo_qp.planning.jointpath.JointPathMove`, timed from the
joint limits and the pen-up speed ``trajectory.travel_speed`` like the lab files' joint moves) is often shorter in
time: the slowest joint sets it. So is a Bézier in joint space that leaves the plane along its normal
(:mod:`fibo_qp.planning.joint_curve`, control points :data:`LAMBDAS`). The fastest of these replaces the leg if it
is faster than the leg and, checked on :data:`SAMPLES` points of its pen path FK(q(α)): it keeps the clearance
rule (docs/canvas.md: at least ``lift`` from the plane farther than ``lift`` in the plane from the stroke end; no
ink off it), it leaves or meets the plane along the normal (within
:data:`~fibo_qp.planning.hops.NORMAL_LEG` of the plane the pen stays within :data:`NEAR` of the stroke end, in
the plane, as the blended hops do) and every sample is within the joint ranges.
"""

from __future__ import annotations

import numpy as np

from fibo_qp.analysis.clearance import clearance_deficit, height_and_offsets
from fibo_qp.canvas import Canvas
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.planning.hops import INK_RADIUS, NORMAL_LEG
from fibo_qp.planning.joint_curve import plan_joint_curve
from fibo_qp.planning.jointpath import plan_joint_path
from fibo_qp.robot import Robot
from fibo_qp.timing.settings import TimingSettings
from fibo_qp.trajectory.move import Move

SAMPLES = 1000
"""Points of a joint-space leg's pen path checked against the rule (0.1-0.2 mm apart on the lab arm's legs)."""

NEAR = 1e-4
"""[m] in-plane distance from the stroke end within which a joint-space leg must stay while lower than NORMAL_LEG."""


LAMBDAS = (0.0, 0.005, 0.01, 0.02, 0.03, 0.045)
"""[m] the control points tried: q_c = q_end_on_plane + λ·J⁺·n (0: the straight joint-space line)."""


def keeps_rule(fk: ForwardKinematics, robot: Robot, qs: np.ndarray, anchor: np.ndarray, canvas: Canvas) -> bool:
    """True if the joint-space path sampled at ``qs`` [rad] keeps the rule around the stroke end ``anchor`` [m]."""
    if np.any(qs < robot.q_lower) or np.any(qs > robot.q_upper):
        return False
    pts = np.array([fk.position(q) for q in qs])
    deficit, stray = clearance_deficit(pts, canvas.normal, [anchor], canvas.lift, INK_RADIUS)
    h, off = height_and_offsets(pts, canvas.normal, [anchor])
    along_normal = bool(np.all(off[h < NORMAL_LEG, 0] <= NEAR))
    return bool(deficit.max() <= 1e-9 and not stray.any() and along_normal)


def _candidates(
    move: Move, robot: Robot, fk: ForwardKinematics, q_plane: np.ndarray, normal: np.ndarray, pen_up: TimingSettings
) -> list[tuple[Move, np.ndarray]]:
    """The joint-space versions of ``move`` (line and Béziers leaving the plane along the normal), with samples."""
    q_a, q_b = np.asarray(move.q_start, dtype=float), np.asarray(move.q_end, dtype=float)
    up = np.linalg.pinv(fk.jacobian(q_plane)) @ normal  # [rad/m]: the joints' way straight off the plane
    alpha = np.linspace(0.0, 1.0, SAMPLES + 1)[:, None]
    out: list[tuple[Move, np.ndarray]] = []
    for lam in LAMBDAS:
        if lam == 0.0:
            line = plan_joint_path(move.kind, move.letter, move.stroke, robot, q_a, q_b, pen_up)
            out.append((line, q_a + alpha * (q_b - q_a)))
            continue
        q_c = q_plane + lam * up
        curve = plan_joint_curve(move.kind, move.letter, move.stroke, robot, q_a, q_c, q_b, pen_up)
        out.append((curve, curve.q(alpha)))
    return out


def joint_space_legs(
    timed: list[Move], robot: Robot, canvas: Canvas, timing: TimingSettings, travel_speed: float
) -> list[Move]:
    """``timed`` with its first and last moves in joint space where that is faster and keeps the rule (above).

    Only legs between home and a stroke end on the plane are considered (the blended plan's ``travel`` from home
    and ``home``); the rest of the plan is left as it is.
    """
    if len(timed) < 2:
        return timed
    fk = ForwardKinematics(robot)
    pen_up = timing.pen_up(travel_speed)
    out = list(timed)
    for index, anchor_end in ((0, "end"), (len(out) - 1, "start")):
        move = out[index]
        if move.kind not in ("travel", "home") or move.pen_down:
            continue
        anchor = np.asarray(getattr(move, anchor_end), dtype=float)
        if abs(float((anchor - canvas.origin) @ canvas.normal)) > 1e-9:
            continue  # not a leg that touches the plane (e.g. straight hops: it ends above the stroke)
        q_a, q_b = np.asarray(move.q_start, dtype=float), np.asarray(move.q_end, dtype=float)
        if (index == 0) != np.allclose(q_a, robot.q_home) or (index != 0) != np.allclose(q_b, robot.q_home):
            continue  # not from home / back to home
        q_plane = q_b if index == 0 else q_a
        for joint, qs in sorted(
            _candidates(move, robot, fk, q_plane, canvas.normal, pen_up), key=lambda c: c[0].duration
        ):
            if joint.duration >= out[index].duration:
                break
            if keeps_rule(fk, robot, qs, anchor, canvas):
                out[index] = joint
                break
    return out
