"""Time one inverse kinematics step: our QP step per solver, stock ``mink.solve_ik``, pink, and the analytic IPK + IVK.

All of them follow the same pen reference (a 3 cm circle on the canvas at 0.1 m/s, 500 Hz), with the same tasks
(pen, posture, plane) and the same limits (joint range and velocity) for the two QP paths. pink (``pip install
pin-pink``, in the ``bench`` extra), when installed, solves the same pen and posture tasks under the same limits
with daqp; it has no plane task. The 6-joint arm (``models/ur5e``, its folder's IK settings: pen axis task on, no
orientation cost) is timed the same way, our step against stock mink. The methods are timed in interleaved rounds,
so that a busy machine slows them alike; the first ``warmup`` steps of each are dropped.

Usage::

    python benchmarks/bench_ik_step.py [--steps 20000] [--solvers daqp osqp proxqp quadprog] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import pstats
import time
import warnings
from collections.abc import Callable
from typing import Any

import mink
import numpy as np
from qpsolvers.warnings import SparseConversionWarning

from fibo_qp.config import DEFAULTS_PATH, merge, read_yaml
from fibo_qp.ik.box_qp import installed_solvers
from fibo_qp.ik.qp_ik import IKSettings, QPInverseKinematics
from fibo_qp.kinematics.server import AnalyticBackend
from fibo_qp.messages import TaskState
from fibo_qp.robot import Robot

DT = 0.002  # control period [s]
CENTER = np.array([0.21, 0.0, 0.0])  # circle centre on the canvas [m]
RADIUS = 0.03  # [m]
SPEED = 0.1  # pen speed [m/s]
ROUND = 500  # steps per method per round


def circle(n: int, center: np.ndarray = CENTER) -> list[TaskState]:
    """The pen reference at n + 1 ticks: the circle starts at ``center`` + (RADIUS, 0, 0)."""
    omega = SPEED / RADIUS  # [rad/s]
    refs = []
    for k in range(n + 1):
        a = omega * k * DT
        p = center + RADIUS * np.array([math.cos(a), math.sin(a), 0.0])
        dp = SPEED * np.array([-math.sin(a), math.cos(a), 0.0])
        refs.append(TaskState(p, dp))
    return refs


def settings_for(robot: Robot, solver: str) -> IKSettings:
    """The lab arm: the settings' defaults; another arm: the packaged defaults under its folder's config."""
    if robot.name == "lab_arm":
        return IKSettings(solver=solver)
    section = merge(read_yaml(DEFAULTS_PATH)["ik"], read_yaml(robot.config_path).get("ik", {}))
    return IKSettings.from_mapping({**section, "solver": solver})


def make_qp(robot: Robot, solver: str, center: np.ndarray = CENTER) -> QPInverseKinematics:
    ik = QPInverseKinematics(robot, settings_for(robot, solver))
    ik.set_plane(center, [0.0, 0.0, 1.0])
    return ik


def qp_stepper(
    robot: Robot, solver: str, q0: np.ndarray, center: np.ndarray = CENTER
) -> Callable[[TaskState, TaskState], object]:
    ik = make_qp(robot, solver, center)
    ik.reset(q0)
    return lambda ref, ref_next: ik.step(ref, ref_next, DT)


def mink_stepper(
    robot: Robot, solver: str, q0: np.ndarray, center: np.ndarray = CENTER
) -> Callable[[TaskState, TaskState], object]:
    """Stock mink: the same tasks, targets and limits, solved by ``mink.solve_ik``, integrated by mink."""
    ik = make_qp(robot, solver, center)
    ik.reset(q0)
    cfg, tasks, limits, damping = ik.configuration, ik.tasks, ik.limits, ik.settings.damping

    def step(ref: TaskState, ref_next: TaskState) -> np.ndarray:
        ik.set_target(ref_next.p)
        v = mink.solve_ik(cfg, tasks, DT, solver, damping=damping, limits=limits)
        cfg.integrate_inplace(v, DT)
        return v

    return step


def pink_stepper(robot: Robot, q0: np.ndarray) -> Callable[[TaskState, TaskState], object] | None:
    """pink (on pinocchio, loading the robot's MJCF): pen and posture tasks, joint range and velocity limits.

    Returns:
        The step, or None when pink is not installed.
    """
    try:
        import pink
        import pinocchio as pin
        from pink.limits import ConfigurationLimit, VelocityLimit
        from pink.tasks import FrameTask, PostureTask
    except ImportError:
        return None
    model = pin.buildModelFromMJCF(str(robot.folder / f"{robot.name}.xml"))
    limits = dict(zip(robot.joint_names, robot.velocity_limit, strict=True))
    for j, name in enumerate(model.names[1:]):
        model.velocityLimit[model.joints[j + 1].idx_v] = limits[name]
    configuration = pink.Configuration(model, model.createData(), np.asarray(q0, dtype=float))
    settings = IKSettings()
    pen = FrameTask("pen_tip", position_cost=settings.position_cost, orientation_cost=settings.orientation_cost)
    posture = PostureTask(cost=settings.posture_cost)
    posture.set_target(np.asarray(robot.q_home, dtype=float))
    bounds = [ConfigurationLimit(model, config_limit_gain=0.95), VelocityLimit(model)]
    tasks = [pen, posture]

    def step(ref: TaskState, ref_next: TaskState) -> np.ndarray:
        pose = configuration.get_transform_frame_to_world("pen_tip")  # the target attitude follows the pen's
        pen.set_target(pin.SE3(pose.rotation, np.asarray(ref_next.p, dtype=float)))
        v = pink.solve_ik(configuration, tasks, DT, solver="daqp", damping=settings.damping, limits=bounds)
        configuration.integrate_inplace(v, DT)
        return v

    return step


def analytic_stepper(robot: Robot) -> Callable[[TaskState, TaskState], object]:
    backend = AnalyticBackend(robot)
    return lambda ref, ref_next: backend.step(ref, ref_next, DT)


def run(
    n_steps: int = 20000,
    solvers: list[str] | None = None,
    warmup: int = 1000,
    mink_solvers: list[str] | None = None,
    robot_name: str = "lab_arm",
    peers: bool = True,
) -> dict[str, dict[str, Any]]:
    """Time each method over ``n_steps`` steps (after ``warmup`` more), in interleaved rounds of ``ROUND`` steps.

    Args:
        n_steps: Timed steps per method.
        solvers: QP solvers for our step (default: all installed).
        warmup: Steps per method run first and dropped.
        mink_solvers: Solvers for stock ``mink.solve_ik`` (default: the same as ``solvers``).
        robot_name: The arm: ``lab_arm`` (the circle on its canvas, from its analytic IPK) or another model folder
            (the circle around its home pen position, from its home pose, with its folder's IK settings).
        peers: Whether to time the analytic step (lab arm) and pink (when installed) too.

    Returns:
        ``{key: {"label", "median_us", "p95_us", "steps"}}`` keyed ``qp_<solver>`` (our step),
        ``mink_solve_ik_<solver>`` (stock mink), ``pink`` (when installed) and ``analytic``, with per-step median
        and 95th percentile [µs]; our steps also carry ``"vs_mink"`` and ``"vs_mink_p95"``: how many times faster
        than ``mink.solve_ik`` with the same solver (ratio of medians, of p95s), where that was timed.
    """
    robot = Robot.load(robot_name)
    solvers = installed_solvers() if solvers is None else solvers
    mink_solvers = solvers if mink_solvers is None else mink_solvers
    total = n_steps + warmup
    if robot_name == "lab_arm":
        center = CENTER
        q0 = AnalyticBackend(robot).kin.ipk(circle(0)[0].p)
    else:
        q0 = np.asarray(robot.q_home, dtype=float)
        home = QPInverseKinematics(robot).configuration.data.site_xpos[robot.pen_site_id]
        center = home - np.array([RADIUS, 0.0, 0.0])
    refs = circle(total, center)
    methods: dict[str, tuple[str, Callable[[TaskState, TaskState], object]]] = {}
    for s in solvers:
        methods[f"qp_{s}"] = (f"qp step ({s})", qp_stepper(robot, s, q0, center))
    for s in mink_solvers:
        methods[f"mink_solve_ik_{s}"] = (f"mink.solve_ik ({s})", mink_stepper(robot, s, q0, center))
    pink = pink_stepper(robot, q0) if peers else None
    if pink is not None:
        methods["pink"] = ("pink.solve_ik (daqp, no plane task)", pink)
    if peers and robot_name == "lab_arm":
        methods["analytic"] = ("analytic IPK + IVK", analytic_stepper(robot))

    times = {key: np.zeros(total) for key in methods}
    clock = time.perf_counter_ns
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SparseConversionWarning)  # stock mink + osqp warns on every call
        warnings.filterwarnings("ignore", category=PendingDeprecationWarning, module="osqp")
        for start in range(0, total, ROUND):
            stop = min(start + ROUND, total)
            for key, (_, step) in methods.items():
                out = times[key]
                for k in range(start, stop):
                    ref, ref_next = refs[k], refs[k + 1]
                    t0 = clock()
                    step(ref, ref_next)
                    out[k] = clock() - t0

    results: dict[str, dict[str, Any]] = {}
    for key, ns in times.items():
        us = ns[warmup:] / 1e3
        results[key] = {
            "label": methods[key][0],
            "median_us": float(np.median(us)),
            "p95_us": float(np.percentile(us, 95)),
            "steps": n_steps,
        }
    for s in solvers:
        if f"mink_solve_ik_{s}" in results:
            ours, stock = results[f"qp_{s}"], results[f"mink_solve_ik_{s}"]
            ours["vs_mink"] = stock["median_us"] / ours["median_us"]
            ours["vs_mink_p95"] = stock["p95_us"] / ours["p95_us"]
    return results


def table(results: dict[str, dict[str, Any]]) -> str:
    """The results as a Markdown table, with ratios to our daqp step (or the first method timed)."""
    base_key = "qp_daqp" if "qp_daqp" in results else next(iter(results))
    base = results[base_key]["median_us"]
    lines = [
        f"| method | median [µs] | p95 [µs] | × {results[base_key]['label']} | ours vs mink.solve_ik |",
        "|---|---:|---:|---:|---:|",
    ]
    for r in results.values():
        vs = f"{r['vs_mink']:.1f}× (p95 {r['vs_mink_p95']:.1f}×)" if "vs_mink" in r else ""
        ratio = r["median_us"] / base
        lines.append(f"| {r['label']} | {r['median_us']:.1f} | {r['p95_us']:.1f} | {ratio:.2f} | {vs} |")
    return "\n".join(lines)


def profile(n_steps: int = 20000, solver: str = "daqp") -> str:
    """cProfile of our QP step: the 15 functions with the most internal time."""
    robot = Robot.load("lab_arm")
    refs = circle(n_steps)
    step = qp_stepper(robot, solver, AnalyticBackend(robot).kin.ipk(refs[0].p))
    profiler = cProfile.Profile()
    profiler.enable()
    for k in range(n_steps):
        step(refs[k], refs[k + 1])
    profiler.disable()
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(15)
    return out.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000, help="timed steps per method")
    parser.add_argument("--solvers", nargs="+", default=None, help="QP solvers (default: all installed)")
    parser.add_argument("--profile", action="store_true", help="also print a cProfile of the daqp step")
    args = parser.parse_args()
    results = run(args.steps, args.solvers)
    print(f"IK step, lab_arm, {args.steps} steps per method after warm-up, dt = {DT * 1e3:g} ms\n")
    print(table(results))
    if pink_stepper(Robot.load("lab_arm"), np.zeros(3)) is None:
        print("\npink is not installed (pip install pin-pink, or the bench extra): not timed")
    print(f"\nIK step, ur5e (pen axis task), {args.steps} steps per method after warm-up\n")
    print(table(run(args.steps, ["daqp"], robot_name="ur5e", peers=False)))
    if args.profile:
        print()
        print(profile(args.steps))


if __name__ == "__main__":
    main()
