"""The tracker's semantics (the lab's step 2) and a constant reference held against gravity."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from fibo_qp.control.tracker import Tracker, per_joint
from fibo_qp.errors import ConfigError
from fibo_qp.messages import JointState, JointTrajectoryPoint
from fibo_qp.robot import Robot

LIMIT = np.array([1.0, 1.0, 1.0])


def make(kp: float = 20.0, ki: float = 100.0) -> Tracker:
    return Tracker(np.full(3, kp), np.full(3, ki), LIMIT, dt=0.002)


def ref(q: list[float], dq: list[float] | None = None) -> JointTrajectoryPoint:
    return JointTrajectoryPoint(q=np.array(q, dtype=float), dq=np.zeros(3) if dq is None else np.array(dq))


def state(q: list[float]) -> JointState:
    return JointState(q=np.array(q, dtype=float), dq=np.zeros(3))


def test_disabled_sends_nothing() -> None:
    assert make().command(ref([0.1, 0, 0]), state([0, 0, 0])) is None


def test_enabled_policy_is_the_labs() -> None:
    tr = make(kp=20.0, ki=100.0)
    tr.enable()
    cmd = tr.command(ref([0.01, -0.02, 0.0], [0.1, 0.0, -0.1]), state([0.0, 0.0, 0.0]))
    e = np.array([0.01, -0.02, 0.0])
    expected = np.array([0.1, 0.0, -0.1]) + 20.0 * e + 100.0 * e * 0.002
    np.testing.assert_allclose(cmd, expected, atol=1e-15)
    cmd2 = tr.command(ref([0.01, -0.02, 0.0], [0.1, 0.0, -0.1]), state([0.0, 0.0, 0.0]))
    np.testing.assert_allclose(cmd2 - cmd, 100.0 * e * 0.002, atol=1e-15)  # the integral grows by e·dt


def test_disable_sends_stop_once() -> None:
    tr = make()
    tr.enable()
    assert tr.command(ref([0.1, 0, 0]), state([0, 0, 0])) is not None
    tr.disable()
    stop = tr.command(ref([0.1, 0, 0]), state([0, 0, 0]))
    np.testing.assert_array_equal(stop, np.zeros(3))
    assert tr.command(ref([0.1, 0, 0]), state([0, 0, 0])) is None
    assert tr.command(ref([0.1, 0, 0]), state([0, 0, 0])) is None


def test_enable_resets_integral() -> None:
    tr = make()
    tr.enable()
    for _ in range(10):
        tr.command(ref([0.01, 0, 0]), state([0, 0, 0]))
    assert tr.integral[0] > 0
    tr.disable()
    tr.enable()
    assert np.all(tr.integral == 0)


def test_clipping_and_anti_windup() -> None:
    tr = make(kp=20.0, ki=100.0)
    tr.enable()
    for _ in range(50):
        cmd = tr.command(ref([1.0, 0.0, 0.0]), state([0.0, 0.0, 0.0]))  # 20 rad/s asked of joint_1
        assert cmd is not None
        assert np.all(np.abs(cmd) <= LIMIT)
    assert tr.clipped_ticks.tolist() == [50, 0, 0]
    assert tr.integral[0] == 0.0  # saturated in the error's direction: the integral did not wind up


def test_gains_per_joint() -> None:
    np.testing.assert_array_equal(per_joint(2.0, 3, "tracker.kp"), [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(per_joint([1, 2, 3], 3, "tracker.kp"), [1.0, 2.0, 3.0])
    with pytest.raises(ConfigError, match=r"tracker\.kp = \[1, 2\]: give one value or 3 values"):
        per_joint([1, 2], 3, "tracker.kp")


def test_constant_reference_held_against_gravity(lab_arm: Robot) -> None:
    """The lab's step-2 check: a constant joint reference with zero velocity is reached and held; with Ki the
    steady error goes to zero despite gravity, without it a steady error remains."""
    model = lab_arm.model
    dt, substeps = 0.002, 4
    model.opt.timestep = dt / substeps
    target = lab_arm.q_home + np.array([0.2, 0.3, 0.4])

    def hold(ki: float, seconds: float) -> np.ndarray:
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, 0)
        tr = Tracker(np.full(3, 20.0), np.full(3, ki), lab_arm.velocity_limit, dt)
        tr.enable()
        for _ in range(round(seconds / dt)):
            cmd = tr.command(ref(list(target)), JointState(q=data.qpos.copy(), dq=data.qvel.copy()))
            data.ctrl[:] = cmd
            for _ in range(substeps):
                mujoco.mj_step(model, data)
        return target - data.qpos

    err_pi = hold(ki=100.0, seconds=3.0)
    err_p = hold(ki=0.0, seconds=3.0)
    assert np.max(np.abs(err_pi)) < 1e-5  # [rad]
    assert np.max(np.abs(err_p)) > 1e-4  # gravity leaves a steady error without the integral term
