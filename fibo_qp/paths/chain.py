"""Composite paths: tangent-continuous segments joined into one path, parametrised by arc length.

A stroke is a chain of :class:`~fibo_qp.paths.Line` and :class:`~fibo_qp.paths.Arc` segments. Where two of them meet
with the same tangent direction (within :data:`TANGENT_TOLERANCE`), the pen need not stop: :func:`smooth_runs`
cuts a stroke only at its corners, and :class:`PathChain` turns each run into one path that a single move (one
α profile) follows. At a corner the pen stops: turning the velocity through a finite angle in no time would need an
unbounded acceleration, and a rounded corner would leave the stroke (the path error budget is 0.3 mm).

The chain's parameter is the arc length σ = s·L (L the total length [m]), so that |p′(s)| = L all along, as it is
on each segment: segment i covers s ∈ [b_i, b_{i+1}] with b_i = σ_i / L, and with u = (s − b_i)/(b_{i+1} − b_i)
its local parameter, p(s) = p_i(u), p′(s) = p_i′(u)·L/L_i, p″(s) = p_i″(u)·(L/L_i)². p′ is continuous across a
tangent-continuous join; p″ (the curvature) may jump there, from a line into an arc.

A closed loop (an "O") is one run: the proximity detector reports its end only once the pen has left it.
"""

from __future__ import annotations

import itertools
import math
from bisect import bisect_right
from collections.abc import Sequence

import numpy as np

from fibo_qp.paths.segments import Segment

TANGENT_TOLERANCE = math.radians(0.5)
"""Largest angle [rad] between the tangents of two segments at a join for the join to count as smooth.

A kink of θ crossed at pen speed v steps the velocity reference by about v·θ: 0.5° at 0.2 m/s is 1.7 mm/s, which the
tracker (Kp 20 1/s) absorbs with ~0.1 mm of transient error. The glyphs' own smooth joins are within 0.02°.
"""

_JOIN_TOL = 1e-9  # [m] consecutive segments must meet within this distance


def tangent_angle(a: Segment, b: Segment) -> float:
    """Angle [rad] between the direction of ``a`` at its end and that of ``b`` at its start (π for a reversal)."""
    ta, tb = np.asarray(a.d1(1.0), dtype=float), np.asarray(b.d1(0.0), dtype=float)
    na, nb = float(np.linalg.norm(ta)), float(np.linalg.norm(tb))
    if na == 0.0 or nb == 0.0:
        return math.pi
    return math.acos(max(-1.0, min(1.0, float(ta @ tb) / (na * nb))))


def smooth_runs(segments: Sequence[Segment], tolerance: float = TANGENT_TOLERANCE) -> list[list[Segment]]:
    """Cut a stroke's segments at its corners: consecutive segments stay together where their tangents agree.

    Args:
        segments: The stroke's segments, each starting where the previous one ends.
        tolerance: Largest tangent angle [rad] at a smooth join.

    Returns:
        The runs, in order; each is drawn without a stop.
    """
    runs: list[list[Segment]] = []
    for seg in segments:
        if runs and tangent_angle(runs[-1][-1], seg) <= tolerance:
            runs[-1].append(seg)
        else:
            runs.append([seg])
    return runs


class PathChain:
    """Segments joined end to end into one path p(s), s ∈ [0, 1], with s proportional to arc length.

    Satisfies :class:`~fibo_qp.trajectory.moves.PathLike`. At a join s = b_i, :meth:`point`, :meth:`d1` and :meth:`d2`
    take the segment that starts there (the last segment at s = 1).

    Args:
        segments: At least one segment; each must start where the previous one ends (within 1 nm).

    Attributes:
        segments: The segments, in order.
        breaks: b_0 = 0 < b_1 < ... < b_m = 1, the parameter at each segment's start (and 1 at the end).

    Raises:
        ValueError: No segments, or two consecutive segments do not meet.
    """

    def __init__(self, segments: Sequence[Segment]):
        if not segments:
            raise ValueError("a path chain needs at least one segment")
        for i, (a, b) in enumerate(itertools.pairwise(segments)):
            gap = float(np.linalg.norm(np.asarray(a.point(1.0)) - np.asarray(b.point(0.0))))
            if gap > _JOIN_TOL:
                raise ValueError(f"path chain: segment {i + 1} starts {gap:.3g} m away from the end of segment {i}")
        lengths = [float(s.length) for s in segments]
        keep = [i for i, x in enumerate(lengths) if x > 0.0] or [0]
        self.segments: tuple[Segment, ...] = tuple(segments[i] for i in keep)
        self._lengths = [lengths[i] for i in keep]
        self._length = math.fsum(self._lengths)
        total = self._length if self._length > 0 else 1.0
        cum = np.cumsum([0.0, *self._lengths]) / total
        cum[-1] = 1.0
        self.breaks: tuple[float, ...] = tuple(float(x) for x in cum)
        self._starts = list(self.breaks[:-1])  # for bisect
        # Chain-rule factors L / L_i and (L / L_i)² of each segment.
        self._k1 = [self._length / x if x > 0 else 1.0 for x in self._lengths]
        self._k2 = [k * k for k in self._k1]

    @property
    def length(self) -> float:
        """Length L [m]."""
        return self._length

    @property
    def joins(self) -> tuple[float, ...]:
        """The parameter s of each join between segments (the interior breaks)."""
        return self.breaks[1:-1]

    def locate(self, s: float) -> tuple[int, float]:
        """(segment index, local parameter u ∈ [0, 1]) at path parameter ``s`` (clamped to [0, 1])."""
        s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
        i = bisect_right(self._starts, s) - 1
        b0, b1 = self.breaks[i], self.breaks[i + 1]
        u = (s - b0) / (b1 - b0) if b1 > b0 else 0.0
        return i, (1.0 if u > 1.0 else u)

    def point(self, s: float) -> np.ndarray:
        """p(s) [m], shape (3,)."""
        i, u = self.locate(s)
        return self.segments[i].point(u)

    def d1(self, s: float) -> np.ndarray:
        """p′(s) [m], shape (3,); |p′| = L."""
        i, u = self.locate(s)
        return self.segments[i].d1(u) * self._k1[i]

    def d2(self, s: float) -> np.ndarray:
        """p″(s) [m], shape (3,)."""
        i, u = self.locate(s)
        return self.segments[i].d2(u) * self._k2[i]


def as_path(segments: Sequence[Segment]) -> Segment | PathChain:
    """One segment as itself (already at constant speed), several as a :class:`PathChain`."""
    return segments[0] if len(segments) == 1 else PathChain(segments)
