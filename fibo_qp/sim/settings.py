"""The rates of the simulation loop (config sections ``sim`` and ``scheduler``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class SimSettings:
    """Rates of the loop.

    Attributes:
        control_rate: Control ticks per second [Hz].
        physics_rate: Physics steps per second [Hz], a whole multiple of ``control_rate``.
        timeout: Extra time after a move's duration before its via point counts as missed [s].
    """

    control_rate: float = 500.0
    physics_rate: float = 2000.0
    timeout: float = 1.0

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return 1.0 / self.control_rate

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(self.physics_rate / self.control_rate)
