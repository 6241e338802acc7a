"""Limits that timing respects: the joints' (:class:`~fibo_qp.limits.JointLimits`) and the ``trajectory:`` settings."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from fibo_qp.errors import ConfigError
from fibo_qp.limits import JointLimits

__all__ = ["JointLimits", "TimingSettings"]


@dataclass(frozen=True)
class TimingSettings:
    """The ``trajectory:`` section of the configuration (defaults.yaml documents each key).

    Attributes:
        pen_speed: Pen speed limit [m/s].
        pen_acceleration: Pen acceleration limit [m/s²].
        pen_jerk: Pen jerk limit [m/s³].
        travel_jerk: Pen jerk limit [m/s³] of the pen-up moves across the canvas (:meth:`pen_up`).
        joint_limit_margin: Fraction of each joint's velocity and acceleration limit timing may use, in (0, 1].
        samples_per_segment: Intervals sampled along a path to time it (≥ 1; both ends are sampled).

    Raises:
        ConfigError: A value is out of range (the message names the key).
    """

    pen_speed: float
    pen_acceleration: float
    pen_jerk: float
    joint_limit_margin: float
    samples_per_segment: int
    travel_jerk: float = 100.0

    def __post_init__(self) -> None:
        for key in ("pen_speed", "pen_acceleration", "pen_jerk", "travel_jerk"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ConfigError(f"trajectory.{key}: must be a positive finite number, not {value!r}")
        m = self.joint_limit_margin
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not 0 < m <= 1:
            raise ConfigError(f"trajectory.joint_limit_margin: must be in (0, 1], not {m!r}")
        n = self.samples_per_segment
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f"trajectory.samples_per_segment: must be a positive integer, not {n!r}")

    @classmethod
    def from_mapping(cls, section: Mapping[str, Any]) -> TimingSettings:
        """Build from a ``trajectory:`` mapping; missing keys take the packaged defaults, unknown keys are errors.

        Keys of the section that other parts of the program read (those of defaults.yaml that are not fields here,
        such as a pen-up speed the plan reads) are accepted and left to them.
        """
        defaults = _default_section()
        unknown = sorted(set(section) - set(defaults))
        if unknown:
            raise ConfigError(f"trajectory: unknown key(s) {unknown}; known: {sorted(defaults)}")
        merged = {**defaults, **section}
        return cls(**{f.name: merged[f.name] for f in dataclasses.fields(cls)})

    def pen_up(self, travel_speed: float) -> TimingSettings:
        """The settings of a pen-up move across the canvas (a hop, the ways from and back to home): the pen speed
        limit ``travel_speed`` [m/s] and the jerk limit ``travel_jerk``. The pen's jerk limit keeps the ink smooth;
        off the paper the joints' limits are what matters, and a hop timed at ``pen_jerk`` was limited by it."""
        return dataclasses.replace(self, pen_speed=travel_speed, pen_jerk=self.travel_jerk)

    @classmethod
    def default(cls) -> TimingSettings:
        """The packaged defaults (``fibo_qp/defaults.yaml``)."""
        return cls.from_mapping({})


def _default_section() -> dict[str, Any]:
    from fibo_qp.config import default_section

    return default_section("trajectory")
