"""Accuracy of the two inverse kinematics backends on the same reference, open loop.

Every move of a drawing's plan (``planning.prepare.prepare``: the FIBO plan by default, with the default config) is
sampled at the control rate, and the same samples p_r(t), ṗ_r(t) (with the look-ahead p_r(t + dt)) are fed to the
QP backend (the drawing's settings and plane task; its q_r carried from move to move, from home) and to the
analytic one. No robot, no tracker: what is compared is the joint reference each backend produces.

Measured, on the ticks where no limit binds (neither QP bound active, no analytic |q̇_r| above a joint's limit):

- pen path error |FK(q_r) − p_r| [mm] of each backend (FK by MuJoCo), max and RMS, over all ticks and pen-down;
- the joint-reference difference |q_r^qp − q_r^analytic| [rad] and |q̇_r^qp − q̇_r^analytic| [rad/s], max and RMS
  (the largest joint's, per tick).

Usage::

    python benchmarks/bench_accuracy.py [TEXT]
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

from fibo_qp.errors import IKError, ReachabilityError
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.kinematics.server import InverseBackend
from fibo_qp.messages import TaskState
from fibo_qp.planning.prepare import Job, prepare
from fibo_qp.sim.runner import make_ik


@dataclass
class OpenLoop:
    """What a backend produced for a sampled reference, one row per tick.

    Attributes:
        t: Time since the first tick [s], shape (k,).
        p_ref: Pen reference p_r(t) [m, world], shape (k, 3).
        q: Joint reference q_r(t) [rad], shape (k, n).
        dq: Joint reference q̇_r(t) [rad/s], shape (k, n).
        p: FK(q_r(t)) [m, world], shape (k, 3).
        limited: True where a QP bound was active in the step at that tick (False for the analytic backend).
        damped: True where the analytic IVK damped near a singularity (False for the QP).
        pen_down: True on ticks of ``draw`` moves.
        error: The message of the error that stopped the run early ("" when none).
    """

    t: np.ndarray
    p_ref: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    p: np.ndarray
    limited: np.ndarray
    damped: np.ndarray
    pen_down: np.ndarray
    error: str = ""

    def path_error_mm(self) -> np.ndarray:
        """|FK(q_r) − p_r| per tick [mm], shape (k,)."""
        return 1e3 * np.linalg.norm(self.p - self.p_ref, axis=1)


def open_loop(
    motions: Sequence[Any],
    ik: InverseBackend,
    fk: ForwardKinematics,
    dt: float,
    q0: np.ndarray,
    pen_down: Sequence[bool] | None = None,
    hold: float = 0.0,
) -> OpenLoop:
    """Feed the sampled references of ``motions`` to ``ik``, one step per control tick.

    Each motion (a ``LinearMove``) is sampled at τ = 0, dt, ... up to its end (the last sample at rest on it); the
    next one starts where it ends. ``hold`` [s] more ticks repeat the last reference. The backend is reset to
    ``q0`` [rad] first and carries its own state from motion to motion, as in the control loop. A
    ``ReachabilityError`` or ``IKError`` ends the run; its message is kept in ``error``.
    """
    ik.reset(q0)
    rows: list[tuple[float, np.ndarray, np.ndarray, np.ndarray, bool, bool, bool]] = []
    error = ""
    samples: list[tuple[Any, float, bool]] = []
    for i, m in enumerate(motions):
        down = bool(pen_down[i]) if pen_down is not None else False
        n = math.ceil(m.duration / dt - 1e-9)
        samples.extend((m, k * dt, down) for k in range(n + 1))
    if samples and hold > 0:
        last, tau, down = samples[-1]
        samples.extend((last, tau + k * dt, down) for k in range(1, math.ceil(hold / dt) + 1))
    for k, (m, tau, down) in enumerate(samples):
        ref: TaskState = m.reference(tau)
        ref_next: TaskState = m.reference(tau + dt)
        before = _limit_counts(ik)
        try:
            point = ik.step(ref, ref_next, dt)
        except (ReachabilityError, IKError) as exc:
            error = f"t = {k * dt:.3f} s: {exc}"
            break
        after = _limit_counts(ik)
        limited = after[0] > before[0] or after[1] > before[1]
        damped = after[2] > before[2]
        rows.append((k * dt, ref.p, np.array(point.q), np.array(point.dq), limited, damped, down))
    n = fk.robot.nq
    if not rows:
        empty = np.zeros((0, 3))
        none = np.zeros(0, dtype=bool)
        return OpenLoop(np.zeros(0), empty, np.zeros((0, n)), np.zeros((0, n)), empty, none, none, none, error)
    q = np.array([r[2] for r in rows])
    return OpenLoop(
        t=np.array([r[0] for r in rows]),
        p_ref=np.array([r[1] for r in rows]),
        q=q,
        dq=np.array([r[3] for r in rows]),
        p=np.array([fk.position(qk) for qk in q]),
        limited=np.array([r[4] for r in rows]),
        damped=np.array([r[5] for r in rows]),
        pen_down=np.array([r[6] for r in rows]),
        error=error,
    )


def _limit_counts(ik: object) -> tuple[int, int, int]:
    return (
        getattr(ik, "velocity_limited_steps", 0),
        getattr(ik, "range_limited_steps", 0),
        getattr(ik, "damped_steps", 0),
    )


def _stats(x: np.ndarray) -> dict[str, float]:
    """Max and RMS of ``x`` (zeros for an empty array)."""
    if x.size == 0:
        return {"max": 0.0, "rms": 0.0}
    return {"max": float(np.max(x)), "rms": float(np.sqrt(np.mean(x * x)))}


def compare(qp: OpenLoop, an: OpenLoop, velocity_limit: np.ndarray) -> dict[str, Any]:
    """The accuracy figures of two runs on the same samples (module docstring)."""
    over = np.any(np.abs(an.dq) > velocity_limit * (1 + 1e-9), axis=1)
    free = ~(qp.limited | over)
    dq_diff = np.max(np.abs(qp.q - an.q), axis=1)  # [rad], the worst joint
    ddq_diff = np.max(np.abs(qp.dq - an.dq), axis=1)  # [rad/s]

    def figures(mask: np.ndarray) -> dict[str, Any]:
        return {
            "ticks": int(mask.sum()),
            "qp_path_error_mm": _stats(qp.path_error_mm()[mask]),
            "analytic_path_error_mm": _stats(an.path_error_mm()[mask]),
            "q_ref_diff_rad": _stats(dq_diff[mask]),
            "dq_ref_diff_rad_s": _stats(ddq_diff[mask]),
        }

    return {
        "ticks": len(qp.t),
        "qp_limited_ticks": int(qp.limited.sum()),
        "analytic_over_limit_ticks": int(over.sum()),
        "analytic_damped_ticks": int(an.damped.sum()),
        "all": figures(free),
        "pen_down": figures(free & qp.pen_down),
    }


def run(text: str = "FIBO", overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """Plan ``text`` (default config, with ``overrides``) and compare the backends on it, open loop.

    Returns:
        ``{"text", "dt_s", "ticks", "qp_limited_ticks", "analytic_over_limit_ticks", "analytic_damped_ticks",
        "all": {...}, "pen_down": {...}}``, each of the last two with ``ticks`` and ``{"max", "rms"}`` of
        ``qp_path_error_mm``, ``analytic_path_error_mm``, ``q_ref_diff_rad`` and ``dq_ref_diff_rad_s``.

    Raises:
        RuntimeError: A backend failed on the plan (the plan is checked reachable, so it should not).
    """
    job = prepare(text, overrides=overrides)
    dt = 1.0 / job.config["sim"]["control_rate"]
    runs = {name: _open_loop_job(job, name, dt) for name in ("qp", "analytic")}
    for name, r in runs.items():
        if r.error:
            raise RuntimeError(f"the {name} backend failed on the {text!r} plan: {r.error}")
    return {"text": text, "dt_s": dt, **compare(runs["qp"], runs["analytic"], job.robot.velocity_limit)}


def _open_loop_job(job: Job, backend: str, dt: float) -> OpenLoop:
    ik = make_ik(dataclasses.replace(job, ik_name=backend))
    motions = [m.motion for m in job.moves]
    down = [m.pen_down for m in job.moves]
    return open_loop(motions, ik, ForwardKinematics(job.robot), dt, job.robot.q_home.copy(), down)


def table(res: dict[str, Any]) -> str:
    """The figures as a Markdown table."""
    lines = [
        f"Open loop on the {res['text']!r} plan, {res['ticks']} ticks at dt = {res['dt_s'] * 1e3:g} ms; "
        f"QP bound active on {res['qp_limited_ticks']}, analytic over a limit on "
        f"{res['analytic_over_limit_ticks']} (excluded)",
        "",
        "| ticks | QP path error max / RMS [mm] | analytic path error max / RMS [mm] | "
        "Δq_r (qp − analytic) max / RMS [rad] | Δq̇_r (qp − analytic) max / RMS [rad/s] |",
        "|---|---:|---:|---:|---:|",
    ]
    for name in ("all", "pen_down"):
        f = res[name]
        cells = [
            f"{f[k]['max']:.2e} / {f[k]['rms']:.2e}"
            for k in ("qp_path_error_mm", "analytic_path_error_mm", "q_ref_diff_rad", "dq_ref_diff_rad_s")
        ]
        lines.append(f"| {name.replace('_', '-')} ({f['ticks']}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    text = sys.argv[1] if len(sys.argv) > 1 else "FIBO"
    print(table(run(text)))


if __name__ == "__main__":
    main()
