"""The one interface of a timed move: what the scheduler hands out and the loop executes.

Every kind of move — a line, arc or chain of them in task space, a turn of the pen axis in place, whatever a plan
adds — implements :class:`Move`, so that the loop never asks what kind a move is: it reads the reference at time
τ since the move started, the pen-axis target if the move has one, and whether its end is judged in joint space.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from fibo_qp.messages import JointTrajectoryPoint, TaskState


@runtime_checkable
class Move(Protocol):
    """A timed move between two via points.

    Attributes:
        kind: What the move does in the plan: ``"travel"``, ``"lower"``, ``"draw"``, ``"raise"`` or ``"home"``
            (names the scheduler state).
        letter: The character drawn or approached ("" when none).
        stroke: The stroke index within its glyph (-1 when none).
        pen_down: True while a stroke is drawn.
        start: First via point p_i [m, world].
        end: Last via point p_f [m, world].
        q_start: Joint configuration at ``start`` [rad], shape (n,).
        q_end: Joint configuration at ``end`` [rad], shape (n,); joint-space proximity compares against it.
        duration: Duration T [s].
        requested_duration: The duration asked for [s], or None (as fast as the limits allow).
        lengthened: True when the limits needed longer than ``requested_duration``.
        reached_in_joint_space: True when the end is judged on q (the pen does not move, e.g. a turn in place).
    """

    @property
    def kind(self) -> str: ...
    @property
    def letter(self) -> str: ...
    @property
    def stroke(self) -> int: ...
    @property
    def pen_down(self) -> bool: ...
    @property
    def start(self) -> np.ndarray: ...
    @property
    def end(self) -> np.ndarray: ...
    @property
    def q_start(self) -> np.ndarray: ...
    @property
    def q_end(self) -> np.ndarray: ...
    @property
    def duration(self) -> float: ...
    @property
    def requested_duration(self) -> float | None: ...
    @property
    def lengthened(self) -> bool: ...
    @property
    def reached_in_joint_space(self) -> bool: ...

    def reference(self, tau: float) -> TaskState:
        """The pen reference p_r, ṗ_r at time ``tau`` [s] since the move started (held at the end after T)."""
        ...

    def pen_axis(self, tau: float) -> np.ndarray | None:
        """The pen-axis target (unit, world) at ``tau`` [s], or None when the move leaves the axis to the IK."""
        ...

    def joint_reference(self, tau: float) -> JointTrajectoryPoint | None:
        """For a move planned in joint space, q_r, q̇_r at ``tau`` [s] (the IK is skipped and takes over from it
        after the move); None for a move whose pen reference the IK maps."""
        ...
