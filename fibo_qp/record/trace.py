"""A run's trace: one row per control tick, in memory (:class:`Trace`) and as ``trace.csv`` (docs/outputs.md).

The pictures and the video are built from the trace after the run, so nothing here imports MuJoCo::

    trace = read_trace("out/trace.csv")
    trace.q[:, 0]          # joint_1's measured position [rad] at every tick
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fibo_qp.strokes import StrokesFormatError

JOINT_GROUPS = ("q", "dq", "dq_cmd", "q_ref", "dq_ref")
HEAD = ("t", "state", "letter", "stroke", "pen_down")
TAIL = ("px", "py", "pz", "px_ref", "py_ref", "pz_ref")


class TraceFormatError(StrokesFormatError):
    """A ``trace.csv`` does not follow docs/outputs.md."""


def trace_header(joint_names: list[str]) -> list[str]:
    """The ``trace.csv`` header for these joints."""
    cols = list(HEAD)
    for group in JOINT_GROUPS:
        cols += [f"{group}_{j}" for j in joint_names]
    return [*cols, *TAIL]


@dataclass
class Trace:
    """A run's trace, one entry per control tick (T ticks, n joints).

    Attributes:
        t: Time [s], shape (T,).
        state: Scheduler state name, shape (T,), strings.
        letter: Character being drawn or approached ("" when none), shape (T,), strings.
        stroke: Stroke index within the letter (-1 when none), shape (T,), int.
        pen_down: True while a stroke is being drawn, shape (T,), bool.
        q: Measured joint positions [rad], shape (T, n).
        dq: Measured joint velocities [rad/s], shape (T, n).
        dq_cmd: Joint velocity command [rad/s], shape (T, n).
        q_ref: Reference joint positions from the inverse kinematics [rad], shape (T, n).
        dq_ref: Reference joint velocities [rad/s], shape (T, n).
        p: Measured pen-tip position [m, world], shape (T, 3).
        p_ref: The generator's pen reference [m, world], shape (T, 3).
        joint_names: The n joint names, in column order.
        effort: Measured actuator forces [N·m], shape (T, n), when the trace comes from a run (the ROS 2 bag's
            ``/joint_states`` carries them); not a ``trace.csv`` column, so None for a trace read from the file.
    """

    t: np.ndarray
    state: np.ndarray
    letter: np.ndarray
    stroke: np.ndarray
    pen_down: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    dq_cmd: np.ndarray
    q_ref: np.ndarray
    dq_ref: np.ndarray
    p: np.ndarray
    p_ref: np.ndarray
    joint_names: list[str]
    effort: np.ndarray | None = None

    @classmethod
    def from_columns(cls, num: np.ndarray, state: list[str], letter: list[str], joint_names: list[str]) -> Trace:
        """A trace from its numeric columns (T, 9 + 5n) — t, stroke, pen_down, q, dq, dq_cmd, q_ref, dq_ref (n each),
        p, p_ref (3 each) — and its state and letter strings."""
        n = len(joint_names)
        block = num[:, 3 : 3 + 5 * n].reshape(-1, 5, n)
        return cls(
            t=num[:, 0].copy(),
            state=np.array(state, dtype=str),
            letter=np.array(letter, dtype=str),
            stroke=num[:, 1].astype(int),
            pen_down=num[:, 2] != 0,
            q=block[:, 0].copy(),
            dq=block[:, 1].copy(),
            dq_cmd=block[:, 2].copy(),
            q_ref=block[:, 3].copy(),
            dq_ref=block[:, 4].copy(),
            p=num[:, -6:-3].copy(),
            p_ref=num[:, -3:].copy(),
            joint_names=list(joint_names),
        )

    @property
    def duration(self) -> float:
        """Time from the first tick to the last [s]."""
        return float(self.t[-1] - self.t[0])

    def columns(self) -> dict[str, np.ndarray]:
        """Every column of ``trace.csv`` by its name, as 1-D arrays (``q_<joint>``, ``px``, ...)."""
        cols: dict[str, np.ndarray] = {
            "t": self.t,
            "state": self.state,
            "letter": self.letter,
            "stroke": self.stroke,
            "pen_down": self.pen_down.astype(int),
        }
        for group in JOINT_GROUPS:
            block = getattr(self, group)
            for j, name in enumerate(self.joint_names):
                cols[f"{group}_{name}"] = block[:, j]
        for k, name in enumerate(TAIL):
            cols[name] = (self.p if k < 3 else self.p_ref)[:, k % 3]
        return cols


def read_trace(path: str | Path) -> Trace:
    """Read a ``trace.csv``.

    Raises:
        TraceFormatError: The header does not have the columns of docs/outputs.md, or a value is not a number.
    """
    path = Path(path)
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise TraceFormatError(f"{path}: empty file, expected a header row")
    header, body = rows[0], rows[1:]
    if len(header) < len(HEAD) + len(TAIL) or tuple(header[: len(HEAD)]) != HEAD:
        raise TraceFormatError(f"{path}: header must start with {','.join(HEAD)}")
    if tuple(header[-len(TAIL) :]) != TAIL:
        raise TraceFormatError(f"{path}: header must end with {','.join(TAIL)}")
    joint_cols = header[len(HEAD) : -len(TAIL)]
    n, rem = divmod(len(joint_cols), len(JOINT_GROUPS))
    names = [c[2:] for c in joint_cols[:n]]
    expected = [f"{g}_{j}" for g in JOINT_GROUPS for j in names]
    if rem or n == 0 or joint_cols != expected:
        raise TraceFormatError(
            f"{path}: joint columns must be q_<j>..., dq_<j>..., dq_cmd_<j>..., q_ref_<j>..., dq_ref_<j>..."
        )
    if not body:
        raise TraceFormatError(f"{path}: no rows after the header")
    bad = next((i for i, r in enumerate(body) if len(r) != len(header)), None)
    if bad is not None:
        raise TraceFormatError(f"{path}: row {bad + 2} has {len(body[bad])} values, the header {len(header)}")
    cols = list(zip(*body, strict=True))
    try:
        num = np.array([cols[0], *cols[3:]], dtype=float).T  # t, stroke, pen_down, joints..., p, p_ref
    except ValueError as exc:
        raise TraceFormatError(f"{path}: {exc}") from None
    return Trace.from_columns(num, list(cols[1]), list(cols[2]), names)
