"""A robot's joint limits: the one type that the timing, the report and ``strokes.json`` share."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits, in joint order (n joints).

    Attributes:
        joint_names: The n joint names.
        velocity_limit: Joint velocity limits [rad/s], shape (n,).
        acceleration_limit: Joint acceleration limits [rad/s²], shape (n,).
        q_lower: Lower ends of the joint ranges [rad], shape (n,).
        q_upper: Upper ends of the joint ranges [rad], shape (n,).
    """

    joint_names: list[str]
    velocity_limit: np.ndarray
    acceleration_limit: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """``{name: {"velocity_limit", "acceleration_limit", "range": [lower, upper]}}``, as ``strokes.json`` has."""
        return {
            name: {
                "velocity_limit": float(self.velocity_limit[j]),
                "acceleration_limit": float(self.acceleration_limit[j]),
                "range": [float(self.q_lower[j]), float(self.q_upper[j])],
            }
            for j, name in enumerate(self.joint_names)
        }

    @classmethod
    def from_dict(cls, doc: dict[str, Any]) -> JointLimits:
        """The inverse of :meth:`to_dict` (raises KeyError, TypeError or ValueError on a malformed mapping)."""
        names = list(doc)
        rows = [doc[n] for n in names]
        return cls(
            joint_names=[str(n) for n in names],
            velocity_limit=np.array([float(r["velocity_limit"]) for r in rows]),
            acceleration_limit=np.array([float(r["acceleration_limit"]) for r in rows]),
            q_lower=np.array([float(r["range"][0]) for r in rows]),
            q_upper=np.array([float(r["range"][1]) for r in rows]),
        )

    def select(self, joint_names: list[str]) -> JointLimits:
        """The limits of ``joint_names``, in that order.

        Raises:
            KeyError: A name is not one of these joints.
        """
        idx = [self.joint_names.index(n) if n in self.joint_names else _missing(n) for n in joint_names]
        return JointLimits(
            list(joint_names),
            self.velocity_limit[idx],
            self.acceleration_limit[idx],
            self.q_lower[idx],
            self.q_upper[idx],
        )


def _missing(name: str) -> int:
    raise KeyError(name)
