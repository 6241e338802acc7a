"""A planned move with its timing: the :class:`~fibo_qp.trajectory.move.Move` that the plan's linear moves are."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fibo_qp.messages import TaskState
from fibo_qp.planning.spec import MoveSpec
from fibo_qp.trajectory.moves import LinearMove


@dataclass
class TimedMove:
    """A :class:`MoveSpec` with its motion profile and its joint configurations at both ends.

    Attributes:
        move: The geometric move.
        motion: The generator's move (a :class:`~fibo_qp.trajectory.moves.LinearMove`).
        q_start: Joint configuration at the first via point [rad] (from the IPK used to time it).
        q_end: Joint configuration at the last via point [rad]; joint-space proximity compares against it.
    """

    move: MoveSpec
    motion: LinearMove
    q_start: np.ndarray
    q_end: np.ndarray

    @property
    def kind(self) -> str:
        return self.move.kind

    @property
    def letter(self) -> str:
        return self.move.letter

    @property
    def stroke(self) -> int:
        return self.move.stroke

    @property
    def pen_down(self) -> bool:
        return self.move.pen_down

    @property
    def start(self) -> np.ndarray:
        return self.move.start

    @property
    def end(self) -> np.ndarray:
        return self.move.end

    @property
    def duration(self) -> float:
        """The move's duration T [s]."""
        return self.motion.duration

    @property
    def requested_duration(self) -> float | None:
        """The duration asked for [s] (None: as fast as the limits allow)."""
        return self.motion.requested_duration

    @property
    def lengthened(self) -> bool:
        """True when the limits needed longer than the requested duration."""
        return self.motion.lengthened

    reached_in_joint_space = False
    """The pen moves: its end is judged in task space (or in joint space if the config asks)."""

    def reference(self, tau: float) -> TaskState:
        """The generator's pen reference at ``tau`` [s] since the move started."""
        return self.motion.reference(tau)

    def pen_axis(self, tau: float) -> np.ndarray | None:
        """No axis target of its own: the IK keeps the one it holds (the canvas normal, if any)."""
        return None

    def joint_reference(self, tau: float) -> None:
        """None: the IK maps the pen reference."""
        return None
