"""Running a prepared job: the nodes built from the config and wired into the simulation loop."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from fibo_qp.control.faults import Faults
from fibo_qp.control.tracker import Tracker, per_joint
from fibo_qp.kinematics.server import AnalyticBackend, InverseBackend
from fibo_qp.planning.prepare import Job
from fibo_qp.scheduling.proximity import ProximityDetector
from fibo_qp.sim.loop import SimResult, SimSettings, Simulation


def make_ik(job: Job) -> InverseBackend:
    """The inverse kinematics backend the config asks for."""
    cfg = job.config["ik"]
    if job.ik_name == "analytic":
        return AnalyticBackend(job.robot, branch=cfg["branch"])
    from fibo_qp.ik.qp_ik import IKSettings, QPInverseKinematics

    ik = QPInverseKinematics(job.robot, IKSettings.from_mapping(cfg))
    ik.set_plane(job.canvas.origin, job.canvas.normal)
    return ik


def simulate(job: Job, progress: Callable[[float], None] | None = None) -> SimResult:
    """Simulate the prepared drawing."""
    cfg = job.config
    sim_settings = SimSettings(
        control_rate=cfg["sim"]["control_rate"],
        physics_rate=cfg["sim"]["physics_rate"],
        timeout=cfg["scheduler"]["timeout"],
    )
    n = job.robot.nq
    tracker = Tracker(
        per_joint(cfg["tracker"]["kp"], n, "tracker.kp"),
        per_joint(cfg["tracker"]["ki"], n, "tracker.ki"),
        job.robot.velocity_limit,
        sim_settings.dt,
    )
    sched = cfg["scheduler"]
    proximity = ProximityDetector(sched["proximity"], sched["epsilon"], sched["epsilon_joint"])
    faults = Faults.from_mapping(cfg["faults"])
    sim = Simulation(
        job.robot,
        job.moves,
        make_ik(job),
        tracker,
        proximity,
        sim_settings,
        canvas=job.canvas,
        canvas_extent=text_extent(job),
        faults=faults,
    )
    return sim.run(progress)


def text_extent(job: Job) -> np.ndarray:
    """Bounding box of the strokes in canvas coordinates [[u_min, v_min], [u_max, v_max]] [m]."""
    if not job.strokes:
        return np.array([[0.0, 0.0], [job.canvas.letter_height, job.canvas.letter_height]])
    pts = np.concatenate([ws.sample(0.002) for ws in job.strokes])
    uv = job.canvas.to_plane(pts)
    return np.array([uv.min(axis=0), uv.max(axis=0)])
