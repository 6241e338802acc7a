"""The lab's scheduler: an event-driven finite-state machine over the plan, with no timer.

Events in: :meth:`Scheduler.start`, :meth:`Scheduler.on_reached` (the proximity detector's ``/hasReached``) and
:meth:`Scheduler.on_timeout` (a via point not reached within its duration plus the configured timeout, raised by
the loop's watchdog). Out: a :class:`SchedulerOutput` with the next :class:`ViaPoints` for the generator and the
tracker's enable flag.

States: ``IDLE`` → (start) the state of the first move; each move's kind names its state (``TRAVEL``,
``LOWER``, ``DRAW``, ``RAISE``, ``HOME``); reached on the last move → ``DONE`` (tracker disabled); timeout or
a fault → ``FAULT`` (tracker disabled, reason kept).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from fibo_qp.trajectory.move import Move


class State(Enum):
    """Scheduler states; their names go to the trace's ``state`` column."""

    IDLE = "IDLE"
    TRAVEL = "TRAVEL"
    LOWER = "LOWER"
    DRAW = "DRAW"
    RAISE = "RAISE"
    HOME = "HOME"
    DONE = "DONE"
    FAULT = "FAULT"


MOVE_STATE = {
    "travel": State.TRAVEL,
    "lower": State.LOWER,
    "draw": State.DRAW,
    "raise": State.RAISE,
    "home": State.HOME,
}


@dataclass
class ViaPoints:
    """The lab's ``/via_points``: two via points and a duration, plus the move they belong to.

    Attributes:
        index: Index of the move in the plan.
        p_i: Initial via point [m, world].
        p_f: Final via point [m, world].
        duration: Duration T [s].
        move: The planned, timed move (its path and profile).
    """

    index: int
    p_i: np.ndarray
    p_f: np.ndarray
    duration: float
    move: Move


@dataclass
class SchedulerOutput:
    """What an event makes the scheduler publish.

    Attributes:
        via_points: The next via points for the generator (None: no new move).
        enable: The tracker's enable flag to set (None: unchanged).
    """

    via_points: ViaPoints | None = None
    enable: bool | None = None


class Scheduler:
    """Walks a plan of timed moves, one via point at a time.

    Args:
        moves: Timed moves (:class:`~fibo_qp.trajectory.move.Move`).
    """

    def __init__(self, moves: Sequence[Move]):
        if not moves:
            raise ValueError("the plan has no moves")
        self.moves = list(moves)
        self.state = State.IDLE
        self.index = -1
        self.fault_reason = ""

    @property
    def current(self) -> Move | None:
        """The move being executed (None before start and after the end)."""
        if self.state in (State.IDLE, State.DONE, State.FAULT):
            return None
        return self.moves[self.index]

    def _go(self, index: int) -> SchedulerOutput:
        self.index = index
        move = self.moves[index]
        self.state = MOVE_STATE[move.kind]
        return SchedulerOutput(ViaPoints(index, move.start, move.end, move.duration, move))

    def start(self) -> SchedulerOutput:
        """Enable the tracker and hand out the first via points."""
        if self.state is not State.IDLE:
            raise RuntimeError(f"start() in state {self.state.name}")
        out = self._go(0)
        out.enable = True
        return out

    def on_reached(self) -> SchedulerOutput:
        """The current via point is reached: the next move, or DONE after the last one."""
        if self.current is None:
            return SchedulerOutput()
        if self.index + 1 < len(self.moves):
            return self._go(self.index + 1)
        self.state = State.DONE
        return SchedulerOutput(enable=False)

    def on_fault(self, reason: str) -> SchedulerOutput:
        """A fault (a missed via point, an IK failure): FAULT, tracker disabled, reason kept."""
        if self.state in (State.DONE, State.FAULT):
            return SchedulerOutput()
        self.state = State.FAULT
        self.fault_reason = reason
        return SchedulerOutput(enable=False)

    def on_timeout(self, elapsed: float) -> SchedulerOutput:
        """The current via point was not reached within its duration plus the timeout (``elapsed`` [s])."""
        move = self.current
        if move is None:
            return SchedulerOutput()
        where = f" of letter '{move.letter}' stroke {move.stroke}" if move.letter else ""
        p = ", ".join(f"{x:.4f}" for x in move.end)
        return self.on_fault(
            f"via point {self.index} ({move.kind}{where}) at [{p}] m not reached after {elapsed:.3f} s "
            f"(its duration is {move.duration:.3f} s)"
        )
