"""The lab's proximity detector: has the pen reached the current via point?

Task space (default): ‖p_f − FPK(q)‖ ≤ ε. Joint space: ‖q_f − q‖ ≤ ε_q, with q_f = IPK(p_f) computed when the
plan was checked. Like the lab's node it checks every tick but reports only when the guard first holds for the
current via point.

A joint-mode move (the arm turning in place, its pen still) is always checked in joint space, with ε_q.

The control loop consults the detector once the generator has handed out the move's last reference, so that a
stroke passing near its own end point before it gets there (an "O" that ends where it starts) is not cut short.
"""

from __future__ import annotations

import math

import numpy as np

MODES = ("task", "joint")


class ProximityDetector:
    """Emits "reached" once per via point.

    Args:
        mode: ``"task"`` or ``"joint"``.
        epsilon: Tolerance in task space ‖p_f − FPK(q)‖ [m].
        epsilon_joint: Tolerance in joint space ‖q_f − q‖ [rad].
    """

    def __init__(self, mode: str = "task", epsilon: float = 1e-4, epsilon_joint: float = 5e-3):
        if mode not in MODES:
            raise ValueError(f"proximity mode must be one of {MODES}, not {mode!r}")
        self.mode = mode
        self.epsilon_task = float(epsilon)
        self.epsilon_joint = float(epsilon_joint)
        self._joint = mode == "joint"  # the space of the current target
        self._target: np.ndarray | None = None
        self._reported = False

    @property
    def epsilon(self) -> float:
        """The tolerance of the current target's space: [m] in task space, [rad] in joint space."""
        return self.epsilon_joint if self._joint else self.epsilon_task

    def set_target(self, p_f: np.ndarray, q_f: np.ndarray | None = None, joint: bool = False) -> None:
        """A new current via point (the scheduler's ``/via_points``).

        Args:
            p_f: The via point [m, world].
            q_f: Its joint configuration [rad] (needed in joint mode).
            joint: Check this via point in joint space whatever the mode (a joint-mode move).
        """
        self._joint = joint or self.mode == "joint"
        target = q_f if self._joint else p_f
        if target is None:
            raise ValueError("joint-space proximity needs the via point's joint configuration q_f")
        self._target = np.array(target, dtype=float)
        self._reported = False

    def distance(self, p: np.ndarray, q: np.ndarray) -> float:
        """Distance to the current via point, [m] or [rad] by mode (inf when there is none)."""
        if self._target is None:
            return float("inf")
        d = self._target - (q if self._joint else p)
        return math.sqrt(float(d @ d))

    def check(self, p: np.ndarray, q: np.ndarray) -> bool:
        """True on the first tick the guard holds for the current via point (the ``/hasReached`` event)."""
        if self._reported or self.distance(p, q) > self.epsilon:
            return False
        self._reported = True
        return True
