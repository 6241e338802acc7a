"""The QP objective ½ΔqᵀHΔq + fᵀΔq of one IK step, from the tasks' errors and Jacobians.

Each task contributes ‖W (J Δq + e)‖² with W = diag(cost), e its error and J its Jacobian, so that::

    H = Σ (W J)ᵀ (W J) + damping·I        f = Σ (W J)ᵀ (W e)

(mink's ``Task.compute_qp_objective``; with a task gain α, e becomes α·e, and a Levenberg-Marquardt term
μ = lm_damping·‖W α e‖² joins the damping). :meth:`Objective.assemble` does this for any list of tasks by calling
their ``compute_error`` and ``compute_jacobian``. :meth:`Objective.assemble_pen` gives the same H and f for this
IK's task set (pen ``FrameTask`` whose target attitude is the pen's current one, ``PostureTask``, ``PlaneTask``)
from one ``mj_jacSite`` call and a handful of in-place operations:

- pen task: with the target attitude equal to the current one, mink's error is (Rᵀ(p* − p), 0) and its Jacobian
  −Rᵀ[J_p; J_r] (mink's SE(3) ``jlog`` returns the identity at zero rotation error), R the site's rotation; with
  isotropic costs, R drops out of ‖W (J Δq + e)‖;
- posture task: e = q − q_home, J = I (hinge and slide joints);
- plane task: e = n·(p − o) − d*, J = nᵀJ_p;
- pen axis task (mink's ``AxisAlignTask``, the site's axis a toward the world direction t): mink's error
  a − Rᵀt and Jacobian −[Rᵀt]ₓ Rᵀ J_r, turned by R (which leaves ‖W (J Δq + e)‖ unchanged for its scalar cost):
  e = R a − t, J = −[t]ₓ J_r.

The tests check both against ``mink.build_ik`` and ``mink.solve_ik``.
"""

from __future__ import annotations

from collections.abc import Sequence

import mink
import mujoco
import numpy as np

from fibo_qp.ik.box_qp import BoxQP
from fibo_qp.tasks import PlaneTask


class Objective:
    """Preallocated assembly of H and f.

    Args:
        model: The MuJoCo model (hinge and slide joints only).
        pen_task: The pen frame task (a site).
        posture_task: The posture task.
        plane_task: The plane task (on the same site as the pen task).
        site_id: MuJoCo id of the pen site.
        axis_task: The pen axis task (on the same site), or None.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        pen_task: mink.FrameTask,
        posture_task: mink.PostureTask,
        plane_task: PlaneTask,
        site_id: int,
        axis_task: mink.AxisAlignTask | None = None,
    ):
        nv = model.nv
        self.model = model
        self.pen_task, self.posture_task, self.plane_task = pen_task, posture_task, plane_task
        self.axis_task = axis_task
        self.site_id = site_id
        self.nv = nv
        self._jac = np.zeros((6, nv))  # [J_p; J_r], world-aligned [m/rad; rad/rad]
        rows = 6 + 1 + 3 + nv  # pen (position, orientation), plane, axis, posture
        self._X = np.zeros((rows, nv + 1))  # [J | e], unweighted
        self._X[10:, :nv] = np.eye(nv)  # posture Jacobian
        self._w = np.zeros(rows)  # costs per row
        self._Z = np.zeros((rows, nv + 1))  # [W J | W e]
        self._G = np.zeros((nv + 1, nv + 1))  # ZᵀZ
        self._skew = np.zeros((3, 3))  # −[t]ₓ of the axis target
        self._skew_dir = np.full(3, np.nan)  # the t that ``_skew`` was made from
        self._axis_jac = np.zeros((3, nv))  # −[t]ₓ J_r [rad/rad], scratch
        self._axis_z = np.zeros(3)  # the pen axis z = R a (world), scratch
        # Views, made once (a slice costs as much as a small numpy operation).
        self._jacp, self._jacr = self._jac[:3], self._jac[3:]
        self._X_jac, self._X_d = self._X[0:6, :nv], self._X[0:3, nv]
        self._X_plane, self._X_posture = self._X[6, :nv], self._X[10:, nv]
        self._X_axis, self._X_axis_e = self._X[7:10, :nv], self._X[7:10, nv]
        self._w_pen, self._w_axis, self._w_posture = self._w[0:6], self._w[7:10], self._w[10:]
        self._w_col = self._w[:, None]
        self._ZT = self._Z.T
        self._G_H, self._G_f = self._G[:nv, :nv], self._G[:nv, nv]
        k = pen_task.k + posture_task.k + plane_task.k + (axis_task.k if axis_task is not None else 0)
        self._W_generic = np.zeros((k, nv))
        self._e_generic = np.zeros(k)

    def assemble(
        self,
        configuration: mink.Configuration,
        tasks: Sequence[mink.Task],
        damping: float,
        qp: BoxQP,
    ) -> None:
        """Write H and f for ``tasks`` (any mink tasks, at most the four of this IK) into ``qp``."""
        W, we = self._W_generic, self._e_generic
        row, mu = 0, 0.0
        for task in tasks:
            k = len(task.cost)
            np.multiply(task.cost[:, None], task.compute_jacobian(configuration), out=W[row : row + k])
            np.multiply(task.cost, task.compute_error(configuration), out=we[row : row + k])
            we[row : row + k] *= task.gain
            mu += task.lm_damping * float(we[row : row + k] @ we[row : row + k])
            row += k
        np.dot(W[:row].T, W[:row], out=qp.H)
        qp.H_diag += damping + mu
        np.dot(we[:row], W[:row], out=qp.f)

    def assemble_pen(
        self,
        configuration: mink.Configuration,
        plane_on: bool,
        damping: float,
        qp: BoxQP,
        axis_on: bool = False,
    ) -> None:
        """Write H and f for the pen, posture, (if ``plane_on``) plane and (if ``axis_on``) axis tasks into ``qp``.

        Valid when :meth:`applies`. With isotropic pen costs the site rotation R cancels out of every term, so the
        weighted residual rows are, with d = p − p* [m], e_plane the plane error [m], z = R a the pen axis and t
        its target direction (world)::

            c_pos·[J_p | d]    c_rot·[J_r | 0]    c_plane·[nᵀJ_p | e_plane]    c_axis·[−[t]ₓ J_r | z − t]
            c_posture·[I | q − q_home]

        stacked as Z = [W | W e]; then ZᵀZ = [[H − damping·I, f], [fᵀ, ·]] in one product.
        """
        data, X = configuration.data, self._X
        pen, posture, plane = self.pen_task, self.posture_task, self.plane_task
        mujoco.mj_jacSite(self.model, data, self._jacp, self._jacr, self.site_id)
        self._X_jac[:] = self._jac
        p = data.site_xpos[self.site_id]
        np.subtract(p, pen.transform_target_to_world.wxyz_xyz[4:], out=self._X_d)  # type: ignore[union-attr]
        w = self._w
        self._w_pen[:] = pen.cost
        if plane_on:
            normal = plane.normal
            assert normal is not None  # plane_on only once the plane is set
            np.dot(normal, self._jacp, out=self._X_plane)
            X[6, -1] = float(normal @ p) - plane.offset - plane.target_distance
            w[6] = plane.cost[0]
        else:
            w[6] = 0.0
        axis = self.axis_task
        if axis_on and axis is not None:
            t = axis.target_dir
            assert t is not None  # axis_on only once the target is set
            if not np.array_equal(t, self._skew_dir):
                sk = self._skew
                sk[0, 1], sk[0, 2], sk[1, 2] = t[2], -t[1], t[0]  # −[t]ₓ
                sk[1, 0], sk[2, 0], sk[2, 1] = -t[2], t[1], -t[0]
                self._skew_dir[:] = t
            np.dot(self._skew, self._jacr, out=self._axis_jac)
            self._X_axis[:] = self._axis_jac
            np.dot(data.site_xmat[self.site_id].reshape(3, 3), axis.axis, out=self._axis_z)
            np.subtract(self._axis_z, t, out=self._X_axis_e)
            self._w_axis[:] = axis.cost
        else:
            self._w_axis[:] = 0.0
        np.subtract(data.qpos, posture.target_q, out=self._X_posture)  # type: ignore[arg-type]
        self._w_posture[:] = posture.cost
        np.multiply(self._w_col, X, out=self._Z)
        np.dot(self._ZT, self._Z, out=self._G)
        qp.H[:] = self._G_H
        qp.H_diag += damping
        qp.f[:] = self._G_f

    def applies(self, held_attitude: bool) -> bool:
        """Whether :meth:`assemble_pen` gives the same objective as :meth:`assemble` for the current tasks.

        It does when the pen task's target attitude follows the pen's (not ``held_attitude``), its position and
        orientation costs are each isotropic, and every task has gain 1 and no Levenberg-Marquardt damping.
        """
        if held_attitude:
            return False
        pen, posture, plane, axis = self.pen_task, self.posture_task, self.plane_task, self.axis_task
        c = pen.cost.tolist()
        return (
            c[0] == c[1] == c[2]
            and c[3] == c[4] == c[5]
            and pen.gain == posture.gain == plane.gain == 1.0
            and pen.lm_damping == posture.lm_damping == plane.lm_damping == 0.0
            and (axis is None or (axis.gain == 1.0 and axis.lm_damping == 0.0))
        )
