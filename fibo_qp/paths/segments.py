"""Geometric paths of the pen in world space: straight lines and circular arcs, parametrised by s ∈ [0, 1].

Each segment gives its point p(s) [m], first derivative p′(s) = dp/ds [m] and second derivative p″(s) [m]; the
generator turns a path parameter α(t) into p_r = p(α), ṗ_r = p′(α)·α̇ (and p̈_r = p″(α)·α̇² + p′(α)·α̈).
Both kinds have constant speed in s: |p′(s)| equals the segment's length.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Line:
    """The straight segment p(s) = (1 − s)·start + s·end.

    Attributes:
        start: First point [m], shape (3,).
        end: Last point [m], shape (3,).
    """

    start: np.ndarray
    end: np.ndarray

    @property
    def length(self) -> float:
        """Length [m]."""
        return float(np.linalg.norm(self.end - self.start))

    def point(self, s: float) -> np.ndarray:
        """p(s) [m], shape (3,)."""
        return (1.0 - s) * self.start + s * self.end

    def d1(self, s: float) -> np.ndarray:
        """p′(s) [m], shape (3,)."""
        return self.end - self.start

    def d2(self, s: float) -> np.ndarray:
        """p″(s) [m], shape (3,): zero."""
        return np.zeros(3)


@dataclass(frozen=True)
class Arc:
    """The circular arc that starts at ``start``, passes through ``via`` and ends at ``end``.

    With centre c, radius r, in-plane unit vectors e1 = (start − c)/r and e2 (so that the arc turns from e1 toward
    e2), and sweep angle φ ∈ (0, 2π): p(s) = c + r·(cos(φs)·e1 + sin(φs)·e2).

    Raises:
        ValueError: The three points are collinear or two of them coincide (no unique circle).
    """

    start: np.ndarray
    via: np.ndarray
    end: np.ndarray
    center: np.ndarray = field(init=False)
    radius: float = field(init=False)
    e1: np.ndarray = field(init=False)
    e2: np.ndarray = field(init=False)
    sweep: float = field(init=False)

    def __post_init__(self) -> None:
        a, b, c = (np.asarray(x, dtype=float) for x in (self.start, self.via, self.end))
        ab, ac = b - a, c - a
        n = np.cross(ab, ac)
        n2 = float(n @ n)
        scale = max(float(ab @ ab), float(ac @ ac), 1e-300)
        if n2 <= 1e-18 * scale * scale:
            raise ValueError("arc points are collinear or coincide: no unique circle through them")
        # Circumcentre of the triangle (a, b, c).
        center = a + (np.cross(n, ab) * float(ac @ ac) + np.cross(ac, n) * float(ab @ ab)) / (2.0 * n2)
        radius = float(np.linalg.norm(a - center))
        e1 = (a - center) / radius
        normal = n / math.sqrt(n2)  # the arc turns counter-clockwise about this normal
        e2 = np.cross(normal, e1)
        angle_c = math.atan2(float((c - center) @ e2), float((c - center) @ e1)) % (2 * math.pi)
        sweep = angle_c if angle_c > 0 else 2 * math.pi
        object.__setattr__(self, "center", center)
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "e1", e1)
        object.__setattr__(self, "e2", e2)
        object.__setattr__(self, "sweep", sweep)

    @property
    def length(self) -> float:
        """Arc length [m]."""
        return self.radius * self.sweep

    def point(self, s: float) -> np.ndarray:
        th = self.sweep * s
        return self.center + self.radius * (math.cos(th) * self.e1 + math.sin(th) * self.e2)

    def d1(self, s: float) -> np.ndarray:
        th = self.sweep * s
        return self.radius * self.sweep * (-math.sin(th) * self.e1 + math.cos(th) * self.e2)

    def d2(self, s: float) -> np.ndarray:
        th = self.sweep * s
        return -self.radius * self.sweep**2 * (math.cos(th) * self.e1 + math.sin(th) * self.e2)


Segment = Line | Arc


def sample(segment: Segment, spacing: float) -> np.ndarray:
    """Points along ``segment`` [m], shape (k, 3), both ends included, no more than ``spacing`` [m] apart."""
    n = max(1, math.ceil(segment.length / spacing))
    return np.array([segment.point(i / n) for i in range(n + 1)])
