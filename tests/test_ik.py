"""QP inverse kinematics: convergence, limits, the plane task, equality with mink.solve_ik, errors."""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import pytest
from mink.exceptions import InvalidTarget, TargetNotSet, TaskDefinitionError
from support import cosine_line

from fibo_qp.errors import ConfigError, IKError
from fibo_qp.ik.box_qp import INF, BoxQP, installed_solvers
from fibo_qp.ik.limits import Bounds
from fibo_qp.ik.qp_ik import IKSettings, QPInverseKinematics
from fibo_qp.kinematics import ForwardKinematics, KinematicsServer
from fibo_qp.kinematics.server import AnalyticBackend
from fibo_qp.messages import TaskState
from fibo_qp.robot import Robot
from fibo_qp.tasks import PlaneTask

DT = 0.002  # control period [s]
CANVAS_POINT = np.array([0.19, -0.065, 0.0])  # defaults.yaml canvas origin [m]
CANVAS_NORMAL = np.array([0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def fk(lab_arm: Robot) -> ForwardKinematics:
    return ForwardKinematics(lab_arm)


def still(p: np.ndarray) -> TaskState:
    return TaskState(np.asarray(p, dtype=float), np.zeros(3))


# -- convergence -------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("posture_cost", "floor"), [(1e-3, 1e-5), (0.0, 1e-9)])
def test_static_target_reached_with_decreasing_error(
    lab_arm: Robot, fk: ForwardKinematics, posture_cost: float, floor: float
) -> None:
    # joint_3 must move 0.25 rad: 125 steps at 1 rad/s and dt = 2 ms; then the error drops to the posture task's
    # bias (~3 µm with posture_cost 1e-3) or to zero.
    q_target = lab_arm.q_home + np.array([0.2, -0.15, 0.25])
    p_target = fk.position(q_target)
    ik = QPInverseKinematics(lab_arm, IKSettings(posture_cost=posture_cost))
    errors = []
    for _ in range(130):
        ik.step(still(p_target), still(p_target), DT)
        errors.append(float(np.linalg.norm(fk.position(ik.q) - p_target)))
    errors_arr = np.array(errors)
    assert errors_arr[0] > 0.04  # the target is 4.4 cm away
    assert np.all(np.diff(errors_arr) <= 1e-12), "the pen error must not grow"
    assert errors_arr[-1] < floor
    assert ik.velocity_limited_steps >= 120


def test_lab_arm_config_reaches_a_point_near_full_stretch_within_the_proximity_tolerance(
    lab_arm: Robot, fk: ForwardKinematics
) -> None:
    """The lab arm's configured posture cost leaves the QP's reference within scheduler.epsilon of a still target
    near full stretch (the end of the 'p' of "fibo qp" in futural at 40 mm, which faulted with posture_cost 1e-3:
    the reference held 0.12 mm short, the proximity detector never fired)."""
    from fibo_qp.planning.prepare import setup

    config, robot, _ = setup(None, None)
    assert robot.joint_names == lab_arm.joint_names
    settings = IKSettings.from_mapping(config["ik"])
    epsilon = float(config["scheduler"]["epsilon"])
    target = np.array([0.20333333, 0.17976190, 0.0])
    ik = QPInverseKinematics(lab_arm, settings)
    for _ in range(3000):
        ik.step(still(target), still(target), DT)
    assert float(np.linalg.norm(fk.position(ik.q) - target)) < 0.1 * epsilon


# -- limits ------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("solver", installed_solvers())
@pytest.mark.parametrize("scale", [1.0, 0.5])
def test_velocity_limit_holds_when_the_target_demands_more(
    lab_arm: Robot, fk: ForwardKinematics, solver: str, scale: float
) -> None:
    limit = lab_arm.velocity_limit * scale  # [rad/s]
    ik = QPInverseKinematics(lab_arm, IKSettings(solver=solver, velocity_limit_scale=scale))
    far = still(fk.position(lab_arm.q_home) + np.array([0.05, 0.05, -0.03]))
    for _ in range(50):
        point = ik.step(far, far, DT)
        assert np.all(np.abs(point.dq) <= limit + 1e-6), (solver, point.dq)
        assert np.max(np.abs(point.dq) / limit) > 1.0 - 1e-6  # the limit binds: the target is 6 cm away
    assert ik.velocity_limited_steps == ik.steps == 50


def test_range_limit_holds_when_pushed_from_near_it(lab_arm: Robot, fk: ForwardKinematics) -> None:
    upper = lab_arm.q_upper[0]
    q0 = lab_arm.q_home.copy()
    q0[0] = upper - 0.02  # 20 mrad from joint_1's upper limit
    beyond = q0.copy()
    beyond[0] = upper + 0.3  # the pen target sits 0.3 rad past the limit
    target = still(fk.position(beyond))
    ik = QPInverseKinematics(lab_arm)
    ik.reset(q0)
    for _ in range(200):
        q_before = ik.q
        ik.step(target, target, DT)
        step = ik.q[0] - q_before[0]
        assert step <= 0.95 * (upper - q_before[0]) + 1e-12  # mink ConfigurationLimit, gain 0.95
        assert ik.q[0] <= upper
    assert ik.q[0] > upper - 1e-4  # pushed up against the limit
    assert ik.range_limited_steps > 100


# -- the plane task ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("plane_cost", "bound_mm"), [(100.0, 0.01), (0.0, None)])
def test_plane_task_keeps_the_pen_on_the_plane_when_velocity_limited(
    lab_arm: Robot, fk: ForwardKinematics, plane_cost: float, bound_mm: float | None
) -> None:
    # The in-plane target is 10 cm away: every step is velocity-limited. Measured: 0.002 mm off the plane with
    # plane_cost 100, 7.7 mm with the plane task's cost at 0.
    start, goal = np.array([0.2, -0.05, 0.0]), np.array([0.2, 0.05, 0.0])
    ik = QPInverseKinematics(lab_arm, IKSettings(plane_cost=plane_cost))
    ik.reset(AnalyticBackend(lab_arm).kin.ipk(start))
    ik.set_plane(CANVAS_POINT, CANVAS_NORMAL)
    heights = []
    for _ in range(300):
        ik.step(still(goal), still(goal), DT)
        heights.append(fk.position(ik.q)[2])
    off_mm = 1e3 * np.max(np.abs(heights))
    assert ik.velocity_limited_steps > 200
    if bound_mm is None:
        assert off_mm > 5.0, "without the plane task the pen leaves the plane (the test would not show anything)"
    else:
        assert off_mm < bound_mm
    assert np.linalg.norm(fk.position(ik.q) - goal) < 2e-5  # and the target is reached (posture bias ~9 µm)


def test_plane_task_error_and_jacobian_match_finite_differences(lab_arm: Robot, fk: ForwardKinematics) -> None:
    rng = np.random.default_rng(7)
    configuration = mink.Configuration(lab_arm.model)
    task = PlaneTask("pen_tip", "site", cost=3.0)
    h = 1e-6
    for _ in range(20):
        normal = rng.normal(size=3)
        point = rng.uniform(-0.2, 0.2, size=3)
        target = float(rng.uniform(-0.05, 0.05))
        task.set_plane(point, normal)
        task.set_target(target)
        q = rng.uniform(lab_arm.q_lower, lab_arm.q_upper)
        configuration.update(q)
        n = normal / np.linalg.norm(normal)
        e = task.compute_error(configuration)
        assert e.shape == (1,)
        assert e[0] == pytest.approx(n @ (fk.position(q) - point) - target, abs=1e-12)
        jac = task.compute_jacobian(configuration)
        assert jac.shape == (1, lab_arm.model.nv)
        fd = np.zeros_like(jac)
        for i in range(lab_arm.model.nv):
            configuration.update(q + h * np.eye(lab_arm.model.nv)[i])
            fd[0, i] = (task.compute_error(configuration)[0] - e[0]) / h
        np.testing.assert_allclose(jac, fd, atol=1e-5)


def test_plane_task_checks_its_inputs() -> None:
    with pytest.raises(TaskDefinitionError) as info:
        PlaneTask("pen_tip", "site", cost=[1.0, 2.0])
    assert str(info.value) == "PlaneTask cost must be a scalar or a vector of shape (1,), got shape (2,)"
    with pytest.raises(TaskDefinitionError) as info:
        PlaneTask("pen_tip", "site", cost=-1.0)
    assert str(info.value) == "PlaneTask cost must be >= 0, got -1.0"
    with pytest.raises(TaskDefinitionError) as info:
        PlaneTask("pen_tip", "joint", cost=1.0)
    assert str(info.value) == "PlaneTask frame_type must be one of ('body', 'geom', 'site'), got 'joint'"
    task = PlaneTask("pen_tip", "site", cost=1.0)
    with pytest.raises(InvalidTarget) as info:
        task.set_plane([0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert str(info.value) == "PlaneTask normal must not be zero"
    with pytest.raises(TargetNotSet):
        task.compute_error(mink.Configuration(Robot.load("lab_arm").model))


# -- the fast QP is mink's QP ------------------------------------------------------------------------------------


def random_case(ik: QPInverseKinematics, fk: ForwardKinematics, rng: np.random.Generator, kind: str) -> None:
    """Put ``ik`` in a random state with targets that make the velocity or the range limit active, or neither."""
    robot = ik.robot
    q = rng.uniform(robot.q_lower + 0.3, robot.q_upper - 0.3)
    push = rng.normal(size=3)
    if kind == "range":
        j = int(rng.integers(3))
        q[j] = robot.q_upper[j] - rng.uniform(1e-4, 1e-3)
        push = np.zeros(3)
        push[j] = 0.3
    ik.reset(q)
    ik.posture_task.set_cost(rng.choice([0.0, 1e-3, 0.1]))
    ik.pen_task.set_position_cost(rng.uniform(0.5, 5.0))
    ik.pen_task.set_orientation_cost(rng.choice([0.0, 0.3]))
    if kind == "free":  # a 10 µm move (only a strong posture pull may hit a limit)
        target = fk.position(q) + 1e-5 * rng.normal(size=3)
    else:  # the pen where a 0.05 rad joint move would put it: 25 steps at 1 rad/s
        target = fk.position(q + 0.05 * push / np.linalg.norm(push))
    ik.clear_plane()
    if rng.random() < 0.5:
        ik.plane_task.set_cost(rng.choice([1.0, 100.0]))
        ik.set_plane(fk.position(q) + rng.normal(scale=0.01, size=3), rng.normal(size=3))
    ik.set_target(target)


@pytest.mark.parametrize("damping", [1e-6, 1e-3])
def test_fast_step_equals_mink_solve_ik(lab_arm: Robot, fk: ForwardKinematics, damping: float) -> None:
    rng = np.random.default_rng(11)
    ik = QPInverseKinematics(lab_arm, IKSettings(damping=damping))
    kinds = ["free", "velocity", "range"] * 40
    for kind in kinds:
        random_case(ik, fk, rng, kind)
        v_fast = ik.solve(DT)
        assert ik.pen_path  # the pen QP (tests/test_pen_qp.py compares it with the general path)
        v_mink = ik.solve_mink(DT)
        np.testing.assert_allclose(v_fast, v_mink, rtol=0, atol=1e-8, err_msg=kind)
    # The cases did exercise both limits.
    assert ik.velocity_limited_steps >= 60
    assert ik.range_limited_steps >= 30


def test_generic_path_equals_mink_solve_ik(lab_arm: Robot, fk: ForwardKinematics) -> None:
    """A held pen attitude, per-axis costs, task gains or LM damping take the path that calls the tasks."""
    rng = np.random.default_rng(12)
    ik = QPInverseKinematics(lab_arm)
    for i in range(40):
        random_case(ik, fk, rng, ["free", "velocity", "range"][i % 3])
        ik.pen_task.lm_damping = 0.5 if i % 4 == 0 else 0.0
        ik.plane_task.gain = 0.7 if i % 4 == 1 else 1.0
        if i % 2:
            ik.hold_attitude(np.eye(3))
            ik.pen_task.set_orientation_cost(0.2)
        else:
            ik.hold_attitude(None)
            ik.pen_task.set_position_cost([1.0, 2.0, 0.5])
        ik.set_target(ik.pen_task.transform_target_to_world.wxyz_xyz[4:].copy())  # type: ignore[union-attr]
        v = ik.solve(DT)
        assert not ik.pen_path
        assert ik._problem.objective.fallback_tasks == 1  # the pen task, by mink's own assembly
        np.testing.assert_allclose(v, ik.solve_mink(DT), rtol=0, atol=1e-8)


def test_objective_and_bounds_equal_minks(lab_arm: Robot, fk: ForwardKinematics) -> None:
    """H, f and the boxes against mink.build_ik, term by term."""
    rng = np.random.default_rng(13)
    ik = QPInverseKinematics(lab_arm)
    qp = BoxQP(3)
    for kind in ["free", "velocity", "range"] * 10:
        random_case(ik, fk, rng, kind)
        problem = mink.build_ik(ik.configuration, ik.tasks, DT, damping=1e-6, limits=ik.limits)
        ik._problem.build(qp, ik.tasks, DT, 1e-6, ik.limits)
        assert ik._problem.objective.fallback_tasks == 0
        np.testing.assert_allclose(qp.H, problem.P, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(qp.f, problem.q, rtol=1e-12, atol=1e-14)
        assert problem.G is not None and problem.h is not None and qp.G is None
        assert_same_box(problem.G, problem.h, qp.lb, qp.ub)


def assert_same_box(G: np.ndarray, h: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> None:
    """mink's stacked rows ±e_jᵀ Δq <= h_i, against the box lb <= Δq <= ub."""
    assert np.all(np.count_nonzero(G, axis=1) == 1)
    for j in range(G.shape[1]):
        upper, lower = h[G[:, j] > 0], -h[G[:, j] < 0]
        # the same float operations as mink: equal to the bit
        assert ub[j] == (upper.min() if upper.size else INF)
        assert lb[j] == (lower.max() if lower.size else -INF)


def test_bounds_with_an_unlimited_joint(lab_arm: Robot) -> None:
    spec = mujoco.MjSpec.from_file(str(lab_arm.scene_path))
    spec.joint("joint_1").limited = mujoco.mjtLimited.mjLIMITED_FALSE
    model = spec.compile()
    range_limit = mink.ConfigurationLimit(model)
    velocity_limit = mink.VelocityLimit(model, {"joint_2": 1.0, "joint_3": 0.5})  # joint_1: no velocity limit
    bounds = Bounds(model)
    configuration = mink.Configuration(model)
    qp = BoxQP(3)
    rng = np.random.default_rng(15)
    for _ in range(20):
        q = rng.uniform(-3.0, 3.0, size=3)
        configuration.update(q)
        bounds.assemble(configuration, [range_limit, velocity_limit], DT, qp)
        G = np.vstack([lim.compute_qp_inequalities(configuration, DT).G for lim in (range_limit, velocity_limit)])
        h = np.hstack([lim.compute_qp_inequalities(configuration, DT).h for lim in (range_limit, velocity_limit)])
        assert_same_box(G, h, qp.lb, qp.ub)
        assert qp.ub[0] == INF and qp.lb[0] == -INF and qp.G is None
        # The range box alone (planning steps): the range limit's own rows.
        bounds.assemble(configuration, [range_limit], DT, qp)
        limit = range_limit.compute_qp_inequalities(configuration, DT)
        assert_same_box(limit.G, limit.h, qp.lb, qp.ub)


@pytest.mark.parametrize("solver", [s for s in installed_solvers() if s != "daqp"])
def test_other_solvers_agree_with_daqp(lab_arm: Robot, fk: ForwardKinematics, solver: str) -> None:
    rng = np.random.default_rng(14)
    ik = QPInverseKinematics(lab_arm)
    other = QPInverseKinematics(lab_arm, IKSettings(solver=solver))
    for kind in ["free", "velocity", "range"] * 5:
        state = rng.bit_generator.state
        random_case(ik, fk, rng, kind)
        rng.bit_generator.state = state
        random_case(other, fk, rng, kind)
        # [rad/s]: quadprog is an exact active-set solver like daqp; proxqp lands within ~2e-6 rad/s and osqp
        # (ADMM, no polishing) within ~2e-5 rad/s, i.e. 4e-8 rad per step.
        tol = {"quadprog": 1e-8, "proxqp": 1e-5, "osqp": 1e-4}.get(solver, 1e-5)
        np.testing.assert_allclose(other.solve(DT), ik.solve(DT), rtol=0, atol=tol)


# -- following a moving reference --------------------------------------------------------------------------------


@pytest.mark.parametrize(("posture_cost", "q_tol", "p_tol"), [(1e-3, 5e-4, 3e-5), (0.0, 1e-5, 1e-6)])
def test_follows_a_moving_reference_like_the_analytic_backend(
    lab_arm: Robot, fk: ForwardKinematics, posture_cost: float, q_tol: float, p_tol: float
) -> None:
    # An 11.7 cm line on the canvas in 1.5 s (peak 0.12 m/s, joints up to 0.56 rad/s: no limit binds).
    # Measured: 3.6e-4 rad / 0.023 mm from IPK with posture_cost 1e-3 (the posture task's bias), 1.7e-6 rad /
    # 0.2 µm without it.
    p0, p1 = np.array([0.19, -0.06, 0.0]), np.array([0.23, 0.05, 0.0])
    duration = 1.5
    ref = cosine_line(p0, p1, duration)
    analytic = AnalyticBackend(lab_arm)
    ik = QPInverseKinematics(lab_arm, IKSettings(posture_cost=posture_cost))
    ik.set_plane(CANVAS_POINT, CANVAS_NORMAL)
    ik.reset(analytic.kin.ipk(p0))
    q_err = p_err = dq_err = 0.0
    for k in range(int(duration / DT) + 50):
        t = k * DT
        point = ik.step(ref(t), ref(t + DT), DT)
        expected = analytic.step(ref(t), ref(t + DT), DT)
        q_err = max(q_err, float(np.max(np.abs(point.q - expected.q))))
        p_err = max(p_err, float(np.linalg.norm(fk.position(point.q) - ref(t).p)))
        if posture_cost == 0.0:
            # Δq/dt is the mean velocity over the step: compare with IVK at its middle.
            mid = ref(t + DT / 2)
            dq_mid = analytic.kin.ivk(analytic.kin.ipk(mid.p), mid.dp).dq
            dq_err = max(dq_err, float(np.max(np.abs(point.dq - dq_mid))))
    assert q_err < q_tol
    assert p_err < p_tol
    assert dq_err < 1e-5  # [rad/s]
    assert ik.velocity_limited_steps == 0


def test_plugs_into_the_kinematics_server(lab_arm: Robot, fk: ForwardKinematics) -> None:
    ik = QPInverseKinematics(lab_arm, IKSettings(posture_cost=0.0))
    server = KinematicsServer(lab_arm, "inverse", backend=ik, dt=DT)
    target = fk.position(lab_arm.q_home) + np.array([0.0, 1e-4, 0.0])
    first = server.map_inverse(still(target))
    np.testing.assert_allclose(first.q, lab_arm.q_home, atol=1e-15)  # q_r before the step
    second = server.map_inverse(still(target))
    # One linearised step leaves a second-order error (~3e-8 m for 0.1 mm); the next one removes it but for the
    # damping's share (~1e-4 of it).
    assert 1e-10 < np.linalg.norm(fk.position(second.q) - target) < 1e-7
    third = server.map_inverse(still(target))
    assert np.linalg.norm(fk.position(third.q) - target) < 1e-11


# -- errors ------------------------------------------------------------------------------------------------------


def test_unknown_solver_is_a_config_error() -> None:
    with pytest.raises(ConfigError) as info:
        IKSettings(solver="gurobi")
    assert str(info.value) == (
        f"ik.solver: unknown or not installed QP solver 'gurobi'; installed solvers: "
        f"{', '.join(installed_solvers())} (choose one of them, or install one: pip install 'fibo_qp[solvers]')"
    )
    assert "daqp" in installed_solvers()


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"plane_cost": -1.0}, "ik.plane_cost: must be a number >= 0, got -1.0"),
        ({"position_cost": "1"}, "ik.position_cost: must be a number >= 0, got '1'"),
        ({"damping": True}, "ik.damping: must be a number >= 0, got True"),
        ({"velocity_limit_scale": 1.5}, "ik.velocity_limit_scale: must be a number in (0, 1], got 1.5"),
        ({"velocity_limit_scale": 0}, "ik.velocity_limit_scale: must be a number in (0, 1], got 0"),
        (
            {"gain": 1.0},
            "ik.gain: unknown key; allowed keys: axis_cost, backend, branch, damping, orientation_cost, "
            "plane_cost, position_cost, posture_cost, solver, velocity_limit_scale",
        ),
    ],
)
def test_bad_settings_are_config_errors(values: dict[str, object], message: str) -> None:
    with pytest.raises(ConfigError) as info:
        IKSettings.from_mapping(values)
    assert str(info.value) == message


def test_settings_from_the_config_section() -> None:
    settings = IKSettings.from_mapping({"backend": "qp", "branch": "up", "solver": "daqp", "plane_cost": 50})
    assert settings == IKSettings(plane_cost=50.0)


@pytest.mark.parametrize("solver", installed_solvers())
def test_infeasible_qp_raises_ik_error(lab_arm: Robot, fk: ForwardKinematics, solver: str) -> None:
    # q_r 0.1 rad beyond joint_1's upper limit: the range limit asks for Δq <= −0.095 rad, the velocity limit
    # allows no less than −0.002 rad.
    ik = QPInverseKinematics(lab_arm, IKSettings(solver=solver))
    q = lab_arm.q_home.copy()
    q[0] = lab_arm.q_upper[0] + 0.1
    ik.reset(q)
    target = fk.position(lab_arm.q_home)
    with pytest.raises(IKError) as info:
        ik.step(still(target), still(target), DT)
    error = info.value
    np.testing.assert_array_equal(error.q, q)
    np.testing.assert_array_equal(error.target, target)
    expected_status = "daqp exitflag -1 (infeasible)" if solver == "daqp" else f"{solver}: no solution found"
    assert error.status.startswith(expected_status)
    assert ik.last_status == error.status
    assert "joint 'joint_1': the limits ask for -0.002 <= Δq <= -0.095 rad, which is empty" in str(error)
    np.testing.assert_array_equal(ik.q, q)  # q_r is left where it was
