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
from mink.exceptions import TargetNotSet
from mink.tasks import BaseTask

from fibo_qp.ik.box_qp import BoxQP
from fibo_qp.ik.terms import Frame, axis_term, frame_term, plane_term
from fibo_qp.tasks import PlaneTask

FRAME, PLANE, AXIS, POSTURE, OTHER = range(5)


class Objective:
    """H and f of the IK QP for the tasks of one configuration (its model and data), into preallocated arrays.

    Args:
        configuration: The mink configuration the tasks are evaluated at.

    Attributes:
        fallback_tasks: How many tasks the last :meth:`assemble` left to mink's own assembly.
    """

    def __init__(self, configuration: mink.Configuration):
        model = configuration.model
        self.configuration = configuration
        self.model, self.data, self.nv = model, configuration.data, model.nv
        self._qpos = self.data.qpos
        hinge_slide = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        #: Whether qpos and dof addresses coincide and q ⊖ q* = q − q* (hinge and slide joints only).
        self.flat = model.nq == model.nv and all(int(t) in hinge_slide for t in model.jnt_type)
        self._frames: dict[tuple[Any, str], Frame] = {}
        self._plans: dict[tuple[BaseTask, ...], tuple[list[tuple[int, Any, Any]], list[Frame]]] = {}
        self._posture: dict[int, tuple[Any, ...]] = {}
        self._layouts: dict[tuple[Any, ...], tuple[Any, ...]] = {}
        self.fallback_tasks = 0

    def _frame(self, name: Any, frame_type: str) -> Frame:
        key = (name, frame_type)
        frame = self._frames.get(key)
        if frame is None:
            frame_id = self.configuration._resolve_frame_id(name, frame_type)
            frame = self._frames[key] = Frame(self.model, self.data, frame_type, frame_id)
        return frame

    def _plan(self, tasks: Sequence[BaseTask]) -> tuple[list[tuple[int, Any, Any]], list[Frame]]:
        """(kind, task, frame) per task and the frames they use, memoised on the tasks (compared by identity)."""
        key = tuple(tasks)
        memo = self._plans.get(key)
        if memo is None:
            plan: list[tuple[int, Any, Any]] = []
            kinds = {mink.FrameTask: FRAME, PlaneTask: PLANE, mink.AxisAlignTask: AXIS}
            for task in tasks:
                kind = kinds.get(type(task), OTHER)
                if kind != OTHER:
                    plan.append((kind, task, self._frame(task.frame_name, task.frame_type)))  # type: ignore[attr-defined]
                elif type(task) is mink.PostureTask and self.flat:
                    plan.append((POSTURE, task, None))
                else:
                    plan.append((OTHER, task, None))
            frames: list[Frame] = []
            for _, _, frame in plan:
                if frame is not None and frame not in frames:
                    frames.append(frame)
            if len(self._plans) > 64:
                self._plans.clear()
            memo = self._plans[key] = (plan, frames)
        return memo

    def assemble(self, tasks: Sequence[BaseTask], damping: float, qp: BoxQP) -> None:
        """Write H and f of ``tasks`` at the configuration's current q into ``qp.H`` and ``qp.f``."""
        plan, frames = self._plan(tasks)
        for frame in frames:
            frame.start()
        mu = damping
        rows: list[tuple[np.ndarray, np.ndarray]] = []  # the other tasks' (C·J, C·α·e)
        dense: list[tuple[np.ndarray, np.ndarray]] = []
        post: list[tuple[Any, ...]] = []
        fallback = 0
        for kind, task, frame in plan:
            if kind == FRAME:
                m = frame_term(task, frame)
                if m is not None:
                    mu += m
                    continue
            elif kind == PLANE:
                mu += plane_term(task, frame)
                continue
            elif kind == AXIS:
                mu += axis_term(task, frame)
                continue
            elif kind == POSTURE:
                post.append(self._posture_cache(task))
                continue
            fallback += 1  # mink's own assembly: the task's weighted residual, or its dense objective
            residual = task.compute_qp_residual(self.configuration)
            if residual is None:
                dense.append(tuple(task.compute_qp_objective(self.configuration)))
            else:
                rows.append((residual[0], -residual[1]))  # mink's weighted error is C·(−α·e)
                mu += residual[2]
        self.fallback_tasks = fallback
        if len(frames) == 1 and not rows:  # the usual case: one frame (the pen's), its rows and a posture task
            key: tuple[Any, ...] = (len(frames[0].r), len(post))
        else:
            key = (tuple([len(frame.r) for frame in frames]), len(post), tuple([len(e) for _, e in rows]))
        layout = self._layouts.get(key)
        if layout is None:
            layout = self._layout(key)
        W, we, frame_blocks, post_blocks, row_blocks = layout
        for frame, (W_block, we_block) in zip(frames, frame_blocks, strict=True):
            frame.write(W_block, we_block)
        qpos = self._qpos
        for (task, target, c, ac, e), (W_block, we_block, held) in zip(post, post_blocks, strict=True):
            if held[0] is not c:  # a new cost: the posture rows C·I
                W_block[:] = np.diag(c)
                held[0] = c
            np.subtract(qpos, target, out=e)  # q ⊖ q* on hinge and slide joints
            np.multiply(ac, e, out=we_block)  # C·α·e
            if task.lm_damping:
                mu += task.lm_damping * float(we_block @ we_block)
        for (task_W, task_we), (W_block, we_block) in zip(rows, row_blocks, strict=True):
            W_block[:] = task_W
            we_block[:] = task_we
        np.dot(W.T, W, out=qp.H)  # every task's weighted rows W = C·J, stacked: WᵀW, as mink
        np.dot(we, W, out=qp.f)
        qp.H_diag += mu
        for H_task, c_task in dense:
            qp.H += H_task
            qp.f += c_task

    def _layout(self, key: tuple[Any, ...]) -> tuple[Any, ...]:
        """Stacked rows W, right-hand sides, and their blocks per frame, posture task and other task."""
        frame_rows, n_post, other_rows = ((key[0],), key[1], ()) if len(key) == 2 else key
        nv = self.nv
        m = sum(frame_rows) + nv * n_post + sum(other_rows)
        W, we = np.zeros((m, nv)), np.zeros(m)
        i, frame_blocks, post_blocks, row_blocks = 0, [], [], []
        for k in frame_rows:
            frame_blocks.append((W[i : i + k], we[i : i + k]))
            i += k
        for _ in range(n_post):
            post_blocks.append((W[i : i + nv], we[i : i + nv], [None]))
            i += nv
        for k in other_rows:
            row_blocks.append((W[i : i + k], we[i : i + k]))
            i += k
        if len(self._layouts) > 16:
            self._layouts.clear()
        layout = self._layouts[key] = (W, we, frame_blocks, post_blocks, row_blocks)
        return layout

    def _posture_cache(self, task: mink.PostureTask) -> tuple[Any, ...]:
        """(task, q*, c, c·α, scratch) of a ``PostureTask`` on hinge and slide joints: J = I, e = q − q*."""
        target = task.target_q
        if target is None:
            raise TargetNotSet(task.__class__.__name__)
        cache = self._posture.get(id(task))
        key = (task.cost.tolist(), task.gain)
        if cache is None or cache[0] is not task or cache[1] != key:
            c = task.cost.copy()
            cache = self._posture[id(task)] = (task, key, c, task.gain * c, np.zeros(self.nv))
        return task, target, cache[2], cache[3], cache[4]
