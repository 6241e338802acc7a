"""QP differential inverse kinematics on mink: the kinematics server's ``"qp"`` backend.

The IK keeps its own reference configuration q_r in a mink :class:`~mink.Configuration`. Each control tick it
solves, over the joint displacement Δq [rad]::

    minimise   Σ_tasks ‖W (J Δq + e)‖² + damping·‖Δq‖²
    subject to −q̇_max·s·dt ≤ Δq ≤ q̇_max·s·dt          (mink VelocityLimit, s = velocity_limit_scale)
               −g·(q_r − q_min) ≤ Δq ≤ g·(q_max − q_r)   (mink ConfigurationLimit, gain g = 0.95)

with e = current − target for each task (mink's convention): the pen ``FrameTask`` toward p_r(t + dt) (the
look-ahead carries the feed-forward), a small ``PostureTask`` toward home and, once :meth:`set_plane` is called,
the :class:`~fibo_qp.tasks.PlaneTask` and, when ``axis_cost`` > 0, mink's ``AxisAlignTask`` that turns the pen's
axis (the ``pen_tip`` site's z axis, :data:`PEN_AXIS`) along −n, into the canvas, leaving the roll about it free.
It returns q̇_r = Δq / dt and advances q_r += Δq.

Each step writes this QP with :class:`~fibo_qp.ik.pen_qp.PenQP` (from the pen site's Jacobian, no search) or,
for what it does not cover (a held attitude, per-axis costs, a limit of the user's own), with
:func:`fibo_qp.ik.solve_ik`'s general assembly: mink's problem either way (:meth:`~QPInverseKinematics.solve_mink`
solves it with :func:`mink.solve_ik`; the tests compare). The pen task's target attitude is the pen's current one
at every step (unless :meth:`~QPInverseKinematics.hold_attitude` holds one): the orientation cost only resists
turning within a step.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from fibo_qp.errors import IKError, ModelError
from fibo_qp.ik.pen_qp import PenQP
from fibo_qp.ik.settings import IGNORED_KEYS, PEN_AXIS, IKSettings
from fibo_qp.ik.solve_ik import problem_for
from fibo_qp.messages import JointTrajectoryPoint, TaskState
from fibo_qp.robot import PEN_SITE, Robot
from fibo_qp.tasks import PlaneTask

__all__ = ["IGNORED_KEYS", "PEN_AXIS", "IKSettings", "QPInverseKinematics"]


class QPInverseKinematics:
    """Inverse backend ``"qp"``: one QP step per control tick on the IK's own reference q_r.

    Args:
        robot: The arm (its joint ranges, velocity limits, pen site and home configuration).
        settings: Costs, damping, solver and velocity-limit scale (defaults: :class:`IKSettings`).

    Attributes:
        configuration: The mink configuration holding q_r.
        pen_task: Pen ``FrameTask`` on ``pen_tip``. Its target is p_r(t + dt) with, unless
            :meth:`hold_attitude` set one, the pen's current attitude (``orientation_cost`` then only resists
            attitude changes within a step).
        posture_task: ``PostureTask`` toward ``robot.q_home``.
        plane_task: The canvas plane task, used once :meth:`set_plane` is called.
        axis_task: mink ``AxisAlignTask`` on the site's :data:`PEN_AXIS`, used when ``axis_cost`` > 0 and a
            direction is set (:meth:`set_plane` sets −n; :meth:`set_pen_axis` any).
        limits: ``[ConfigurationLimit, VelocityLimit]``, always passed together.
        bounds: The bounds of the last solve (:class:`~fibo_qp.ik.limits.Bounds`).
        pen_path: Whether the last solve's QP was written by :class:`~fibo_qp.ik.pen_qp.PenQP` (else by the
            general path).
        steps: QP solves (by :meth:`step` or :meth:`solve`).
        velocity_limited_steps: Solves where a joint-velocity bound was active.
        range_limited_steps: Solves where a joint-range bound was active.

    Raises:
        ModelError: A joint is neither a hinge nor a slide.
    """

    def __init__(self, robot: Robot, settings: IKSettings | None = None):
        self.robot = robot
        self.settings = settings = IKSettings() if settings is None else settings
        model = robot.model
        box_joints = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        if not all(int(t) in box_joints for t in model.jnt_type) or model.nq != model.nv:
            raise ModelError("ik: the QP backend supports hinge and slide joints only")
        self._qpos_adr, self._dof_adr = robot.qpos_adr, robot.dof_adr
        order = np.arange(model.nq)
        self._in_order = np.array_equal(robot.qpos_adr, order) and np.array_equal(robot.dof_adr, order)
        self.configuration = mink.Configuration(model, model.qpos0.copy())
        self._model, self._data, self._has_equalities = model, self.configuration.data, model.neq > 0
        self._qpos = self._data.qpos
        self.pen_task = mink.FrameTask(
            PEN_SITE, "site", position_cost=settings.position_cost, orientation_cost=settings.orientation_cost
        )
        self.posture_task = mink.PostureTask(model, cost=settings.posture_cost)
        home = model.qpos0.copy()
        home[self._qpos_adr] = robot.q_home
        self.posture_task.set_target(home)
        self.plane_task = PlaneTask(PEN_SITE, "site", cost=settings.plane_cost)
        self._plane_on = False
        self.axis_task = mink.AxisAlignTask(PEN_SITE, "site", axis=PEN_AXIS, cost=settings.axis_cost)
        self._axis_on = False
        self._held_quat: np.ndarray | None = None
        scale = settings.velocity_limit_scale
        velocities = {name: scale * float(v) for name, v in zip(robot.joint_names, robot.velocity_limit, strict=True)}
        self.range_limit = mink.ConfigurationLimit(model)
        self.velocity_limit = mink.VelocityLimit(model, velocities)
        self.limits: list[mink.Limit] = [self.range_limit, self.velocity_limit]
        self._range_only: list[mink.Limit] = [self.range_limit]
        self._problem = problem_for(self.configuration)
        self.bounds = self._problem.bounds
        self._qp = self._problem.qp_for(settings.solver, None, check=True)
        self._tasks: list[mink.Task] = []
        self._update_tasks()
        self._pen_qp = PenQP(self)
        self.pen_path, self._dt = False, (0.0, np.array(0.0))  # dt [s] and as a 0-d array (Δq / dt: same quotients)
        self.steps = self.velocity_limited_steps = self.range_limited_steps = 0
        self.reset(robot.q_home)

    def reset(self, q: npt.ArrayLike) -> None:
        """Set the reference configuration q_r [rad], shape (n,) in the robot's joint order.

        A q_r outside the joint ranges by more than the velocity limit can recover in one step makes the next
        step's QP infeasible (:class:`~fibo_qp.errors.IKError`).
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (self.robot.nq,):
            raise ValueError(f"q must have shape ({self.robot.nq},), got {q.shape}")
        cfg = self.configuration
        cfg.data.qpos[self._qpos_adr] = q
        cfg.update()
        self._site_xmat = cfg.data.site_xmat[self.robot.pen_site_id]
        self.pen_task.set_target_from_configuration(cfg)
        self._target = self.pen_task.transform_target_to_world.wxyz_xyz  # type: ignore[union-attr]
        xyz = self._target[4:].data.cast("B").cast("d")  # the target position [m], as a memoryview of floats
        self._target_quat, self._target_xyz = self._target[:4], xyz

    @property
    def q(self) -> np.ndarray:
        """The reference configuration q_r [rad], shape (n,), in the robot's joint order (a copy)."""
        return self.configuration.data.qpos[self._qpos_adr]

    @property
    def last_status(self) -> str:
        """The solver's status at the last step."""
        return self._qp.status

    @property
    def tasks(self) -> list[mink.Task]:
        """The tasks of the QP: pen, posture and, when on, the plane and the pen axis tasks."""
        return list(self._tasks)

    def _update_tasks(self) -> None:
        tasks: list[mink.Task] = [self.pen_task, self.posture_task]
        if self._plane_on:
            tasks.append(self.plane_task)
        if self._axis_on:
            tasks.append(self.axis_task)
        self._tasks = tasks

    @property
    def axis_on(self) -> bool:
        """Whether the pen axis task is in the QP (``axis_cost`` > 0 and a direction set)."""
        return self._axis_on

    def set_plane(self, point: npt.ArrayLike, normal: npt.ArrayLike) -> None:
        """Turn the plane task on, for the canvas plane through ``point`` [m, world] with normal ``normal``.

        Each step the plane task's target distance is the reference's own, n·(p_r(t + dt) − point): it adds
        weight ``plane_cost`` [cost/m] along the normal, which keeps the pen on the plane when the in-plane
        target cannot be met within the limits. It also aims the pen axis task at −n (into the canvas): the
        task is in the QP when ``axis_cost`` > 0.
        """
        self.plane_task.set_plane(point, normal)
        self._plane_on = True
        assert self.plane_task.normal is not None
        self._normal = self.plane_task.normal.tolist()
        self.set_pen_axis(-self.plane_task.normal)

    def clear_plane(self) -> None:
        """Turn the plane task off (the pen axis task keeps its direction)."""
        self._plane_on = False
        self._update_tasks()

    def set_pen_axis(self, direction: npt.ArrayLike | None) -> None:
        """Aim the pen axis (:data:`PEN_AXIS` of the site) along ``direction`` (world, shape (3,), any length).

        The axis task is in the QP when ``axis_cost`` > 0; None takes it out.

        Raises:
            mink.exceptions.InvalidTarget: ``direction`` has another shape, or is zero.
        """
        if direction is None:
            self._axis_on = False
        else:
            self.axis_task.set_target(np.asarray(direction, dtype=float))
            self._axis_on = bool(self.axis_task.cost[0] > 0.0)
        self._update_tasks()

    def hold_attitude(self, rotation: npt.ArrayLike | None) -> None:
        """Give the pen task a fixed attitude target (a world rotation matrix, shape (3, 3)).

        None (the default) makes the target attitude follow the pen's current one, for arms without the joints
        to orient the pen. A held attitude takes mink's own assembly of the pen task (its error has a rotation).
        """
        if rotation is None:
            self._held_quat = None
            return
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.asarray(rotation, dtype=float).reshape(9))
        self._held_quat = quat

    def set_target(self, p: np.ndarray) -> None:
        """Set the task targets for the pen target ``p`` [m, world], shape (3,), at the current q_r.

        The pen task's target attitude is the held one, or else the pen's current one, whatever the orientation
        cost (mink's frame error couples position and attitude: a stale attitude would bend the position task).
        """
        x, y, z = p.tolist() if isinstance(p, np.ndarray) else p
        self._target_xyz[0], self._target_xyz[1], self._target_xyz[2] = x, y, z  # fewer instructions than [:] = p
        if self._held_quat is not None:
            self._target_quat[:] = self._held_quat
        else:
            mujoco.mju_mat2Quat(self._target_quat, self._site_xmat)
        if self._plane_on:
            n = self._normal
            self.plane_task.target_distance = n[0] * x + n[1] * y + n[2] * z - self.plane_task.offset

    def step(self, ref: TaskState, ref_next: TaskState, dt: float) -> JointTrajectoryPoint:
        """Joint reference for the pen reference; advances q_r by one QP step toward ``ref_next.p``.

        Args:
            ref: Pen reference at t (unused: q_r is the IK's own, and the look-ahead carries the feed-forward).
            ref_next: Pen reference at t + dt; its position is the pen task's target [m, world].
            dt: Control period [s].

        Returns:
            q = q_r at t [rad] and dq = Δq / dt [rad/s], in the robot's joint order.

        Raises:
            IKError: The QP is infeasible or the solver failed (q_r is left unchanged).
        """
        qpos = self._qpos
        q_r = qpos.copy() if self._in_order else qpos[self._qpos_adr]
        self.set_target(ref_next.p)
        dq = self._solve(dt, same_attitude=self._held_quat is None)
        qpos += dq  # hinge and slide joints: qpos and dof addresses coincide
        self._forward()
        if dt != self._dt[0]:  # dividing by a 0-d array takes fewer instructions than by a Python float
            self._dt = (dt, np.array(dt))
        return JointTrajectoryPoint(q=q_r, dq=dq / self._dt[1] if self._in_order else dq[self._dof_adr] / dt)

    def _forward(self) -> None:
        """The configuration's forward kinematics, as ``mink.Configuration.update`` runs it."""
        if self._has_equalities:
            self.configuration.update()
        else:
            mujoco.mj_kinematics(self._model, self._data)
            mujoco.mj_comPos(self._model, self._data)

    def solve(self, dt: float) -> np.ndarray:
        """Solve the QP at the current q_r and targets, without moving q_r: v = Δq / dt [rad/s], shape (nv,), in
        MuJoCo's dof order (:class:`~fibo_qp.errors.IKError` when the QP is infeasible or the solver fails)."""
        return self._solve(dt) / dt

    def solve_mink(self, dt: float) -> np.ndarray:
        """:meth:`solve` by stock :func:`mink.solve_ik` (the reference both paths must match) [rad/s]."""
        s = self.settings
        return mink.solve_ik(self.configuration, self._tasks, dt, s.solver, damping=s.damping, limits=self.limits)

    def _solve(self, dt: float, same_attitude: bool = False) -> np.ndarray:
        """Δq [rad], shape (nv,), in the QP's buffer (``same_attitude``: the target attitude was just set)."""
        qp, damping = self._qp, self.settings.damping
        self.pen_path = self._pen_qp.assemble(qp, dt, damping, same_attitude)
        solved = qp.solve() if self.pen_path else self._problem.solve_dq(qp, self._tasks, dt, damping, self.limits)
        if not solved:
            raise self._failure(qp.status)
        vel, rng = self._pen_qp.active(qp.x, qp.x_values) if self.pen_path else self.bounds.active(qp.x)
        self.steps += 1
        self.velocity_limited_steps += vel
        self.range_limited_steps += rng
        return qp.x

    def converge_step(self, p: np.ndarray) -> np.ndarray:
        """One step of the same QP toward the pen target ``p`` [m, world], with the joint ranges but no velocity
        limit, applied to q_r: a Gauss-Newton step on the tasks' weighted errors (for planning, see
        :class:`~fibo_qp.kinematics.numeric.NumericIK`).

        Returns:
            The step Δq [rad], shape (nv,), in MuJoCo's dof order (the QP's buffer: copy it to keep it).

        Raises:
            IKError: The QP is infeasible or the solver failed (q_r is left unchanged).
        """
        cfg, qp = self.configuration, self._qp
        self.set_target(p)
        if not self._problem.solve_dq(qp, self._tasks, 1.0, self.settings.damping, self._range_only):
            raise self._failure(qp.status)
        cfg.data.qpos += qp.x  # hinge and slide joints: qpos and dof addresses coincide
        cfg.update()
        return qp.x

    def _failure(self, status: str) -> IKError:
        q, target = self.q, self._target[4:].copy()
        message = (
            f"ik: the QP step failed ({status}) at q_r = {np.round(q, 4).tolist()} rad for the pen target "
            f"{np.round(target, 4).tolist()} m{self.bounds.explain_empty()}"
        )
        return IKError(message, q=q, target=target, status=status)
