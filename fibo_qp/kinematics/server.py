"""The lab's kinematics server: one object, a mode (``"forward"`` or ``"inverse"``) and a backend.

In the lab, two instances of one node run: a ``forward`` server maps ``/joint_states`` to the pen's task state (for
the proximity detector), an ``inverse`` server maps the generator's ``/reference/task_states`` to the tracker's
``/reference/joint_states``. Here the same: :meth:`KinematicsServer.map_forward` (forward mode) and
:meth:`KinematicsServer.map_inverse` (inverse mode) take the message their mode consumes and return the one it
publishes.

Inverse backends:

- ``"analytic"``: q_r = IPK(p_r(t)), q̇_r = IVK(q_r, ṗ_r(t)), closed form (lab arm only);
- ``"qp"``: a QP step on mink that integrates its own q_r toward p_r(t + dt) (:mod:`fibo_qp.ik.qp_ik`).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from fibo_qp.errors import ModelError
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.messages import JointState, JointTrajectoryPoint, TaskState
from fibo_qp.robot import Robot

MODES = ("forward", "inverse")


class InverseBackend(Protocol):
    """What an inverse kinematics backend provides to the server and the control loop."""

    def reset(self, q: np.ndarray) -> None:
        """Set the reference configuration q_r [rad] (at start, and after a joint-mode move)."""

    def step(self, ref: TaskState, ref_next: TaskState, dt: float) -> JointTrajectoryPoint:
        """Joint reference for the pen reference ``ref`` at t, given ``ref_next`` at t + dt [s]."""

    def set_pen_axis(self, axis: np.ndarray) -> None:
        """Hold the pen along ``axis`` (unit, world) from the next step on (a move with a pen-axis target)."""


class AnalyticBackend:
    """Inverse backend ``"analytic"``: closed-form IPK and IVK, evaluated at the current reference.

    Attributes:
        damped_steps: Number of steps where IVK damped near a singularity.
    """

    def __init__(self, robot: Robot, branch: str = "up"):
        self.kin = AnalyticKinematics(robot, branch=branch)
        self.damped_steps = 0

    def reset(self, q: np.ndarray) -> None:
        """Nothing to keep: the analytic solution is memoryless."""

    def step(self, ref: TaskState, ref_next: TaskState, dt: float) -> JointTrajectoryPoint:
        q_r = self.kin.ipk(ref.p)
        ivk = self.kin.ivk(q_r, ref.dp)
        self.damped_steps += int(ivk.damped)
        return JointTrajectoryPoint(q=q_r, dq=ivk.dq)

    def set_pen_axis(self, axis: np.ndarray) -> None:
        """The 3-joint arm cannot orient its pen.

        Raises:
            ModelError: Always: a plan with a pen-axis target needs the ``qp`` backend.
        """
        raise ModelError("the analytic backend cannot hold a pen axis; use --ik qp")


class KinematicsServer:
    """The lab's kinematics server node.

    Args:
        robot: The arm.
        mode: ``"forward"`` (JointState → TaskState) or ``"inverse"`` (TaskState → JointTrajectoryPoint).
        backend: For ``"inverse"``: ``"analytic"``, ``"qp"`` (default settings) or an :class:`InverseBackend`.
        dt: Control period [s] used by the inverse mode's look-ahead.
    """

    def __init__(
        self,
        robot: Robot,
        mode: str,
        backend: InverseBackend | str = "analytic",
        dt: float = 0.002,
    ):
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
        self.mode = mode
        self.dt = dt
        self.forward = ForwardKinematics(robot) if mode == "forward" else None
        self.inverse: InverseBackend | None = None
        if mode == "inverse":
            if backend == "analytic":
                self.inverse = AnalyticBackend(robot)
            elif backend == "qp":
                from fibo_qp.ik.qp_ik import QPInverseKinematics

                self.inverse = QPInverseKinematics(robot)
            elif isinstance(backend, str):
                raise ValueError(f"unknown inverse backend {backend!r}: use 'analytic' or 'qp'")
            else:
                self.inverse = backend

    def map_forward(self, joint_state: JointState) -> TaskState:
        """Forward mode: the pen's task state at the given joint state."""
        assert self.forward is not None, "map_forward needs mode 'forward'"
        return self.forward.task_state(joint_state)

    def map_inverse(self, ref: TaskState, ref_next: TaskState | None = None) -> JointTrajectoryPoint:
        """Inverse mode: the joint reference for the pen reference (``ref_next`` at t + dt defaults to ``ref``)."""
        assert self.inverse is not None, "map_inverse needs mode 'inverse'"
        return self.inverse.step(ref, ref if ref_next is None else ref_next, self.dt)
