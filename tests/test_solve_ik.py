"""fibo_qp.ik.solve_ik against mink.solve_ik: the same velocity at every step of long moving-target runs, any task."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mink
import numpy as np
import pytest
from mink.exceptions import NoSolutionFound, NotWithinConfigurationLimits

from fibo_qp.ik import PEN_AXIS, IKSettings, QPInverseKinematics, solve_ik
from fibo_qp.ik.solve_ik import problem_for
from fibo_qp.messages import TaskState
from fibo_qp.robot import PEN_SITE, Robot
from fibo_qp.tasks import PlaneTask

DT = 0.002  # control period [s]
STEPS = 400
TOL = 1e-8  # [rad/s]


@dataclass
class Run:
    """What a paired run saw: the largest velocity difference [rad/s] and how often each limit was active."""

    max_dv: float
    velocity_limited: int
    range_limited: int
    fallback_tasks: int


def home_pose(robot: Robot) -> tuple[np.ndarray, np.ndarray, mink.Configuration]:
    configuration = mink.Configuration(robot.model)
    configuration.update(robot.q_home)
    pose = configuration.get_transform_frame_to_world(PEN_SITE, "site")
    return pose.translation(), pose.rotation().as_matrix(), configuration


def rotation_about_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def paired_run(
    robot: Robot,
    tasks: Sequence[mink.BaseTask],
    limits: Sequence[mink.Limit],
    set_targets: Callable[[int], None],
    *,
    q0: np.ndarray | None = None,
    damping: float = 1e-6,
    steps: int = STEPS,
) -> Run:
    """Two configurations from the same q0, one driven by our solve_ik and one by mink's, compared at every step."""
    ours, theirs = mink.Configuration(robot.model), mink.Configuration(robot.model)
    q0 = robot.q_home if q0 is None else q0
    ours.update(q0.copy())
    theirs.update(q0.copy())
    run = Run(0.0, 0, 0, 0)
    vmax = dict(zip(robot.joint_names, robot.velocity_limit, strict=True))
    vel_box = np.array([vmax[robot.model.joint(int(robot.model.dof_jntid[i])).name] for i in range(robot.model.nv)])
    for k in range(steps):
        set_targets(k)
        v_mink = mink.solve_ik(theirs, tasks, DT, "daqp", damping=damping, limits=limits)
        v = solve_ik(ours, tasks, DT, "daqp", damping=damping, limits=limits)
        run.max_dv = max(run.max_dv, float(np.max(np.abs(v - v_mink))))
        bounds = problem_for(ours).bounds
        vel, rng = bounds.active(v * DT)
        run.velocity_limited += vel
        run.range_limited += rng
        run.fallback_tasks = max(run.fallback_tasks, problem_for(ours).objective.fallback_tasks)
        assert np.all(np.abs(v) <= vel_box * (1 + 1e-9) + 1e-12) or not limits
        ours.integrate_inplace(v, DT)
        theirs.integrate_inplace(v_mink, DT)
    return run


def pen_tasks(robot: Robot, orientation_cost: float, axis_cost: float) -> list[mink.BaseTask]:
    pen = mink.FrameTask(PEN_SITE, "site", position_cost=1.0, orientation_cost=orientation_cost)
    posture = mink.PostureTask(robot.model, cost=1e-3)
    posture.set_target(robot.q_home)
    plane = PlaneTask(PEN_SITE, "site", cost=100.0)
    tasks: list[mink.BaseTask] = [pen, posture, plane]
    if axis_cost > 0:
        tasks.append(mink.AxisAlignTask(PEN_SITE, "site", axis=PEN_AXIS, cost=axis_cost))
    return tasks


def moving_targets(
    robot: Robot, tasks: Sequence[mink.BaseTask], radius: float, speed: float, turn: float
) -> Callable[[int], None]:
    """A circle of ``radius`` [m] at ``speed`` [m/s] around the home pen position, its plane tilting, the attitude
    target turning about z at ``turn`` [rad/s] and the axis target swinging."""
    p0, R0, _ = home_pose(robot)
    pen, _, plane = tasks[0], tasks[1], tasks[2]
    assert isinstance(pen, mink.FrameTask) and isinstance(plane, PlaneTask)
    axis = tasks[3] if len(tasks) > 3 else None
    z0 = R0 @ np.array(PEN_AXIS)

    def set_targets(k: int) -> None:
        t = k * DT
        a = speed / radius * t
        p = p0 + radius * np.array([math.cos(a) - 1.0, math.sin(a), 0.2 * math.sin(3 * a)])
        pen.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation_about_z(turn * t) @ R0), p))
        normal = np.array([0.05 * math.sin(a), 0.0, 1.0])
        plane.set_plane(p0, normal)
        plane.set_target(float(plane.normal @ (p - p0)))  # type: ignore[operator]
        if isinstance(axis, mink.AxisAlignTask):
            axis.set_target(z0 + np.array([0.1 * math.sin(2 * a), 0.05 * math.cos(a), 0.0]))

    return set_targets


def limits_of(robot: Robot, scale: float = 1.0) -> list[mink.Limit]:
    velocities = {n: scale * float(v) for n, v in zip(robot.joint_names, robot.velocity_limit, strict=True)}
    return [mink.ConfigurationLimit(robot.model), mink.VelocityLimit(robot.model, velocities)]


# -- long runs, both robots --------------------------------------------------------------------------------------


@pytest.mark.parametrize("robot_name", ["lab_arm", "ur5e"])
@pytest.mark.parametrize("orientation_cost", [0.0, 0.3])
def test_equal_to_mink_at_every_step_with_moving_targets(robot_name: str, orientation_cost: float) -> None:
    robot = Robot.load(robot_name)
    tasks = pen_tasks(robot, orientation_cost, axis_cost=1.0 if robot_name == "ur5e" else 0.0)
    # The attitude target turns only where the costs weigh it (with no orientation cost it stays put, stale).
    targets = moving_targets(robot, tasks, radius=0.03, speed=0.1, turn=0.5 if orientation_cost else 0.0)
    run = paired_run(robot, tasks, limits_of(robot, scale=0.5), targets)
    assert run.max_dv <= TOL, run
    assert 5 <= run.velocity_limited < STEPS, run  # half the joint speeds bind at some steps, not all
    assert run.fallback_tasks == 1  # the pen task, its attitude target not the pen's: mink's own assembly


@pytest.mark.parametrize("robot_name", ["lab_arm", "ur5e"])
def test_equal_to_mink_against_the_joint_range(robot_name: str) -> None:
    """The base joint starts 0.1 rad from its upper limit and the target swings on around the base."""
    robot = Robot.load(robot_name)
    tasks = pen_tasks(robot, 0.0, axis_cost=1.0 if robot_name == "ur5e" else 0.0)
    q0 = robot.q_home.copy()
    q0[0] = robot.q_upper[0] - 0.1
    configuration = mink.Configuration(robot.model)
    configuration.update(q0)
    pose = configuration.get_transform_frame_to_world(PEN_SITE, "site")
    p0, R0 = pose.translation(), pose.rotation().as_matrix()
    pen, plane = tasks[0], tasks[2]
    assert isinstance(pen, mink.FrameTask) and isinstance(plane, PlaneTask)
    plane.set_plane(p0, [0.0, 0.0, 1.0])
    if len(tasks) > 3:
        tasks[3].set_target(R0 @ np.array(PEN_AXIS))  # type: ignore[attr-defined]

    def set_targets(k: int) -> None:
        turn = rotation_about_z(0.6 * k * DT)  # 0.6 rad/s about the base: the base joint runs into its limit
        pen.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(R0), turn @ p0))

    run = paired_run(robot, tasks, limits_of(robot), set_targets, q0=q0)
    assert run.max_dv <= TOL, run
    assert run.range_limited >= 50, run


@pytest.mark.parametrize("robot_name", ["lab_arm", "ur5e"])
def test_project_ik_equals_mink_at_every_step(robot_name: str) -> None:
    """QPInverseKinematics.step (its fast path, the attitude target following the pen) against mink.solve_ik on
    the same tasks, each on its own q_r, for 2000 steps: no drift (a stale attitude target used to drift apart)."""
    robot = Robot.load(robot_name)
    settings = IKSettings(orientation_cost=0.0, axis_cost=1.0 if robot_name == "ur5e" else 0.0, plane_cost=100.0)
    ours, theirs = QPInverseKinematics(robot, settings), QPInverseKinematics(robot, settings)
    p0, _, _ = home_pose(robot)
    for ik in (ours, theirs):
        ik.set_plane(p0, [0.0, 0.0, 1.0])
    limited = 0
    max_dv = 0.0
    for k in range(2000):
        a = 3.0 * k * DT  # a 2 cm circle at 6 cm/s
        p = p0 + 0.02 * np.array([math.cos(a) - 1.0, math.sin(a), 0.0])
        point = ours.step(TaskState(p, np.zeros(3)), TaskState(p, np.zeros(3)), DT)
        assert ours.pen_path  # the pen QP, every step
        theirs.set_target(p)
        v = theirs.solve_mink(DT)
        theirs.configuration.integrate_inplace(v, DT)
        max_dv = max(max_dv, float(np.max(np.abs(point.dq - v))))
        limited += ours.bounds.active(point.dq * DT)[0]
    assert max_dv <= TOL
    np.testing.assert_allclose(ours.q, theirs.q, rtol=0, atol=1e-10)


# -- any task, any limit -----------------------------------------------------------------------------------------


def test_tasks_it_does_not_know_take_minks_own_assembly(lab_arm: Robot) -> None:
    """A centre-of-mass task, a damping task (a PostureTask subclass) and a kinetic-energy task (a dense Hessian)
    beside the recognised ones."""
    robot = lab_arm
    tasks = pen_tasks(robot, 0.0, 0.0)
    com = mink.ComTask(cost=0.5)
    configuration = mink.Configuration(robot.model)
    configuration.update(robot.q_home)
    com.set_target(configuration.data.subtree_com[1].copy())
    energy = mink.KineticEnergyRegularizationTask(cost=1e-4)
    energy.set_dt(DT)
    tasks += [com, mink.DampingTask(robot.model, cost=1e-3), energy]
    targets = moving_targets(robot, tasks[:3], radius=0.03, speed=0.1, turn=0.0)
    run = paired_run(robot, tasks, limits_of(robot, scale=0.5), targets)
    assert run.max_dv <= TOL, run
    assert run.fallback_tasks == 4, run  # pen (stale attitude), com, damping, energy
    assert run.velocity_limited >= 5, run


def test_default_limits_no_limits_and_equality_constraints(lab_arm: Robot) -> None:
    robot = lab_arm
    tasks = pen_tasks(robot, 0.0, 0.0)
    targets = moving_targets(robot, tasks, radius=0.03, speed=0.1, turn=0.0)
    configuration = mink.Configuration(robot.model)
    configuration.update(robot.q_home)
    plane = tasks[2]
    for k in range(50):
        targets(k)
        for limits, constraints in ((None, None), ([], None), (limits_of(robot), [plane])):
            v = solve_ik(configuration, tasks[:2], DT, "daqp", 1e-6, limits=limits, constraints=constraints)
            v_mink = mink.solve_ik(configuration, tasks[:2], DT, "daqp", 1e-6, limits=limits, constraints=constraints)
            np.testing.assert_allclose(v, v_mink, rtol=0, atol=TOL)
        configuration.integrate_inplace(v, DT)
    # The equality constraint holds: J Δq = −e for the plane task (the pen steps onto its target distance) [m].
    v = solve_ik(configuration, tasks[:2], DT, "daqp", 1e-6, limits=limits_of(robot), constraints=[plane])
    residual = plane.compute_jacobian(configuration) @ v * DT + plane.compute_error(configuration)
    assert abs(float(residual[0])) < 1e-12


@pytest.mark.parametrize("solver", ["quadprog", "proxqp"])
def test_other_solvers_and_solver_options_go_through_qpsolvers(lab_arm: Robot, solver: str) -> None:
    from fibo_qp.ik.box_qp import installed_solvers

    if solver not in installed_solvers():
        pytest.skip(f"{solver} is not installed")
    tasks = pen_tasks(lab_arm, 0.0, 0.0)
    moving_targets(lab_arm, tasks, radius=0.03, speed=0.1, turn=0.0)(10)
    configuration = mink.Configuration(lab_arm.model)
    configuration.update(lab_arm.q_home)
    limits = limits_of(lab_arm, 0.5)
    v = solve_ik(configuration, tasks, DT, solver, 1e-6, limits=limits)
    v_mink = mink.solve_ik(configuration, tasks, DT, solver, 1e-6, limits=limits)
    # [rad/s]: quadprog is exact; proxqp stops at its default tolerance, on a stacked or a box form alike
    np.testing.assert_allclose(v, v_mink, rtol=0, atol=TOL if solver == "quadprog" else 1e-4)
    # DAQP options are forwarded (through qpsolvers, as mink does)
    v = solve_ik(configuration, tasks, DT, "daqp", 1e-6, limits=limits, iter_limit=1000)
    np.testing.assert_allclose(v, mink.solve_ik(configuration, tasks, DT, "daqp", 1e-6, limits=limits), atol=TOL)


def test_errors_are_minks(lab_arm: Robot) -> None:
    tasks = pen_tasks(lab_arm, 0.0, 0.0)
    moving_targets(lab_arm, tasks, radius=0.03, speed=0.1, turn=0.0)(0)
    configuration = mink.Configuration(lab_arm.model)
    q = lab_arm.q_home.copy()
    q[0] = lab_arm.q_upper[0] + 0.2  # outside the range by more than a step at the velocity limit can mend
    configuration.update(q)
    with pytest.raises(NotWithinConfigurationLimits):
        solve_ik(configuration, tasks, DT, "daqp", safety_break=True)
    for solve in (solve_ik, mink.solve_ik):
        with pytest.raises(NoSolutionFound):
            solve(configuration, tasks, DT, "daqp", limits=limits_of(lab_arm))
