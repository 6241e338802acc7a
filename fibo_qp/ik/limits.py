"""mink's joint-range and joint-velocity limits as bounds lb ≤ Δq ≤ ub on the QP step.

For hinge and slide joints, mink's ``ConfigurationLimit`` and ``VelocityLimit`` both return G = [P; −P] with P a
selection of identity rows, i.e. a box on Δq [rad]::

    VelocityLimit:       −q̇_max·dt ≤ Δq ≤ q̇_max·dt
    ConfigurationLimit:  −g·(q − q_min) ≤ Δq ≤ g·(q_max − q)

:class:`BoxLimits` reads the range limit's own parameters (``lower``, ``upper``, ``gain``, ``indices``) at
construction and the velocity limit's own inequalities at each new dt (they depend on dt only), checks the box
form, and updates the range box from q with a few float operations instead of mink's generic
``compute_qp_inequalities``. A test checks both boxes against the limits' inequalities.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from fibo_qp.errors import ModelError
from fibo_qp.ik.box_qp import INF
from fibo_qp.robot import Robot

#: Relative tolerance under which a bound counts as active.
ACTIVE_TOL = 1e-6


class BoxLimits:
    """Joint-range and joint-velocity limits as boxes on Δq, in MuJoCo's dof order.

    Args:
        model: The MuJoCo model; its joints must be hinges or slides.
        range_limit: The mink range limit.
        velocity_limit: The mink velocity limit.

    Attributes:
        velocity_lb: Lower velocity bound −q̇_max·dt [rad], shape (nv,).
        velocity_ub: Upper velocity bound q̇_max·dt [rad], shape (nv,).

    Raises:
        ModelError: A joint is neither a hinge nor a slide (its limits are not boxes on Δq).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        range_limit: mink.ConfigurationLimit,
        velocity_limit: mink.VelocityLimit,
    ):
        box_joints = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        if not all(int(t) in box_joints for t in model.jnt_type) or model.nq != model.nv:
            raise ModelError("ik: the QP backend supports hinge and slide joints only")
        nv = model.nv
        self.model = model
        self.range_limit = range_limit
        self.velocity_limit = velocity_limit
        # With hinge and slide joints only, qpos and dof addresses coincide.
        self._range_dofs = np.asarray(range_limit.indices, dtype=int)
        self._range_full = np.array_equal(self._range_dofs, np.arange(nv))
        self._gain = range_limit.gain
        self._g_upper = (range_limit.gain * range_limit.upper[self._range_dofs]).tolist()  # g·q_max [rad]
        self._g_lower = (range_limit.gain * range_limit.lower[self._range_dofs]).tolist()  # g·q_min [rad]
        self._ub: list[float] = []
        self._lb: list[float] = []
        self.velocity_lb = np.full(nv, -INF)
        self.velocity_ub = np.full(nv, INF)
        self._vlo: list[float] = []
        self._vhi: list[float] = []
        self._dt = float("nan")

    @classmethod
    def for_robot(cls, robot: Robot, velocity_limit_scale: float = 1.0) -> BoxLimits:
        """The mink limits of ``robot`` (its joint ranges; its velocity limits times ``velocity_limit_scale``)."""
        velocities = {
            name: velocity_limit_scale * float(v)
            for name, v in zip(robot.joint_names, robot.velocity_limit, strict=True)
        }
        model = robot.model
        return cls(model, mink.ConfigurationLimit(model), mink.VelocityLimit(model, velocities))

    def explain_empty(self, lb: np.ndarray, ub: np.ndarray) -> str:
        """For an error message: which joint's box is empty (lb > ub), or ``""``."""
        if not np.any(lb > ub):
            return ""
        j = int(np.argmax(lb - ub))
        joint = self.model.joint(int(self.model.dof_jntid[j])).name
        return (
            f"; joint '{joint}': the limits ask for {lb[j]:.4g} <= Δq <= {ub[j]:.4g} rad, which is empty "
            "(is q_r outside the joint range? the velocity limit cannot bring it back in one step)"
        )

    def set_dt(self, dt: float, configuration: mink.Configuration) -> None:
        """Build the velocity box for the control period ``dt`` [s] from the limit's own inequalities.

        Raises:
            ModelError: The limit's inequalities are not a box (G ≠ [P; −P]).
        """
        G, h = self.velocity_limit.compute_qp_inequalities(configuration, dt)
        self.velocity_ub[:] = INF
        self.velocity_lb[:] = -INF
        if G is not None and h is not None:
            nb = G.shape[0] // 2
            dofs = np.argmax(G[:nb], axis=1)
            eye = np.eye(G.shape[1])
            if not (np.array_equal(G[:nb], eye[dofs]) and np.array_equal(G[nb:], -eye[dofs])):
                raise ModelError("ik: the velocity limit is not a box on Δq")
            self.velocity_ub[dofs] = h[:nb]
            self.velocity_lb[dofs] = -h[nb:]
        self._vlo, self._vhi = self.velocity_lb.tolist(), self.velocity_ub.tolist()
        self._dt = dt

    def update(
        self, q: np.ndarray, dt: float, configuration: mink.Configuration, lb: np.ndarray, ub: np.ndarray
    ) -> None:
        """Write the intersection of both boxes at ``q`` [rad] (qpos, shape (nq,)) into ``lb`` and ``ub``."""
        if dt != self._dt:
            self.set_dt(dt, configuration)
        g = self._gain
        if self._range_full:  # every joint limited (the usual case): a few floats, faster than numpy calls
            gq = [g * x for x in q.tolist()]
            ub_list = [min(v, u - x) for v, u, x in zip(self._vhi, self._g_upper, gq, strict=True)]
            lb_list = [max(v, lo - x) for v, lo, x in zip(self._vlo, self._g_lower, gq, strict=True)]
            ub[:] = ub_list
            lb[:] = lb_list
        else:
            box_ub, box_lb = self.velocity_ub.copy(), self.velocity_lb.copy()
            gq = g * q[self._range_dofs]
            box_ub[self._range_dofs] = np.minimum(box_ub[self._range_dofs], np.array(self._g_upper) - gq)
            box_lb[self._range_dofs] = np.maximum(box_lb[self._range_dofs], np.array(self._g_lower) - gq)
            ub[:], lb[:] = box_ub, box_lb
            ub_list, lb_list = ub.tolist(), lb.tolist()
        self._ub, self._lb = ub_list, lb_list

    def range_box(self, q: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> None:
        """Write the range box alone at ``q`` [rad] (qpos, shape (nq,)) into ``lb`` and ``ub`` (no velocity limit).

        For steps that are not taken in one control period (planning, :meth:`~fibo_qp.ik.qp_ik.QPInverseKinematics.
        converge_step`); unlimited joints get no bound. :meth:`active` then refers to the last :meth:`update`.
        """
        ub[:] = INF
        lb[:] = -INF
        gq = self._gain * q[self._range_dofs]
        ub[self._range_dofs] = np.array(self._g_upper) - gq
        lb[self._range_dofs] = np.array(self._g_lower) - gq

    def active(self, dq: np.ndarray) -> tuple[bool, bool]:
        """Whether a velocity bound and whether a range bound is active at the step ``dq`` [rad].

        Against the bounds of the last :meth:`update`. A bound counts as active when Δq is within
        ``ACTIVE_TOL``·q̇_max·dt of it; it is a velocity bound if the velocity box sets it, else a range bound.
        """
        vel = rng = False
        for x, lo, hi, vlo, vhi in zip(dq.tolist(), self._lb, self._ub, self._vlo, self._vhi, strict=True):
            tol = ACTIVE_TOL * vhi
            if x >= hi - tol:
                vel, rng = vel or hi == vhi, rng or hi != vhi
            elif x <= lo + tol:
                vel, rng = vel or lo == vlo, rng or lo != vlo
        return vel, rng

    def inequalities(self, q: np.ndarray, dt: float, configuration: mink.Configuration) -> np.ndarray:
        """Bounds (lb, ub) at ``q``, stacked as shape (2, nv) (for tests and diagnostics)."""
        out = np.zeros((2, len(self.velocity_lb)))
        self.update(q, dt, configuration, out[0], out[1])
        return out
