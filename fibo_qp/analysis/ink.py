"""Where the pen leaves ink: within 1 mm of the plane (docs/canvas.md)."""

from __future__ import annotations

import numpy as np

from fibo_qp.analysis.clearance import INK_DISTANCE
from fibo_qp.canvas import Canvas
from fibo_qp.record.trace import Trace

__all__ = ["INK_DISTANCE", "ink_mask", "runs"]


def ink_mask(trace: Trace, canvas: Canvas) -> np.ndarray:
    """Ticks at which the pen tip is within 1 mm of the plane (it leaves ink), shape (T,), bool."""
    return np.abs(np.asarray(canvas.distance(trace.p))) <= INK_DISTANCE


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The [start, stop) index ranges where ``mask`` is True, in order."""
    edges = np.diff(np.concatenate([[0], np.asarray(mask).astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]
