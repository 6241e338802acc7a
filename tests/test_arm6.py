"""The 6-joint arm (models/ur5e): its model, the pen axis task, the numeric IK and its sampler, drawing end to end."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import mink
import mujoco
import numpy as np
import pytest
from support import cosine_line

from fibo_qp.analysis.report import build_report
from fibo_qp.canvas import Canvas
from fibo_qp.config import DEFAULTS_PATH, merge, read_yaml
from fibo_qp.errors import ModelError, ReachabilityError
from fibo_qp.ik.box_qp import BoxQP
from fibo_qp.ik.qp_ik import PEN_AXIS, IKSettings, QPInverseKinematics
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.kinematics.numeric import NumericIK, pen_axis_errors
from fibo_qp.messages import TaskState
from fibo_qp.paths.chain import PathChain
from fibo_qp.paths.segments import Arc, Line
from fibo_qp.planning.prepare import Job, prepare
from fibo_qp.record.trace import Trace
from fibo_qp.robot import Robot
from fibo_qp.sim.runner import simulate as run
from fibo_qp.timing.linear import TimingSettings, path_grid

DT = 0.002  # control period [s]
TABLE = np.array([0.0, 0.0, 1.0])  # the folder config's canvas normal
TILT_30 = np.array([-math.sin(math.pi / 6), 0.0, math.cos(math.pi / 6)])  # a plane tilted 30° toward the base
WALL = np.array([-1.0, 0.0, 0.0])  # a wall in front of the arm, facing it


@pytest.fixture(scope="module")
def ur5e() -> Robot:
    return Robot.load("ur5e")


@pytest.fixture(scope="module")
def settings() -> IKSettings:
    """The ``ik`` section the arm draws with: the packaged defaults under its folder's config.yaml."""
    section = merge(read_yaml(DEFAULTS_PATH)["ik"], read_yaml(Robot.load("ur5e").config_path)["ik"])
    return IKSettings.from_mapping(section)


@pytest.fixture(scope="module")
def fk(ur5e: Robot) -> ForwardKinematics:
    return ForwardKinematics(ur5e)


def axis_of(robot: Robot, data: mujoco.MjData) -> np.ndarray:
    """The pen axis (world) at ``data``'s kinematics."""
    return data.site_xmat[robot.pen_site_id].reshape(3, 3) @ np.array(PEN_AXIS)


# -- the model ---------------------------------------------------------------------------------------------------


def test_model_joints_limits_and_pen(ur5e: Robot, fk: ForwardKinematics) -> None:
    assert ur5e.joint_names == ["shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3"]
    np.testing.assert_allclose(ur5e.velocity_limit, math.pi, rtol=1e-8)  # the UR5e's 180°/s
    np.testing.assert_allclose(ur5e.q_upper, [2 * math.pi, 2 * math.pi, math.pi, *[2 * math.pi] * 3], rtol=1e-8)
    assert ur5e.model.opt.timestep == 0.0005
    # UR5e proportions: shoulder height, upper arm, forearm, wrist offsets, with the pen 0.1 m past the flange.
    model, data = ur5e.model, mujoco.MjData(ur5e.model)
    data.qpos[:] = 0.0
    mujoco.mj_kinematics(model, data)
    np.testing.assert_allclose(data.xpos[model.body("shoulder_link").id], [0, 0, 0.1625], atol=1e-12)
    np.testing.assert_allclose(
        data.site_xpos[ur5e.pen_site_id], [0.425 + 0.3922, 0.1333 + 0.0996 + 0.1, 0.1625 - 0.0997]
    )
    # The pen_tip site's z axis is the pen axis: from the flange to the tip.
    flange = data.xpos[model.body("pen").id]
    axis = data.site_xpos[ur5e.pen_site_id] - flange
    np.testing.assert_allclose(axis_of(ur5e, data), axis / np.linalg.norm(axis), atol=1e-12)
    # Home: the pen points down, above the folder config's table canvas, away from singularities.
    assert pen_axis_errors(ur5e, ur5e.q_home[None], TABLE)[0] < 1e-3
    jac = np.zeros((6, model.nv))
    data.qpos[:] = ur5e.q_home
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_jacSite(model, data, jac[:3], jac[3:], ur5e.pen_site_id)
    assert np.linalg.svd(jac, compute_uv=False).min() > 0.2  # [m/rad or rad/rad]: 0.25
    canvas_cfg = merge(read_yaml(DEFAULTS_PATH)["canvas"], read_yaml(ur5e.config_path)["canvas"])
    canvas = Canvas.from_config(canvas_cfg, str(ur5e.config_path))
    assert 0.10 < canvas.distance(fk.position(ur5e.q_home)) < 0.2


def test_analytic_ik_refuses_it(ur5e: Robot) -> None:
    with pytest.raises(ModelError, match=r"robot 'ur5e': the analytic IK supports only .*; use --ik qp"):
        AnalyticKinematics(ur5e)


def test_clamped_velocity_actuators_stay_stable() -> None:
    """A step to full speed clamps every actuator's force for tens of steps; the joints settle without chatter."""
    robot = Robot.load("ur5e")
    model = robot.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    clamped = np.zeros(robot.nq, dtype=int)
    qvel = []
    for _ in range(round(0.3 / model.opt.timestep)):
        data.ctrl[robot.actuator_ids] = robot.velocity_limit
        mujoco.mj_step(model, data)
        clamped += np.abs(data.actuator_force) >= model.actuator_forcerange[:, 1] - 1e-9
        qvel.append(data.qvel.copy())
    v = np.array(qvel)
    assert np.all(clamped >= 15)  # the force limit did bind
    flips = (np.diff(np.sign(np.diff(v, axis=0)), axis=0) != 0).sum(axis=0)
    assert flips.max() <= 8, flips  # (at kv·dt/I ≈ 3 the wrists reverse their acceleration dozens of times)
    np.testing.assert_allclose(v[-1], robot.velocity_limit, atol=0.05)  # [rad/s]
    assert all(w.number == 0 for w in data.warning)


def test_velocity_actuators_hold_still_under_gravity() -> None:
    """Gravity is compensated (the UR's controller does it): a zero command holds the arm where it is."""
    robot = Robot.load("ur5e")
    model = robot.model
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(round(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    np.testing.assert_allclose(data.qpos, robot.q_home, atol=1e-9)


# -- the pen axis task -------------------------------------------------------------------------------------------


def test_axis_task_jacobian_matches_finite_differences(ur5e: Robot) -> None:
    rng = np.random.default_rng(3)
    configuration = mink.Configuration(ur5e.model)
    task = mink.AxisAlignTask("pen_tip", "site", axis=PEN_AXIS, cost=1.0)
    h = 1e-6  # [rad]
    for _ in range(10):
        q = rng.uniform(-math.pi, math.pi, ur5e.nq)
        task.set_target(rng.normal(size=3))
        configuration.update(q)
        jac = task.compute_jacobian(configuration)
        fd = np.zeros_like(jac)
        for j in range(ur5e.nq):
            dq = np.zeros(ur5e.nq)
            dq[j] = h
            configuration.update(q + dq)
            e_plus = task.compute_error(configuration)
            configuration.update(q - dq)
            fd[:, j] = (e_plus - task.compute_error(configuration)) / (2 * h)
        np.testing.assert_allclose(jac, fd, atol=1e-8)
        # e = a − Rᵀt: zero when the pen axis is along the target, of norm 2·sin(θ/2) at an angle θ.
        configuration.update(q)
        target = task.target_dir
        assert target is not None
        angle = math.acos(np.clip(axis_of(ur5e, configuration.data) @ target, -1, 1))
        assert np.linalg.norm(task.compute_error(configuration)) == pytest.approx(2 * math.sin(angle / 2))


def random_axis_case(ik: QPInverseKinematics, fk: ForwardKinematics, rng: np.random.Generator) -> None:
    robot = ik.robot
    q = rng.uniform(robot.q_lower / 2, robot.q_upper / 2)
    ik.reset(q)
    ik.pen_task.set_position_cost(rng.uniform(0.5, 5.0))
    ik.pen_task.set_orientation_cost(rng.choice([0.0, 0.3]))
    ik.axis_task.set_cost(rng.choice([0.1, 1.0, 10.0]))
    ik.posture_task.set_cost(rng.choice([0.0, 1e-3]))
    ik.configuration.update()
    axis = axis_of(robot, ik.configuration.data)
    normal = rng.normal(size=3) if rng.random() < 0.3 else -axis + 0.002 * rng.normal(size=3)  # far, or ~0.2° off
    if rng.random() < 0.5:
        ik.set_plane(fk.position(q) + rng.normal(scale=0.01, size=3), normal)
    else:
        ik.clear_plane()
        ik.set_pen_axis(-normal)
    ik.set_target(fk.position(q + 0.002 * rng.normal(size=robot.nq)))  # some steps at the velocity limit


def test_fast_objective_with_the_axis_task_equals_minks(ur5e: Robot, fk: ForwardKinematics) -> None:
    rng = np.random.default_rng(5)
    ik = QPInverseKinematics(ur5e, IKSettings(axis_cost=1.0))
    qp = BoxQP(ur5e.model.nv)
    limited = 0
    for _ in range(30):
        random_axis_case(ik, fk, rng)
        assert ik.axis_on and ik.axis_task in ik.tasks
        problem = mink.build_ik(ik.configuration, ik.tasks, DT, damping=1e-6, limits=ik.limits)
        ik._problem.build(qp, ik.tasks, DT, 1e-6, ik.limits)
        assert ik._problem.objective.fallback_tasks == 0  # every task by the fast path
        np.testing.assert_allclose(qp.H, problem.P, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(qp.f, problem.q, rtol=1e-10, atol=1e-12)
        v = ik.solve(DT)
        assert ik.pen_path
        velocity_limited, _ = ik.bounds.active(v * DT)
        limited += velocity_limited
        # [rad/s]; at a velocity bound mink's stacked form lands within ~1e-7 of it
        np.testing.assert_allclose(v, ik.solve_mink(DT), rtol=0, atol=1e-7 if velocity_limited else 1e-9)
    assert 5 <= limited <= 25


def test_axis_task_off_for_the_lab_arm(lab_arm: Robot) -> None:
    section = merge(read_yaml(DEFAULTS_PATH)["ik"], read_yaml(lab_arm.config_path).get("ik", {}))
    ik = QPInverseKinematics(lab_arm, IKSettings.from_mapping(section))
    ik.set_plane([0.19, 0.0, 0.0], [0.0, 0.0, 1.0])
    assert not ik.axis_on and ik.axis_task not in ik.tasks


@pytest.mark.parametrize("normal", [TILT_30, WALL], ids=["tilted", "wall"])
def test_qp_holds_the_pen_axis_while_tracking_a_line(
    ur5e: Robot, fk: ForwardKinematics, settings: IKSettings, normal: np.ndarray
) -> None:
    """No simulation: the QP's own q_r along a 6 cm line drawn in 0.6 s on the plane."""
    p0 = np.array([0.50, 0.03, 0.20]) if normal is WALL else np.array([0.45, 0.03, 0.05])
    v = np.cross(normal, [0.0, 1.0, 0.0])
    line = cosine_line(p0, p0 + 0.05 * np.array([0.0, 1.0, 0.0]) + 0.03 * v, 0.6)
    q0 = NumericIK(ur5e, settings, normal, p0).solve(p0, ur5e.q_home)
    ik = QPInverseKinematics(ur5e, settings)
    ik.set_plane(p0, normal)
    ik.reset(q0)
    q_rows, errors = [], []
    for k in range(round(0.7 / DT)):
        point = ik.step(line(k * DT), line((k + 1) * DT), DT)
        q_rows.append(point.q)
        errors.append(np.linalg.norm(fk.position(point.q) - line(k * DT).p))
    axis_err = pen_axis_errors(ur5e, np.array(q_rows), normal)
    assert axis_err.max() <= 2.0  # [deg] the budget; in fact ~1e-4°
    assert axis_err.max() <= 0.01
    assert max(errors) <= 1e-5  # [m]
    assert ik.velocity_limited_steps == 0


def test_axis_task_turns_the_pen_to_the_normal(ur5e: Robot, fk: ForwardKinematics, settings: IKSettings) -> None:
    """From home (pen down) toward a wall: the axis task turns the pen 90° while it stays put; without it, not."""
    p = fk.position(ur5e.q_home)
    for cost, expected in ((settings.axis_cost, 0.0), (0.0, 90.0)):
        ik = QPInverseKinematics(ur5e, dataclasses.replace(settings, axis_cost=cost))
        ik.set_plane(p, WALL)
        for _ in range(round(1.0 / DT)):
            ik.step(TaskState(p, np.zeros(3)), TaskState(p, np.zeros(3)), DT)
        assert pen_axis_errors(ur5e, ik.q[None], WALL)[0] == pytest.approx(expected, abs=0.01)
        assert np.linalg.norm(fk.position(ik.q) - p) < 1e-5


# -- numeric inverse kinematics and the joint-path sampler ---------------------------------------------------------


@pytest.mark.parametrize("normal", [TABLE, TILT_30, WALL], ids=["table", "tilted", "wall"])
def test_numeric_ik_round_trip(ur5e: Robot, fk: ForwardKinematics, settings: IKSettings, normal: np.ndarray) -> None:
    rng = np.random.default_rng(7)
    centre = np.array([0.50, 0.05, 0.25]) if normal is WALL else np.array([0.47, 0.08, 0.03])
    nik = NumericIK(ur5e, settings, normal, centre)
    q = ur5e.q_home
    for _ in range(10):
        p = centre + rng.uniform(-0.08, 0.08, 3) * (1 - np.abs(normal))  # in the plane
        q = nik.solve(p, q)
        assert np.linalg.norm(fk.position(q) - p) <= 1e-6  # [m]; in fact ~1e-15
        assert pen_axis_errors(ur5e, q[None], normal)[0] <= 1e-4  # [deg]
        assert np.all(q >= ur5e.q_lower) and np.all(q <= ur5e.q_upper)
        # The same point from a seed nearby: the same solution (the sampler's finite differences rely on it).
        np.testing.assert_allclose(nik.solve(p, q + 1e-3 * rng.normal(size=ur5e.nq)), q, atol=1e-9)


def test_numeric_ik_sits_where_the_control_qp_settles(ur5e: Robot, settings: IKSettings) -> None:
    """The converged solution is the control-tick QP's fixed point, up to the posture task's bias (~1e-6 rad)."""
    p = np.array([0.46, 0.1, 0.01])
    q = NumericIK(ur5e, settings, TABLE, p).solve(p, ur5e.q_home)
    ik = QPInverseKinematics(ur5e, settings)
    ik.set_plane(p, TABLE)
    ik.reset(ur5e.q_home)
    for _ in range(round(2.0 / DT)):
        ik.step(TaskState(p, np.zeros(3)), TaskState(p, np.zeros(3)), DT)
    np.testing.assert_allclose(ik.q, q, atol=1e-5)


def test_numeric_ik_out_of_reach_says_where_and_how_far(ur5e: Robot, settings: IKSettings) -> None:
    nik = NumericIK(ur5e, settings, TABLE, np.zeros(3))
    with pytest.raises(ReachabilityError) as info:
        nik.solve([1.2, 0.1, 0.0], ur5e.q_home)
    message = str(info.value)
    assert message.startswith("pen position [1.2000, 0.1000, 0.0000] m: the arm gets no closer than ")
    assert "mm to it with its joints in range (its pen axis then" in message
    assert 0.2 < info.value.distance < 0.4  # [m]: the arm reaches ~0.9 m of the 1.2 m


def chain() -> PathChain:
    """A line, then a tangent quarter arc (its curvature jumps at the join), on the tilted plane."""
    u = np.array([0.0, 1.0, 0.0])
    v = np.cross(TILT_30, u)
    o = np.array([0.45, 0.02, 0.05])
    r = 0.015
    line = Line(o, o + 0.03 * u)
    c = o + 0.03 * u + r * v
    arc = Arc(line.end, c + r * (math.sin(math.pi / 4) * u - math.cos(math.pi / 4) * v), c + r * u)
    return PathChain([line, arc])


def jacobians(robot: Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pen position and rotation Jacobians (world) [m/rad], [rad/rad], each (3, n)."""
    data = mujoco.MjData(robot.model)
    data.qpos[:] = q
    mujoco.mj_kinematics(robot.model, data)
    mujoco.mj_comPos(robot.model, data)
    jp, jr = np.zeros((3, robot.nq)), np.zeros((3, robot.nq))
    mujoco.mj_jacSite(robot.model, data, jp, jr, robot.pen_site_id)
    return jp, jr


def test_sampler_derivatives(ur5e: Robot, settings: IKSettings) -> None:
    path = chain()
    grid = path_grid(path, TimingSettings.default())
    nik = NumericIK(ur5e, settings, TILT_30, path.point(0.0))
    smp = nik.sample_joint_path(path, grid, ur5e.q_home)
    assert smp.q.shape == (len(grid), 6) and np.array_equal(smp.s, grid)
    np.testing.assert_allclose(smp.dp_norm, path.length, rtol=1e-9)
    h = 1e-6  # [rad] directional step of the Jacobian
    curvature = max(float(np.linalg.norm(path.d2(s))) for s in grid)  # |p″| [m]
    for k, s in enumerate(grid):
        q, dq, d2q = smp.q[k], smp.dq[k], smp.d2q[k]
        jp, jr = jacobians(ur5e, q)
        # The pen follows the path, p(q(s)) = p(s): J q′ = p′ and J q″ + (dJ/ds) q′ = p″ ...
        np.testing.assert_allclose(jp @ dq, path.d1(s), atol=2e-5 * path.length)  # [m]; ~1e-5 one-sided
        djp = (jacobians(ur5e, q + h * dq)[0] - jacobians(ur5e, q - h * dq)[0]) / (2 * h)
        np.testing.assert_allclose(jp @ d2q + djp @ dq, path.d2(s), atol=1e-4 * curvature)  # [m]
        # ... and its axis stays along −n: no rotation about any axis across it.
        z = -TILT_30
        np.testing.assert_allclose(np.cross(z, jr @ dq), 0.0, atol=1e-6)  # [rad]
    # q′ and q″ against finite differences of the sampled q(s) itself, inside each smooth piece.
    join = path.breaks[1]
    for lo, hi in ((0.0, join), (join, 1.0)):
        sel = (grid >= lo) & (grid < hi - 1e-6)
        s, q = grid[sel], smp.q[sel]
        fd1 = np.gradient(q, s, axis=0)
        fd2 = np.gradient(smp.dq[sel], s, axis=0)
        ds = float(np.max(np.diff(s)))
        # np.gradient's own error is O(ds²) (ds ≈ 0.01 here): ~3e-5 on q′, ~1e-4 on q″ (|q′| ≈ 0.2, |q″| ≈ 0.7)
        np.testing.assert_allclose(smp.dq[sel][1:-1], fd1[1:-1], atol=2 * ds**2 * np.abs(smp.d2q).max())
        np.testing.assert_allclose(smp.d2q[sel][2:-2], fd2[2:-2], atol=1e-3 * np.abs(smp.d2q).max())
    # At the join, q′ is continuous and q″ jumps with the arc's curvature (one-sided differences on each side).
    left, right = np.flatnonzero(grid < join)[-1], np.flatnonzero(grid >= join)[0]
    assert grid[right] - grid[left] < 1e-8
    np.testing.assert_allclose(smp.dq[left], smp.dq[right], atol=1e-5)  # one-sided: ~2e-6
    jump = np.linalg.norm(path.d2(grid[right]) - path.d2(grid[left]))  # [m]
    sigma_max = np.linalg.svd(jacobians(ur5e, smp.q[right])[0], compute_uv=False).max()
    assert np.linalg.norm(smp.d2q[right] - smp.d2q[left]) > 0.5 * jump / sigma_max


def test_sampler_raises_for_a_path_out_of_reach(ur5e: Robot, settings: IKSettings) -> None:
    path = Line(np.array([0.6, 0.1, 0.0]), np.array([1.3, 0.1, 0.0]))
    nik = NumericIK(ur5e, settings, TABLE, path.start)
    with pytest.raises(ReachabilityError, match=r"pen position \[.*\] m: the arm gets no closer than .* mm"):
        nik.sample_joint_path(path, np.linspace(0.0, 1.0, 15), ur5e.q_home)


def test_pen_axis_errors(ur5e: Robot) -> None:
    np.testing.assert_allclose(pen_axis_errors(ur5e, ur5e.q_home[None], [0.0, 0.0, 2.0]), 0.0, atol=1e-3)
    np.testing.assert_allclose(pen_axis_errors(ur5e, ur5e.q_home[None], [0.0, 0.0, -1.0]), 180.0, atol=1e-3)
    np.testing.assert_allclose(pen_axis_errors(ur5e, ur5e.q_home[None], WALL), 90.0, atol=1e-3)
    tilted = ur5e.q_home.copy()
    tilted[3] += math.radians(20.0)  # wrist_1 pitches the pen by 20°
    assert pen_axis_errors(ur5e, tilted[None], TABLE)[0] == pytest.approx(20.0, abs=1e-3)


# -- end to end: a short word on a wall and on a 30° tilted plane ---------------------------------------------------


@dataclass
class Drawn:
    job: Job
    trace: Trace
    report: dict[str, Any]
    axis_deg: np.ndarray  # pen axis error at each pen-down tick [deg]


def draw(text: str, canvas: dict[str, Any]) -> Drawn:
    """Plan, simulate and report ``text`` on the ur5e with the project's own pipeline (``fibo-qp draw``'s)."""
    job = prepare(text, overrides={"robot": "ur5e", "canvas": canvas})
    result = run(job)
    report = build_report(job, result).to_dict()
    down = result.trace.pen_down.astype(bool)
    return Drawn(job, result.trace, report, pen_axis_errors(job.robot, result.trace.q[down], job.canvas.normal))


CANVASES = {
    "wall": {"origin": [0.55, 0.20, 0.28], "u": [0.0, -1.0, 0.0], "normal": WALL.tolist()},
    "tilted": {"origin": [0.47, 0.06, 0.05], "u": [0.0, 1.0, 0.0], "normal": TILT_30.tolist()},
}


@pytest.fixture(scope="module", params=list(CANVASES))
def drawn(request: pytest.FixtureRequest) -> Drawn:
    return draw("BO", CANVASES[request.param])


def test_word_drawn_within_the_path_plane_and_axis_budgets(drawn: Drawn) -> None:
    report = drawn.report
    assert report["ok"] is True, report
    assert report["max_path_error_mm"] <= 0.3
    assert report["max_off_plane_mm"] <= 0.2
    assert drawn.axis_deg.size > 1000
    assert drawn.axis_deg.max() <= 2.0  # [deg] while drawing
    assert report["max_pen_axis_error_deg"] == pytest.approx(drawn.axis_deg.max())
    for name, joint in report["joints"].items():
        assert joint["peak"] <= joint["limit"], name


def nearest(points: np.ndarray, cloud: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest point of ``cloud``."""
    best = np.empty(len(points))
    for i in range(0, len(points), 256):
        best[i : i + 256] = np.linalg.norm(points[i : i + 256, None, :] - cloud[None], axis=2).min(axis=1)
    return best


def test_every_stroke_inked_and_no_ink_elsewhere(drawn: Drawn) -> None:
    """Recomputed from the trace: ink (the pen within 1 mm of the plane) lies on the strokes and covers them."""
    job, trace = drawn.job, drawn.trace
    canvas = job.canvas
    assert sorted((ws.letter, ws.stroke) for ws in job.strokes) == [("B", 0), ("B", 1), ("O", 0)]  # each once
    ink = canvas.to_plane(trace.p[np.abs(canvas.distance(trace.p)) <= 1e-3])
    intended = [canvas.to_plane(ws.sample(1e-4)) for ws in job.strokes]
    assert nearest(ink, np.concatenate(intended)).max() <= 5e-4  # [m]
    for ws, points in zip(job.strokes, intended, strict=True):
        assert nearest(points, ink).max() <= 5e-4, f"stroke {ws.letter}:{ws.stroke} has a gap"
    # The pen stays lifted away from the strokes: at least lift − 0.2 mm above the plane farther than lift (in the
    # plane) from the stroke ends, where it leaves and meets the paper.
    ends = canvas.to_plane(np.array([p for ws in job.strokes for p in (ws.sample(1e-3)[0], ws.sample(1e-3)[-1])]))
    r = np.linalg.norm(canvas.to_plane(trace.p)[:, None, :] - ends[None, :, :], axis=2).min(axis=1)
    far = (trace.state != "DRAW") & (r > canvas.lift)
    assert far.sum() > 100 and canvas.distance(trace.p[far]).min() >= canvas.lift - 2e-4


def test_starts_and_ends_at_home_turning_the_pen_in_place(drawn: Drawn) -> None:
    """The arm starts at its home keyframe, turns its pen onto the normal without moving it, and turns it back."""
    job, trace = drawn.job, drawn.trace
    robot = job.robot
    assert job.moves[0].reached_in_joint_space and job.moves[-1].reached_in_joint_space  # the turns
    assert job.moves[0].pen_axis(0.0) is not None and job.moves[1].pen_axis(0.0) is None
    np.testing.assert_allclose(trace.q[0], robot.q_home, atol=1e-12)
    np.testing.assert_allclose(trace.q[-1], robot.q_home, atol=0.01)  # [rad] within the joint-space ε of home
    p_home = ForwardKinematics(robot).position(robot.q_home)
    turning = np.linalg.norm(trace.p_ref - p_home, axis=1) < 1e-12  # the ticks whose reference is home's pen
    assert turning.sum() > 100
    assert np.linalg.norm(trace.p[turning] - p_home, axis=1).max() < 1e-3  # [m] the pen stays put while turning
    axis = pen_axis_errors(robot, trace.q[[0, -1]], job.canvas.normal)
    assert axis[0] > 10.0  # home does not hold the pen along the normal of these canvases [deg]
