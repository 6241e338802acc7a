"""Recording the trace during a run, and writing it as ``trace.csv`` (columns in docs/outputs.md).

:class:`TraceRecorder` preallocates its arrays and fills one row per control tick; :meth:`TraceRecorder.finish`
gives the :class:`~fibo_qp.record.trace.Trace` that the report and the pictures read (the same object
:func:`~fibo_qp.record.trace.read_trace` returns from the file).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from fibo_qp.record.trace import Trace, trace_header


class TraceRecorder:
    """Rows of the trace, appended tick by tick into preallocated arrays (grown by doubling when full).

    Args:
        joint_names: The joints, in column order.
        capacity: Rows to preallocate.
    """

    def __init__(self, joint_names: list[str], capacity: int = 4096):
        self.joint_names = list(joint_names)
        n = len(joint_names)
        cap = max(16, int(capacity))
        self._num = np.zeros((cap, 1 + 2 + 5 * n + 6))  # t, stroke, pen_down, joint groups, p, p_ref
        self._effort = np.zeros((cap, n))  # measured actuator forces [N·m]: not a trace.csv column (see Trace)
        self._state: list[str] = []
        self._letter: list[str] = []
        self._n = n
        self._rows = 0

    def __len__(self) -> int:
        return self._rows

    def append(
        self,
        t: float,
        state: str,
        letter: str,
        stroke: int,
        pen_down: int,
        q: np.ndarray,
        dq: np.ndarray,
        dq_cmd: np.ndarray,
        q_ref: np.ndarray,
        dq_ref: np.ndarray,
        p: np.ndarray,
        p_ref: np.ndarray,
        effort: np.ndarray | None = None,
    ) -> None:
        """Add one tick's row (arrays are copied); ``effort`` [N·m] is kept beside the columns (None: zeros)."""
        if self._rows == len(self._num):
            self._num = np.concatenate([self._num, np.zeros_like(self._num)])
            self._effort = np.concatenate([self._effort, np.zeros_like(self._effort)])
        if effort is not None:
            self._effort[self._rows] = effort
        n = self._n
        row = self._num[self._rows]
        row[0], row[1], row[2] = t, stroke, pen_down
        row[3 : 3 + n] = q
        row[3 + n : 3 + 2 * n] = dq
        row[3 + 2 * n : 3 + 3 * n] = dq_cmd
        row[3 + 3 * n : 3 + 4 * n] = q_ref
        row[3 + 4 * n : 3 + 5 * n] = dq_ref
        row[3 + 5 * n : 6 + 5 * n] = p
        row[6 + 5 * n : 9 + 5 * n] = p_ref
        self._state.append(state)
        self._letter.append(letter)
        self._rows += 1

    def finish(self) -> Trace:
        """The recorded rows as a :class:`~fibo_qp.record.trace.Trace`."""
        trace = Trace.from_columns(self._num[: self._rows], self._state, self._letter, self.joint_names)
        trace.effort = self._effort[: self._rows].copy()
        return trace


def write_trace_csv(trace: Trace, path: Path) -> None:
    """Write ``trace`` as CSV (quoted where a field needs it), header first; numbers as ``repr`` (exact round trip)."""
    n = len(trace.joint_names)
    with Path(path).open("w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(trace_header(trace.joint_names))
        for i in range(len(trace.t)):
            nums = [
                *trace.q[i],
                *trace.dq[i],
                *trace.dq_cmd[i],
                *trace.q_ref[i],
                *trace.dq_ref[i],
                *trace.p[i],
                *trace.p_ref[i],
            ]
            assert len(nums) == 5 * n + 6
            head = [
                repr(float(trace.t[i])),
                trace.state[i],
                trace.letter[i],
                int(trace.stroke[i]),
                int(trace.pen_down[i]),
            ]
            writer.writerow(head + [repr(float(x)) for x in nums])
