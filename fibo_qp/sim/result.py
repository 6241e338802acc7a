"""What a run of the simulation loop produced."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fibo_qp.record.trace import Trace
from fibo_qp.scheduling.scheduler import State


@dataclass
class SimResult:
    """What a run produced.

    Attributes:
        trace: One row per control tick.
        final_state: The scheduler's state at the end (DONE or FAULT).
        fault_reason: Why it faulted ("" when it did not).
        wall_time: Wall-clock time of the loop [s].
        ik_step_s: Wall-clock time of each IK step [s].
        clipped_ticks: Per joint, ticks whose command the tracker clipped to the velocity limit.
        move_times: Per move: (index, kind, letter, stroke, start time, end time) [s].
        ik_limited_steps: IK steps on which the QP's joint velocity bound, and its range bound, was active
            (zeros for the analytic backend, which has no bounds).
    """

    trace: Trace
    final_state: State
    fault_reason: str
    wall_time: float
    ik_step_s: np.ndarray
    clipped_ticks: np.ndarray
    move_times: list[tuple[int, str, str, int, float, float]] = field(default_factory=list)
    ik_limited_steps: dict[str, int] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.trace.t[-1]) if len(self.trace.t) else 0.0
