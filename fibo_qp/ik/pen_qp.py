"""The pen step's QP, written straight from the pen site's Jacobian: the IK's own tasks and limits, no search.

:mod:`fibo_qp.ik.objective` and :mod:`fibo_qp.ik.limits` assemble mink's QP for any list of tasks and limits, and
much of their time goes into finding out what they were given. :class:`~fibo_qp.ik.qp_ik.QPInverseKinematics`
always gives the same few: the pen ``FrameTask``, the ``PostureTask``, the plane and axis tasks when on, all on
one frame (the pen site), and its two limits. :class:`PenQP` writes that QP with one ``mj_jacSite``::

    W = [ L·[J_p; J_r] ]      we = [ r                ]      H = WᵀW + μ·I,   f = Wᵀ·we
        [ diag(c_q)    ]           [ c_q·α_q·(q − q*) ]

    max(−q̇_max·dt, −g·(q − q_min)) ≤ Δq ≤ min(q̇_max·dt, g·(q_max − q))

The rows L and right-hand sides r of the pen, plane and axis tasks are those of :mod:`fibo_qp.ik.terms`, the
posture rows C·I and the boxes those of the general path, in the same order and with the same float operations:
the QP is the general path's to the bit (to rounding when the posture task has Levenberg-Marquardt damping), and
so mink's; the tests compare both, and the steps with ``mink.solve_ik``. What is left out is the general path's
search: which task is which, which limit is a box, which rows go where.

It applies when the pen task's target attitude is the pen's own and its costs are isotropic, and the limits are
the IK's two; :meth:`PenQP.assemble` returns False otherwise and the IK takes the general path.
"""

from __future__ import annotations

import struct
from operator import lt, mul, sub
from typing import TYPE_CHECKING, Any

import numpy as np
from mink.exceptions import TargetNotSet

from fibo_qp.ik.box_qp import INF, BoxQP
from fibo_qp.ik.limits import ACTIVE_TOL
from fibo_qp.ik.terms import Frame, axis_term, frame_term, plane_term

if TYPE_CHECKING:
    from fibo_qp.ik.qp_ik import QPInverseKinematics


class PenQP:
    """The QP of one :class:`~fibo_qp.ik.qp_ik.QPInverseKinematics` (module docstring), into its buffers.

    Args:
        ik: The IK whose tasks, limits and configuration the QP is written from.
    """

    def __init__(self, ik: QPInverseKinematics):
        self.ik = ik
        model, data = ik.configuration.model, ik.configuration.data
        self.nv = nv = model.nv
        self._qpos = data.qpos
        self._frame = Frame(model, data, "site", ik.robot.pen_site_id)
        self._bounds = ik.bounds
        limit = ik.range_limit
        #: Whether the range limit is a box on every joint in order (else the general path writes it).
        self._full_range = list(limit.indices) == list(range(nv)) and len(limit._ball_qposadr) == 0
        self._lower, self._upper = limit.lower.tolist(), limit.upper.tolist()
        self._speeds: list[float | None] = [None] * nv  # q̇_max [rad/s] by dof, None: no velocity limit
        for i, v in zip(ik.velocity_limit.indices.tolist(), ik.velocity_limit.limit.tolist(), strict=True):
            self._speeds[i] = v
        self._boxes: dict[tuple[float, float], tuple[Any, ...]] = {}
        self._inner: list[float] | None = None  # the last box's "no bound active" steps (active())
        self._layouts: dict[int, tuple[Any, ...]] = {}
        self._posture_key: tuple[list[float], float, np.ndarray | None] = ([], 0.0, None)  # cost, gain, rows
        self._posture_ac: list[float] = []  # C·α of the posture task

    def assemble(self, qp: BoxQP, dt: float, damping: float, same_attitude: bool = False) -> bool:
        """Write H, f and the box of the IK's QP at its current q_r into ``qp``.

        Args:
            qp: The QP to write into.
            dt: Control period [s].
            damping: Levenberg-Marquardt damping of the QP [cost].
            same_attitude: The caller has just set the pen task's target attitude to the pen's own (else it is
                compared with the pen's).

        Returns:
            False (and nothing written) when the shortcut does not hold; the general path must assemble the QP.
        """
        ik = self.ik
        limits = ik.limits
        if not self._full_range or len(limits) != 2 or limits[0] is not ik.range_limit:
            return False
        if limits[1] is not ik.velocity_limit:
            return False
        frame = self._frame
        frame.start()
        mu = frame_term(ik.pen_task, frame, same_attitude)
        if mu is None:  # a held attitude or per-axis costs
            return False
        mu += damping
        if ik._plane_on:
            mu += plane_term(ik.plane_task, frame)
        if ik._axis_on:
            mu += axis_term(ik.axis_task, frame)
        k = len(frame.r)
        layout = self._layouts.get(k)
        if layout is None:
            W, we = np.zeros((k + self.nv, self.nv)), np.zeros(k + self.nv)
            layout = self._layouts[k] = (W, W.T, we, we.data, struct.Struct(f"{k + self.nv}d"), W[:k], W[k:])
        W, WT, we, we_view, we_format, W_frame, W_posture = layout
        q = self._qpos.tolist()
        rhs, mu_posture = self._posture(W_posture, q)
        mu += mu_posture
        frame.write_rows(W_frame)
        we_format.pack_into(we_view, 0, *frame.r, *rhs)  # we = [r; rhs], fewer instructions than we[:] = list
        np.dot(WT, W, out=qp.H)
        np.dot(we, W, out=qp.f)
        qp.add_to_diagonal(mu)
        self._box(qp, dt, q)
        return True

    def _velocity_box(self, dt: float, g: float) -> tuple[list[float], list[float], list[float], list[float], Any]:
        """The velocity box ±q̇_max·dt, the joint positions strictly inside which the range box is the looser one
        (g·(q_max − q) > q̇_max·dt and likewise below, with 1e-9 rad to spare for rounding), and the step sizes
        strictly inside which no velocity bound is active (|Δq| < q̇_max·dt − ACTIVE_TOL·q̇_max·dt, the rule of
        :meth:`Bounds.active <fibo_qp.ik.limits.Bounds.active>`; None if a joint has no velocity limit)."""
        if len(self._boxes) > 8:
            self._boxes.clear()
        vub = [INF if v is None else dt * v for v in self._speeds]
        vlb = [-INF if v is None else -(dt * v) for v in self._speeds]
        limits = zip(self._lower, self._upper, vlb, vub, strict=True)
        inside = [(lo - v / g + 1e-9, hi - u / g - 1e-9) if g > 0 else (INF, -INF) for lo, hi, v, u in limits]
        inner = None if INF in vub else [u - ACTIVE_TOL * u for u in vub]  # Bounds.active's hi − tol
        return vlb, vub, [lo for lo, _ in inside], [hi for _, hi in inside], inner

    def active(self, dq: np.ndarray, values: list[float] | None = None) -> tuple[bool, bool]:
        """:meth:`Bounds.active <fibo_qp.ik.limits.Bounds.active>` at the step ``dq`` [rad], at once when the box
        of the last :meth:`assemble` was the velocity box and ``dq`` is well inside it (``values``: dq as floats,
        if the caller has them)."""
        inner = self._inner
        if inner is not None and all(map(lt, map(abs, dq.tolist() if values is None else values), inner)):
            return False, False  # −t < x < t for every joint: |x| < t
        return self._bounds.active(dq)

    def _posture(self, W_posture: np.ndarray, q: list[float]) -> tuple[list[float], float]:
        """The posture task's rows C·I (written into ``W_posture`` when its cost changes), their right-hand sides
        C·α·(q − q*) at ``q`` [rad] and the task's Levenberg-Marquardt term."""
        task = self.ik.posture_task
        if task.target_q is None:
            raise TargetNotSet(task.__class__.__name__)
        cost, (held, gain, rows) = task.cost.tolist(), self._posture_key
        if cost != held or task.gain != gain or W_posture is not rows:
            W_posture[:] = np.diag(task.cost)
            self._posture_ac = (task.gain * task.cost).tolist()  # C·α
            self._posture_key = (cost, task.gain, W_posture)
        rhs = list(map(mul, self._posture_ac, map(sub, q, task.target_q.tolist())))  # C·α·(q − q*)
        if task.lm_damping:
            return rhs, task.lm_damping * sum([r * r for r in rhs])
        return rhs, 0.0

    def _box(self, qp: BoxQP, dt: float, q: list[float]) -> None:
        """The velocity box at ``dt`` [s] intersected with the range box at ``q`` [rad], as the general path writes
        them (and records them in the IK's :class:`~fibo_qp.ik.limits.Bounds`, for ``active``)."""
        g = self.ik.range_limit.gain
        box = self._boxes.get((dt, g))
        if box is None:
            box = self._boxes[(dt, g)] = self._velocity_box(dt, g)
        vlb, vub, inside_lo, inside_hi, inner = box
        if all(map(lt, inside_lo, q)) and all(map(lt, q, inside_hi)):  # far from every range bound
            ub, lb = vub, vlb
            self._inner = inner
        else:
            ub = [u if u < g * (hi - x) else g * (hi - x) for u, hi, x in zip(vub, self._upper, q, strict=True)]
            lb = [v if v > -(g * (x - lo)) else -(g * (x - lo)) for v, lo, x in zip(vlb, self._lower, q, strict=True)]
            self._inner = None
        bounds = self._bounds
        bounds.lb, bounds.ub, bounds.velocity_lb, bounds.velocity_ub = lb, ub, vlb, vub
        if qp.ub.tolist() != ub:  # mostly the velocity box, already there: reading is cheaper than writing
            qp.ub[:] = ub
        if qp.lb.tolist() != lb:
            qp.lb[:] = lb
        if qp.G is not None or qp.A is not None:
            qp.G = qp.h = qp.A = qp.b = None
