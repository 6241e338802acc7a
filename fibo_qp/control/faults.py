"""Faults injected into a run (config section ``faults``), to test that the chain fails safely and reports honestly.

All are off by default:

- a **push**: an external force on the pen's link for a time window (``push_force`` [N, world], ``push_start`` and
  ``push_duration`` [s]); the report gives the deviation it caused and the time to recover;
- **joint-state noise**: Gaussian noise of σ ``joint_noise`` [rad] and ``joint_velocity_noise`` [rad/s] on what
  the sensors report (the controller sees it; the trace's pen position is the true one, so errors stay honest);
- a **lagging or weak actuator**: a first-order lag of time constant ``actuator_lag`` [s] between the command and
  the joint, and actuators that reach only ``actuator_limit`` × the velocity limit;
- an **IK failure**: at ``ik_failure_at`` [s] the QP's reference configuration is put outside the joint range, which
  makes its range limit infeasible (``IKError``): the loop must stop safely (FAULT, zero velocity sent once);
- a **stalled joint**: from ``stall_at`` [s] the actuator of ``stall_joint`` holds it still, so a via point is never
  reached and the scheduler's timeout must fire.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from fibo_qp.errors import ConfigError


@dataclass
class Faults:
    """The ``faults`` config section (see the module docstring for each key and its unit)."""

    push_force: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    push_start: float = 0.0
    push_duration: float = 0.0
    joint_noise: float = 0.0
    joint_velocity_noise: float = 0.0
    noise_seed: int = 0
    actuator_lag: float = 0.0
    actuator_limit: float = 1.0
    ik_failure_at: float = -1.0
    stall_joint: str = ""
    stall_at: float = 0.0

    @classmethod
    def from_mapping(cls, values: dict[str, Any]) -> Faults:
        """Build from the validated config section."""
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in values.items() if k in known})

    @property
    def push_active(self) -> bool:
        """Whether a push is configured."""
        return self.push_duration > 0 and any(f != 0 for f in self.push_force)

    @property
    def noisy(self) -> bool:
        """Whether the sensors are noisy."""
        return self.joint_noise > 0 or self.joint_velocity_noise > 0

    def check(self, joint_names: list[str], ik_name: str, source: str = "config") -> None:
        """Check what needs the robot and the backend.

        Raises:
            ConfigError: An unknown ``stall_joint``, or an IK failure asked of the analytic backend.
        """
        if self.stall_joint and self.stall_joint not in joint_names:
            raise ConfigError(
                f"{source}: faults.stall_joint = {self.stall_joint!r}: not a joint of the robot; use one of "
                f"{', '.join(joint_names)}"
            )
        if self.ik_failure_at >= 0 and ik_name != "qp":
            raise ConfigError(
                f"{source}: faults.ik_failure_at = {self.ik_failure_at}: the injected IK failure makes the QP "
                "infeasible; use --ik qp"
            )


class FaultInjector:
    """Applies :class:`Faults` inside the control loop.

    Args:
        faults: What to inject.
        joint_names: The robot's controlled joints.
        velocity_limit: The joints' velocity limits [rad/s].
        dt: Control period [s].
    """

    def __init__(self, faults: Faults, joint_names: list[str], velocity_limit: np.ndarray, dt: float):
        self.faults = faults
        self.rng = np.random.default_rng(faults.noise_seed)
        self.limit = faults.actuator_limit * np.asarray(velocity_limit, dtype=float)
        self.stall = joint_names.index(faults.stall_joint) if faults.stall_joint else -1
        self.lag_gain = dt / (faults.actuator_lag + dt) if faults.actuator_lag > 0 else 1.0
        self.force = np.array(faults.push_force, dtype=float)
        self._ctrl = np.zeros(len(joint_names))
        self.ik_failed = False

    def sense(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """What the sensors report for the true joint positions [rad] and velocities [rad/s]."""
        f = self.faults
        if f.joint_noise > 0:
            q = q + self.rng.normal(0.0, f.joint_noise, q.shape)
        if f.joint_velocity_noise > 0:
            dq = dq + self.rng.normal(0.0, f.joint_velocity_noise, dq.shape)
        return q, dq

    def actuate(self, command: np.ndarray, t: float) -> np.ndarray:
        """The velocity the actuators actually servo to [rad/s], given the command in force."""
        target = np.clip(command, -self.limit, self.limit)
        if self.stall >= 0 and t >= self.faults.stall_at:
            target[self.stall] = 0.0
        self._ctrl += self.lag_gain * (target - self._ctrl)
        return self._ctrl

    def push(self, t: float) -> np.ndarray | None:
        """The external force on the pen's link at ``t`` [N, world], or None."""
        f = self.faults
        if self.faults.push_active and f.push_start <= t < f.push_start + f.push_duration:
            return self.force
        return None

    def ik_failure_due(self, t: float) -> bool:
        """True once, at the first tick at or after ``ik_failure_at``."""
        if self.ik_failed or self.faults.ik_failure_at < 0 or t < self.faults.ik_failure_at:
            return False
        self.ik_failed = True
        return True


def push_recovery(t: np.ndarray, error: np.ndarray, faults: Faults, threshold: float) -> dict[str, float]:
    """How a push showed in the pen error: the largest deviation and the time to recover below ``threshold``.

    Args:
        t: Tick times [s], shape (T,).
        error: |p − p_ref| at each tick [m], shape (T,).
        faults: The faults (the push window).
        threshold: The error that counts as recovered [m].

    Returns:
        ``max_deviation_mm`` over the window and the 2 s after it, and ``recovery_time_s``: from the end of the push
        to the last tick of that span whose error exceeded the threshold (0 when it never did).
    """
    start, end = faults.push_start, faults.push_start + faults.push_duration
    span = (t >= start) & (t <= end + 2.0)
    if not np.any(span):
        return {"max_deviation_mm": 0.0, "recovery_time_s": 0.0}
    dev = float(error[span].max())
    over = span & (error > threshold)
    recovery = float(t[over].max() - end) if np.any(over) else 0.0
    return {
        "max_deviation_mm": dev * 1e3,
        "recovery_time_s": max(0.0, recovery),
        "threshold_mm": threshold * 1e3,
        "start_s": start,
        "duration_s": faults.push_duration,
        "force_n": float(math.hypot(*faults.push_force)),
    }
