"""Small typed values passed between the nodes, named after the lab's ROS messages.

The lab is a ROS2 graph; each topic there carries one of these here. They are plain dataclasses of numpy arrays:
the control loop hands them from node to node, and no node reaches into another's internals.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class JointState:
    """``sensor_msgs/JointState``: what the robot's sensors measure.

    Attributes:
        q: Joint positions [rad], shape (n,).
        dq: Joint velocities [rad/s], shape (n,).
        effort: Actuator forces [N·m], shape (n,).
    """

    q: np.ndarray
    dq: np.ndarray
    effort: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass
class TaskState:
    """The pen in task space (the lab's ``/end_effector_states`` and ``/reference/task_states``).

    Attributes:
        p: Pen-tip position [m, world], shape (3,).
        dp: Pen-tip velocity [m/s, world], shape (3,).
    """

    p: np.ndarray
    dp: np.ndarray


@dataclass
class JointTrajectoryPoint:
    """``trajectory_msgs/JointTrajectoryPoint``: the joint reference the tracker follows.

    Attributes:
        q: Reference joint positions q_r [rad], shape (n,).
        dq: Reference joint velocities q̇_r [rad/s], shape (n,).
    """

    q: np.ndarray
    dq: np.ndarray
