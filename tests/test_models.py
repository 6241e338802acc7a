"""Every model folder's scene loads and steps cleanly; the lab arm's velocity actuators track their command."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from fibo_qp.errors import ModelError
from fibo_qp.robot import MODELS_DIR, Robot, available_robots

SCENES = sorted(MODELS_DIR.glob("*/scene.xml"))


def test_models_found() -> None:
    assert "lab_arm" in available_robots()


@pytest.mark.parametrize("scene", SCENES, ids=[s.parent.name for s in SCENES])
def test_scene_steps_without_warnings(scene: Path) -> None:
    robot = Robot.load(scene.parent.name)
    model = robot.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home"))
    rng = np.random.default_rng(0)
    cmd = rng.uniform(-0.2, 0.2, robot.nq) * robot.velocity_limit
    steps = round(0.1 / model.opt.timestep)
    for _ in range(steps):
        data.ctrl[robot.actuator_ids] = cmd
        mujoco.mj_step(model, data)
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]
    assert np.all(np.isfinite(data.qpos))


@pytest.mark.parametrize("scene", SCENES, ids=[s.parent.name for s in SCENES])
def test_model_conventions(scene: Path) -> None:
    robot = Robot.load(scene.parent.name)
    assert robot.model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert robot.velocity_limit.shape == (robot.nq,) and np.all(robot.velocity_limit > 0)
    assert robot.acceleration_limit.shape == (robot.nq,) and np.all(robot.acceleration_limit > 0)
    assert np.all(robot.q_lower < robot.q_home) and np.all(robot.q_home < robot.q_upper)
    # Sensors for the lab's state interfaces: position, velocity and effort of every joint.
    kinds = {int(t) for t in robot.model.sensor_type}
    for kind in ("mjSENS_JOINTPOS", "mjSENS_JOINTVEL", "mjSENS_ACTUATORFRC"):
        assert int(getattr(mujoco.mjtSensor, kind)) in kinds


def test_lab_arm_joints(lab_arm: Robot) -> None:
    assert lab_arm.joint_names == ["joint_1", "joint_2", "joint_3"]
    np.testing.assert_allclose(lab_arm.q_lower, -np.pi, atol=1e-6)
    np.testing.assert_allclose(lab_arm.q_upper, np.pi, atol=1e-6)


def test_unknown_robot_lists_models() -> None:
    with pytest.raises(ModelError, match=r"unknown robot 'nope'.*available robots: .*lab_arm"):
        Robot.load("nope")


def test_velocity_actuator_tracks_command(lab_arm: Robot) -> None:
    """The lab's step-1 check: command a joint velocity, the joint moves at it."""
    model = lab_arm.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    cmd = np.array([0.5, -0.3, 0.4]) * lab_arm.velocity_limit
    for _ in range(round(0.3 / model.opt.timestep)):  # settle for 0.3 s
        data.ctrl[lab_arm.actuator_ids] = cmd
        mujoco.mj_step(model, data)
    # A velocity actuator has a finite gain kv: at steady velocity it balances gravity, Coriolis and joint damping,
    # kv·(cmd − q̇) = bias + damping·q̇, so the joint runs slower than commanded by that much (the tracker's integral
    # term removes the resulting position error).
    dof = lab_arm.dof_adr
    kv = model.actuator_gainprm[lab_arm.actuator_ids, 0]
    qvel = data.qvel[dof]
    expected = cmd - (data.qfrc_bias[dof] + model.dof_damping[dof] * qvel) / kv
    np.testing.assert_allclose(qvel, expected, atol=2e-3)  # [rad/s]
    np.testing.assert_allclose(qvel, cmd, atol=0.06)  # [rad/s] within 6 % of the limit under gravity
