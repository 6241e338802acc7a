"""Read the outputs of ``fibo-qp draw`` back: ``trace.csv`` and ``strokes.json`` (formats in CONTRACT.md).

The pictures and the video are built from these files after the run, so nothing here imports MuJoCo::

    trace = read_trace("out/trace.csv")
    strokes = read_strokes("out/strokes.json")
    trace.q[:, 0]          # joint_1's measured position [rad] at every tick
    strokes.canvas.to_plane(trace.p)  # pen tip in the canvas frame [m]
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ConfigError, FiboQPError

INK_DISTANCE = 0.001  # the pen leaves ink within this distance of the plane [m] (CONTRACT.md)

_JOINT_GROUPS = ("q", "dq", "dq_cmd", "q_ref", "dq_ref")
_HEAD = ("t", "state", "letter", "stroke", "pen_down")
_TAIL = ("px", "py", "pz", "px_ref", "py_ref", "pz_ref")


class TraceFormatError(FiboQPError):
    """A ``trace.csv`` or ``strokes.json`` does not follow CONTRACT.md."""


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


@dataclass
class Stroke:
    """One intended stroke: world points [m], shape (k, 3), no more than 1 mm apart."""

    letter: str
    stroke: int
    points: np.ndarray


@dataclass
class JointLimits:
    """A joint's limits as the run used them: velocity [rad/s], acceleration [rad/s²], range [rad]."""

    velocity_limit: float
    acceleration_limit: float
    range: tuple[float, float]


@dataclass
class Strokes:
    """The contents of ``strokes.json``: what was meant to be drawn, and with which robot."""

    text: str
    model: str
    pen_site: str
    joints: dict[str, JointLimits]
    canvas: Canvas
    strokes: list[Stroke]

    def velocity_limits(self, joint_names: list[str]) -> np.ndarray:
        """Velocity limits [rad/s] of ``joint_names``, in that order, shape (n,)."""
        try:
            return np.array([self.joints[j].velocity_limit for j in joint_names])
        except KeyError as exc:
            raise TraceFormatError(f"strokes.json has no limits for joint {exc.args[0]!r}") from None


def ink_mask(trace: Trace, canvas: Canvas) -> np.ndarray:
    """Ticks at which the pen tip is within 1 mm of the plane (it leaves ink), shape (T,), bool."""
    return np.abs(np.asarray(canvas.distance(trace.p))) <= INK_DISTANCE


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The [start, stop) index ranges where ``mask`` is True, in order."""
    edges = np.diff(np.concatenate([[0], np.asarray(mask).astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def read_trace(path: str | Path) -> Trace:
    """Read a ``trace.csv``.

    Raises:
        TraceFormatError: The header does not have the contract's columns, or a value is not a number.
    """
    path = Path(path)
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise TraceFormatError(f"{path}: empty file, expected a header row")
    header, body = rows[0], rows[1:]
    if len(header) < len(_HEAD) + len(_TAIL) or tuple(header[: len(_HEAD)]) != _HEAD:
        raise TraceFormatError(f"{path}: header must start with {','.join(_HEAD)}")
    if tuple(header[-len(_TAIL) :]) != _TAIL:
        raise TraceFormatError(f"{path}: header must end with {','.join(_TAIL)}")
    joint_cols = header[len(_HEAD) : -len(_TAIL)]
    n, rem = divmod(len(joint_cols), len(_JOINT_GROUPS))
    names = [c[2:] for c in joint_cols[:n]]
    expected = [f"{g}_{j}" for g in _JOINT_GROUPS for j in names]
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


def read_strokes(path: str | Path) -> Strokes:
    """Read a ``strokes.json``.

    Raises:
        TraceFormatError: A key is missing or a value has the wrong shape.
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
        try:
            canvas = Canvas.from_config(doc["canvas"], str(path))
        except ConfigError as exc:
            raise TraceFormatError(str(exc)) from None
        joints = {
            name: JointLimits(
                velocity_limit=float(j["velocity_limit"]),
                acceleration_limit=float(j["acceleration_limit"]),
                range=(float(j["range"][0]), float(j["range"][1])),
            )
            for name, j in doc["joints"].items()
        }
        strokes = [
            Stroke(str(s["letter"]), int(s["stroke"]), np.asarray(s["points"], dtype=float).reshape(-1, 3))
            for s in doc["strokes"]
        ]
        return Strokes(
            text=str(doc["text"]),
            model=str(doc["model"]),
            pen_site=str(doc["pen_site"]),
            joints=joints,
            canvas=canvas,
            strokes=strokes,
        )
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        kind = "missing key" if isinstance(exc, KeyError) else "bad value"
        raise TraceFormatError(f"{path}: {kind}: {exc} (format: CONTRACT.md, strokes.json)") from None
