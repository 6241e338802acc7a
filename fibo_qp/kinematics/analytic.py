"""Closed-form kinematics of the lab's 3-joint arm (yaw, pitch, pitch).

Geometry, read from the MuJoCo model at q = 0 (the stretched pose): joint_1 turns about the world z axis through
the base; joint_2 sits at height ``h`` and radial offset ``a0`` from that axis; joint_3 is ``l1`` further along the
arm, and the pen tip ``l2`` beyond it. With ``R = a0 + l1·cos q2 + l2·cos(q2 + q3)``::

    p = (R·cos q1,  R·sin q1,  h + l1·sin q2 + l2·sin(q2 + q3))

IPK inverts this with an explicit elbow branch: ``"up"`` (q3 < 0, the elbow above the shoulder–pen line) or
``"down"`` (q3 > 0). IVK solves J·q̇ = ṗ; near a singularity (the stretched or folded arm, sin q3 ≈ 0, or the pen
on the yaw axis, R ≈ 0) it switches to damped least squares so that q̇ stays finite, and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from fibo_qp.errors import ModelError, ReachabilityError
from fibo_qp.robot import Robot

BRANCHES = ("up", "down")


@dataclass
class IVKResult:
    """Inverse velocity kinematics answer.

    Attributes:
        dq: Joint velocities [rad/s], shape (3,).
        damped: True when damped least squares was used because the arm is near a singularity.
        sigma_min: Smallest singular value of the pen Jacobian [m/rad].
    """

    dq: np.ndarray
    damped: bool
    sigma_min: float


class AnalyticKinematics:
    """Closed-form IPK/IVK (and FPK, for checking) of a yaw-pitch-pitch arm.

    Args:
        robot: The arm; its geometry is read from the model and checked to have the shape described above.
        branch: Elbow branch, ``"up"`` or ``"down"``.
        sigma_threshold: Below this smallest singular value of J [m/rad], IVK damps.
        damping: Damping λ of the damped least squares [m/rad].

    Raises:
        ModelError: The robot is not a yaw-pitch-pitch arm of that shape.
    """

    def __init__(
        self,
        robot: Robot,
        branch: str = "up",
        sigma_threshold: float = 0.01,
        damping: float = 0.01,
    ):
        if branch not in BRANCHES:
            raise ValueError(f"branch must be one of {BRANCHES}, not {branch!r}")
        self.robot = robot
        self.branch = branch
        self.sigma_threshold = sigma_threshold
        self.damping = damping
        self.h, self.a0, self.l1, self.l2 = self._geometry(robot)
        self.reach_max = self.l1 + self.l2
        self.reach_min = abs(self.l1 - self.l2)

    @staticmethod
    def _geometry(robot: Robot) -> tuple[float, float, float, float]:
        model = robot.model
        unsupported = ModelError(
            f"robot '{robot.name}': the analytic IK supports only the lab's 3-joint yaw-pitch-pitch arm; use --ik qp"
        )
        if robot.nq != 3:
            raise unsupported
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.joint_names]
        axes = data.xaxis[jid]
        anchors = data.xanchor[jid]
        pen = data.site_xpos[robot.pen_site_id]
        tol = 1e-9
        ok = (
            np.allclose(axes[0], [0, 0, 1], atol=tol)
            and np.allclose(anchors[0, :2], 0, atol=tol)
            and np.allclose(axes[1], [0, -1, 0], atol=tol)
            and np.allclose(axes[2], [0, -1, 0], atol=tol)
            and np.allclose(anchors[1:, 1], 0, atol=tol)
            and np.allclose([anchors[2, 2], pen[2]], anchors[1, 2], atol=tol)
            and abs(pen[1]) < tol
            and anchors[1, 0] >= 0
            and anchors[2, 0] > anchors[1, 0]
            and pen[0] > anchors[2, 0]
        )
        if not ok:
            raise unsupported
        h = float(anchors[1, 2])
        a0 = float(anchors[1, 0])
        l1 = float(anchors[2, 0] - anchors[1, 0])
        l2 = float(pen[0] - anchors[2, 0])
        return h, a0, l1, l2

    def position(self, q: np.ndarray) -> np.ndarray:
        """FPK: pen position [m, world], shape (3,)."""
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
        r = self.a0 + self.l1 * math.cos(q2) + self.l2 * math.cos(q2 + q3)
        z = self.h + self.l1 * math.sin(q2) + self.l2 * math.sin(q2 + q3)
        return np.array([r * math.cos(q1), r * math.sin(q1), z])

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Pen Jacobian ∂p/∂q [m/rad], shape (3, 3)."""
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
        c1, s1 = math.cos(q1), math.sin(q1)
        r = self.a0 + self.l1 * math.cos(q2) + self.l2 * math.cos(q2 + q3)
        dr2 = -self.l1 * math.sin(q2) - self.l2 * math.sin(q2 + q3)  # ∂R/∂q2 [m/rad]
        dr3 = -self.l2 * math.sin(q2 + q3)  # ∂R/∂q3 [m/rad]
        dz2 = self.l1 * math.cos(q2) + self.l2 * math.cos(q2 + q3)
        dz3 = self.l2 * math.cos(q2 + q3)
        return np.array(
            [
                [-r * s1, dr2 * c1, dr3 * c1],
                [r * c1, dr2 * s1, dr3 * s1],
                [0.0, dz2, dz3],
            ]
        )

    def overshoot(self, p: np.ndarray) -> float:
        """How far [m] ``p`` [m, world] lies outside the reachable shell (0 inside): beyond the reach or inside
        the closest reach, measured from the shoulder."""
        r = math.hypot(float(p[0]), float(p[1])) - self.a0
        d = math.hypot(r, float(p[2]) - self.h)
        return max(0.0, d - self.reach_max, self.reach_min - d)

    def ipk(self, p: np.ndarray, branch: str | None = None) -> np.ndarray:
        """IPK: joint positions [rad], shape (3,), that put the pen at ``p`` [m, world].

        joint_1 takes the front solution (the pen in front of the shoulder, q1 = atan2(y, x)).

        Raises:
            ReachabilityError: ``p`` is farther from the shoulder than l1 + l2, or nearer than |l1 − l2|.
        """
        branch = self.branch if branch is None else branch
        x, y, z = float(p[0]), float(p[1]), float(p[2])
        q1 = math.atan2(y, x)
        r = math.hypot(x, y) - self.a0  # radial distance from the shoulder [m]
        dz = z - self.h
        d = math.hypot(r, dz)
        if d > self.reach_max or d < self.reach_min:
            limit = "reach" if d > self.reach_max else "closest reach"
            bound = self.reach_max if d > self.reach_max else self.reach_min
            raise ReachabilityError(
                f"pen position [{x:.4f}, {y:.4f}, {z:.4f}] m is {d:.4f} m from the shoulder; the arm's {limit} "
                f"is {bound:.4f} m (off by {abs(d - bound) * 1000:.1f} mm)",
                distance=d,
                reach=self.reach_max,
            )
        c3 = (d * d - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2)
        c3 = min(1.0, max(-1.0, c3))
        q3 = math.acos(c3)
        if branch == "up":
            q3 = -q3
        q2 = math.atan2(dz, r) - math.atan2(self.l2 * math.sin(q3), self.l1 + self.l2 * math.cos(q3))
        q2 = (q2 + math.pi) % (2 * math.pi) - math.pi
        return np.array([q1, q2, q3])

    def ivk(self, q: np.ndarray, dp: np.ndarray) -> IVKResult:
        """IVK: joint velocities [rad/s] that move the pen at ``dp`` [m/s] from ``q`` [rad].

        In the frame turned by q1 (tangential t, radial r, vertical z) the Jacobian is block diagonal: the yaw row
        ``v_t = R·q̇1`` and the planar 2×2 block ``B·(q̇2, q̇3) = (v_r, v_z)``. Each block is solved exactly when its
        smallest singular value is at least ``sigma_threshold``; otherwise by damped least squares
        q̇ = Bᵀ(BBᵀ + λ²I)⁻¹v, which bounds |q̇| by |v| / (2λ). Since the frame change is a rotation, this is the
        damped least-squares solution of J·q̇ = ṗ itself, applied only to the block that is near-singular.
        """
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
        c1, s1 = math.cos(q1), math.sin(q1)
        c2, s2 = math.cos(q2), math.sin(q2)
        c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
        r = self.a0 + self.l1 * c2 + self.l2 * c23
        a, b = -self.l1 * s2 - self.l2 * s23, -self.l2 * s23  # ∂R/∂q2, ∂R/∂q3 [m/rad]
        c, d = self.l1 * c2 + self.l2 * c23, self.l2 * c23  # ∂z/∂q2, ∂z/∂q3 [m/rad]
        vx, vy, v_z = float(dp[0]), float(dp[1]), float(dp[2])
        v_r, v_t = c1 * vx + s1 * vy, -s1 * vx + c1 * vy
        lam2 = self.damping**2
        thr = self.sigma_threshold
        # Yaw block.
        damped = abs(r) < thr
        dq1 = r * v_t / (r * r + lam2) if damped else v_t / r
        # Planar block: singular values from the Frobenius norm and the determinant.
        frob, det = a * a + b * b + c * c + d * d, a * d - b * c
        sig_min = math.sqrt(max(0.0, 0.5 * (frob - math.sqrt(max(0.0, frob * frob - 4 * det * det)))))
        if sig_min >= thr:
            dq2, dq3 = (d * v_r - b * v_z) / det, (a * v_z - c * v_r) / det
        else:
            damped = True
            m11, m12, m22 = a * a + b * b + lam2, a * c + b * d, c * c + d * d + lam2  # BBᵀ + λ²I
            mdet = m11 * m22 - m12 * m12
            w1, w2 = (m22 * v_r - m12 * v_z) / mdet, (m11 * v_z - m12 * v_r) / mdet
            dq2, dq3 = a * w1 + c * w2, b * w1 + d * w2
        return IVKResult(np.array([dq1, dq2, dq3]), damped=damped, sigma_min=min(abs(r), sig_min))
