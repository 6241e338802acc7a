"""Inverse position kinematics for any arm, by converging the QP of :mod:`fibo_qp.ik.qp_ik`, and a joint-path sampler.

Planning needs q(s) along each move's path, with q′(s) and q″(s) for the timing (:mod:`fibo_qp.timing.linear`). For the
lab's 3-joint arm the closed form gives them; for an arm with more joints than the pen's position fixes, the joint
path is whichever the QP picks among many, so it is computed by the QP itself. :class:`NumericIK` repeats the
control-tick QP of :class:`~fibo_qp.ik.qp_ik.QPInverseKinematics` on its own q — the same tasks and costs (pen position,
pen axis along −n, posture toward home, plane), the joint-range limits, no velocity limit — until the step
vanishes: a Gauss-Newton iteration on Σ‖W e‖², whose fixed point is where the control-tick QP settles for a pen
at rest. Then a few more steps with the posture task off take out the posture task's small bias (≤ ~10 µm on the pen
and ~1e-5 rad on q, the more the farther q is from home; the control loop has the same), so that the pen is on its
target to rounding; those steps are least-norm, so they do not move q along the self-motion (the roll of the pen
about its axis) that the posture task chose.

:meth:`NumericIK.sample_joint_path` walks a path, warm-starting each sample from the previous one (so the joint
path stays on one branch), and takes q′ and q″ by finite differences of the converged q(s) at s ± h (central; one
sided next to a path's ends and joins, where q″ may jump), with h = :data:`FD_STEP` [m] of path length.
:func:`pen_axis_errors` gives the angle between the pen axis and −n along a joint trajectory, for the report.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from fibo_qp.errors import IKError, ReachabilityError
from fibo_qp.ik.qp_ik import PEN_AXIS, IKSettings, QPInverseKinematics
from fibo_qp.robot import Robot
from fibo_qp.timing.linear import JointPathSamples
from fibo_qp.trajectory.moves import PathLike

#: Path length [m] between the finite-difference samples of q′ and q″.
FD_STEP = 1e-4
#: Converged when the largest joint step is below this [rad].
STEP_TOLERANCE = 1e-11
#: Steps of the posture-biased phase, and of the polishing phase, before giving up.
MAX_STEPS = 200
POLISH_STEPS = 20


def pen_axis_errors(robot: Robot, q: npt.ArrayLike, normal: npt.ArrayLike) -> np.ndarray:
    """Angle between the pen axis and −``normal`` (into the canvas) at each row of ``q``.

    Args:
        robot: The arm; its pen axis is :data:`fibo_qp.ik.qp_ik.PEN_AXIS` of the ``pen_tip`` site (the site's z axis).
        q: Joint positions [rad], shape (T, n), in the robot's joint order.
        normal: Canvas normal (world, pointing from the surface toward the pen), shape (3,), any length.

    Returns:
        Angles [deg], shape (T,), in [0, 180].
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    model, data = robot.model, mujoco.MjData(robot.model)
    axis = np.asarray(PEN_AXIS, dtype=float)
    out = np.empty(len(q))
    for i, row in enumerate(q):
        data.qpos[robot.qpos_adr] = row
        mujoco.mj_kinematics(model, data)
        z = data.site_xmat[robot.pen_site_id].reshape(3, 3) @ axis
        out[i] = np.degrees(np.arccos(np.clip(-float(z @ n), -1.0, 1.0)))
    return out


class NumericIK:
    """Inverse position kinematics by the IK's own QP, converged; and a joint-path sampler for the timing.

    Args:
        robot: The arm.
        settings: The QP's settings (``fibo_qp.ik.qp_ik.IKSettings``: costs, damping, solver); the same as the control
            loop's, so that the joint path planned is the one it follows.
        canvas_normal: Canvas normal (world, toward the pen): the pen axis task aims the pen along −n, when
            ``settings.axis_cost`` > 0. None: no axis task.
        canvas_point: A point of the canvas plane [m, world]: with it the plane task joins, as in the control loop.
        tolerance: Largest pen position error [m] accepted at a converged point.
        axis_tolerance: Largest pen axis error [rad] accepted at a converged point (when the axis task is on).

    Attributes:
        ik: The QP (its reference configuration is this solver's iterate).
        iterations: QP steps taken so far (all calls).
    """

    def __init__(
        self,
        robot: Robot,
        settings: IKSettings | None = None,
        canvas_normal: npt.ArrayLike | None = None,
        canvas_point: npt.ArrayLike | None = None,
        tolerance: float = 1e-6,
        axis_tolerance: float = 1e-6,
    ):
        self.robot = robot
        self.ik = ik = QPInverseKinematics(robot, settings)
        if canvas_point is not None and canvas_normal is not None:
            ik.set_plane(canvas_point, canvas_normal)  # also aims the axis task at −n
        elif canvas_normal is not None:
            ik.set_pen_axis(-np.asarray(canvas_normal, dtype=float))
        self.tolerance = float(tolerance)
        self.axis_tolerance = float(axis_tolerance)
        self.iterations = 0
        self._posture_cost = ik.posture_task.cost.copy()
        self._zero_posture = np.zeros_like(self._posture_cost)
        self._site = robot.pen_site_id
        self._axis = np.asarray(PEN_AXIS, dtype=float)

    def solve(self, p: npt.ArrayLike, q_seed: npt.ArrayLike) -> np.ndarray:
        """Joint positions [rad], shape (n,), that put the pen at ``p`` [m, world], from ``q_seed`` [rad].

        Raises:
            ReachabilityError: The iteration ends with the pen farther than ``tolerance`` from ``p`` (or its axis
                off by more than ``axis_tolerance``): the message gives the point and by how much.
        """
        p = np.asarray(p, dtype=float)
        ik = self.ik
        ik.reset(np.asarray(q_seed, dtype=float))
        try:
            self._iterate(p, MAX_STEPS)
            if self._within(*self.errors(p), factor=1e3):  # polish only what is close: it has no posture to hold it
                ik.posture_task.cost[:] = self._zero_posture
                self._iterate(p, POLISH_STEPS)
        except IKError as exc:
            raise ReachabilityError(f"pen position {_fmt(p)} m: the QP failed ({exc.status})") from None
        finally:
            ik.posture_task.cost[:] = self._posture_cost
        error, axis_error = self.errors(p)
        if not self._within(error, axis_error):
            axis = f" (its pen axis then {np.degrees(axis_error):.2f}° off the canvas normal)"
            raise ReachabilityError(
                f"pen position {_fmt(p)} m: the arm gets no closer than {error * 1000:.1f} mm to it with its joints "
                f"in range{axis if ik.axis_on else ''}",
                distance=error,
            )
        return ik.q.copy()

    def overshoot(self, p: npt.ArrayLike, q_seed: npt.ArrayLike) -> float:
        """How far [m] the pen stays from ``p`` [m, world] at best, iterating from ``q_seed`` [rad] (0: reached)."""
        try:
            self.solve(p, q_seed)
        except ReachabilityError as exc:
            return float(exc.distance) if exc.distance == exc.distance else float("inf")
        return 0.0

    def _within(self, error: float, axis_error: float, factor: float = 1.0) -> bool:
        return error <= factor * self.tolerance and axis_error <= factor * self.axis_tolerance

    def errors(self, p: np.ndarray) -> tuple[float, float]:
        """At the current iterate: the pen's distance to ``p`` [m] and its axis error [rad] (0 with no axis task)."""
        data = self.ik.configuration.data
        error = float(np.linalg.norm(data.site_xpos[self._site] - p))
        if not self.ik.axis_on:
            return error, 0.0
        target = self.ik.axis_task.target_dir
        assert target is not None
        z = data.site_xmat[self._site].reshape(3, 3) @ self._axis
        return error, float(np.arccos(np.clip(float(z @ target), -1.0, 1.0)))

    def _iterate(self, p: np.ndarray, max_steps: int) -> None:
        """QP steps toward ``p`` until the step vanishes; if it does not, back to the iterate nearest ``p``."""
        ik, site = self.ik, self._site
        pos = ik.configuration.data.site_xpos[site]
        best_q, best = ik.q.copy(), float(np.linalg.norm(pos - p))
        for _ in range(max_steps):
            dq = ik.converge_step(p)
            self.iterations += 1
            if float(np.max(np.abs(dq))) < STEP_TOLERANCE:
                return
            error = float(np.linalg.norm(pos - p))
            if error < best:
                best_q[:], best = ik.q, error
        ik.reset(best_q)

    def sample_joint_path(self, path: PathLike, s_grid: npt.ArrayLike, q_seed: npt.ArrayLike) -> JointPathSamples:
        """The joint image of ``path`` at ``s_grid``, with q′(s) and q″(s) (module docstring).

        Args:
            path: The pen's path p(s), s in [0, 1] (a Line, an Arc or a PathChain, whose ``breaks`` are its joins).
            s_grid: Path parameters, increasing, shape (k,) (e.g. :func:`fibo_qp.timing.linear.path_grid`).
            q_seed: Where the first sample's iteration starts [rad], shape (n,): the configuration at the path's
                start (the previous move's last sample, or home).

        Returns:
            ``JointPathSamples`` with q [rad], q′ and q″ [rad] per unit s, |p′| and |p″| [m].

        Raises:
            ReachabilityError: A point of the path (or a finite-difference neighbour) cannot be reached within
                ``tolerance``; the message gives the point and by how much.
        """
        s = np.asarray(s_grid, dtype=float)
        q_prev = np.asarray(q_seed, dtype=float)
        breaks = [float(b) for b in getattr(path, "breaks", (0.0, 1.0))]
        length = float(path.length)
        q_rows, dq_rows, d2q_rows, dp_n, d2p_n = [], [], [], [], []
        dq = np.zeros_like(q_prev)
        s_prev = float(s[0]) if s.size else 0.0
        for sk in s.tolist():
            # Warm start from the previous sample, one step ahead along its tangent (fewer iterations).
            q = self.solve(path.point(sk), self._clip(q_prev + (sk - s_prev) * dq))
            if length > 0:
                dq, d2q = self._derivatives(path, sk, q, dq, FD_STEP / length, breaks)
            else:
                dq = d2q = np.zeros_like(q)
            q_rows.append(q)
            dq_rows.append(dq)
            d2q_rows.append(d2q)
            dp_n.append(float(np.linalg.norm(path.d1(sk))))
            d2p_n.append(float(np.linalg.norm(path.d2(sk))))
            q_prev, s_prev = q, sk
        return JointPathSamples(
            s, np.array(q_rows), np.array(dq_rows), np.array(d2q_rows), np.array(dp_n), np.array(d2p_n)
        )

    def _clip(self, q: np.ndarray) -> np.ndarray:
        return np.clip(q, self.robot.q_lower, self.robot.q_upper)

    def _derivatives(
        self, path: PathLike, s: float, q: np.ndarray, dq_guess: np.ndarray, h: float, breaks: Sequence[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """q′ and q″ at s by finite differences of converged solutions; one-sided next to a join or an end.

        ``dq_guess`` (q′ nearby) only warm-starts the neighbours' iterations.
        """
        # The smooth piece [lo, hi] of the path that s belongs to (a join belongs to the piece it starts; the
        # sample just before a join, see path_grid, to the piece it ends).
        lo, hi = breaks[-2], breaks[-1]
        for b0, b1 in itertools.pairwise(breaks):
            if b0 <= s < b1:
                lo, hi = b0, b1
                break
        h = min(h, 0.25 * (hi - lo))
        if s - h < lo or s + h > hi:
            sign = 1.0 if s - h < lo else -1.0  # forward from the piece's start, backward to its end
            step = sign * h * dq_guess
            q1 = self.solve(path.point(s + sign * h), self._clip(q + step))
            q2 = self.solve(path.point(s + 2 * sign * h), self._clip(q1 + step))
            q3 = self.solve(path.point(s + 3 * sign * h), self._clip(q2 + step))
            dq = sign * (-3 * q + 4 * q1 - q2) / (2 * h)  # both second order in h
            d2q = (2 * q - 5 * q1 + 4 * q2 - q3) / (h * h)
            return dq, d2q
        step = h * dq_guess
        qm = self.solve(path.point(s - h), self._clip(q - step))
        qp = self.solve(path.point(s + h), self._clip(q + step))
        return (qp - qm) / (2 * h), (qp - 2 * q + qm) / (h * h)


def _fmt(p: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.4f}" for x in p) + "]"
