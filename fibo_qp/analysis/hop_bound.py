"""The least time any move can take to lift the pen by h from the plane, from the joints' limits alone.

A move that leaves the plane at rest (z = 0, ż = 0, joints at rest: a stroke ends at rest) and reaches height h,
with the joints within |q̇_i| ≤ v_i, |q̈_i| ≤ a_i. At time t after the start each joint is within D_i(t) of where it
started (D_i(t) = a_i t²/2 up to t = v_i/a_i, then v_i t − v_i²/(2a_i)) and moves at most at σ(t)·v_i,
σ(t) = min(1, t · max_i a_i/v_i). So, with (L_k, Q±_k) the certified bounds of
:class:`~fibo_qp.analysis.normal_accel.NormalAccel` over the boxes of radius D(t_k) around the start
configurations where 0 ≤ z ≤ Z (a ladder of times t_k; the last rung is the whole joint range),

    −A₋(t) ≤ z̈(t) ≤ A₊(t),   A±(t) = L_k + σ(t)² Q±_k  for t_{k−1} < t ≤ t_k,  while 0 ≤ z ≤ Z.

Both bounds grow with t. Rising to a highest point H ≥ h (where ż = 0) takes at least the least τ with

    h_max(τ) = ∫₀^τ min(∫₀^t A₊, ∫_t^τ A₋) dt ≥ h

(ż(t) is at most the speed gained since the start and at most the speed it can still lose before τ; h_max grows
with τ because A± grow with t), unless the pen goes above Z first, which takes at least the least t₁ with
∫₀^t₁ ∫₀^t A₊ = Z. The rise takes at least min(τ, t₁): :func:`rise_time`. Time runs backwards the same way (z̈
keeps its sign), so the way back down onto a stroke that starts at rest takes as long again: a hop between two
strokes whose ends are more than 2·lift apart in the plane must reach lift (docs/canvas.md) and takes at least
2·:func:`rise_time` (lift). The integrals are taken on a grid of ``dt`` with every cell at its larger end, which
only overestimates h_max and so underestimates the time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from fibo_qp.analysis.normal_accel import NormalAccel, NormalAccelBound


def reach_radius(t: float, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """How far [rad] each joint can move in t [s] from rest under |q̇| ≤ v [rad/s], |q̈| ≤ a [rad/s²]."""
    t_v = v / a
    return np.where(t <= t_v, a * t**2 / 2, v * t - v**2 / (2 * a))


@dataclass
class NormalLadder:
    """The bounds (L, Q₊, Q₋) around some start configurations, rung by rung in time (module docstring).

    Args:
        accel: The arm and canvas.
        starts: Joint configurations [rad] a move may start from at rest, shape (k, n).
        z_top: Z [m]: the band 0 ≤ z ≤ Z where the bounds hold.
        step: Time between rungs [s].
        rungs: Rungs before the last (the whole joint range).
        tol: Tolerance of each bound [m/s²].
    """

    accel: NormalAccel
    starts: np.ndarray
    z_top: float
    step: float = 0.025
    rungs: int = 16
    tol: float = 0.01
    _cache: dict[int, NormalAccelBound] = field(default_factory=dict)

    def rung(self, k: int) -> NormalAccelBound:
        """Bounds valid up to t = (k + 1)·step after the start (the whole joint range for k ≥ ``rungs``)."""
        k = min(k, self.rungs)
        if k not in self._cache:
            robot = self.accel.robot
            if k == self.rungs:
                boxes = [(robot.q_lower.copy(), robot.q_upper.copy())]
            else:
                d = reach_radius((k + 1) * self.step, self.accel.v, self.accel.a)
                boxes = [(q - d, q + d) for q in self.starts]
            self._cache[k] = self.accel.bound(boxes, (-1e-9, self.z_top), tol=self.tol)  # the starts are on the plane
        return self._cache[k]

    def limits(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(A₊, A₋) [m/s²] at each time t [s] after the start."""
        ratio = float(np.max(self.accel.a / self.accel.v))
        sigma2 = np.minimum(1.0, ratio * t) ** 2
        ks = np.ceil(t / self.step - 1e-12).astype(int) - 1
        up, down = np.empty_like(t), np.empty_like(t)
        for k in np.unique(np.maximum(ks, 0)):
            b = self.rung(int(k))
            sel = np.maximum(ks, 0) == k
            up[sel] = b.linear + sigma2[sel] * b.quad_up
            down[sel] = b.linear + sigma2[sel] * b.quad_down
        return up, down


def rise_time(ladder: NormalLadder, h: float, dt: float = 5e-4, t_max: float = 5.0) -> float:
    """A lower bound [s] of the time to rise by h [m] from rest on the plane (module docstring).

    Raises:
        ValueError: h is not within the ladder's band (0 < h ≤ Z).
        RuntimeError: No bound below ``t_max`` [s].
    """
    if not 0.0 < h <= ladder.z_top:
        raise ValueError(f"rise_time: h = {h} m must be in (0, {ladder.z_top}] (the ladder's band)")
    n = int(np.ceil(t_max / dt))
    t_right = dt * np.arange(1, n + 1)
    grown = False
    up = down = np.zeros(0)
    m = 0
    while not grown:  # compute the rungs only as far as needed
        m = min(n, m + max(1, round(ladder.step / dt)))  # one more rung
        up, down = ladder.limits(t_right[:m])
        speed_up = np.cumsum(up) * dt  # ≥ ∫₀^t A₊ at each cell's right end
        height_up = np.cumsum(speed_up) * dt  # ≥ the height reachable by then
        over = np.flatnonzero(height_up >= ladder.z_top)
        t1 = float(t_right[over[0] - 1]) if len(over) and over[0] > 0 else (0.0 if len(over) else np.inf)
        tau = np.inf
        lose = np.cumsum(down)  # W_τ(t_j) = (lose[τ] − lose[j−1])·dt: the speed that can be lost in cells j..τ
        for j in range(1, m):
            w = (lose[j] - np.concatenate([[0.0], lose[:j]])) * dt  # cells 0..j, each at its left end
            if np.sum(np.minimum(speed_up[: j + 1], w)) * dt >= h:
                tau = float(t_right[j - 1])  # no τ up to the previous grid time reaches h
                break
        found = min(tau, t1)
        grown = found < t_right[m - 1] or m == n
    if not np.isfinite(found):
        raise RuntimeError(f"rise_time: no bound below {t_max} s")
    return found


def hop_time(ladder: NormalLadder, lift: float, dt: float = 5e-4) -> float:
    """Least time [s] of a hop that must reach ``lift`` [m] between two strokes ending and starting at rest."""
    return 2.0 * rise_time(ladder, lift, dt)


def rest_to_rest(distance: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    """Least time [s] to move each joint by ``distance`` [rad] from rest to rest (the slowest joint sets it)."""
    d = np.abs(np.asarray(distance, dtype=float))
    t = np.where(d <= v**2 / a, 2 * np.sqrt(d / a), d / v + v / a)
    return float(np.max(t))


def far_apart(a: np.ndarray, b: np.ndarray, normal: np.ndarray, lift: float) -> bool:
    """True if the points a, b [m] are more than 2·lift apart in the plane (the hop between must reach lift)."""
    d = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    n = np.asarray(normal, dtype=float)
    return bool(np.linalg.norm(d - (d @ n) * n) > 2 * lift)


def starts_of(configs: Sequence[np.ndarray]) -> np.ndarray:
    """Stack configurations [rad] as a ladder's ``starts``."""
    return np.array([np.asarray(q, dtype=float) for q in configs])
