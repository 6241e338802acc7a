"""Forward kinematics computed by MuJoCo: FPK p = FK(q) and FVK ṗ = J(q)·q̇."""

from __future__ import annotations

import mujoco
import numpy as np

from fibo_qp.messages import JointState, TaskState
from fibo_qp.robot import Robot


class ForwardKinematics:
    """Pen-tip position, Jacobian and velocity from joint positions, on an ``MjData`` of its own.

    Args:
        robot: The robot whose ``pen_tip`` site is the task point.
    """

    def __init__(self, robot: Robot):
        self.robot = robot
        self.model = robot.model
        self.data = mujoco.MjData(robot.model)
        self._jacp = np.zeros((3, self.model.nv))  # (3, nv) [m/rad]

    def position(self, q: np.ndarray) -> np.ndarray:
        """FPK: pen-tip position [m, world], shape (3,), at joint positions ``q`` [rad]."""
        self.data.qpos[self.robot.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self.robot.pen_site_id].copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Pen-tip translational Jacobian ∂p/∂q [m/rad], shape (3, n)."""
        self.data.qpos[self.robot.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_jacSite(self.model, self.data, self._jacp, None, self.robot.pen_site_id)
        return self._jacp[:, self.robot.dof_adr].copy()

    def velocity(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """FVK: pen-tip velocity ṗ = J(q)·q̇ [m/s, world], shape (3,)."""
        return self.jacobian(q) @ dq

    def task_state(self, joint_state: JointState) -> TaskState:
        """Map a joint state to the pen's task state (the lab's ``forward`` server)."""
        return TaskState(p=self.position(joint_state.q), dp=self.velocity(joint_state.q, joint_state.dq))
