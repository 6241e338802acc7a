"""Helpers shared by several test modules (imported as ``support``; pytest puts this folder on the path)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from fibo_qp.messages import TaskState


def vec(x: float, y: float, z: float = 0.0) -> np.ndarray:
    """A 3-vector [m]."""
    return np.array([x, y, z])


def cosine_line(p0: np.ndarray, p1: np.ndarray, duration: float) -> Callable[[float], TaskState]:
    """A straight pen move p0 → p1 [m] in ``duration`` [s] with the smooth profile α(t) = (1 − cos(πt/T)) / 2."""

    def ref(t: float) -> TaskState:
        s = min(max(t / duration, 0.0), 1.0)
        alpha = 0.5 * (1.0 - math.cos(math.pi * s))
        dalpha = 0.5 * math.pi / duration * math.sin(math.pi * s) if 0.0 < t < duration else 0.0
        return TaskState(p0 + alpha * (p1 - p0), dalpha * (p1 - p0))

    return ref
