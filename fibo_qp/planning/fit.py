"""Fitting a drawing to the arm's reach (config ``canvas.fit``, docs/fitting.md).

:func:`plan_drawing` lays out a drawing (text or SVG) at its configured size, orders its strokes
(:mod:`fibo_qp.planning.order`), plans it and runs the preflight. When the preflight finds a point out of reach
and ``canvas.fit`` is ``shrink``, it chooses the largest size ``scale`` (letter height, or ``svg.height``) on a
0.1 mm grid, not below ``canvas.min_letter_height``, and an origin moved within the plane, that make every point of
the drawing — pen down on the plane, and pen up at ``lift`` along its travel, the ways from and back to home
included — reachable by the cheap reach test (:mod:`fibo_qp.planning.reachtest`); the preflight then confirms it (and,
should it still refuse, the size is lowered by 1 % at a time).

The search, for each size tried (by bisection on the 0.1 mm grid): the origin as configured; the origin that centres
the drawing's box on the reachable stretch of the plane along u (through the box's centre) and along v; and, where
the reach test measures its margin (the lab arm), a pattern search from the better of the two that maximises the
smallest margin over all points. A size is reachable when one of these origins is.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ReachabilityError
from fibo_qp.planning.order import order_strokes, travel_length
from fibo_qp.planning.plan import build_plan
from fibo_qp.planning.reachtest import ReachTest

GRID = 1e-4
"""The grid [m] of sizes that fitting chooses from (0.1 mm)."""

Make = Callable[[Canvas, float], list[Any]]
"""Lays out the drawing on a canvas at a size [m]: the world strokes."""
Preflight = Callable[[list[Any], Canvas], list[Any]]
"""Times a plan's moves on a canvas, raising ReachabilityError when a point is out of reach."""


@dataclass
class Planned:
    """A drawing planned at the size and place it will be drawn.

    Attributes:
        strokes: The world strokes in drawing order.
        canvas: The canvas used (its origin moved by fitting).
        scale: The size used [m] (letter height, or SVG height).
        moves: The timed plan.
        fit: What fitting changed (``letter_height``/``scale``, ``origin``, ``reason``), or None.
        travel: Pen-up travel [m] from home, between the strokes and back home, ``{"before", "after"}`` ordering.
    """

    strokes: list[Any]
    canvas: Canvas
    scale: float
    moves: list[Any]
    fit: dict[str, Any] | None
    travel: dict[str, float]


@dataclass
class _Shape:
    """The drawing in units of its size, in the plane frame of the first canvas (origin at its origin)."""

    down: np.ndarray  # (k, 2) pen-down points [sizes]
    up: np.ndarray  # (m, 2) pen-up travel points, at lift [sizes]
    first: np.ndarray  # (2,) first stroke's start [sizes]
    last: np.ndarray  # (2,) last stroke's end [sizes]


def _shape(strokes: list[Any], canvas: Canvas, scale: float, spacing: float) -> _Shape:
    down = np.concatenate([ws.sample(spacing) for ws in strokes])
    ups = [np.zeros((0, 3))]
    for a, b in itertools.pairwise(strokes):
        n = max(2, math.ceil(np.linalg.norm(b.start - a.end) / (4 * spacing)) + 1)
        ups.append(a.end + (b.start - a.end) * np.linspace(0.0, 1.0, n)[:, None])
    plane = canvas.to_plane
    return _Shape(
        plane(down) / scale,
        plane(np.concatenate(ups)).reshape(-1, 2) / scale,
        plane(strokes[0].start) / scale,
        plane(strokes[-1].end) / scale,
    )


class _Search:
    """Which sizes and origins the reach test accepts, for one drawing (module docstring)."""

    def __init__(
        self, shape: _Shape, canvas: Canvas, reach: ReachTest, p_home: np.ndarray, arm: tuple[np.ndarray, float]
    ) -> None:
        self.shape, self.canvas, self.reach, self.p_home = shape, canvas, reach, p_home
        self.basis = np.stack([canvas.u, canvas.v])  # (2, 3)
        lo, hi = shape.down.min(axis=0), shape.down.max(axis=0)
        self.box = (lo, hi)
        centre = 0.5 * (lo + hi)
        step = 0.005 if reach.exact else 0.02
        self.arm = arm
        self.span_u = self._span(np.array([0.0, centre[1]]), 0, step)
        mid_u = 0.5 * sum(self.span_u)
        self.span_v = self._span(np.array([mid_u, 0.0]), 1, step)

    def _span(self, through: np.ndarray, axis: int, step: float) -> tuple[float, float]:
        """The reachable stretch [m] along u (axis 0) or v (1) of the plane through ``through`` [m, plane]: sampled
        where the line passes within the arm's length of its first joint."""
        anchor, length = self.arm
        direction = self.basis[axis]
        base = self.canvas.origin + through @ self.basis
        t0 = float((anchor - base) @ direction)
        miss = float(np.linalg.norm(anchor - base - t0 * direction))
        if miss >= length:
            return (float(through[axis]), float(through[axis]))
        half = math.sqrt(length * length - miss * miss)
        a = float(through[axis]) + t0 + np.arange(-half, half + step / 2, step)
        pts = np.tile(through, (len(a), 1))
        pts[:, axis] = a
        ok = self.reach.margin(self.canvas.origin + pts @ self.basis) >= 0.0
        if not ok.any():
            return (float(through[axis]), float(through[axis]))
        # the longest run of reachable samples
        best, start, runs = (0, 0), None, []
        for i, flag in enumerate([*ok.tolist(), False]):
            if flag and start is None:
                start = i
            elif not flag and start is not None:
                runs.append((start, i - 1))
                start = None
        best = max(runs, key=lambda r: r[1] - r[0])
        return float(a[best[0]]), float(a[best[1]])

    def points(self, scale: float, shift: np.ndarray) -> np.ndarray:
        """World points [m] of the drawing at ``scale`` [m] with its origin moved by ``shift`` [m, (u, v)]."""
        c, sh = self.canvas, self.shape
        origin = c.origin + shift @ self.basis
        down = origin + (scale * sh.down) @ self.basis
        up = origin + (scale * sh.up) @ self.basis + c.lift * c.normal
        first = origin + (scale * sh.first) @ self.basis + c.lift * c.normal
        last = origin + (scale * sh.last) @ self.basis + c.lift * c.normal
        legs = np.linspace(0.0, 1.0, 25)[:, None]
        home = np.concatenate([self.p_home + (first - self.p_home) * legs, last + (self.p_home - last) * legs])
        return np.concatenate([down, up, home])

    def centred(self, scale: float) -> np.ndarray:
        lo, hi = self.box
        mid = 0.5 * (lo + hi) * scale
        return np.array([0.5 * sum(self.span_u) - mid[0], 0.5 * sum(self.span_v) - mid[1]])

    def _worst(self, scale: float, shift: np.ndarray) -> float:
        return float(self.reach.margin(self.points(scale, shift)).min())

    def shift_for(self, scale: float) -> np.ndarray | None:
        """An origin shift [m] at which every point is reachable at ``scale`` [m], or None."""
        candidates = [np.zeros(2), self.centred(scale)]
        if not self.reach.exact:
            for shift in candidates:
                if self.reach.all_reachable(self.points(scale, shift)):
                    return shift
            return None
        worst = [self._worst(scale, s) for s in candidates]
        if max(worst) >= 0.0 and worst[0] >= 0.0:
            return candidates[0]
        k = int(np.argmax(worst))
        shift, value, step = candidates[k], worst[k], 0.008
        moves = [np.array((du, dv), dtype=float) for du in (-1, 0, 1) for dv in (-1, 0, 1) if du or dv]
        while step >= 5e-5:
            trials = [(self._worst(scale, shift + step * d), i) for i, d in enumerate(moves)]
            best, i = max(trials)
            if best > value:
                shift, value = shift + step * moves[i], best
            else:
                step /= 2
        return shift if value >= 0.0 else None


def farthest_out(points: np.ndarray, reach: ReachTest) -> str:
    """``"the point farthest out, [x, y, z] m, is off by X mm"`` for the least reachable of ``points``."""
    margin = reach.margin(points)
    k = int(np.argmin(margin))
    p = ", ".join(f"{x:.4f}" for x in points[k])
    return f"the point farthest out, [{p}] m, is off by {max(0.0, -margin[k]) * 1000:.1f} mm"


def _arm(robot: Any) -> tuple[np.ndarray, float]:
    """The arm's first joint [m, world] and an upper bound on its reach from there [m] (its links' lengths)."""
    import mujoco

    model = robot.model
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.joint_names]
    chain = [*data.xanchor[ids], data.site_xpos[robot.pen_site_id]]
    arm = sum(float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(chain))
    return np.array(chain[0], dtype=float), arm


def plan_drawing(
    make: Make,
    scale: float,
    canvas: Canvas,
    robot: Any,
    preflight: Preflight,
    reach: Callable[[], ReachTest],
    p_home: np.ndarray,
    order: bool = True,
    plan_options: Mapping[str, Any] | None = None,
) -> Planned:
    """Lay out, order, plan and preflight a drawing, fitted to the reach when ``canvas.fit`` is ``shrink``.

    Args:
        make: Lays the drawing out on a canvas at a size [m].
        scale: The configured size [m] (``canvas.letter_height`` or ``svg.height``).
        canvas: The configured canvas.
        robot: The arm.
        preflight: Times a plan's moves (raises ReachabilityError).
        reach: Builds the cheap reach test (only called when fitting is needed).
        p_home: The pen at home [m, world].
        order: Whether to order the strokes (:func:`~fibo_qp.planning.order.order_strokes`).
        plan_options: Keyword arguments of :func:`~fibo_qp.planning.plan.build_plan` (hops, cornering).

    Raises:
        ReachabilityError: Out of reach with ``fit: none``, or even at ``canvas.min_letter_height``: the message
            says by how much the point farthest out misses.
    """

    def attempt(c: Canvas, s: float) -> tuple[list[Any], list[Any], dict[str, float]]:
        given = make(c, s)
        strokes = order_strokes(given, p_home, seams=True) if order else given
        travel = {"before": travel_length(given, p_home), "after": travel_length(strokes, p_home)}
        return strokes, preflight(build_plan(strokes, c.normal, c.lift, p_home, **dict(plan_options or {})), c), travel

    try:
        strokes, moves, travel = attempt(canvas, scale)
        return Planned(strokes, canvas, scale, moves, None, travel)
    except ReachabilityError as exc:
        failure = exc
    if canvas.fit == "none":
        raise failure  # the preflight's message names the plan's farthest point out of reach and by how much
    given = make(canvas, scale)
    given = order_strokes(given, p_home, seams=True) if order else given  # the travel as the plan will have it
    test = reach()
    spacing = 0.00025 if test.exact else 0.008  # [m]: chords of 0.25 mm stray ≤ 6 µm from arcs of ≥ 1.4 mm radius
    search = _Search(_shape(given, canvas, scale, spacing), canvas, test, p_home, _arm(robot))
    n_hi = math.floor(scale / GRID + 1e-9)
    n_lo = math.ceil(canvas.min_letter_height / GRID - 1e-9)
    shifts = {n_hi: search.shift_for(n_hi * GRID)}
    if shifts[n_hi] is None:
        shifts[n_lo] = search.shift_for(n_lo * GRID)
        if shifts[n_lo] is None:
            where = farthest_out(search.points(n_lo * GRID, search.centred(n_lo * GRID)), test)
            raise ReachabilityError(
                f"{failure.finding}; it does not fit even at canvas.min_letter_height = {canvas.min_letter_height:g} m "
                f"centred on the reach ({where}): move canvas.origin or the plane into the arm's reach"
            ) from None
        lo, hi = n_lo, n_hi
        while hi - lo > 1:
            mid = (lo + hi) // 2
            shifts[mid] = search.shift_for(mid * GRID)
            lo, hi = (mid, hi) if shifts[mid] is not None else (lo, mid)
        n_hi = lo
    n = n_hi
    for _ in range(20):
        shift = shifts.get(n)
        if shift is None:
            shift = search.shift_for(n * GRID)
        if shift is not None:
            c = canvas.replace(origin=canvas.origin + shift @ search.basis)
            try:
                strokes, moves, travel = attempt(c, n * GRID)
            except ReachabilityError:
                pass
            else:
                fit = {"scale": n * GRID, "origin": c.origin.tolist(), "reason": failure.finding}
                return Planned(strokes, c, n * GRID, moves, fit, travel)
        if n <= n_lo:
            break
        n = max(n_lo, n - max(1, n // 100))
    raise ReachabilityError(
        f"{failure.finding}; fitting found no size and origin that the preflight accepts", fix=failure.fix
    ) from None
