"""Exceptions raised by fibo_qp.

Every error a user can cause derives from :class:`FiboQPError`. The command line turns any of them into one line
``fibo-qp: error: <message>`` and exit code 2 (bad input) or, for faults during a run, records them in the report.
Messages say what is wrong (file, key, value) and how to fix it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np


class FiboQPError(Exception):
    """Base class of all fibo_qp errors."""


class ConfigError(FiboQPError):
    """A configuration file or value is invalid."""


class LetterError(FiboQPError):
    """A glyph file is invalid, or the text asks for a glyph that does not exist."""


class ModelError(FiboQPError):
    """A robot model folder is missing or does not describe a usable robot."""


class ReachabilityError(FiboQPError):
    """A pen position cannot be reached by the robot.

    Attributes:
        distance: Distance that had to be spanned [m] (for the lab arm: shoulder to target).
        reach: The most the arm can span [m].
        finding: What is out of reach, and by how much (the message without its advice).
        fix: How to fix it (the message's end), or "".
    """

    def __init__(self, message: str, distance: float = float("nan"), reach: float = float("nan"), fix: str = ""):
        super().__init__(f"{message}; {fix}" if fix else message)
        self.distance = distance
        self.reach = reach
        self.finding = message
        self.fix = fix


class IKError(FiboQPError):
    """The inverse kinematics failed (infeasible QP, solver failure).

    Attributes:
        q: Reference configuration at the time of failure [rad].
        target: Pen target position [m, world].
        status: The solver's status, as it reported it.
    """

    def __init__(self, message: str, q: np.ndarray, target: np.ndarray, status: str):
        import numpy as np

        super().__init__(message)
        self.q = np.array(q, dtype=float)
        self.target = np.array(target, dtype=float)
        self.status = status
