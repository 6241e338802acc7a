"""The lab's via-point files, read by ``fibo-qp run FILE`` beside the project's own plan files.

The lab's ROS 2 solutions give their scheduler a YAML list of via points, in one of two forms
(``docs/via-points.md``, "The lab's via-point files")::

    via_point:                      # the pen state is implied by height:
    - [0.31, 0.0, 0.135]            #   a point within 1 mm of the canvas plane (config canvas) is on the paper,
    - [0.20, 0.10, 0.16]            #   a move between two such points is drawn, every other move is pen-up
    - [0.20, 0.10, 0.135]

    - {Pentype: PenUp, Position: [0.18, -0.10, 0.35]}    # Pentype: the pen state of the move that starts here;
    - {Pentype: PenDown, Position: [0.20, -0.10, 0.35]}  # the plane is the one through the drawn points
    - {Pentype: PenUp, Position: [0.20, -0.10, 0.45]}

Points are in metres in the world frame; config ``run.offset`` [m] is added to each. The points at the ends of drawn
moves are on the paper: they are projected onto the plane (they move by at most 1 mm), so that the pen is held on
it. :func:`read_lab_file` returns the points, the pen state of each move and the canvas; the moves themselves are
planned in :mod:`fibo_qp.planning.labplan`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ConfigError

ON_PAPER = 0.001
"""A point within this distance [m] of the plane is on the paper (the contract's ink distance)."""
PEN_TYPES = ("PenUp", "PenDown")


@dataclass(frozen=True)
class LabFile:
    """A lab via-point file, read and placed.

    Attributes:
        source: The file's path, for messages.
        style: ``"via_point"`` (pen state implied by height) or ``"Pentype"`` (pen state on each point).
        points: The via points [m, world], offset applied and drawn ends projected onto the plane, shape (N, 3).
        pen_down: Whether move i (from point i to point i + 1, 0-based) is drawn, shape (N − 1,).
        canvas: The plane: the config's (``via_point``) or the one through the drawn points (``Pentype``).
        offset: The ``run.offset`` added to every point [m].
        projected_mm: The largest distance a drawn point was moved onto the plane [mm].
    """

    source: str
    style: str
    points: np.ndarray
    pen_down: np.ndarray
    canvas: Canvas
    offset: np.ndarray
    projected_mm: float


def load_document(path: Path) -> Any:
    """The parsed YAML of ``path``, whatever its top level.

    Raises:
        ConfigError: The file cannot be read or is not YAML (one line naming the file).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read it ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not UTF-8 text; save it as UTF-8") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: malformed YAML{where}: {getattr(exc, 'problem', None) or 'invalid YAML'}") from None


def is_lab_document(doc: Any) -> bool:
    """Whether a parsed via-point file is in one of the lab's forms (a ``via_point`` list, or a list of points)."""
    return isinstance(doc, list) or (isinstance(doc, dict) and "via_point" in doc)


def _point(value: Any, where: str) -> np.ndarray:
    ok = isinstance(value, (list, tuple)) and len(value) == 3
    ok = ok and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)
    if not ok:
        raise ConfigError(f"{where} = {value!r}: must be a point [x, y, z] in metres")
    p = np.array(value, dtype=float)
    if not np.all(np.isfinite(p)):
        raise ConfigError(f"{where} = {value!r}: must be finite (no NaN or inf)")
    return p


def _via_points(doc: dict[str, Any], src: str) -> list[np.ndarray]:
    extra = sorted(str(k) for k in doc if k != "via_point")
    if extra:
        raise ConfigError(f"{src}: unknown key '{extra[0]}'; a lab via-point file has only 'via_point'")
    pts = doc["via_point"]
    if not isinstance(pts, list):
        raise ConfigError(f"{src}: via_point must be a list of points [x, y, z], not {type(pts).__name__}")
    return [_point(p, f"{src}: point {i + 1}") for i, p in enumerate(pts)]


def _pentype_points(doc: list[Any], src: str) -> tuple[list[np.ndarray], list[bool]]:
    pts, down = [], []
    for i, entry in enumerate(doc):
        where = f"{src}: point {i + 1}"
        if not isinstance(entry, dict) or set(entry) != {"Pentype", "Position"}:
            raise ConfigError(f"{where} = {entry!r}: write it {{Pentype: PenUp | PenDown, Position: [x, y, z]}}")
        if entry["Pentype"] not in PEN_TYPES:
            raise ConfigError(f"{where}: Pentype = {entry['Pentype']!r}: choose PenUp or PenDown")
        pts.append(_point(entry["Position"], f"{where} Position"))
        down.append(entry["Pentype"] == "PenDown")
    return pts, down


def _fit_plane(points: np.ndarray, drawn: np.ndarray, config: Canvas, src: str) -> tuple[np.ndarray, np.ndarray]:
    """A point of the plane through the drawn points and its unit normal (sign not yet chosen)."""
    pts = points[drawn]
    centre = pts.mean(axis=0)
    _, sv, vt = np.linalg.svd(pts - centre)
    spread = sv / np.sqrt(len(pts))  # RMS extent along each principal axis [m]
    if len(pts) >= 3 and spread[1] > 1e-6:
        normal = vt[2]
    else:  # the drawn points lie on a line: the plane through it closest to the config's
        line = vt[0]
        normal = config.normal - (config.normal @ line) * line
        if float(np.linalg.norm(normal)) < 1e-6:
            raise ConfigError(
                f"{src}: the PenDown points lie on one line along canvas.normal, so they fix no plane; draw on at "
                "least three points not on a line, or give canvas.normal across the line"
            )
        normal = normal / float(np.linalg.norm(normal))
    dist = np.abs((pts - centre) @ normal)
    worst = int(np.argmax(dist))
    if dist[worst] > ON_PAPER:
        index = int(np.flatnonzero(drawn)[worst]) + 1
        raise ConfigError(
            f"{src}: the drawn points do not lie on one plane: point {index} {np.round(pts[worst], 6).tolist()} is "
            f"{dist[worst] * 1e3:.2f} mm from the best-fit plane (at most 1 mm); correct it or mark its moves PenUp"
        )
    return centre, normal


def _plane_canvas(origin: np.ndarray, normal: np.ndarray, config: Canvas) -> Canvas:
    u = config.u - (config.u @ normal) * normal
    if float(np.linalg.norm(u)) < 1e-6:
        axis = np.eye(3)[int(np.argmin(np.abs(normal)))]
        u = axis - (axis @ normal) * normal
    u = u / float(np.linalg.norm(u))
    return Canvas(
        origin=origin,
        u=u + 0.0,  # no negative zeros in the report
        normal=normal + 0.0,
        letter_height=config.letter_height,
        letter_spacing=config.letter_spacing,
        lift=config.lift,
        source=config.source,
    )


def read_lab_file(path: Path, doc: Any, config_canvas: Canvas, offset: Any) -> LabFile:
    """Read a lab via-point file (already parsed: ``doc``), add ``offset`` [m] and find its plane.

    Raises:
        ConfigError: A malformed point or entry, fewer than two points, or (``Pentype``) drawn points that are not on
            one plane within 1 mm; one line naming the file and the point's 1-based index.
    """
    src = str(path)
    off = np.asarray(offset, dtype=float)
    if isinstance(doc, dict):
        style, raw = "via_point", _via_points(doc, src)
        marks: list[bool] = []
    else:
        style = "Pentype"
        raw, marks = _pentype_points(doc, src)
    if len(raw) < 2:
        raise ConfigError(f"{src}: has {len(raw)} point(s); a via-point file needs at least two")
    points = np.array(raw) + off
    if style == "via_point":
        canvas = config_canvas
        on = np.abs(np.asarray(canvas.distance(points))) <= ON_PAPER
        pen_down = on[:-1] & on[1:]
    else:
        pen_down = np.array(marks[:-1], dtype=bool)
        ends = np.zeros(len(points), dtype=bool)
        ends[:-1] |= pen_down
        ends[1:] |= pen_down
        if ends.any():
            centre, normal = _fit_plane(points, ends, config_canvas, src)
            side = (points[~ends] - centre) @ normal
            side = side[np.abs(side) > ON_PAPER]
            ups, downs = int((side > 0).sum()), int((side < 0).sum())
            flip = downs > ups or (downs == ups and float(normal @ config_canvas.normal) < 0)
            canvas = _plane_canvas(centre, -normal if flip else normal, config_canvas)
        else:
            canvas = config_canvas
    drawn = np.zeros(len(points), dtype=bool)
    drawn[:-1] |= pen_down
    drawn[1:] |= pen_down
    height = np.asarray(canvas.distance(points))
    projected = float(np.abs(height[drawn]).max() * 1e3) if drawn.any() else 0.0
    points[drawn] -= height[drawn, None] * canvas.normal
    points.setflags(write=False)
    return LabFile(src, style, points, pen_down, canvas, off, projected)
