"""Behaviour of the two inverse kinematics backends at the limits, open loop (as ``bench_accuracy``).

Three cases on the canvas plane (z = 0), each a straight ``Line`` timed by an ``AlphaProfile`` from pen limits
alone, without the joint limits, as a move timed carelessly would be; both backends get the same samples, with the
drawing's IK settings and plane task, and 0.5 s of hold at the end:

- ``fast_line``: 12 cm across the canvas at x = 0.17 m at up to 0.5 m/s and 5 m/s² (the joints allow ~0.17 m/s).
  Analytic: its q̇_r exceeds the joint limit (peak ratio |q̇_r,j| / q̇_max,j). QP: it holds the limit (peak ratio
  ≤ 1 + 1e-6) and leaves the path: the lag |FK(q_r) − p_r(t)|, the distance from the line, off the plane [mm],
  and how long after the reference stops it takes to catch up within 0.1 mm.
- ``beyond_reach``: from x = 0.21 m out to x = 0.32 m, 41 mm beyond the arm's reach. Analytic: IPK raises
  ``ReachabilityError`` (message kept). QP: how far the pen still is from the target at the end, against the least
  possible (on the plane, and in space), and whether it stayed within the velocity limits and joint ranges.
- ``near_singular``: radially out to 0.5 mm short of full reach (the stretched, singular pose; the analytic IVK
  damps below σ_min = 0.01 m/rad, ~0.75 mm from it), at the default pen limits (0.1 m/s, 1 m/s², 30 m/s³).
  Analytic: peak |q̇_r| and damped ticks; QP: peak |q̇_r|, path error.

For ``fast_line`` and ``near_singular``, ``timed`` gives the same line timed from the joint limits
(``fibo_qp.timing.linear.time_linear``) for comparison: its duration, and both backends' peak ratio and path error.

Usage::

    python benchmarks/bench_limits.py
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
from bench_accuracy import OpenLoop, open_loop

from fibo_qp.canvas import Canvas
from fibo_qp.config import load_config
from fibo_qp.ik.qp_ik import IKSettings, QPInverseKinematics
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.kinematics.server import AnalyticBackend
from fibo_qp.paths.segments import Line
from fibo_qp.robot import Robot
from fibo_qp.timing.linear import TimingSettings, time_linear
from fibo_qp.trajectory.moves import AlphaProfile, LinearMove

HOLD = 0.5  # [s] of hold after each reference ends
VELOCITY_TOL = 1e-6  # relative tolerance on the QP's velocity limit
CATCH_UP_MM = 0.1  # [mm]: the QP has caught up once within this of the reference
SINGULAR_MARGIN = 5e-4  # [m] short of full reach for near_singular


@dataclasses.dataclass
class Setup:
    """What each case needs: the arm, its kinematics, the drawing's IK settings and canvas, the control period."""

    robot: Robot
    kin: AnalyticKinematics
    fk: ForwardKinematics
    settings: IKSettings
    canvas: Canvas
    dt: float
    timing: TimingSettings

    @classmethod
    def default(cls) -> Setup:
        """From the default config."""
        cfg = load_config()
        robot = Robot.load(cfg["robot"])
        return cls(
            robot=robot,
            kin=AnalyticKinematics(robot, branch=cfg["ik"]["branch"]),
            fk=ForwardKinematics(robot),
            settings=IKSettings.from_mapping(cfg["ik"]),
            canvas=Canvas.from_config(cfg["canvas"], "config"),
            dt=1.0 / cfg["sim"]["control_rate"],
            timing=TimingSettings.from_mapping(cfg["trajectory"]),
        )

    def qp(self) -> QPInverseKinematics:
        ik = QPInverseKinematics(self.robot, self.settings)
        ik.set_plane(self.canvas.origin, self.canvas.normal)
        return ik

    def both(self, move: LinearMove) -> tuple[OpenLoop, OpenLoop]:
        """(QP, analytic) open loop on ``move``, from the IPK of its start, with HOLD seconds of hold."""
        q0 = self.kin.ipk(move.start)
        qp = open_loop([move], self.qp(), self.fk, self.dt, q0, hold=HOLD)
        an = open_loop([move], AnalyticBackend(self.robot, self.kin.branch), self.fk, self.dt, q0, hold=HOLD)
        return qp, an


def pen_profile(length: float, speed: float, acceleration: float, jerk: float) -> AlphaProfile:
    """α(t) for a line of ``length`` [m] from pen limits alone [m/s, m/s², m/s³]."""
    return AlphaProfile(speed / length, acceleration / length, jerk / length)


def peak_ratio(r: OpenLoop, velocity_limit: np.ndarray) -> float:
    """max over ticks and joints of |q̇_r,j| / q̇_max,j."""
    return float(np.max(np.abs(r.dq) / velocity_limit)) if len(r.t) else 0.0


def distance_to_line(p: np.ndarray, line: Line) -> np.ndarray:
    """Distance [m] from each point of ``p`` (k, 3) to the segment."""
    d = line.end - line.start
    s = np.clip((p - line.start) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(p - (line.start + s[:, None] * d), axis=1)


def _summary(r: OpenLoop, setup: Setup) -> dict[str, Any]:
    """Peak |q̇_r| [rad/s] and its ratio to the limit; the rate q_r itself moves at, max |Δq_r| / dt [rad/s]
    (equal to q̇_r for the QP; what the tracker must follow for the analytic backend, whose q̇_r is only the
    feed-forward); the largest and the final |FK(q_r) − p_r| [mm]."""
    if len(r.t) < 2:
        return {}
    err = r.path_error_mm()
    return {
        "peak_velocity_ratio": peak_ratio(r, setup.robot.velocity_limit),
        "peak_dq_rad_s": float(np.max(np.abs(r.dq))),
        "peak_q_rate_rad_s": float(np.max(np.abs(np.diff(r.q, axis=0))) / setup.dt),
        "max_path_error_mm": float(err.max()),
        "final_path_error_mm": float(err[-1]),
    }


def _timed(line: Line, setup: Setup) -> dict[str, Any]:
    """The line timed from the joint limits, both backends."""
    move = time_linear(line, setup.kin.ipk, setup.kin.jacobian, setup.robot, setup.timing)
    qp, an = setup.both(move)
    return {"duration_s": move.duration, "qp": _summary(qp, setup), "analytic": _summary(an, setup)}


def fast_line(setup: Setup) -> dict[str, Any]:
    """Case ``fast_line`` (module docstring)."""
    line = Line(np.array([0.17, -0.06, 0.0]), np.array([0.17, 0.06, 0.0]))
    move = LinearMove(line, pen_profile(line.length, 0.5, 5.0, 150.0))
    qp, an = setup.both(move)
    lag = qp.path_error_mm()
    after = (qp.t > move.duration) & (lag < CATCH_UP_MM)
    catch_up = float(qp.t[np.argmax(after)] - move.duration) if after.any() else None
    return {
        "duration_s": move.duration,
        "peak_pen_speed_m_s": float(np.linalg.norm(np.diff(an.p_ref, axis=0), axis=1).max() / setup.dt),
        "analytic": {**_summary(an, setup), "error": an.error},
        "qp": {
            **_summary(qp, setup),
            "within_limit": peak_ratio(qp, setup.robot.velocity_limit) <= 1 + VELOCITY_TOL,
            "max_off_line_mm": float(1e3 * distance_to_line(qp.p, line).max()),
            "max_off_plane_mm": float(1e3 * np.abs(setup.canvas.distance(qp.p)).max()),
            "limited_ticks": int(qp.limited.sum()),
            "catch_up_s": catch_up,
            "error": qp.error,
        },
        "timed": _timed(line, setup),
    }


def beyond_reach(setup: Setup) -> dict[str, Any]:
    """Case ``beyond_reach`` (module docstring)."""
    kin, target = setup.kin, np.array([0.32, 0.0, 0.0])
    line = Line(np.array([0.21, 0.0, 0.0]), target)
    move = LinearMove(line, pen_profile(line.length, setup.timing.pen_speed, setup.timing.pen_acceleration, 30.0))
    qp, an = setup.both(move)
    d = math.hypot(math.hypot(target[0], target[1]) - kin.a0, target[2] - kin.h)  # shoulder to target [m]
    rho_max = kin.a0 + math.sqrt(kin.reach_max**2 - kin.h**2)  # farthest reach on the plane z = 0 [m]
    q_ok = bool(np.all(qp.q >= setup.robot.q_lower) and np.all(qp.q <= setup.robot.q_upper))
    ratio = peak_ratio(qp, setup.robot.velocity_limit)
    return {
        "target": target.tolist(),
        "beyond_reach_mm": 1e3 * (d - kin.reach_max),
        "analytic": {"raised": bool(an.error), "error": an.error, "ticks_before_error": len(an.t)},
        "qp": {
            "remaining_mm": float(1e3 * np.linalg.norm(qp.p[-1] - target)),
            "least_on_plane_mm": 1e3 * (math.hypot(target[0], target[1]) - rho_max),
            "least_in_space_mm": 1e3 * (d - kin.reach_max),
            "max_off_plane_mm": float(1e3 * np.abs(setup.canvas.distance(qp.p)).max()),
            "peak_velocity_ratio": ratio,
            "within_limits": ratio <= 1 + VELOCITY_TOL and q_ok,
            "error": qp.error,
        },
    }


def near_singular(setup: Setup) -> dict[str, Any]:
    """Case ``near_singular`` (module docstring)."""
    kin = setup.kin
    x_end = kin.a0 + math.sqrt((kin.reach_max - SINGULAR_MARGIN) ** 2 - kin.h**2)
    line = Line(np.array([0.20, 0.0, 0.0]), np.array([x_end, 0.0, 0.0]))
    t = setup.timing
    move = LinearMove(line, pen_profile(line.length, t.pen_speed, t.pen_acceleration, t.pen_jerk))
    qp, an = setup.both(move)
    sigma = kin.ivk(kin.ipk(line.end), np.zeros(3)).sigma_min
    return {
        "margin_mm": 1e3 * SINGULAR_MARGIN,
        "sigma_min_at_end": sigma,
        "duration_s": move.duration,
        "analytic": {
            **_summary(an, setup),
            "damped_ticks": int(an.damped[an.t <= move.duration].sum()),
            "error": an.error,
        },
        "qp": {**_summary(qp, setup), "limited_ticks": int(qp.limited.sum()), "error": qp.error},
        "timed": _timed(line, setup),
    }


def run() -> dict[str, Any]:
    """All three cases: ``{"fast_line": {...}, "beyond_reach": {...}, "near_singular": {...}}`` (module docstring)."""
    setup = Setup.default()
    return {"fast_line": fast_line(setup), "beyond_reach": beyond_reach(setup), "near_singular": near_singular(setup)}


def table(res: dict[str, Any]) -> str:
    """The figures as a Markdown table."""
    f, b, s = res["fast_line"], res["beyond_reach"], res["near_singular"]
    catch = "never" if f["qp"]["catch_up_s"] is None else f"{f['qp']['catch_up_s']:.2f} s"
    lines = [
        "| case | analytic | QP |",
        "|---|---|---|",
        f"| fast line ({f['peak_pen_speed_m_s']:.2f} m/s) | peak q̇/limit {f['analytic']['peak_velocity_ratio']:.2f} | "
        f"peak q̇/limit {f['qp']['peak_velocity_ratio']:.3f}; lag ≤ {f['qp']['max_path_error_mm']:.1f} mm, "
        f"off the line ≤ {f['qp']['max_off_line_mm']:.2f} mm, off the plane ≤ {f['qp']['max_off_plane_mm']:.3f} mm; "
        f"catches up {catch} after the end |",
        f"| same line timed from the joint limits ({f['timed']['duration_s']:.2f} s vs {f['duration_s']:.2f} s) | "
        f"peak q̇/limit {f['timed']['analytic']['peak_velocity_ratio']:.2f} | "
        f"peak q̇/limit {f['timed']['qp']['peak_velocity_ratio']:.2f}, "
        f"path error ≤ {f['timed']['qp']['max_path_error_mm']:.3f} mm |",
        f"| target {b['beyond_reach_mm']:.0f} mm beyond reach | "
        f"{'raises: ' + b['analytic']['error'] if b['analytic']['raised'] else 'did not raise'} | "
        f"{b['qp']['remaining_mm']:.1f} mm short (least possible on the plane {b['qp']['least_on_plane_mm']:.1f}, "
        f"in space {b['qp']['least_in_space_mm']:.1f}); peak q̇/limit {b['qp']['peak_velocity_ratio']:.3f}, "
        f"within limits: {'yes' if b['qp']['within_limits'] else 'no'} |",
        f"| {s['margin_mm']:.1f} mm short of full reach | peak q̇ {s['analytic']['peak_dq_rad_s']:.2f} rad/s "
        f"(q_r moves at up to {s['analytic']['peak_q_rate_rad_s']:.2f} rad/s), damped on "
        f"{s['analytic']['damped_ticks']} ticks | peak q̇ {s['qp']['peak_dq_rad_s']:.2f} rad/s, "
        f"path error ≤ {s['qp']['max_path_error_mm']:.2f} mm "
        f"({s['qp']['final_path_error_mm']:.3f} mm after the hold) |",
        f"| same, timed from the joint limits ({s['timed']['duration_s']:.2f} s vs {s['duration_s']:.2f} s) | "
        f"peak q̇/limit {s['timed']['analytic']['peak_velocity_ratio']:.2f} | "
        f"peak q̇/limit {s['timed']['qp']['peak_velocity_ratio']:.2f}, "
        f"path error ≤ {s['timed']['qp']['max_path_error_mm']:.3f} mm |",
    ]
    return "\n".join(lines)


def main() -> None:
    print(table(run()))


if __name__ == "__main__":
    main()
