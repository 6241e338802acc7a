"""The pen QP (fibo_qp.ik.pen_qp): the general path's QP to the bit, mink's steps, and where it steps aside."""

from __future__ import annotations

import mink
import numpy as np
import pytest

from fibo_qp.ik import solve_ik
from fibo_qp.ik.box_qp import BoxQP
from fibo_qp.ik.qp_ik import IKSettings, QPInverseKinematics
from fibo_qp.kinematics import ForwardKinematics
from fibo_qp.messages import TaskState
from fibo_qp.robot import Robot

DT = 0.002  # control period [s]


def random_state(ik: QPInverseKinematics, fk: ForwardKinematics, rng: np.random.Generator) -> None:
    """q_r anywhere in the ranges (sometimes a hair from a bound), random costs, plane and axis, a target that
    the velocity limit sometimes cuts short."""
    robot = ik.robot
    q = rng.uniform(robot.q_lower + 0.05, robot.q_upper - 0.05)
    if rng.random() < 0.3:  # at a range bound: the range box is the tighter one
        j = int(rng.integers(robot.nq))
        q[j] = robot.q_upper[j] - rng.uniform(1e-5, 1e-3)
    ik.reset(q)
    ik.pen_task.set_position_cost(rng.uniform(0.5, 5.0))
    ik.pen_task.set_orientation_cost(rng.choice([0.0, 0.3]))
    ik.pen_task.gain = rng.choice([1.0, 0.6])
    ik.posture_task.set_cost(rng.choice([0.0, 1e-3, 0.1]))
    ik.posture_task.gain = rng.choice([1.0, 0.5])
    ik.clear_plane()
    if rng.random() < 0.6:
        ik.plane_task.set_cost(rng.choice([1.0, 100.0]))
        ik.set_plane(fk.position(q) + rng.normal(scale=0.01, size=3), rng.normal(size=3))
    ik.range_limit.gain = rng.choice([0.95, 0.5])
    ik.set_target(fk.position(q + 0.004 * rng.normal(size=robot.nq)))


@pytest.mark.parametrize(("robot_name", "axis_cost"), [("lab_arm", 0.0), ("ur5e", 1.0), ("ur5e", 0.0)])
def test_pen_qp_is_the_general_paths_qp_to_the_bit(robot_name: str, axis_cost: float) -> None:
    robot = Robot.load(robot_name)
    fk = ForwardKinematics(robot)
    ik = QPInverseKinematics(robot, IKSettings(axis_cost=axis_cost))
    rng = np.random.default_rng(21)
    pen, general = BoxQP(robot.model.nv), BoxQP(robot.model.nv)
    range_tight = 0
    for _ in range(60):
        random_state(ik, fk, rng)
        assert ik._pen_qp.assemble(pen, DT, 1e-6)
        ik._problem.build(general, ik.tasks, DT, 1e-6, ik.limits)
        assert ik._problem.objective.fallback_tasks == 0
        np.testing.assert_array_equal(pen.H, general.H)
        np.testing.assert_array_equal(pen.f, general.f)
        np.testing.assert_array_equal(pen.lb, general.lb)
        np.testing.assert_array_equal(pen.ub, general.ub)
        range_tight += bool(np.any(pen.ub < ik.velocity_limit.limit * DT))
    assert range_tight >= 5  # the range box did bind in some states


def test_posture_damping_to_rounding(lab_arm: Robot) -> None:
    """With a posture task's Levenberg-Marquardt damping the μ sums differ in order: equal to rounding."""
    fk = ForwardKinematics(lab_arm)
    ik = QPInverseKinematics(lab_arm)
    rng = np.random.default_rng(22)
    pen, general = BoxQP(3), BoxQP(3)
    for _ in range(20):
        random_state(ik, fk, rng)
        ik.posture_task.lm_damping = 0.7
        ik.pen_task.lm_damping = 0.3
        assert ik._pen_qp.assemble(pen, DT, 1e-6)
        ik._problem.build(general, ik.tasks, DT, 1e-6, ik.limits)
        np.testing.assert_allclose(pen.H, general.H, rtol=1e-14, atol=1e-15)
        np.testing.assert_array_equal(pen.f, general.f)
        v = ik.solve(DT)
        assert ik.pen_path
        np.testing.assert_allclose(v, ik.solve_mink(DT), rtol=0, atol=1e-8)


@pytest.mark.parametrize("robot_name", ["lab_arm", "ur5e"])
def test_steps_equal_minks_and_the_general_paths(robot_name: str) -> None:
    """Each state solved three ways: the pen path, the drop-in solve_ik (the general path), stock mink."""
    robot = Robot.load(robot_name)
    fk = ForwardKinematics(robot)
    ik = QPInverseKinematics(robot, IKSettings(axis_cost=1.0 if robot_name == "ur5e" else 0.0))
    rng = np.random.default_rng(23)
    velocity_limited = 0
    for _ in range(60):
        random_state(ik, fk, rng)
        v = ik.solve(DT)
        assert ik.pen_path
        general = solve_ik(ik.configuration, ik.tasks, DT, "daqp", damping=1e-6, limits=ik.limits)
        np.testing.assert_array_equal(v, general)  # the same QP, the same solver
        np.testing.assert_allclose(v, ik.solve_mink(DT), rtol=0, atol=1e-7)
        velocity_limited += ik.bounds.active(v * DT)[0]
    assert velocity_limited >= 10


def test_it_steps_aside_for_what_it_does_not_know(lab_arm: Robot) -> None:
    """A held attitude, per-axis costs or a limit of the user's own: the general path, still mink's step."""
    fk = ForwardKinematics(lab_arm)
    ik = QPInverseKinematics(lab_arm)
    p = fk.position(lab_arm.q_home) + np.array([0.004, 0.002, 0.0])
    ref = TaskState(p, np.zeros(3))
    ik.step(ref, ref, DT)
    assert ik.pen_path
    ik.hold_attitude(np.eye(3))
    ik.pen_task.set_orientation_cost(0.2)
    ik.step(ref, ref, DT)
    assert not ik.pen_path
    ik.hold_attitude(None)
    ik.pen_task.set_position_cost([1.0, 2.0, 1.0])
    ik.step(ref, ref, DT)
    assert not ik.pen_path
    ik.pen_task.set_position_cost(1.0)
    ik.limits.append(mink.VelocityLimit(lab_arm.model, {"joint_1": 0.1}))
    ik.set_target(p)
    v = ik.solve(DT)
    assert not ik.pen_path
    np.testing.assert_allclose(v, ik.solve_mink(DT), rtol=0, atol=1e-8)
    assert abs(v[0]) <= 0.1 + 1e-9  # the user's limit holds
    ik.limits.pop()
    ik.step(ref, ref, DT)
    assert ik.pen_path


def test_active_agrees_with_the_bounds_rule(lab_arm: Robot) -> None:
    """The pen QP's quick 'nothing active' answer against Bounds.active, at steps on either side of its threshold."""
    from fibo_qp.ik.limits import ACTIVE_TOL

    fk = ForwardKinematics(lab_arm)
    ik = QPInverseKinematics(lab_arm)
    rng = np.random.default_rng(24)
    qp = BoxQP(3)
    quick = 0
    for _ in range(40):
        random_state(ik, fk, rng)
        assert ik._pen_qp.assemble(qp, DT, 1e-6)
        ub = np.array(ik.bounds.ub)
        edge = ub - ACTIVE_TOL * ub  # where Bounds.active starts to count a bound
        for scale in (0.5, 1.0 - 1e-12, 1.0, 1.0 + 1e-12, -1.0, -(1.0 + 1e-12)):
            dq = np.where(rng.random(3) < 0.5, scale, 0.3) * edge
            assert ik._pen_qp.active(dq) == ik.bounds.active(dq), (scale, dq)
            assert ik._pen_qp.active(dq, dq.tolist()) == ik.bounds.active(dq), (scale, dq)
        quick += ik._pen_qp._inner is not None
    assert 10 <= quick < 40  # both the quick answer and the full rule were exercised


def test_box_qp_hands_daqp_its_own_arrays(lab_arm: Robot) -> None:
    """BoxQP's memoryviews are its arrays' memory: the same minimiser as daqp.solve on the arrays, to the bit;
    H + μ·I element by element is NumPy's; x_values are x's floats."""
    import daqp

    fk = ForwardKinematics(lab_arm)
    ik = QPInverseKinematics(lab_arm)
    rng = np.random.default_rng(25)
    qp = BoxQP(3)
    for _ in range(20):
        random_state(ik, fk, rng)
        assert ik._pen_qp.assemble(qp, DT, 1e-6)
        mu = float(rng.uniform(1e-6, 1e-2))
        expected = qp.H + mu * np.eye(3)
        qp.add_to_diagonal(mu)
        np.testing.assert_array_equal(qp.H, expected)
        assert qp.solve()
        x, _, exitflag, _ = daqp.solve(qp.H.copy(), qp.f.copy(), np.zeros((0, 3)), qp.ub.copy(), qp.lb.copy())
        assert exitflag == 1
        np.testing.assert_array_equal(qp.x, x)
        assert qp.x_values == x.tolist()
