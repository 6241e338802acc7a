"""Shared fixtures: the robot is loaded once per test session (models live in the repo)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

from fibo_qp.robot import Robot


@pytest.fixture(scope="session")
def lab_arm() -> Robot:
    return Robot.load("lab_arm")
