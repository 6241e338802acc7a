"""What is meant to be drawn: strokes in world coordinates, and ``strokes.json`` (docs/outputs.md).

One type from the text's layout to the report and the pictures. A :class:`Stroke` laid out from a glyph (or read
from a drawing) carries its path as segments (lines and arcs); one read back from ``strokes.json`` carries only
its points. :class:`Strokes` is the whole drawing with the robot's limits and the canvas it was drawn on, and
writes and reads ``strokes.json``::

    strokes = Strokes.read("out/strokes.json")
    strokes.canvas.to_plane(strokes.strokes[0].points)  # the first stroke in the canvas frame [m]
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ConfigError, FiboQPError
from fibo_qp.limits import JointLimits
from fibo_qp.paths.segments import Segment, sample

STROKE_SPACING = 2e-4
"""Spacing [m] of the points of ``strokes.json`` (at most 1 mm is allowed): the chord of an arc then strays from
it by at most spacing²/(8·radius), 0.25 µm on a 20 mm radius, so path errors measured against these points are the
pen's, not the polyline's (at 1 mm spacing the chords alone would add up to 6 µm)."""


class StrokesFormatError(FiboQPError):
    """A ``strokes.json`` (or ``trace.csv``) does not follow docs/outputs.md."""


@dataclass
class Stroke:
    """One stroke, drawn pen-down from its first point to its last.

    Attributes:
        letter: The label of what it draws: the character of the text (or an SVG element's id).
        stroke: Its index within its glyph or element (from 0).
        segments: Its path in world coordinates [m], on the plane: lines and arcs, each starting where the previous
            one ends (empty for a stroke read back from ``strokes.json``).
        position: Index of its character in the text (from 0).
    """

    letter: str
    stroke: int
    segments: list[Segment] = field(default_factory=list)
    position: int = 0
    _points: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def from_points(cls, letter: str, stroke: int, points: np.ndarray) -> Stroke:
        """A stroke known only by its points [m, world], shape (k, 3)."""
        return cls(letter, stroke, [], 0, np.asarray(points, dtype=float).reshape(-1, 3))

    @property
    def points(self) -> np.ndarray:
        """World points [m], shape (k, 3), no more than :data:`STROKE_SPACING` apart (those read, if read)."""
        if self._points is None:
            self._points = self.sample(STROKE_SPACING)
        return self._points

    def sample(self, spacing: float = 0.001) -> np.ndarray:
        """Points along the path, both ends included, no more than ``spacing`` [m] apart; a corner appears once.

        Raises:
            ValueError: ``spacing`` is not a finite number > 0.
        """
        if not (math.isfinite(spacing) and spacing > 0.0):
            raise ValueError(f"spacing must be a finite number > 0 [m], got {spacing}")
        if not self.segments:
            return self.points
        parts = [sample(self.segments[0], spacing)]
        parts += [sample(seg, spacing)[1:] for seg in self.segments[1:]]
        return np.concatenate(parts)

    @property
    def start(self) -> np.ndarray:
        """First point [m, world], shape (3,)."""
        return self.segments[0].start if self.segments else self.points[0]

    @property
    def end(self) -> np.ndarray:
        """Last point [m, world], shape (3,)."""
        return self.segments[-1].end if self.segments else self.points[-1]

    @property
    def length(self) -> float:
        """Length along the stroke [m]."""
        if self.segments:
            return float(sum(seg.length for seg in self.segments))
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())


@dataclass
class Strokes:
    """A drawing as ``strokes.json`` holds it: what was meant to be drawn, with which robot, on which canvas.

    Attributes:
        text: The text drawn (or the drawing's name).
        model: Path of the MJCF scene that was simulated.
        pen_site: The pen tip's site name.
        joints: The joint limits that the timing respected.
        canvas: The canvas actually used (after any fitting).
        strokes: The strokes, in the order they were laid out.
        extra: Further top-level entries of ``strokes.json`` (e.g. ``"svg"``), written as they are.
    """

    text: str
    model: str
    pen_site: str
    joints: JointLimits
    canvas: Canvas
    strokes: list[Stroke]
    extra: dict[str, Any] = field(default_factory=dict)

    def velocity_limits(self, joint_names: list[str]) -> np.ndarray:
        """Velocity limits [rad/s] of ``joint_names``, in that order, shape (n,).

        Raises:
            StrokesFormatError: A joint has no limits here.
        """
        try:
            return self.joints.select(joint_names).velocity_limit
        except KeyError as exc:
            raise StrokesFormatError(f"strokes.json has no limits for joint {exc.args[0]!r}") from None

    def find(self, letter: str, stroke: int) -> list[Stroke]:
        """The strokes with this label (a letter that appears twice has two)."""
        return [s for s in self.strokes if s.letter == letter and s.stroke == stroke]

    def to_dict(self) -> dict[str, Any]:
        """The ``strokes.json`` document."""
        return {
            "text": self.text,
            "model": self.model,
            "pen_site": self.pen_site,
            "joints": self.joints.to_dict(),
            "canvas": self.canvas.as_dict(),
            **self.extra,
            "strokes": [{"letter": s.letter, "stroke": s.stroke, "points": s.points.tolist()} for s in self.strokes],
        }

    def write(self, path: str | Path) -> None:
        """Write ``strokes.json``."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def read(cls, path: str | Path) -> Strokes:
        """Read a ``strokes.json``.

        Raises:
            StrokesFormatError: A key is missing or a value has the wrong shape.
        """
        path = Path(path)
        try:
            doc = json.loads(path.read_text())
            try:
                canvas = Canvas.from_config(doc["canvas"], str(path))
            except ConfigError as exc:
                raise StrokesFormatError(str(exc)) from None
            known = {"text", "model", "pen_site", "joints", "canvas", "strokes"}
            return cls(
                text=str(doc["text"]),
                model=str(doc["model"]),
                pen_site=str(doc["pen_site"]),
                joints=JointLimits.from_dict(doc["joints"]),
                canvas=canvas,
                strokes=[Stroke.from_points(str(s["letter"]), int(s["stroke"]), s["points"]) for s in doc["strokes"]],
                extra={k: v for k, v in doc.items() if k not in known},
            )
        except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
            kind = "missing key" if isinstance(exc, KeyError) else "bad value"
            raise StrokesFormatError(f"{path}: {kind}: {exc} (format: docs/outputs.md, strokes.json)") from None
