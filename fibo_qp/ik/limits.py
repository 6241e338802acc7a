"""mink limits as bounds lb ≤ Δq ≤ ub on the QP step, plus the rows G Δq ≤ h of any other limit.

On hinge and slide joints, mink's ``ConfigurationLimit`` and ``VelocityLimit`` both return G = [P; −P] with P a
selection of identity rows, i.e. a box on Δq [rad]::

    VelocityLimit:       −q̇_max·dt ≤ Δq ≤ q̇_max·dt
    ConfigurationLimit:  −g·(q − q_min) ≤ Δq ≤ g·(q_max − q)

:class:`Bounds` writes these boxes with the same float operations as mink (so the bounds are mink's to the bit),
intersected, and leaves every other limit (a ball joint's range, collision avoidance, a user's own) to its own
``compute_qp_inequalities``, whose rows it stacks as mink does. A test checks the boxes against the limits'
inequalities.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import mink
import mujoco
import numpy as np

from fibo_qp.ik.box_qp import INF, BoxQP

#: Relative tolerance under which a bound counts as active.
ACTIVE_TOL = 1e-6

_BOX_JOINTS = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


class Bounds:
    """The box and the extra rows of a list of mink limits, for one model.

    Args:
        model: The MuJoCo model.

    Attributes:
        lb: Lower bounds of the last :meth:`assemble` [rad], a list of nv floats in MuJoCo's dof order.
        ub: Upper bounds of the last :meth:`assemble` [rad].
        velocity_lb: The part of ``lb`` that velocity limits set alone [rad] (−INF where none).
        velocity_ub: The part of ``ub`` that velocity limits set alone [rad] (INF where none).
    """

    def __init__(self, model: mujoco.MjModel):
        self.model, self.nv = model, model.nv
        self._default: mink.ConfigurationLimit | None = None
        self._memo: dict[int, tuple[Any, ...]] = {}
        self._plans: dict[tuple[mink.Limit, ...], list[Any]] = {}
        self._configuration: mink.Configuration | None = None
        self._qpos = np.zeros(0)
        self.lb: list[float] = [-INF] * model.nv
        self.ub: list[float] = [INF] * model.nv
        self.velocity_lb: list[float] = list(self.lb)
        self.velocity_ub: list[float] = list(self.ub)

    def default_limits(self) -> list[mink.Limit]:
        """mink's default when ``limits`` is None: the model's configuration limit (made once)."""
        if self._default is None:
            self._default = mink.ConfigurationLimit(self.model)
        return [self._default]

    def _recognise(self, limit: mink.Limit) -> tuple[Any, ...]:
        """("range", dofs, qpos addresses, lower, upper, full), ("velocity", dofs, q̇_max) or ("other",), memoised."""
        memo = self._memo.get(id(limit))
        if memo is not None and memo[0] is limit:
            return memo[1]
        model = self.model
        kind: tuple[Any, ...] = ("other",)
        if type(limit) is mink.ConfigurationLimit and len(limit._ball_qposadr) == 0:
            dofs = [int(i) for i in limit.indices]
            joints = [int(model.dof_jntid[i]) for i in dofs]
            if all(int(model.jnt_type[j]) in _BOX_JOINTS for j in joints):
                qadr = [int(model.jnt_qposadr[j]) for j in joints]
                lower, upper = limit.lower.tolist(), limit.upper.tolist()
                full = dofs == list(range(model.nv)) and qadr == dofs  # every joint, in order
                kind = ("range", dofs, qadr, [lower[a] for a in qadr], [upper[a] for a in qadr], full)
        elif type(limit) is mink.VelocityLimit:
            kind = ("velocity", [int(i) for i in limit.indices], limit.limit.tolist())
        if len(self._memo) > 64:
            self._memo.clear()
        self._memo[id(limit)] = (limit, kind)
        return kind

    def _plan(self, limits: Sequence[mink.Limit]) -> list[Any]:
        """[range kinds, velocity kinds, other limits, {dt: velocity box}] of ``limits``, memoised on them."""
        key = tuple(limits)
        plan = self._plans.get(key)
        if plan is None:
            kinds = [(limit, self._recognise(limit)) for limit in limits]
            ranges = [(limit, k) for limit, k in kinds if k[0] == "range"]
            velocities = [k for _, k in kinds if k[0] == "velocity"]
            others = [limit for limit, k in kinds if k[0] == "other"]
            if len(self._plans) > 64:
                self._plans.clear()
            plan = self._plans[key] = [ranges, velocities, others, {}]
        return plan

    def _velocity_box(self, velocities: list[tuple[Any, ...]], dt: float) -> tuple[list[float], list[float]]:
        """The velocity limits' box at ``dt`` [s]: ±dt·q̇_max as mink computes it."""
        nv = self.nv
        vlb, vub = [-INF] * nv, [INF] * nv
        for _, dofs, vmax in velocities:
            for i, v in zip(dofs, vmax, strict=True):
                u = dt * v
                if u < vub[i]:
                    vub[i] = u
                if -u > vlb[i]:
                    vlb[i] = -u
        return vlb, vub

    def assemble(self, configuration: mink.Configuration, limits: Sequence[mink.Limit], dt: float, qp: BoxQP) -> None:
        """Write the box of ``limits`` into ``qp.lb``, ``qp.ub`` and the other limits' rows into ``qp.G``, ``qp.h``.

        Args:
            configuration: The configuration q [rad] the limits are taken at.
            limits: mink limits (an empty list: no bound).
            dt: Control period [s].
            qp: The QP to write into.
        """
        ranges, velocities, others, boxes = self._plan(limits)
        box = boxes.get(dt)
        if box is None:
            if len(boxes) > 8:
                boxes.clear()
            box = boxes[dt] = self._velocity_box(velocities, dt)
        vlb, vub = box
        lb, ub = vlb, vub
        if ranges:
            if configuration is not self._configuration:
                self._configuration, self._qpos = configuration, configuration.data.qpos
            q = self._qpos.tolist()
            for limit, (_, dofs, qadr, lower, upper, full) in ranges:
                g = limit.gain
                if full:  # the usual case
                    ub = [u if u < g * (hi - x) else g * (hi - x) for u, hi, x in zip(ub, upper, q, strict=True)]
                    lb = [v if v > -(g * (x - lo)) else -(g * (x - lo)) for v, lo, x in zip(lb, lower, q, strict=True)]
                    continue
                ub, lb = list(ub), list(lb)
                for i, a, lo, hi in zip(dofs, qadr, lower, upper, strict=True):
                    x = q[a]
                    u, v = g * (hi - x), -(g * (x - lo))
                    if u < ub[i]:
                        ub[i] = u
                    if v > lb[i]:
                        lb[i] = v
        self.lb, self.ub = lb, ub
        self.velocity_lb, self.velocity_ub = vlb, vub
        qp.ub[:] = ub
        qp.lb[:] = lb
        G_list: list[np.ndarray] = []
        h_list: list[np.ndarray] = []
        for limit in others:
            inequality = limit.compute_qp_inequalities(configuration, dt)
            if not inequality.inactive:
                assert inequality.G is not None and inequality.h is not None
                G_list.append(inequality.G)
                h_list.append(inequality.h)
        if G_list:
            qp.G, qp.h = np.ascontiguousarray(np.vstack(G_list)), np.ascontiguousarray(np.hstack(h_list))
        else:
            qp.G = qp.h = None

    def active(self, dq: np.ndarray) -> tuple[bool, bool]:
        """Whether a velocity bound and whether a range bound is active at the step ``dq`` [rad].

        Against the bounds of the last :meth:`assemble`. A bound counts as active when Δq is within
        ``ACTIVE_TOL``·q̇_max·dt of it; it is a velocity bound if the velocity box sets it, else a range bound.
        """
        vel = rng = False
        for x, lo, hi, vlo, vhi in zip(dq.tolist(), self.lb, self.ub, self.velocity_lb, self.velocity_ub, strict=True):
            tol = ACTIVE_TOL * vhi if vhi < INF else ACTIVE_TOL * max(abs(hi), 1e-9)
            if x >= hi - tol:
                vel, rng = vel or hi == vhi, rng or hi != vhi
            elif x <= lo + tol:
                vel, rng = vel or lo == vlo, rng or lo != vlo
        return vel, rng

    def explain_empty(self) -> str:
        """For an error message: which joint's box is empty (lb > ub) at the last :meth:`assemble`, or ``""``."""
        gaps = [lo - hi for lo, hi in zip(self.lb, self.ub, strict=True)]
        j = int(np.argmax(gaps))
        if gaps[j] <= 0:
            return ""
        joint = self.model.joint(int(self.model.dof_jntid[j])).name
        return (
            f"; joint '{joint}': the limits ask for {self.lb[j]:.4g} <= Δq <= {self.ub[j]:.4g} rad, which is empty "
            "(is q_r outside the joint range? the velocity limit cannot bring it back in one step)"
        )
