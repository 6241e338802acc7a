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

The tasks and limits are mink objects and stay the source of errors, Jacobians and bounds, but the QP is assembled
into preallocated arrays (:mod:`fibo_qp.ik.objective`, :mod:`fibo_qp.ik.limits`) and handed to the solver
directly (:mod:`fibo_qp.ik.box_qp`): the problem :func:`mink.solve_ik` builds (:meth:`QPInverseKinematics.solve_mink`
solves it that way, and the tests compare), without its generic overhead (``benchmarks/bench_ik_step.py``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

import mink
import mujoco
import numpy as np
import numpy.typing as npt

from fibo_qp.errors import ConfigError, IKError
from fibo_qp.ik.box_qp import BoxQP, check_solver
from fibo_qp.ik.limits import BoxLimits
from fibo_qp.ik.objective import Objective
from fibo_qp.messages import JointTrajectoryPoint, TaskState
from fibo_qp.robot import PEN_SITE, Robot
from fibo_qp.tasks import PlaneTask

#: Keys of the config's ``ik:`` section that other backends read.
IGNORED_KEYS = ("backend", "branch")

#: The pen axis in the ``pen_tip`` site's frame: its z axis, pointing out of the tip.
PEN_AXIS = (0.0, 0.0, 1.0)


@dataclass
class IKSettings:
    """Settings of the QP inverse kinematics (the config's ``ik:`` section).

    Attributes:
        solver: QP solver, one of the installed ones (``daqp`` is called directly).
        position_cost: Pen position task cost [cost/m].
        orientation_cost: Pen orientation task cost [cost/rad] (0 for the 3-joint arm).
        plane_cost: Pen-to-canvas distance task cost [cost/m].
        axis_cost: Pen axis task cost [cost/rad]: keeps the pen's axis along the canvas normal, into the canvas
            (0: off, as for the 3-joint arm, which cannot orient its pen; a robot folder's config sets it). The
            task's error a − Rᵀt has norm 2·sin(θ/2) ≈ θ at an angle θ [rad] off the normal.
        posture_cost: Posture task cost toward home [cost/rad].
        damping: Levenberg-Marquardt damping added to the QP's Hessian diagonal [cost].
        velocity_limit_scale: QP joint-velocity limit as a fraction of the robot's limit, in (0, 1].

    Raises:
        ConfigError: A value has the wrong type or is out of range; the message names the key.
    """

    solver: str = "daqp"
    position_cost: float = 1.0
    orientation_cost: float = 0.0
    plane_cost: float = 1.0
    axis_cost: float = 0.0
    posture_cost: float = 1e-3
    damping: float = 1e-6
    velocity_limit_scale: float = 1.0

    def __post_init__(self) -> None:
        check_solver(self.solver)
        for name in ("position_cost", "orientation_cost", "plane_cost", "axis_cost", "posture_cost", "damping"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
                raise ConfigError(f"ik.{name}: must be a number >= 0, got {value!r}")
            setattr(self, name, float(value))
        scale = self.velocity_limit_scale
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not 0 < scale <= 1:
            raise ConfigError(f"ik.velocity_limit_scale: must be a number in (0, 1], got {scale!r}")
        self.velocity_limit_scale = float(scale)

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> IKSettings:
        """Settings from the config's ``ik:`` mapping (``backend`` and ``branch`` are ignored).

        Raises:
            ConfigError: An unknown key, or a bad value.
        """
        known = {f.name for f in fields(cls)}
        for key in values:
            if key not in known and key not in IGNORED_KEYS:
                allowed = ", ".join(sorted(known | set(IGNORED_KEYS)))
                raise ConfigError(f"ik.{key}: unknown key; allowed keys: {allowed}")
        return cls(**{k: v for k, v in values.items() if k in known})  # type: ignore[arg-type]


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
        steps: QP solves (by :meth:`step` or :meth:`solve`).
        velocity_limited_steps: Solves where a joint-velocity bound was active.
        range_limited_steps: Solves where a joint-range bound was active.
    """

    def __init__(self, robot: Robot, settings: IKSettings | None = None):
        self.robot = robot
        self.settings = settings = IKSettings() if settings is None else settings
        model = robot.model
        self._qpos_adr, self._dof_adr = robot.qpos_adr, robot.dof_adr
        order = np.arange(model.nq)
        self._in_order = np.array_equal(robot.qpos_adr, order) and np.array_equal(robot.dof_adr, order)
        self.configuration = mink.Configuration(model, model.qpos0.copy())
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
        self.bounds = BoxLimits.for_robot(robot, settings.velocity_limit_scale)
        self.limits: list[mink.Limit] = [self.bounds.range_limit, self.bounds.velocity_limit]
        self.objective = Objective(
            model, self.pen_task, self.posture_task, self.plane_task, robot.pen_site_id, self.axis_task
        )
        self._qp = BoxQP(model.nv, settings.solver)
        self.steps = 0
        self.velocity_limited_steps = 0
        self.range_limited_steps = 0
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
        self._target_quat, self._target_pos = self._target[:4], self._target[4:]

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
        tasks: list[mink.Task] = [self.pen_task, self.posture_task]
        if self._plane_on:
            tasks.append(self.plane_task)
        if self._axis_on:
            tasks.append(self.axis_task)
        return tasks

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
        self.set_pen_axis(-self.plane_task.normal)

    def clear_plane(self) -> None:
        """Turn the plane task off (the pen axis task keeps its direction)."""
        self._plane_on = False

    def set_pen_axis(self, direction: npt.ArrayLike | None) -> None:
        """Aim the pen axis (:data:`PEN_AXIS` of the site) along ``direction`` (world, shape (3,), any length).

        The axis task is in the QP when ``axis_cost`` > 0; None takes it out.

        Raises:
            mink.exceptions.InvalidTarget: ``direction`` has another shape, or is zero.
        """
        if direction is None:
            self._axis_on = False
            return
        self.axis_task.set_target(np.asarray(direction, dtype=float))
        self._axis_on = bool(self.axis_task.cost[0] > 0.0)

    def hold_attitude(self, rotation: npt.ArrayLike | None) -> None:
        """Give the pen task a fixed attitude target (a world rotation matrix, shape (3, 3)).

        None (the default) makes the target attitude follow the pen's current one, for arms without the joints
        to orient the pen. A held attitude takes the slower path that calls the tasks themselves.
        """
        if rotation is None:
            self._held_quat = None
            return
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.asarray(rotation, dtype=float).reshape(9))
        self._held_quat = quat

    def set_target(self, p: np.ndarray) -> None:
        """Set the task targets for the pen target ``p`` [m, world], shape (3,), at the current q_r."""
        self._target_pos[:] = p
        if self._held_quat is not None:
            self._target_quat[:] = self._held_quat
        elif self.settings.orientation_cost > 0:  # with no orientation cost the attitude target does not matter
            mujoco.mju_mat2Quat(self._target_quat, self._site_xmat)
        if self._plane_on:
            plane = self.plane_task
            plane.target_distance = float(plane.normal @ p) - plane.offset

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
        qpos = self.configuration.data.qpos
        q_r = qpos.copy() if self._in_order else qpos[self._qpos_adr]
        self.set_target(ref_next.p)
        dq = self._solve(dt)
        qpos += dq  # hinge and slide joints: qpos and dof addresses coincide
        self.configuration.update()
        return JointTrajectoryPoint(q=q_r, dq=dq / dt if self._in_order else dq[self._dof_adr] / dt)

    def solve(self, dt: float) -> np.ndarray:
        """Solve the QP at the current q_r and targets, without moving q_r.

        Returns:
            Velocity v = Δq / dt [rad/s], shape (nv,), in MuJoCo's dof order.

        Raises:
            IKError: The QP is infeasible or the solver failed.
        """
        return self._solve(dt) / dt

    def solve_mink(self, dt: float) -> np.ndarray:
        """Solve the same problem with stock :func:`mink.solve_ik` (the reference the fast path must match).

        Returns:
            Velocity v = Δq / dt [rad/s], shape (nv,), in MuJoCo's dof order.
        """
        s = self.settings
        return mink.solve_ik(self.configuration, self.tasks, dt, s.solver, damping=s.damping, limits=self.limits)

    def _solve(self, dt: float) -> np.ndarray:
        """Δq [rad], shape (nv,), in the QP's own buffer."""
        cfg, qp = self.configuration, self._qp
        self._assemble()
        self.bounds.update(cfg.data.qpos, dt, cfg, qp.lb, qp.ub)
        if not qp.solve():
            raise self._failure(qp.status)
        vel, rng = self.bounds.active(qp.x)
        self.steps += 1
        self.velocity_limited_steps += vel
        self.range_limited_steps += rng
        return qp.x

    def _assemble(self) -> None:
        """H and f of the QP at the current q_r and targets, by the fast path when it applies."""
        cfg, qp, damping = self.configuration, self._qp, self.settings.damping
        if self.objective.applies(self._held_quat is not None):
            self.objective.assemble_pen(cfg, self._plane_on, damping, qp, self._axis_on)
        else:
            self.objective.assemble(cfg, self.tasks, damping, qp)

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
        self._assemble()
        self.bounds.range_box(cfg.data.qpos, qp.lb, qp.ub)
        if not qp.solve():
            raise self._failure(qp.status)
        cfg.data.qpos += qp.x  # hinge and slide joints: qpos and dof addresses coincide
        cfg.update()
        return qp.x

    def _failure(self, status: str) -> IKError:
        q, target = self.q, self._target[4:].copy()
        message = (
            f"ik: the QP step failed ({status}) at q_r = {np.round(q, 4).tolist()} rad for the pen target "
            f"{np.round(target, 4).tolist()} m{self.bounds.explain_empty(self._qp.lb, self._qp.ub)}"
        )
        return IKError(message, q=q, target=target, status=status)
