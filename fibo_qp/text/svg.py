"""SVG drawings (``fibo-qp draw --svg FILE``, docs/svg.md): the strokes of an SVG file, read with svgelements.

Every ``path``, ``line``, ``polyline``, ``polygon``, ``rect``, ``circle`` and ``ellipse`` is taken after its
transforms (svgelements' ``Path(shape).reify()``), fill and stroke style ignored; each subpath is one stroke.
Straight segments (``L``, ``H``, ``V``, ``Z`` and the sides of rects and polygons) stay straight lines. Curves
(cubic and quadratic Béziers, elliptical arcs; circles come as circular arcs) become circular arcs through three
points of the curve, split in two until the curve strays from its arc by at most ``tolerance`` (checked at
``CHECK_SAMPLES`` points of each piece; a circular arc is its own arc at once). Tangents at the joins of these arcs
agree to well under the planner's 0.5° smooth-run tolerance, so a curve is drawn without stops.

Placement: the bounding box of all strokes is scaled uniformly to height ``height`` [m]; its bottom-left corner
(SVG x_min, y_max) lands on ``canvas.origin``; SVG +x runs along u and SVG +y along −v::

    p = origin + k·((x − x_min)·u + (y_max − y)·v),    k = height / (y_max − y_min)

``letter`` is the element's ``id``, or ``svg<k>`` (k its index among the drawn elements, from 0); ``stroke`` is
the subpath's index within its element.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import FiboQPError
from fibo_qp.paths.segments import Arc, Line, Segment
from fibo_qp.strokes import Stroke

TOLERANCE = 5e-6
"""How far [m] a drawn curve may stray from the SVG's (at the configured ``svg.height``; fitting only shrinks):
half the 0.01 mm that docs/svg.md promises."""
CHECK_SAMPLES = 24
"""Points of the curve checked against each fitted arc, evenly spread over the piece's parameter."""
MAX_DEPTH = 14
"""Most halvings of one curve segment."""


class SvgError(FiboQPError):
    """An SVG file that cannot be drawn (not SVG, nothing drawable, or a drawing of zero height)."""


Piece = tuple[np.ndarray, ...]
"""A stroke piece in SVG user units: (a, b) a straight line, (a, m, b) the circular arc from a through m to b."""


@dataclass(frozen=True)
class SvgStroke:
    """One subpath of an element, in SVG user units (after transforms).

    Attributes:
        letter: The element's id, or ``svg<k>``.
        stroke: The subpath's index within its element.
        pieces: Its lines and arcs, each starting where the previous one ends.
    """

    letter: str
    stroke: int
    pieces: list[Piece]


@dataclass(frozen=True)
class SvgDrawing:
    """The strokes of an SVG file and their bounding box (x_min, y_min, x_max, y_max) [SVG user units]."""

    file: Path
    strokes: list[SvgStroke]
    box: tuple[float, float, float, float]


def _xy(p: Any) -> np.ndarray:
    return np.array([float(p[0]), float(p[1])])


def _arc_error(point: Any, t0: float, t1: float, a: np.ndarray, m: np.ndarray, b: np.ndarray) -> float:
    """Largest distance of the curve on [t0, t1] from the circle (or line) through a, m, b [user units]."""
    ts = t0 + (t1 - t0) * (np.arange(1, CHECK_SAMPLES + 1) / (CHECK_SAMPLES + 1))
    pts = np.array([_xy(point(t)) for t in ts])
    d = b - a
    cross = d[0] * (m - a)[1] - d[1] * (m - a)[0]
    if abs(cross) <= 1e-12 * max(1e-300, float(d @ d)):
        n = np.array([-d[1], d[0]]) / max(1e-300, float(np.linalg.norm(d)))
        return float(np.abs((pts - a) @ n).max())
    arc = Arc(np.array([*a, 0.0]), np.array([*m, 0.0]), np.array([*b, 0.0]))
    return float(np.abs(np.linalg.norm(pts - arc.center[:2], axis=1) - arc.radius).max())


def _curve(point: Any, tol: float, t0: float = 0.0, t1: float = 1.0, depth: int = 0) -> list[Piece]:
    """The curve ``point(t)`` on [t0, t1] as arcs (or lines) within ``tol`` [user units] (module docstring)."""
    a, m, b = _xy(point(t0)), _xy(point(0.5 * (t0 + t1))), _xy(point(t1))
    if _arc_error(point, t0, t1, a, m, b) <= tol or depth >= MAX_DEPTH:
        d = b - a
        cross = d[0] * (m - a)[1] - d[1] * (m - a)[0]
        if abs(cross) <= 1e-9 * max(1e-300, float(d @ d)):
            return [(a, b)]
        return [(a, m, b)]
    tm = 0.5 * (t0 + t1)
    return _curve(point, tol, t0, tm, depth + 1) + _curve(point, tol, tm, t1, depth + 1)


def read_svg(path: Path | str, height: float, tolerance: float = TOLERANCE) -> SvgDrawing:
    """Read the strokes of an SVG file (module docstring).

    Args:
        path: The SVG file.
        height: The height [m] its bounding box will be drawn at: curves are fitted within ``tolerance`` [m] there.
        tolerance: The largest distance [m] of a drawn curve from the SVG's, at ``height``.

    Raises:
        SvgError: The file cannot be read or is not SVG, it holds nothing drawable, or its drawing has zero height.
    """
    import svgelements as se

    path = Path(path)
    try:
        svg = se.SVG.parse(str(path))
    except FileNotFoundError:
        raise SvgError(f"--svg {path}: no such file") from None
    except Exception as exc:  # svgelements raises what its XML parser raises
        raise SvgError(f"--svg {path}: not an SVG file ({type(exc).__name__}: {exc}): give an .svg drawing") from None
    if not isinstance(svg, se.SVG):
        raise SvgError(f"--svg {path}: not an SVG file (no <svg> root element): give an .svg drawing")
    shapes = [e for e in svg.elements() if isinstance(e, se.Shape)]
    raw: list[tuple[str, int, list[Any]]] = []
    k = 0
    for shape in shapes:
        p = se.Path(shape)
        p.reify()
        subpaths: list[list[Any]] = []
        for seg in p:
            if isinstance(seg, se.Move):
                subpaths.append([])
            elif seg.start is not None and seg.end is not None:
                if not subpaths:
                    subpaths.append([])
                subpaths[-1].append(seg)
        drawn = [(i, segs) for i, segs in enumerate(subpaths) if any(_length(s) > 0 for s in segs)]
        if not drawn:
            continue
        name = shape.id or f"svg{k}"
        k += 1
        raw.extend((name, i, segs) for i, segs in drawn)
    if not raw:
        raise SvgError(
            f"--svg {path}: nothing drawable (no path, line, polyline, polygon, rect, circle or ellipse "
            "with a length): give a drawing with strokes"
        )
    pts = np.array([_xy(s.point(t)) for _, _, segs in raw for s in segs for t in np.linspace(0, 1, 9)])
    for _, _, segs in raw:
        for s in segs:
            bb = s.bbox()
            if bb is not None and all(math.isfinite(v) for v in bb):
                pts = np.vstack([pts, [[bb[0], bb[1]], [bb[2], bb[3]]]])
    x0, y0 = pts.min(axis=0)
    x1, y1 = pts.max(axis=0)
    if not (y1 - y0) > 1e-12 * max(1.0, abs(y0), abs(y1)):
        raise SvgError(
            f"--svg {path}: the drawing has zero height (all of it at y = {y0:g}): svg.height cannot scale it; "
            "give a drawing that extends in y"
        )
    tol = tolerance * (y1 - y0) / height  # [user units]
    strokes = [SvgStroke(name, i, _pieces(segs, tol, se)) for name, i, segs in raw]
    return SvgDrawing(path, [s for s in strokes if s.pieces], (float(x0), float(y0), float(x1), float(y1)))


def _length(seg: Any) -> float:
    return float(np.linalg.norm(_xy(seg.end) - _xy(seg.start))) or float(seg.length())


def _pieces(segs: list[Any], tol: float, se: Any) -> list[Piece]:
    out: list[Piece] = []
    for seg in segs:
        if _length(seg) <= 0.0:
            continue
        if isinstance(seg, (se.Line, se.Close)):
            out.append((_xy(seg.start), _xy(seg.end)))
        else:
            out.extend(_curve(seg.point, tol))
    return out


def svg_strokes(drawing: SvgDrawing, canvas: Canvas, height: float) -> list[Stroke]:
    """The drawing's strokes on the canvas at ``height`` [m] (module docstring's placement)."""
    x0, y0, _, y1 = drawing.box
    k = height / (y1 - y0)
    o, u, v = canvas.origin, canvas.u, canvas.v

    def place(p: np.ndarray) -> np.ndarray:
        return o + k * ((p[0] - x0) * u + (y1 - p[1]) * v)

    out = []
    for n, s in enumerate(drawing.strokes):
        segments: list[Segment] = []
        for piece in s.pieces:
            w = [place(p) for p in piece]
            segments.append(Line(w[0], w[1]) if len(w) == 2 else Arc(w[0], w[1], w[2]))
        out.append(Stroke(letter=s.letter, stroke=s.stroke, segments=segments, position=n))
    return out
