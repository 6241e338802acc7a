"""The fixed-rate loop that wires the nodes (the lab's launch file), on a MuJoCo scene.

One control tick (default 500 Hz), data flowing one way, one method of :class:`Simulation` per stage:

    sense (joint state from the sensors, forward kinematics) → detect (proximity → scheduler events) → generate
    (the move's reference) → solve_ik → track → actuate → record (trace row) → physics (substeps, default 2 kHz)

``mj_step1`` computes the sensors at the tick's state before the command is applied, ``mj_step2`` integrates the
first substep with it, plain ``mj_step`` the rest. A watchdog raises the scheduler's timeout event when a via
point is not reached within its duration plus ``scheduler.timeout``. The loop is deterministic: the same inputs
give the same trace.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.control.faults import FaultInjector, Faults
from fibo_qp.control.tracker import Tracker
from fibo_qp.errors import IKError, ReachabilityError
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.kinematics.server import InverseBackend
from fibo_qp.messages import JointState, JointTrajectoryPoint, TaskState
from fibo_qp.record.recorder import TraceRecorder
from fibo_qp.robot import Robot
from fibo_qp.scheduling.proximity import ProximityDetector
from fibo_qp.scheduling.scheduler import Scheduler, SchedulerOutput, State
from fibo_qp.sim.result import SimResult
from fibo_qp.sim.scene import place_canvas
from fibo_qp.sim.settings import SimSettings
from fibo_qp.trajectory.move import Move


class Simulation:
    """Runs a plan of timed moves on the robot.

    Args:
        robot: The arm (its model's timestep is set to the physics period).
        moves: Timed moves (:class:`~fibo_qp.trajectory.move.Move`), e.g. from
            :func:`fibo_qp.planning.plan.time_plan`.
        ik: The inverse kinematics backend.
        tracker: The PI tracker.
        proximity: The proximity detector.
        settings: Rates and timeout.
        canvas: Where the canvas plate is shown (optional).
        canvas_extent: The text's bounding box on the canvas (see :func:`~fibo_qp.sim.scene.place_canvas`).
        faults: Faults to inject (none by default).
        q_start: The configuration the arm starts from [rad] (default: the ``home`` keyframe).
    """

    def __init__(
        self,
        robot: Robot,
        moves: Sequence[Move],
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
        self.moves = list(moves)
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

    # --- the run -------------------------------------------------------------------------------------------------

    def run(self, progress: Callable[[float], None] | None = None) -> SimResult:
        """Run the plan to DONE or FAULT and return the trace.

        Args:
            progress: Called now and then with the simulated time [s].
        """
        self._begin()
        wall0 = time.perf_counter()
        self._apply(self.scheduler.start())
        ending = False
        while True:
            self.t = self.k * self.settings.dt
            self.sense()
            self.detect()
            if self.move is not None:
                self.generate()
                self.solve_ik()
            self.track()
            self.actuate()
            self.record()
            if ending:
                break
            ending = self.scheduler.state in (State.DONE, State.FAULT)  # one more tick: the stop goes out
            self.physics()
            self.k += 1
            if progress is not None and self.k % 250 == 0:
                progress(self.t)
        return self._result(time.perf_counter() - wall0)

    def _begin(self) -> None:
        """Reset the run's state: scheduler, trace, the IK at the start pose, the reference at the pen."""
        n, dt = self.robot.nq, self.settings.dt
        self.scheduler = Scheduler(self.moves)
        total = sum(mv.duration for mv in self.moves)
        self.trace = TraceRecorder(self.robot.joint_names, capacity=int((total * 1.2 + 2.0) / dt))
        self.ik_times: list[float] = []
        self.move_times: list[tuple[int, str, str, int, float, float]] = []
        self.k, self.t = 0, 0.0
        self.move: Move | None = None  # the move being executed
        self.move_index, self.t_move = -1, 0.0  # its index in the plan, and when it started [s]
        self.ref = TaskState(p=self.fk.position(self.q_start), dp=np.zeros(3))
        self._ref_next = self.ref  # last tick's look-ahead: this tick's reference, unless the move changed
        self._ref_next_key: tuple[Move | None, float] = (None, -1.0)  # (move, τ) the look-ahead was computed for
        self.point = JointTrajectoryPoint(q=self.q_start.copy(), dq=np.zeros(n))
        self.sent = np.zeros(n)  # the velocity command in force (the last one sent) [rad/s]
        self.js = JointState(q=self.q_start.copy(), dq=np.zeros(n), effort=np.zeros(n))
        self.p = self.ref.p
        self._pen_body = int(self.model.site_bodyid[self.robot.pen_site_id])
        self.ik.reset(self.q_start.copy())

    def _apply(self, out: SchedulerOutput) -> None:
        """Act on what the scheduler published: close the move that ended, start the next, enable or disable."""
        t = self.t
        if self.move is not None and (out.via_points is not None or self.scheduler.current is None):
            mv = self.move
            self.move_times.append((self.move_index, mv.kind, mv.letter, mv.stroke, self.t_move, t))
            self.move = None
        if out.via_points is not None:
            self.move, self.move_index, self.t_move = out.via_points.move, out.via_points.index, t
            self.proximity.set_target(self.move.end, self.move.q_end, joint=self.move.reached_in_joint_space)
        if out.enable is True:
            self.tracker.enable()
        elif out.enable is False:
            self.tracker.disable()

    # --- the stages of a tick ------------------------------------------------------------------------------------

    def sense(self) -> None:
        """``/joint_states`` from the sensors at this tick's state (``mj_step1``), and the pen by forward kinematics."""
        mujoco.mj_step1(self.model, self.data)
        js = self.joint_state()
        inject = self.injector
        if inject is not None and inject.faults.noisy:
            js.q, js.dq = inject.sense(js.q, js.dq)
        self.js = js
        self.p = self.fk.position(js.q)

    def detect(self) -> None:
        """The proximity detector and the watchdog: reached and timeout events to the scheduler."""
        move = self.move
        if move is None:
            return
        elapsed = self.t - self.t_move
        # The detector listens once the generator has handed out the move's last reference (t ≥ T): a stroke that
        # passes near its own end before it gets there (an O, a loop) is not cut short.
        if elapsed >= move.duration and self.proximity.check(self.p, self.js.q):
            self._apply(self.scheduler.on_reached())
        elif elapsed > move.duration + self.settings.timeout:
            self._apply(self.scheduler.on_timeout(elapsed))

    def generate(self) -> None:
        """The generator: the move's reference at t, and its look-ahead at t + dt (which carries the feed-forward)."""
        move, dt = self.move, self.settings.dt
        assert move is not None
        tau = self.t - self.t_move
        same = self._ref_next_key[0] is move and self._ref_next_key[1] == tau
        self.ref = self._ref_next if same else move.reference(tau)
        self._ref_next = move.reference(tau + dt)
        self._ref_next_key = (move, (self.k + 1) * dt - self.t_move)
        axis = move.pen_axis(tau + dt)
        if axis is not None:
            self.ik.set_pen_axis(axis)

    def solve_ik(self) -> None:
        """Inverse kinematics: the joint reference q_r, q̇_r for the look-ahead (a failure is a FAULT)."""
        inject, n = self.injector, self.robot.nq
        joint = self.move.joint_reference(self.t - self.t_move) if self.move is not None else None
        if joint is not None:  # planned in joint space: q_r is the move's; the IK takes over from it afterwards
            self.point = joint
            self.ik.reset(joint.q)
            return
        if inject is not None and inject.ik_failure_due(self.t):
            q_bad = self.point.q.copy()
            q_bad[0] = self.robot.q_upper[0] + 0.1  # outside the range: the range limit is infeasible
            self.ik.reset(q_bad)
        w0 = time.perf_counter()
        try:
            self.point = self.ik.step(self.ref, self._ref_next, self.settings.dt)
        except (IKError, ReachabilityError) as exc:
            self._apply(self.scheduler.on_fault(f"inverse kinematics failed at t = {self.t:.3f} s: {exc}"))
            self.point = JointTrajectoryPoint(q=self.point.q, dq=np.zeros(n))
        self.ik_times.append(time.perf_counter() - w0)

    def track(self) -> None:
        """The tracker's command on the measured joints (None while disabled: the last one stays in force)."""
        cmd = self.tracker.command(self.point, self.js)
        if cmd is not None:
            self.sent = cmd

    def actuate(self) -> None:
        """The command to the velocity actuators (through the injected faults, if any)."""
        d, act, inject = self.data, self.robot.actuator_ids, self.injector
        if inject is None:
            d.ctrl[act] = self.sent
            return
        d.ctrl[act] = inject.actuate(self.sent, self.t)
        force = inject.push(self.t)
        d.xfrc_applied[self._pen_body, :3] = 0.0 if force is None else force

    def record(self) -> None:
        """One trace row."""
        state, cur = self.scheduler.state, self.scheduler.current
        self.trace.append(
            self.t,
            state.name,
            cur.letter if cur is not None else "",
            cur.stroke if cur is not None else -1,
            1 if state is State.DRAW else 0,
            self.js.q,
            self.js.dq,
            self.sent,
            self.point.q,
            self.point.dq,
            self.data.site_xpos[self.robot.pen_site_id],  # the true pen tip (equals p unless the sensors are noisy)
            self.ref.p,
            effort=self.js.effort,
        )

    def physics(self) -> None:
        """The physics substeps to the next tick: ``mj_step2`` with the command, then plain ``mj_step``."""
        m, d = self.model, self.data
        mujoco.mj_step2(m, d)
        for _ in range(self.settings.substeps - 1):
            mujoco.mj_step(m, d)

    def _result(self, wall: float) -> SimResult:
        return SimResult(
            trace=self.trace.finish(),
            final_state=self.scheduler.state,
            fault_reason=self.scheduler.fault_reason,
            wall_time=wall,
            ik_step_s=np.array(self.ik_times),
            clipped_ticks=self.tracker.clipped_ticks.copy(),
            move_times=self.move_times,
            ik_limited_steps={
                "velocity": int(getattr(self.ik, "velocity_limited_steps", 0)),
                "range": int(getattr(self.ik, "range_limited_steps", 0)),
            },
        )


__all__ = ["SimResult", "SimSettings", "Simulation"]
