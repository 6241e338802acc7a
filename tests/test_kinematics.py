"""Forward kinematics (MuJoCo) against the closed form, IPK/IVK round trips, singular and out-of-reach cases."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fibo_qp.errors import ReachabilityError
from fibo_qp.kinematics import AnalyticKinematics, ForwardKinematics, KinematicsServer
from fibo_qp.messages import JointState, TaskState
from fibo_qp.robot import Robot


@pytest.fixture(scope="module")
def fk(lab_arm: Robot) -> ForwardKinematics:
    return ForwardKinematics(lab_arm)


def random_configs(robot: Robot, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.q_lower, robot.q_upper, size=(n, robot.nq))


def test_analytic_fk_equals_mujoco(lab_arm: Robot, kin: AnalyticKinematics, fk: ForwardKinematics) -> None:
    for q in random_configs(lab_arm, 1000):
        np.testing.assert_allclose(kin.position(q), fk.position(q), rtol=0, atol=1e-9)


def test_jacobians_match_finite_differences(lab_arm: Robot, kin: AnalyticKinematics, fk: ForwardKinematics) -> None:
    eps = 1e-6
    for q in random_configs(lab_arm, 50, seed=1):
        fd = np.column_stack([(fk.position(q + eps * e) - fk.position(q - eps * e)) / (2 * eps) for e in np.eye(3)])
        np.testing.assert_allclose(fk.jacobian(q), fd, atol=1e-8)
        np.testing.assert_allclose(kin.jacobian(q), fd, atol=1e-8)


def test_fvk_is_derivative_of_fpk(lab_arm: Robot, fk: ForwardKinematics) -> None:
    rng = np.random.default_rng(2)
    h = 1e-6
    for q in random_configs(lab_arm, 50, seed=3):
        dq = rng.normal(size=3)
        fd = (fk.position(q + h * dq) - fk.position(q - h * dq)) / (2 * h)
        np.testing.assert_allclose(fk.velocity(q, dq), fd, atol=1e-8)


@pytest.mark.parametrize("branch", ["up", "down"])
def test_ipk_round_trip(lab_arm: Robot, kin: AnalyticKinematics, branch: str) -> None:
    checked = 0
    for q in random_configs(lab_arm, 500, seed=4):
        # Only configurations on this branch and with the pen in front of the yaw axis (the front solution).
        if (q[2] < 0) != (branch == "up") or abs(np.sin(q[2])) < 0.05:
            continue
        p = kin.position(q)
        radial = np.hypot(p[0], p[1])
        if radial < 1e-3 or np.cos(q[0]) * p[0] + np.sin(q[0]) * p[1] < 0:
            continue
        q_ik = kin.ipk(p, branch=branch)
        np.testing.assert_allclose(kin.position(q_ik), p, atol=1e-12)
        wrapped = (q_ik - q + np.pi) % (2 * np.pi) - np.pi
        np.testing.assert_allclose(wrapped, 0, atol=1e-7)
        checked += 1
    assert checked > 50


def test_ipk_branches_differ(kin: AnalyticKinematics) -> None:
    p = np.array([0.2, 0.05, 0.02])
    up, down = kin.ipk(p, "up"), kin.ipk(p, "down")
    assert up[2] < 0 < down[2]
    np.testing.assert_allclose(kin.position(up), p, atol=1e-12)
    np.testing.assert_allclose(kin.position(down), p, atol=1e-12)


def test_ivk_solves_velocity(lab_arm: Robot, kin: AnalyticKinematics) -> None:
    rng = np.random.default_rng(5)
    q = lab_arm.q_home
    dp = rng.normal(size=3) * 0.05
    res = kin.ivk(q, dp)
    assert not res.damped
    np.testing.assert_allclose(kin.jacobian(q) @ res.dq, dp, atol=1e-12)


def test_out_of_reach_names_distance(kin: AnalyticKinematics) -> None:
    with pytest.raises(ReachabilityError, match=r"0\.3100 m from the shoulder; the arm's reach is 0\.2700 m") as e:
        kin.ipk(np.array([0.04 + 0.31, 0.0, 0.135]))
    assert e.value.distance == pytest.approx(0.31)
    assert e.value.reach == pytest.approx(0.27)


def test_ivk_near_singularity_is_finite_and_flagged(kin: AnalyticKinematics) -> None:
    q = np.array([0.0, 0.3, 1e-6])  # almost stretched
    dp = np.array([0.05, 0.0, 0.0])  # asks to extend further: impossible
    res = kin.ivk(q, dp)
    assert res.damped
    assert res.sigma_min < kin.sigma_threshold
    # Damped least squares bounds |q̇| ≤ |ṗ| / (2λ).
    assert np.linalg.norm(res.dq) <= np.linalg.norm(dp) / (2 * kin.damping) + 1e-12


def test_server_modes(lab_arm: Robot, kin: AnalyticKinematics) -> None:
    forward = KinematicsServer(lab_arm, "forward")
    inverse = KinematicsServer(lab_arm, "inverse", backend="analytic")
    q = lab_arm.q_home
    dq = np.array([0.1, -0.2, 0.3])
    task = forward.map_forward(JointState(q=q, dq=dq))
    point = inverse.map_inverse(TaskState(p=task.p, dp=task.dp))
    np.testing.assert_allclose(point.q, q, atol=1e-9)
    np.testing.assert_allclose(point.dq, dq, atol=1e-9)
    qp = KinematicsServer(lab_arm, "inverse", backend="qp")
    qp.inverse.reset(q)  # type: ignore[union-attr]
    point = qp.map_inverse(TaskState(p=task.p, dp=np.zeros(3)))
    np.testing.assert_allclose(point.q, q, atol=1e-12)  # already there: q_r is the configuration itself
    np.testing.assert_allclose(point.dq, 0.0, atol=1e-6)  # and no motion is needed [rad/s]
    with pytest.raises(ValueError, match="mode must be one of"):
        KinematicsServer(lab_arm, "sideways")


# --- property-based: round trips over the whole workspace ------------------------------------------------------

_LAB = Robot.load("lab_arm")
_KIN = AnalyticKinematics(_LAB)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    yaw=st.floats(-3.0, 3.0),
    radius=st.floats(0.0, 1.0),  # fraction of the way from the closest to the farthest reach
    elevation=st.floats(-1.5, 1.5),  # angle of the pen seen from the shoulder [rad]
    branch=st.sampled_from(["up", "down"]),
)
def test_ipk_fpk_round_trip_anywhere_in_reach(yaw: float, radius: float, elevation: float, branch: str) -> None:
    """Any point the arm can reach (in front of the yaw axis) comes back from IPK∘FPK to 1e-9 m."""
    k = _KIN
    d = k.reach_min + 1e-6 + radius * (k.reach_max - k.reach_min - 2e-6)  # shoulder-to-pen distance [m]
    r = k.a0 + d * np.cos(elevation)
    if r < 1e-3:
        return  # on the yaw axis: joint_1 is undetermined
    p = np.array([r * np.cos(yaw), r * np.sin(yaw), k.h + d * np.sin(elevation)])
    q = k.ipk(p, branch=branch)
    np.testing.assert_allclose(k.position(q), p, atol=1e-9)
    assert (q[2] <= 0) if branch == "up" else (q[2] >= 0)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(q=st.tuples(*[st.floats(-3.1, 3.1)] * 3), v=st.tuples(*[st.floats(-1.0, 1.0)] * 3))
def test_ivk_inverts_fvk_away_from_singularities(q: tuple[float, ...], v: tuple[float, ...]) -> None:
    """Where J is well conditioned, IVK(q, J·q̇) returns q̇."""
    qa, dq = np.array(q), np.array(v)
    res = _KIN.ivk(qa, _KIN.jacobian(qa) @ dq)
    if res.damped:
        return
    np.testing.assert_allclose(res.dq, dq, atol=1e-6 / max(res.sigma_min, 1e-3))
