"""The lab's tracker node: PI control with feed-forward on joint velocity.

    q̇_cmd = q̇_r + Kp·(q_r − q) + Ki·∫(q_r − q) dt

With the velocity-controlled joint q̇ = q̇_cmd, the tracking error e = q_r − q obeys ë + Kp·ė + Ki·e = 0, which
converges to zero for positive gains; the integral term removes the steady error that gravity leaves through the
velocity actuators' finite gain.

Enable/disable is the lab's ``/enable`` service: while enabled, :meth:`Tracker.command` returns a command every
tick; on disable it returns zeros once, then ``None`` (nothing is sent). Enabling resets the integral. The command
is clipped to the joint velocity limits; while a joint is clipped its integral does not grow (anti-windup by
conditional integration: the integral
stops growing in the direction that saturates), and each clipped tick is counted.
"""

from __future__ import annotations

import numpy as np

from fibo_qp.errors import ConfigError
from fibo_qp.messages import JointState, JointTrajectoryPoint


def per_joint(value: float | list[float], n: int, key: str, source: str = "config") -> np.ndarray:
    """A scalar or per-joint setting as an array of shape (n,).

    Raises:
        ConfigError: A list whose length is not ``n``.
    """
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.full(n, float(arr[0]))
    if arr.size != n:
        raise ConfigError(f"{source}: {key} = {value!r}: give one value or {n} values (one per joint)")
    return arr


class Tracker:
    """PI + feed-forward joint velocity tracker.

    Args:
        kp: Proportional gains [1/s], shape (n,).
        ki: Integral gains [1/s²], shape (n,).
        velocity_limit: Command limit |q̇_cmd| ≤ velocity_limit [rad/s], shape (n,).
        dt: Control period [s].

    Attributes:
        enabled: Whether the tracker commands the robot.
        clipped_ticks: Per joint, the ticks whose command was clipped to the limit, shape (n,).
        integral: ∫(q_r − q) dt [rad·s], shape (n,).
    """

    def __init__(self, kp: np.ndarray, ki: np.ndarray, velocity_limit: np.ndarray, dt: float):
        if np.any(kp <= 0) or np.any(ki < 0):
            raise ConfigError(f"config: tracker gains must be kp > 0 and ki >= 0, not kp={kp}, ki={ki}")
        self.kp = np.array(kp, dtype=float)
        self.ki = np.array(ki, dtype=float)
        self.velocity_limit = np.array(velocity_limit, dtype=float)
        self.dt = float(dt)
        n = self.kp.size
        self.integral = np.zeros(n)
        self.clipped_ticks = np.zeros(n, dtype=int)
        self.enabled = False
        self._stop_pending = False

    def enable(self) -> None:
        """Start commanding (the lab's ``/enable`` true); resets the integral."""
        if not self.enabled:
            self.integral[:] = 0.0
        self.enabled = True
        self._stop_pending = False

    def disable(self) -> None:
        """Stop commanding (``/enable`` false): the next :meth:`command` sends zero once."""
        if self.enabled:
            self._stop_pending = True
        self.enabled = False

    def command(self, ref: JointTrajectoryPoint, state: JointState) -> np.ndarray | None:
        """The velocity command for this tick [rad/s], shape (n,), or ``None`` when nothing is to be sent.

        Args:
            ref: Joint reference (q_r, q̇_r).
            state: Measured joint state (q used; q̇ unused by the policy).
        """
        if not self.enabled:
            if self._stop_pending:
                self._stop_pending = False
                return np.zeros_like(self.kp)
            return None
        error = ref.q - state.q  # [rad]
        self.integral += error * self.dt
        raw = ref.dq + self.kp * error + self.ki * self.integral  # [rad/s]
        clipped = np.abs(raw) > self.velocity_limit
        if clipped.any():
            # Conditional integration: a saturated joint does not wind its integral further into saturation.
            winding = clipped & (np.sign(error) == np.sign(raw))
            self.integral -= np.where(winding, error * self.dt, 0.0)
            self.clipped_ticks += clipped
            return np.clip(raw, -self.velocity_limit, self.velocity_limit)
        return raw
