"""The fixed-rate loop that wires the nodes (the lab's launch file), on a MuJoCo scene.

One control tick (default 500 Hz), data flowing one way:

    joint state (sensors) → forward kinematics → proximity → (event) scheduler → generator → inverse
    kinematics → tracker → actuators → physics substeps (default 2 kHz) → trace row

``mj_step1`` computes the sensors at the tick's state before the command is applied, ``mj_step2`` integrates the
first substep with it, plain ``mj_step`` the rest. A watchdog raises the scheduler's timeout event when a via
point is not reached within its duration plus ``scheduler.timeout``. The loop is deterministic: the same inputs
give the same trace.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.control.faults import FaultInjector, Faults
from fibo_qp.control.tracker import Tracker
from fibo_qp.errors import IKError, ReachabilityError
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.kinematics.server import InverseBackend
from fibo_qp.messages import JointState, JointTrajectoryPoint, TaskState
from fibo_qp.record.files import Trace
from fibo_qp.record.trace import TraceRecorder
from fibo_qp.robot import Robot
from fibo_qp.scheduling.proximity import ProximityDetector
from fibo_qp.scheduling.scheduler import Scheduler, SchedulerOutput, State


@dataclass
class SimSettings:
    """Rates of the loop.

    Attributes:
        control_rate: Control ticks per second [Hz].
        physics_rate: Physics steps per second [Hz], a whole multiple of ``control_rate``.
        timeout: Extra time after a move's duration before its via point counts as missed [s].
    """

    control_rate: float = 500.0
    physics_rate: float = 2000.0
    timeout: float = 1.0

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return 1.0 / self.control_rate

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return round(self.physics_rate / self.control_rate)


@dataclass
class SimResult:
    """What a run produced.

    Attributes:
        trace: One row per control tick.
        final_state: The scheduler's state at the end (DONE or FAULT).
        fault_reason: Why it faulted ("" when it did not).
        wall_time: Wall-clock time of the loop [s].
        ik_step_s: Wall-clock time of each IK step [s].
        clipped_ticks: Per joint, ticks whose command the tracker clipped to the velocity limit.
        move_times: Per move: (index, kind, letter, stroke, start time, end time) [s].
        ik_limited_steps: IK steps on which the QP's joint velocity bound, and its range bound, was active
            (zeros for the analytic backend, which has no bounds).
    """

    trace: Trace
    final_state: State
    fault_reason: str
    wall_time: float
    ik_step_s: np.ndarray
    clipped_ticks: np.ndarray
    move_times: list[tuple[int, str, str, int, float, float]] = field(default_factory=list)
    ik_limited_steps: dict[str, int] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """Simulated time [s]."""
        return float(self.trace.t[-1]) if len(self.trace.t) else 0.0


def place_canvas(model: mujoco.MjModel, data: mujoco.MjData, canvas: Canvas, extent: np.ndarray) -> None:
    """Move the scene's ``canvas`` plate to the configured plane, under the text.

    Args:
        extent: Text bounding box in canvas coordinates [[u_min, v_min], [u_max, v_max]] [m].
    """
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "canvas")
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "canvas")
    if body < 0 or geom < 0 or model.body_mocapid[body] < 0:
        return
    margin = 0.5 * canvas.letter_height
    lo, hi = extent[0] - margin, extent[1] + margin
    centre = 0.5 * (lo + hi)
    rot = np.column_stack([canvas.u, canvas.v, canvas.normal])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rot.flatten())
    mocap = model.body_mocapid[body]
    data.mocap_pos[mocap] = canvas.origin + centre[0] * canvas.u + centre[1] * canvas.v
    data.mocap_quat[mocap] = quat
    model.geom_size[geom, :2] = 0.5 * (hi - lo)


class Simulation:
    """Runs a plan of timed moves on the robot.

    Args:
        robot: The arm (its model's timestep is set to the physics period).
        moves: Timed moves (see :func:`fibo_qp.scheduling.timing.time_plan`).
        ik: The inverse kinematics backend.
        tracker: The PI tracker.
        proximity: The proximity detector.
        settings: Rates and timeout.
        canvas: Where the canvas plate is shown (optional).
        canvas_extent: The text's bounding box on the canvas (see :func:`place_canvas`).
        faults: Faults to inject (none by default).
        q_start: The configuration the arm starts from [rad] (default: the ``home`` keyframe).
    """

    def __init__(
        self,
        robot: Robot,
        moves: list[Any],
        ik: InverseBackend,
        tracker: Tracker,
        proximity: ProximityDetector,
        settings: SimSettings,
        canvas: Canvas | None = None,
        canvas_extent: np.ndarray | None = None,
        faults: Faults | None = None,
        q_start: np.ndarray | None = None,
    ):
        self.robot = robot
        self.moves = moves
        self.ik = ik
        self.tracker = tracker
        self.proximity = proximity
        self.settings = settings
        self.model = robot.model
        self.model.opt.timestep = 1.0 / settings.physics_rate
        self.data = mujoco.MjData(self.model)
        key = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, "home")
        mujoco.mj_resetDataKeyframe(self.model, self.data, key)
        self.q_start = robot.q_home.copy() if q_start is None else np.array(q_start, dtype=float)
        self.data.qpos[robot.qpos_adr] = self.q_start
        if canvas is not None and canvas_extent is not None:
            place_canvas(self.model, self.data, canvas, canvas_extent)
        self.fk = ForwardKinematics(robot)
        self._sensor_adr = self._sensor_addresses()
        self.injector = (
            FaultInjector(faults, robot.joint_names, robot.velocity_limit, settings.dt)
            if faults is not None and faults != Faults()
            else None
        )

    def _sensor_addresses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m, r = self.model, self.robot
        jids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in r.joint_names]

        def find(kind: mujoco.mjtSensor, objs: list[int]) -> np.ndarray:
            adr = []
            for obj in objs:
                hits = [s for s in range(m.nsensor) if m.sensor_type[s] == kind and m.sensor_objid[s] == obj]
                if not hits:
                    raise ValueError(f"{r.scene_path}: no {kind.name} sensor for object {obj}")
                adr.append(m.sensor_adr[hits[0]])
            return np.array(adr, dtype=int)

        return (
            find(mujoco.mjtSensor.mjSENS_JOINTPOS, jids),
            find(mujoco.mjtSensor.mjSENS_JOINTVEL, jids),
            find(mujoco.mjtSensor.mjSENS_ACTUATORFRC, list(r.actuator_ids)),
        )

    def joint_state(self) -> JointState:
        """The lab's ``/joint_states`` from the sensors."""
        sd = self.data.sensordata
        qa, va, ea = self._sensor_adr
        return JointState(q=sd[qa], dq=sd[va], effort=sd[ea])

    def run(self, progress: Callable[[float], None] | None = None) -> SimResult:
        """Run the plan to DONE or FAULT and return the trace.

        Args:
            progress: Called now and then with the simulated time [s].
        """
        m, d, s = self.model, self.data, self.settings
        dt, substeps = s.dt, s.substeps
        act, n = self.robot.actuator_ids, self.robot.nq
        inject = self.injector
        scheduler = Scheduler(self.moves)
        total = sum(mv.duration for mv in self.moves)
        trace = TraceRecorder(self.robot.joint_names, capacity=int((total * 1.2 + 2.0) / dt))
        ik_times: list[float] = []
        move_times: list[tuple[int, str, str, int, float, float]] = []
        pen_body = int(m.site_bodyid[self.robot.pen_site_id])

        move: Any = None  # the move being executed
        move_index, t_move = -1, 0.0  # its index in the plan, and when it started [s]
        ref = TaskState(p=self.fk.position(self.q_start), dp=np.zeros(3))
        ref_next = ref
        cached_move: Any = None  # the move whose look-ahead ``ref_next`` was, and for which time since its start
        cached_tau = -1.0
        point = JointTrajectoryPoint(q=self.q_start.copy(), dq=np.zeros(n))
        sent = np.zeros(n)  # the velocity command in force (the last one sent) [rad/s]
        self.ik.reset(self.q_start.copy())

        def apply(out: SchedulerOutput, t: float) -> None:
            nonlocal move, move_index, t_move
            if move is not None and (out.via_points is not None or scheduler.current is None):
                move_times.append((move_index, move.kind, move.letter, move.stroke, t_move, t))
                move = None
            if out.via_points is not None:
                move, move_index, t_move = out.via_points.move, out.via_points.index, t
                joint = move.mode != "linear"  # a turn, a joint-space move: reached is a joint-space matter
                self.proximity.set_target(move.end, move.q_end, joint=joint)
            if out.enable is True:
                self.tracker.enable()
            elif out.enable is False:
                self.tracker.disable()

        wall0 = time.perf_counter()
        apply(scheduler.start(), 0.0)
        k = 0
        ending = False
        while True:
            t = k * dt
            mujoco.mj_step1(m, d)  # sensors and kinematics at this tick's state
            js = self.joint_state()
            if inject is not None and inject.faults.noisy:
                js.q, js.dq = inject.sense(js.q, js.dq)
            p = self.fk.position(js.q)  # the "forward" kinematics server on the measured state
            if move is not None:
                # The detector listens once the generator has handed out the move's last reference (t ≥ T): a
                # stroke that passes near its own end before it gets there (an O, a loop) is not cut short.
                if t - t_move >= move.duration and self.proximity.check(p, js.q):
                    apply(scheduler.on_reached(), t)
                elif t - t_move > move.duration + s.timeout:
                    apply(scheduler.on_timeout(t - t_move), t)
            if move is not None and move.mode == "joint":  # joint space: the generator gives q_r itself
                point = move.motion.reference(t - t_move)
                ref = TaskState(p=self.fk.position(point.q), dp=np.zeros(3))
                self.ik.reset(point.q)  # the next task-space move starts from where this one ends
            elif move is not None:
                tau = t - t_move
                # The reference at t was computed last tick as that tick's look-ahead, unless the move changed.
                ref = ref_next if (move is cached_move and tau == cached_tau) else move.motion.reference(tau)
                ref_next = move.motion.reference(tau + dt)
                cached_move, cached_tau = move, (k + 1) * dt - t_move
                if inject is not None and inject.ik_failure_due(t):
                    q_bad = point.q.copy()
                    q_bad[0] = self.robot.q_upper[0] + 0.1  # outside the range: the range limit is infeasible
                    self.ik.reset(q_bad)
                if move.mode == "turn":
                    self.ik.set_pen_axis(move.motion.axis(tau + dt))  # type: ignore[attr-defined]
                w0 = time.perf_counter()
                try:
                    point = self.ik.step(ref, ref_next, dt)
                except (IKError, ReachabilityError) as exc:
                    apply(scheduler.on_fault(f"inverse kinematics failed at t = {t:.3f} s: {exc}"), t)
                    point = JointTrajectoryPoint(q=point.q, dq=np.zeros(n))
                ik_times.append(time.perf_counter() - w0)
            cmd = self.tracker.command(point, js)
            if cmd is not None:
                sent = cmd
            if inject is None:
                d.ctrl[act] = sent
            else:
                d.ctrl[act] = inject.actuate(sent, t)
                force = inject.push(t)
                d.xfrc_applied[pen_body, :3] = 0.0 if force is None else force
            state = scheduler.state
            cur = scheduler.current
            trace.append(
                t,
                state.name,
                cur.letter if cur is not None else "",
                cur.stroke if cur is not None else -1,
                1 if state is State.DRAW else 0,
                js.q,
                js.dq,
                sent,
                point.q,
                point.dq,
                d.site_xpos[self.robot.pen_site_id],  # the true pen tip (equals p unless the sensors are noisy)
                ref.p,
                effort=js.effort,
            )
            if ending:
                break
            if state in (State.DONE, State.FAULT):
                ending = True  # one more tick: the tracker sends its stop, and the trace shows it
            mujoco.mj_step2(m, d)
            for _ in range(substeps - 1):
                mujoco.mj_step(m, d)
            k += 1
            if progress is not None and k % 250 == 0:
                progress(t)
        wall = time.perf_counter() - wall0
        return SimResult(
            trace=trace.finish(),
            final_state=scheduler.state,
            fault_reason=scheduler.fault_reason,
            wall_time=wall,
            ik_step_s=np.array(ik_times),
            clipped_ticks=self.tracker.clipped_ticks.copy(),
            move_times=move_times,
            ik_limited_steps={
                "velocity": int(getattr(self.ik, "velocity_limited_steps", 0)),
                "range": int(getattr(self.ik, "range_limited_steps", 0)),
            },
        )
