"""Shared fixtures: the robot is loaded once per test session (models live in the repo)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.robot import Robot
from fibo_qp.timing.linear import TimingSettings


@pytest.fixture(scope="session")
def lab_arm() -> Robot:
    return Robot.load("lab_arm")


@pytest.fixture(scope="session")
def kin(lab_arm: Robot) -> AnalyticKinematics:
    """The lab arm's closed-form kinematics."""
    return AnalyticKinematics(lab_arm)


@pytest.fixture(scope="session")
def settings() -> TimingSettings:
    """The default timing settings."""
    return TimingSettings.default()
