"""Settings of the QP inverse kinematics (the config's ``ik:`` section), and the pen axis."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

from fibo_qp.errors import ConfigError
from fibo_qp.ik.box_qp import check_solver

#: Keys of the config's ``ik:`` section that other backends read.
IGNORED_KEYS = ("backend", "branch")

#: The pen axis in the ``pen_tip`` site's frame: its z axis, pointing out of the tip.
PEN_AXIS = (0.0, 0.0, 1.0)


@dataclass
class IKSettings:
    """Settings of the QP inverse kinematics (the config's ``ik:`` section).

    Attributes:
        solver: QP solver, one of the installed ones (``daqp`` is called directly).
        position_cost: Pen position task cost [cost/m].
        orientation_cost: Pen orientation task cost [cost/rad] (0 for the 3-joint arm).
        plane_cost: Pen-to-canvas distance task cost [cost/m].
        axis_cost: Pen axis task cost [cost/rad]: keeps the pen's axis along the canvas normal, into the canvas
            (0: off, as for the 3-joint arm, which cannot orient its pen; a robot folder's config sets it). The
            task's error a − Rᵀt has norm 2·sin(θ/2) ≈ θ at an angle θ [rad] off the normal.
        posture_cost: Posture task cost toward home [cost/rad].
        damping: Levenberg-Marquardt damping added to the QP's Hessian diagonal [cost].
        velocity_limit_scale: QP joint-velocity limit as a fraction of the robot's limit, in (0, 1].

    Raises:
        ConfigError: A value has the wrong type or is out of range; the message names the key.
    """

    solver: str = "daqp"
    position_cost: float = 1.0
    orientation_cost: float = 0.0
    plane_cost: float = 1.0
    axis_cost: float = 0.0
    posture_cost: float = 1e-3
    damping: float = 1e-6
    velocity_limit_scale: float = 1.0

    def __post_init__(self) -> None:
        check_solver(self.solver)
        for name in ("position_cost", "orientation_cost", "plane_cost", "axis_cost", "posture_cost", "damping"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
                raise ConfigError(f"ik.{name}: must be a number >= 0, got {value!r}")
            setattr(self, name, float(value))
        scale = self.velocity_limit_scale
        if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not 0 < scale <= 1:
            raise ConfigError(f"ik.velocity_limit_scale: must be a number in (0, 1], got {scale!r}")
        self.velocity_limit_scale = float(scale)

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> IKSettings:
        """Settings from the config's ``ik:`` mapping (``backend`` and ``branch`` are ignored).

        Raises:
            ConfigError: An unknown key, or a bad value.
        """
        known = {f.name for f in fields(cls)}
        for key in values:
            if key not in known and key not in IGNORED_KEYS:
                allowed = ", ".join(sorted(known | set(IGNORED_KEYS)))
                raise ConfigError(f"ik.{key}: unknown key; allowed keys: {allowed}")
        return cls(**{k: v for k, v in values.items() if k in known})  # type: ignore[arg-type]
