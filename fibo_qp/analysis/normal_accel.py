"""How fast the joints can accelerate the pen along the canvas normal: a certified upper bound over a region.

The pen's height above the plane is z(q) = n·(p(q) − o). Along any motion, with g = ∇z and H = ∇²z,

    z̈ = g(q)·q̈ + q̇ᵀ H(q) q̇,

so under |q̈_i| ≤ a_i and |q̇_i| ≤ σ v_i (σ ≤ 1: how fast the joints may be going at that moment) the most
upward acceleration the joints can give the pen at q is at most

    L(q) + σ² Q₊(q),   L(q) = Σ a_i |g_i(q)|,   Q₊(q) = max over |x_i| ≤ v_i of xᵀ H(q) x,

and the most downward L(q) + σ² Q₋(q), Q₋ the same with −H. The box maximum of the quadratic form is exact (a
vertex if H ⪰ 0, 0 if H ⪯ 0, else every coordinate at a bound or at the stationary point of the free ones).
For revolute joints g and H are
exact cross products of the joint axes ω_i, anchors o_i and the pen tip p (``∂_j p = ω_j × (p − o_j)``,
``∂_i∂_j p = ω_i × (ω_j × (p − o_j))`` for joint i at or before j in the chain).

The maximum over a region (boxes of joint space, cut to the joint ranges, where z lies in a band) is found by
Lipschitz branch and bound: every partial derivative of p, of any order, is a nested cross product of unit axes
with some p − o_m, so its norm is at most R, the length of the chain from the first anchor to the pen tip (the
distances between successive anchors are rigid). The base joint's axis is fixed, so a derivative along it is
(n × ω₁)·(...) and gets the factor |n × ω₁| (0 for a yaw joint under a horizontal canvas). Hence

    |L(q') − L(q)| ≤ Σ a_i · Σ_j c_j R |q'_j − q_j|,   |Q±(q') − Q±(q)| ≤ (Σ v_i)² · Σ_j c_j R |q'_j − q_j|,

with c₁ = |n × ω₁| and c_j = 1 otherwise (the sums leaving out joint 1 if c₁ = 0: its terms of g and H are 0),

and |z(q') − z(q)| ≤ Σ_j c_j R |q'_j − q_j|. A box's bound is the value at its centre plus the constant times
that weighted half-width; the search splits the box of highest bound until it is within ``tol`` of the best value
found, and returns that bound: no configuration of the region has a larger value (up to floating point).
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from fibo_qp.errors import ModelError
from fibo_qp.robot import Robot


@dataclass(frozen=True)
class NormalAccelBound:
    """Certified bounds over a region (module docstring).

    Attributes:
        linear: max of L = Σ a_i |g_i|: the normal acceleration the joint accelerations alone can give [m/s²].
        quad_up: max of Q₊: the most the joint velocities (at their limits) add away from the plane [m/s²].
        quad_down: max of Q₋: the same towards the plane [m/s²].
        found: The largest values of (L, Q₊, Q₋) met at evaluated configurations (each bound within ``tol``).
        evaluations: Configurations evaluated.
    """

    linear: float
    quad_up: float
    quad_down: float
    found: tuple[float, float, float]
    evaluations: int

    def up(self, sigma: float = 1.0) -> float:
        """Most upward normal acceleration [m/s²] with the joints at most at σ times their speed limits."""
        return self.linear + sigma**2 * self.quad_up

    def down(self, sigma: float = 1.0) -> float:
        """Most downward normal acceleration [m/s²] with the joints at most at σ times their speed limits."""
        return self.linear + sigma**2 * self.quad_down


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a × b of (k, 3) arrays (numpy's cross costs more than the rest of an evaluation)."""
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def box_max_quadratic(h: np.ndarray, v: np.ndarray, vertices: np.ndarray | None = None) -> float:
    """max xᵀ h x over |x_i| ≤ v_i, exactly (h symmetric; ``vertices``: the box's corners, if at hand)."""
    eig = np.linalg.eigvalsh(h)
    if eig[-1] <= 0.0:
        return 0.0
    n = len(v)
    if eig[0] >= 0.0:  # convex: a vertex
        x = np.array(list(itertools.product((-1.0, 1.0), repeat=n))) * v if vertices is None else vertices
        return float(np.max(np.einsum("ki,ij,kj->k", x, h, x)))
    best = 0.0
    for pattern in itertools.product((-1, 0, 1), repeat=n):
        x = np.array(pattern, dtype=float) * v
        free = [i for i in range(n) if pattern[i] == 0]
        if free:
            fixed = [i for i in range(n) if pattern[i] != 0]
            rhs = -h[np.ix_(free, fixed)] @ x[fixed] if fixed else np.zeros(len(free))
            try:
                xf = np.linalg.solve(h[np.ix_(free, free)], rhs)
            except np.linalg.LinAlgError:
                continue  # a flat direction: its value is reached on the face's boundary, another pattern
            if np.any(np.abs(xf) > v[free] * (1 + 1e-12)):
                continue
            x[free] = xf
        best = max(best, float(x @ h @ x))
    return best


class NormalAccel:
    """L, Q₊, Q₋ and z of a revolute serial arm (module docstring) for one canvas.

    Args:
        robot: The arm: its joints must be hinges, one chain from the base to the pen tip.
        normal: Canvas normal (unit) [world].
        origin: A point of the plane [m, world].

    Raises:
        ModelError: A joint is not a hinge, or the joints are not one chain.
    """

    def __init__(self, robot: Robot, normal: np.ndarray, origin: np.ndarray) -> None:
        m = robot.model
        self.robot = robot
        self.n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
        self.o = np.asarray(origin, dtype=float)
        self.data = mujoco.MjData(m)
        self.jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) for name in robot.joint_names]
        if m.njnt != len(self.jids) or any(m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE for j in self.jids):
            raise ModelError(f"{robot.name}: the normal-acceleration bound needs hinge joints only, one chain")
        bodies = [int(m.jnt_bodyid[j]) for j in self.jids]
        for parent, child in itertools.pairwise(bodies):
            b = child
            while b not in (parent, 0):
                b = int(m.body_parentid[b])
            if b != parent:
                raise ModelError(f"{robot.name}: joint bodies {parent} and {child} are not one chain")
        self.v = np.asarray(robot.velocity_limit, dtype=float)
        self.a = np.asarray(robot.acceleration_limit, dtype=float)
        anchors, axes, p = self._geometry(robot.q_home)
        self.reach = float(np.linalg.norm(np.diff(np.vstack([anchors, p]), axis=0), axis=1).sum())  # R [m]
        self.weights = np.full(len(self.jids), self.reach)  # c_j R; the first joint has no joint before it
        self.weights[0] *= float(np.linalg.norm(np.cross(self.n, axes[0])))
        # Lipschitz constants of L, Q₊, Q₋ against the weighted distance Σ c_j R |Δq_j|: every term of g and H
        # changes at most that fast; those that involve the first joint are identically 0 when c₁ = 0 (a yaw joint
        # under a horizontal canvas) and then do not count.
        u = np.ones(len(self.jids))
        u[0] = 0.0 if self.weights[0] == 0.0 else 1.0
        kq = float(np.sum(np.outer(self.v, self.v) * np.minimum.outer(u, u)))
        self.constants = (float(self.a @ u), kq, kq)
        self._vertices = np.array(list(itertools.product((-1.0, 1.0), repeat=len(self.jids)))) * self.v

    def _geometry(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        d = self.data
        d.qpos[self.robot.qpos_adr] = q
        mujoco.mj_kinematics(self.robot.model, d)
        return d.xanchor[self.jids].copy(), d.xaxis[self.jids].copy(), d.site_xpos[self.robot.pen_site_id].copy()

    def derivatives(self, q: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """z [m], g = ∇z [m/rad] and H = ∇²z [m/rad²] at q."""
        anchors, axes, p = self._geometry(q)
        col = _cross(axes, p - anchors)  # ∂_j p
        g = col @ self.n
        pair = (
            _cross(np.broadcast_to(self.n, axes.shape), axes) @ col.T
        )  # [i, j] = n·(ω_i × ∂_j p) = ∂_i∂_j z for i ≤ j
        h = np.triu(pair) + np.triu(pair, 1).T
        return float(self.n @ (p - self.o)), g, h

    def values(self, q: np.ndarray) -> tuple[float, tuple[float, float, float]]:
        """(z [m], (L, Q₊, Q₋) [m/s²]) at q."""
        z, g, h = self.derivatives(q)
        return z, (
            float(self.a @ np.abs(g)),
            box_max_quadratic(h, self.v, self._vertices),
            box_max_quadratic(-h, self.v, self._vertices),
        )

    def bound(
        self,
        boxes: Sequence[tuple[np.ndarray, np.ndarray]],
        z_band: tuple[float, float],
        tol: float = 0.005,
        max_evaluations: int = 200_000,
    ) -> NormalAccelBound:
        """Certified maxima of L, Q₊, Q₋ over the union of boxes ``(lower, upper)`` [rad] where z ∈ ``z_band`` [m].

        The boxes are cut to the joint ranges. ``tol`` [m/s²]: how close each bound comes to a value attained.

        Raises:
            RuntimeError: ``max_evaluations`` spent before a bound came within ``tol`` (raise ``tol``).
        """
        lo_r, hi_r = self.robot.q_lower, self.robot.q_upper
        start = [(np.maximum(lo, lo_r), np.minimum(hi, hi_r)) for lo, hi in boxes]
        start = [(lo, hi) for lo, hi in start if np.all(lo <= hi)]
        cache: dict[bytes, tuple[float, tuple[float, float, float]]] = {}

        def evaluate(lo: np.ndarray, hi: np.ndarray) -> tuple[float, tuple[float, float, float], float] | None:
            c = (lo + hi) / 2
            key = c.tobytes()
            if key not in cache:
                cache[key] = self.values(c)
            z, vals = cache[key]
            s = float(self.weights @ ((hi - lo) / 2))
            if z - s > z_band[1] or z + s < z_band[0]:
                return None  # no configuration of the box has its z in the band
            return z, vals, s

        out, found = [], []
        for which in range(3):
            top, best = self._maximise(which, start, evaluate, z_band, tol, max_evaluations, cache)
            out.append(top)
            found.append(best)
        return NormalAccelBound(out[0], out[1], out[2], (found[0], found[1], found[2]), len(cache))

    def _maximise(
        self,
        which: int,
        start: list[tuple[np.ndarray, np.ndarray]],
        evaluate: Callable[[np.ndarray, np.ndarray], tuple[float, tuple[float, float, float], float] | None],
        z_band: tuple[float, float],
        tol: float,
        max_evaluations: int,
        cache: dict[bytes, Any],
    ) -> tuple[float, float]:
        """Branch and bound of value ``which`` (0: L, 1: Q₊, 2: Q₋): (certified bound, best value found)."""
        k = self.constants[which]
        heap: list[tuple[float, int, np.ndarray, np.ndarray]] = []
        best, tick = 0.0, itertools.count()

        def push(lo: np.ndarray, hi: np.ndarray) -> None:
            nonlocal best
            e = evaluate(lo, hi)
            if e is None:
                return
            z, vals, s = e
            if z_band[0] <= z <= z_band[1]:
                best = max(best, vals[which])
            heapq.heappush(heap, (-(vals[which] + k * s), next(tick), lo, hi))

        for lo, hi in start:
            push(lo, hi)
        while heap and -heap[0][0] > best + tol:
            if len(cache) >= max_evaluations:
                raise RuntimeError(f"normal-acceleration bound: {len(cache)} evaluations, gap > {tol} m/s²")
            _, _, lo, hi = heapq.heappop(heap)
            j = int(np.argmax(self.weights * (hi - lo)))
            mid = (lo[j] + hi[j]) / 2
            left_hi, right_lo = hi.copy(), lo.copy()
            left_hi[j], right_lo[j] = mid, mid
            push(lo, left_hi)
            push(right_lo, hi)
        return (-heap[0][0] if heap else 0.0), best
