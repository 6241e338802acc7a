"""The QP objective ½ΔqᵀHΔq + fᵀΔq of one IK step, for any list of mink tasks, as ``mink.solve_ik`` builds it.

Each task contributes ‖C (J Δq + α e)‖² with C = diag(cost), α its gain, e its error and J its Jacobian, and a
Levenberg-Marquardt term μ = lm_damping·‖C α e‖² on the diagonal::

    H = Σ JᵀC²J + (damping + Σ μ)·I        f = Σ α JᵀC²e

(mink's ``Task.compute_qp_residual`` and ``solve_ik._compute_qp_objective``). :class:`Objective` assembles the
tasks it recognises from one world-aligned Jacobian [J_p; J_r] per frame (``mj_jacSite``, ``mj_jacBody`` or
``mj_jacGeom``), shared by every task on that frame: each such task's rows are T·[J_p; J_r] for a small matrix T,
so a frame's tasks add up to Jᵀ K J and Jᵀ g with K = Σ TᵀC²T (6×6, or 3×3 when no task turns the frame) and
g = Σ α TᵀC²e, built from a few floats:

- ``mink.FrameTask`` with isotropic position and orientation costs and a target attitude equal to the frame's
  (quaternions within :data:`SAME_ATTITUDE`): mink's error is (Rᵀ(p* − p), 0) and its Jacobian −Rᵀ[J_p; J_r]
  (mink's SE(3) ``jlog`` is the identity at zero rotation); R drops out of the isotropic costs: T = I, e = (p − p*, 0);
- ``mink.AxisAlignTask`` (axis a of the frame toward the world direction t): mink's error a − Rᵀt and Jacobian
  −[Rᵀt]ₓRᵀJ_r, turned by R: T = [0, −[t]ₓ], e = Ra − t, so TᵀT = [0; I − ttᵀ] and Tᵀe = [0; t × Ra];
- :class:`~fibo_qp.tasks.PlaneTask`: T = [nᵀ, 0], e = n·p − offset − d*;
- ``mink.PostureTask`` on a model of hinge and slide joints only: J = I, e = q − q*: a diagonal.

Anything else (another task type, a subclass, a held attitude, per-axis costs, a free joint) goes through the
task's own ``compute_qp_residual`` (or ``compute_qp_objective`` when it has no residual form), as in mink.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import mink
import mujoco
import numpy as np
from mink.constants import FRAME_TO_JAC_FUNC, FRAME_TO_POS_ATTR, FRAME_TO_XMAT_ATTR
from mink.exceptions import TargetNotSet

from fibo_qp.ik.box_qp import BoxQP
from fibo_qp.tasks import PlaneTask

#: Largest quaternion difference (per component) under which a frame task's target attitude counts as the
#: frame's own: a rotation error below ~2e-12 rad, whose effect on the step is below 1e-11 of it.
SAME_ATTITUDE = 1e-12


class _Frame:
    """One frame's shared Jacobian, views of its pose and scratch for its K and g."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, frame_type: str, frame_id: int):
        nv = model.nv
        self.model, self.data, self.frame_id = model, data, frame_id
        self.jac_func = FRAME_TO_JAC_FUNC[frame_type]
        self.pos = getattr(data, FRAME_TO_POS_ATTR[frame_type])[frame_id]
        self.xmat = getattr(data, FRAME_TO_XMAT_ATTR[frame_type])[frame_id]
        self.jac = np.zeros((6, nv))
        self.jacp = np.zeros((3, nv))
        self.jacp_t = self.jacp.T
        self.jac_t = self.jac.T
        self.K6, self.K3 = np.zeros((6, 6)), np.zeros((3, 3))
        self.KJ6, self.KJ3 = np.zeros((6, nv)), np.zeros((3, nv))
        self.g6, self.g3 = np.zeros(6), np.zeros(3)
        self.quat = np.zeros(4)
        self.K: list[float] = [0.0] * 36
        self.g: list[float] = [0.0] * 6
        self.turns = False  # whether any task weighs the rotation rows

    def start(self) -> None:
        """Zero K and g for a new assembly."""
        self.K = [0.0] * 36
        self.g = [0.0] * 6
        self.turns = False  # whether any task weighs the rotation rows


class Objective:
    """H and f of the IK QP for the tasks of one configuration (its model and data), into preallocated arrays.

    Args:
        configuration: The mink configuration the tasks are evaluated at.
    """

    def __init__(self, configuration: mink.Configuration):
        model = configuration.model
        self.configuration = configuration
        self.model, self.data, self.nv = model, configuration.data, model.nv
        hinge_slide = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        #: Whether qpos and dof addresses coincide and q ⊖ q* = q − q* (hinge and slide joints only).
        self.flat = model.nq == model.nv and all(int(t) in hinge_slide for t in model.jnt_type)
        self._frames: dict[tuple[Any, str], _Frame] = {}
        self._plans: dict[tuple[mink.BaseTask, ...], list[tuple[Any, Any]]] = {}
        #: Tasks that the last :meth:`assemble` left to mink's own assembly.
        self.fallback_tasks = 0
        self._tmp = np.zeros((self.nv, self.nv))
        self._tmp_f = np.zeros(self.nv)
        self._diag = np.zeros(self.nv)

    def _frame(self, name: Any, frame_type: str) -> _Frame:
        key = (name, frame_type)
        frame = self._frames.get(key)
        if frame is None:
            frame_id = self.configuration._resolve_frame_id(name, frame_type)
            frame = self._frames[key] = _Frame(self.model, self.data, frame_type, frame_id)
        return frame

    def _plan(self, tasks: Sequence[mink.BaseTask]) -> list[tuple[Any, Any]]:
        """(handler, (task, frame)) per task, memoised on the tasks (tasks compare by identity)."""
        key = tuple(tasks)
        plan = self._plans.get(key)
        if plan is None:
            plan = []
            for task in tasks:
                kind = type(task)
                if kind is mink.FrameTask:
                    plan.append((self._frame_task, (task, self._frame(task.frame_name, task.frame_type))))
                elif kind is PlaneTask:
                    plan.append((self._plane_task, (task, self._frame(task.frame_name, task.frame_type))))
                elif kind is mink.AxisAlignTask:
                    plan.append((self._axis_task, (task, self._frame(task.frame_name, task.frame_type))))
                elif kind is mink.PostureTask and self.flat:
                    plan.append((self._posture_task, (task, None)))
                else:
                    plan.append((self._other_task, (task, None)))
            if len(self._plans) > 64:
                self._plans.clear()
            self._plans[key] = plan
        return plan

    def assemble(self, tasks: Sequence[mink.BaseTask], damping: float, qp: BoxQP) -> None:
        """Write H and f of ``tasks`` at the configuration's current q into ``qp.H`` and ``qp.f``."""
        plan = self._plan(tasks)
        frames: list[_Frame] = []
        self._mu = damping
        self._rows: list[tuple[np.ndarray, np.ndarray]] = []
        self._dense: list[tuple[np.ndarray, np.ndarray]] = []
        self._post_h: list[float] | None = None
        self.fallback_tasks = 0
        for handler, (task, frame) in plan:
            if frame is not None and frame not in frames:
                frame.start()
                frames.append(frame)
            handler(task, frame)
        H, f = qp.H, qp.f
        first = True
        for frame in frames:
            self._add_frame(frame, H, f, first)
            first = False
        if first:
            H.fill(0.0)
            f.fill(0.0)
        if self._rows:
            W = np.vstack([w for w, _ in self._rows])
            we = np.concatenate([e for _, e in self._rows])
            H += W.T @ W
            f -= we @ W
        if self._post_h is not None:
            post_h, post_f = self._post_h, self._post_f
            qp.H_diag += [h + self._mu for h in post_h]
            f += post_f
        else:
            qp.H_diag += self._mu
        for H_task, c_task in self._dense:
            H += H_task
            f += c_task

    def _add_frame(self, frame: _Frame, H: np.ndarray, f: np.ndarray, first: bool) -> None:
        """H += JᵀKJ, f += Jᵀg for one frame (written, not added, when ``first``)."""
        model, data = self.model, self.data
        if frame.turns:
            frame.jac_func(model, data, frame.jac[:3], frame.jac[3:], frame.frame_id)
            J, JT, K, KJ, g = frame.jac, frame.jac_t, frame.K6, frame.KJ6, frame.g6
            K.reshape(-1)[:] = frame.K
            g[:] = frame.g
        else:
            frame.jac_func(model, data, frame.jacp, None, frame.frame_id)
            J, JT, K, KJ, g = frame.jacp, frame.jacp_t, frame.K3, frame.KJ3, frame.g3
            Kl = frame.K
            K.reshape(-1)[:] = Kl[0:3] + Kl[6:9] + Kl[12:15]
            g[:] = frame.g[:3]
        np.dot(K, J, out=KJ)
        if first:
            np.dot(JT, KJ, out=H)
            np.dot(g, J, out=f)
        else:
            np.dot(JT, KJ, out=self._tmp)
            H += self._tmp
            np.dot(g, J, out=self._tmp_f)
            f += self._tmp_f

    # -- the recognised tasks ---------------------------------------------------------------------------------

    def _frame_task(self, task: mink.FrameTask, frame: _Frame) -> None:
        target = task.transform_target_to_world
        if target is None:
            raise TargetNotSet(task.__class__.__name__)
        c = task.cost.tolist()
        t = target.wxyz_xyz.tolist()
        mujoco.mju_mat2Quat(frame.quat, frame.xmat)
        w = frame.quat.tolist()
        same = max(abs(t[0] - w[0]), abs(t[1] - w[1]), abs(t[2] - w[2]), abs(t[3] - w[3])) <= SAME_ATTITUDE or (
            max(abs(t[0] + w[0]), abs(t[1] + w[1]), abs(t[2] + w[2]), abs(t[3] + w[3])) <= SAME_ATTITUDE
        )
        if not (same and c[0] == c[1] == c[2] and c[3] == c[4] == c[5]):
            self._other_task(task, None)
            return
        p = frame.pos.tolist()
        a = task.gain
        cp2, cr2 = c[0] * c[0], c[3] * c[3]
        d = (p[0] - t[4], p[1] - t[5], p[2] - t[6])
        K, g = frame.K, frame.g
        K[0] += cp2
        K[7] += cp2
        K[14] += cp2
        if cr2 != 0.0:
            K[21] += cr2
            K[28] += cr2
            K[35] += cr2
            frame.turns = True
        s = a * cp2
        g[0] += s * d[0]
        g[1] += s * d[1]
        g[2] += s * d[2]
        if task.lm_damping:
            self._mu += task.lm_damping * s * a * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])

    def _plane_task(self, task: PlaneTask, frame: _Frame) -> None:
        n = task.normal
        if n is None:
            raise TargetNotSet(task.__class__.__name__)
        nx, ny, nz = n.tolist()
        p = frame.pos.tolist()
        e = nx * p[0] + ny * p[1] + nz * p[2] - task.offset - task.target_distance
        c2 = float(task.cost[0]) ** 2
        K, g = frame.K, frame.g
        K[0] += c2 * nx * nx
        K[1] += c2 * nx * ny
        K[2] += c2 * nx * nz
        K[6] += c2 * ny * nx
        K[7] += c2 * ny * ny
        K[8] += c2 * ny * nz
        K[12] += c2 * nz * nx
        K[13] += c2 * nz * ny
        K[14] += c2 * nz * nz
        s = task.gain * c2 * e
        g[0] += s * nx
        g[1] += s * ny
        g[2] += s * nz
        if task.lm_damping:
            self._mu += task.lm_damping * s * task.gain * e

    def _axis_task(self, task: mink.AxisAlignTask, frame: _Frame) -> None:
        t = task.target_dir
        if t is None:
            raise TargetNotSet(task.__class__.__name__)
        tx, ty, tz = t.tolist()
        R = frame.xmat.tolist()
        a = task.axis.tolist()
        zx = R[0] * a[0] + R[1] * a[1] + R[2] * a[2]  # z = R a, the frame's axis in the world
        zy = R[3] * a[0] + R[4] * a[1] + R[5] * a[2]
        zz = R[6] * a[0] + R[7] * a[1] + R[8] * a[2]
        c2 = float(task.cost[0]) ** 2
        if c2 == 0.0:
            return
        K, g = frame.K, frame.g
        # c²(I − ttᵀ) in the rotation block (t is unit: mink normalises it)
        K[21] += c2 * (1.0 - tx * tx)
        K[22] -= c2 * tx * ty
        K[23] -= c2 * tx * tz
        K[27] -= c2 * ty * tx
        K[28] += c2 * (1.0 - ty * ty)
        K[29] -= c2 * ty * tz
        K[33] -= c2 * tz * tx
        K[34] -= c2 * tz * ty
        K[35] += c2 * (1.0 - tz * tz)
        s = task.gain * c2
        g[3] += s * (ty * zz - tz * zy)  # α c² (t × z)
        g[4] += s * (tz * zx - tx * zz)
        g[5] += s * (tx * zy - ty * zx)
        frame.turns = True
        if task.lm_damping:
            ex, ey, ez = zx - tx, zy - ty, zz - tz
            self._mu += task.lm_damping * s * task.gain * (ex * ex + ey * ey + ez * ez)

    def _posture_task(self, task: mink.PostureTask, _: None) -> None:
        target = task.target_q
        if target is None:
            raise TargetNotSet(task.__class__.__name__)
        c = task.cost.tolist()
        a = task.gain
        c2 = [x * x for x in c]
        e = [x - y for x, y in zip(self.data.qpos.tolist(), target.tolist(), strict=True)]
        post_f = [a * w * x for w, x in zip(c2, e, strict=True)]
        if self._post_h is None:
            self._post_h, self._post_f = c2, post_f
        else:
            self._post_h = [x + y for x, y in zip(self._post_h, c2, strict=True)]
            self._post_f = [x + y for x, y in zip(self._post_f, post_f, strict=True)]
        if task.lm_damping:
            self._mu += task.lm_damping * a * sum(w * x * x for w, x in zip(post_f, e, strict=True))

    def _other_task(self, task: mink.BaseTask, _: None) -> None:
        """mink's own assembly of a task (its weighted residual, or its dense objective)."""
        self.fallback_tasks += 1
        residual = task.compute_qp_residual(self.configuration)
        if residual is None:
            self._dense.append(tuple(task.compute_qp_objective(self.configuration)))  # type: ignore[arg-type]
            return
        weighted_jacobian, weighted_error, mu = residual
        self._rows.append((weighted_jacobian, weighted_error))
        self._mu += mu
