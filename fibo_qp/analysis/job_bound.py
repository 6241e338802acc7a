"""A lower bound of a whole drawing's time from the joint limits and the clearance rule (docs/bench.md).

Every move of the plan starts and ends at rest (strokes are drawn from rest to rest, corners that the pen-down
bound rests at included), so the job takes at least

    pen-down bound + Σ over the moves off the paper of a bound of each.

A move off the paper from configuration q_a to q_b (on the drawing's IK branch, as the pen-down bound has them)
takes at least ``rest_to_rest`` (the slowest joint's least time from rest to rest). A hop between strokes whose
ends are more than 2·lift apart in the plane must also reach lift and come back (docs/canvas.md): at least
:func:`~fibo_qp.analysis.hop_bound.hop_time`, from a ladder of certified normal-acceleration bounds over every
stroke end of the drawing (valid for every hop). The start leg (from home) and the home leg are bounded by their
joint distance only. The hop bound does not depend on the order of the strokes; :attr:`JobBound.any_order_s` is a
bound for every order and direction of the strokes (:func:`_any_order_legs`, an assignment relaxation), and
:attr:`JobBound.best_order_s` the least of the bound over them, taken exactly (:mod:`fibo_qp.analysis.order_bound`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fibo_qp.analysis.hop_bound import NormalLadder, far_apart, hop_time, rest_to_rest, starts_of
from fibo_qp.analysis.normal_accel import NormalAccel
from fibo_qp.analysis.order_bound import MAX_STROKES, best_order
from fibo_qp.kinematics.analytic import AnalyticKinematics


@dataclass
class JobBound:
    """The job's lower bound and its parts (module docstring); times in [s].

    Attributes:
        pen_down_bound_s: The pen-down bound given.
        hop_s: Least time of a hop that must reach lift.
        lift: lift [m].
        hops: Per move off the paper between strokes: ``far`` (must reach lift), ``joints_s`` (joint distance
            bound), ``bound_s`` (the larger of that and ``hop_s`` if far).
        start_s: Bound of the leg from home to the first stroke.
        home_s: Bound of the leg from the last stroke home.
        total_s: The job's lower bound.
        any_order_s: The same for any order and direction of the strokes (a relaxation: see :func:`_any_order_legs`).
        best_order_s: The least of the bound over every order and direction of the strokes, exactly
            (:mod:`fibo_qp.analysis.order_bound`); None above :data:`~fibo_qp.analysis.order_bound.MAX_STROKES`.
        best_order: The strokes' order that has it: (index in ``job.strokes``, reversed).
        groups: Groups of strokes chained within 2·lift.
        accel: [m/s²] ``at_rest``: the most the joint accelerations alone give the pen along the normal at a stroke
            end (Σ a_i |∂z/∂q_i|, at rest); ``up``, ``down``: the bounds with the joints at full speed over the last
            rung of the ladder the hop bound used (``rungs_s``: how long after the start it holds [s]).
    """

    pen_down_bound_s: float
    hop_s: float
    lift: float
    hops: list[dict[str, Any]] = field(default_factory=list)
    start_s: float = 0.0
    home_s: float = 0.0
    total_s: float = 0.0
    any_order_s: float = 0.0
    best_order_s: float | None = None
    best_order: list[tuple[int, bool]] | None = None
    groups: int = 1
    accel: dict[str, float] = field(default_factory=dict)

    @property
    def floor_s(self) -> float:
        """What the bound keeps as lift → 0 [s]: the pen-down bound and every move's joint-distance bound."""
        return self.pen_down_bound_s + self.start_s + self.home_s + sum(h["joints_s"] for h in self.hops)

    @property
    def ratio(self) -> float:
        """total / pen-down bound: the least job / bound any plan can reach."""
        return self.total_s / self.pen_down_bound_s

    def as_dict(self) -> dict[str, Any]:
        """The figures as plain data (``job_vs_toppra``'s ``lower_bound``, docs/bench.md)."""
        far = [h for h in self.hops if h["far"]]
        off = self.total_s - self.pen_down_bound_s
        return {
            "lower_bound_s": self.total_s,
            "off_paper_lower_s": off,
            "lower_bound_ratio": self.ratio,
            "any_order_s": self.any_order_s,
            "any_order_ratio": self.any_order_s / self.pen_down_bound_s,
            "best_order_s": self.best_order_s,
            "best_order_ratio": None if self.best_order_s is None else self.best_order_s / self.pen_down_bound_s,
            "pen_down_bound_s": self.pen_down_bound_s,
            "lift_m": self.lift,
            "hops": len(self.hops),
            "far_hops": len(far),
            "hop_s": self.hop_s,
            "hops_s": sum(h["bound_s"] for h in self.hops),
            "start_s": self.start_s,
            "home_s": self.home_s,
            "groups": self.groups,
            "floor_ratio": self.floor_s / self.pen_down_bound_s,
            "normal_accel": dict(self.accel),
        }


def _groups(ends: list[tuple[np.ndarray, np.ndarray]], normal: np.ndarray, lift: float) -> int:
    """Connected groups of strokes, two joined when an end of one is within 2·lift of an end of the other."""
    parent = list(range(len(ends)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(ends)):
        for j in range(i + 1, len(ends)):
            if any(not far_apart(a, b, normal, lift) for a in ends[i] for b in ends[j]):
                parent[root(i)] = root(j)
    return len({root(i) for i in range(len(ends))})


def _legs(moves: list[Any]) -> list[tuple[Any, Any, str]]:
    """Each run of moves off the paper (from rest to rest: between draws, before the first, after the last) as
    (first move, last move, ``"start"`` | ``"hop"`` | ``"home"``)."""
    legs, run = [], []
    drawn = False
    for m in [*moves, None]:
        if m is not None and m.kind != "draw":
            run.append(m)
            continue
        if run:
            kind = "hop" if drawn and m is not None else ("start" if not drawn else "home")
            legs.append((run[0], run[-1], kind))
        run, drawn = [], drawn or m is not None
    return legs


def job_lower_bound(
    job: Any, pen_down_bound_s: float, lift: float | None = None, step: float = 0.025, tol: float = 0.01
) -> JobBound:
    """The lower bound of ``job``'s time (a prepared :class:`~fibo_qp.planning.prepare.Job` of a text).

    Args:
        job: The prepared drawing: its robot, canvas, strokes and the plan's moves (their order).
        pen_down_bound_s: The pen-down bound [s] (TOPP-RA on the strokes, rest at the corners).
        lift: Clearance [m] (default the canvas's ``lift``).
        step: Ladder rung spacing [s] (:class:`~fibo_qp.analysis.hop_bound.NormalLadder`).
        tol: Tolerance of each certified acceleration bound [m/s²].
    """
    robot, canvas = job.robot, job.canvas
    lift = canvas.lift if lift is None else lift
    kin = AnalyticKinematics(robot, branch=job.config["ik"]["branch"])
    v, a = np.asarray(robot.velocity_limit, float), np.asarray(robot.acceleration_limit, float)
    ends = [(np.asarray(s.start, float), np.asarray(s.end, float)) for s in job.strokes]
    configs = [kin.ipk(p) for pair in ends for p in pair]
    accel = NormalAccel(robot, canvas.normal, canvas.origin)
    ladder = NormalLadder(accel, starts_of(configs), 3.0 * lift, step=step, tol=tol)
    hop = hop_time(ladder, lift)
    rungs = sorted(ladder._cache)
    out = JobBound(pen_down_bound_s, hop, lift)
    out.accel = {
        "at_rest": max(accel.values(q)[1][0] for q in configs),
        "up": ladder.rung(rungs[-1]).up(),
        "down": ladder.rung(rungs[-1]).down(),
        "rungs_s": (rungs[-1] + 1) * step,
    }
    q_home = np.asarray(robot.q_home, float)
    for first, last, kind in _legs(job.moves):
        qa = q_home if kind == "start" else kin.ipk(first.start)
        qb = q_home if kind == "home" else kin.ipk(last.end)
        joints = rest_to_rest(qb - qa, v, a)
        if kind == "start":
            out.start_s += joints
        elif kind == "home":
            out.home_s += joints
        else:
            far = far_apart(first.start, last.end, canvas.normal, lift)
            out.hops.append({"far": far, "joints_s": joints, "bound_s": max(joints, hop if far else 0.0)})
    out.total_s = pen_down_bound_s + out.start_s + out.home_s + sum(h["bound_s"] for h in out.hops)
    out.groups = _groups(ends, canvas.normal, lift)
    costs = leg_costs([p for pair in ends for p in pair], configs, q_home, v, a, canvas.normal, lift, hop)
    out.any_order_s = pen_down_bound_s + _any_order_legs(ends, costs, canvas.normal, lift, hop)
    if len(ends) <= MAX_STROKES:
        legs, order = best_order([[(2 * k, 2 * k + 1, 0.0), (2 * k + 1, 2 * k, 0.0)] for k in range(len(ends))], *costs)
        out.best_order_s = pen_down_bound_s + legs
        out.best_order = [(k, option == 1) for k, option in order]
    return out


def leg_costs(
    points: list[np.ndarray],
    configs: list[np.ndarray],
    q_home: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    normal: np.ndarray,
    lift: float,
    hop: float,
) -> tuple[Callable[[int, int], float], Callable[[int], float], Callable[[int], float]]:
    """The bounds [s] of a move off the paper between stroke ends i and j, from home to end i and from end i
    home, as :func:`~fibo_qp.analysis.order_bound.best_order` takes them: end i is at ``points[i]`` [m] with the
    configuration ``configs[i]`` [rad]."""

    def cost(i: int, j: int) -> float:
        joints = rest_to_rest(configs[j] - configs[i], v, a)
        return max(joints, hop if far_apart(points[i], points[j], normal, lift) else 0.0)

    return cost, lambda i: rest_to_rest(configs[i] - q_home, v, a), lambda i: rest_to_rest(q_home - configs[i], v, a)


def _any_order_legs(
    ends: list[tuple[np.ndarray, np.ndarray]],
    costs: tuple[Callable[[int, int], float], Callable[[int], float], Callable[[int], float]],
    normal: np.ndarray,
    lift: float,
    hop: float,
) -> float:
    """A bound [s] of the moves off the paper in any order and direction of the strokes (``costs``: of
    :func:`leg_costs`, end e of stroke k numbered 2k + e).

    Any order enters each stroke once (from home or from an end of another stroke, at one of its own ends) and
    leaves the last one for home: the sum over strokes of the cheapest way in, plus the cheapest way home, is at
    most what the order spends (an assignment relaxation of the tour). The groups of :func:`_groups` give the other
    bound, (groups − 1) hops that reach lift; the larger of the two is returned.
    """
    cost, from_home, to_home = costs
    n = len(ends)
    way_in = 0.0
    for j in range(n):
        best = min(from_home(2 * j + ej) for ej in (0, 1))
        for i in range(n):
            if i != j:
                best = min(best, *(cost(2 * i + ei, 2 * j + ej) for ei in (0, 1) for ej in (0, 1)))
        way_in += best
    home = min(to_home(i) for i in range(2 * n))
    legs = 2 * min(from_home(i) for i in range(2 * n))
    return max(way_in + home, legs + (_groups(ends, normal, lift) - 1) * hop)


def lift_for_ratio(
    job: Any, pen_down_bound_s: float, target: float, bound: JobBound | None = None, iterations: int = 6, **kw: Any
) -> float | None:
    """The largest lift [m] at which the bound no longer excludes ``target`` (job / pen-down bound), to a bisection
    of ``iterations`` steps below the canvas's lift; the canvas's lift if it is not excluded there; None if it is
    excluded as lift → 0 (:attr:`JobBound.floor_s`). ``kw`` goes to :func:`job_lower_bound`."""
    here = bound or job_lower_bound(job, pen_down_bound_s, **kw)
    if here.ratio <= target:
        return float(here.lift)
    if here.floor_s / pen_down_bound_s > target:
        return None
    lo, hi = 0.0, float(here.lift)
    for _ in range(iterations):
        mid = (lo + hi) / 2
        if mid > 0 and job_lower_bound(job, pen_down_bound_s, lift=mid, **kw).ratio <= target:
            lo = mid
        else:
            hi = mid
    return lo if lo > 0 else None
