"""Near-time-optimal drawing: composite paths, timing along the joint path, no stop where the stroke is smooth."""

from __future__ import annotations

import functools
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fibo_qp import drawing
from fibo_qp.cli import main
from fibo_qp.kinematics import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.path import Arc, Line
from fibo_qp.path_chain import PathChain, smooth_runs, split_near_end, tangent_angle
from fibo_qp.path_profile import PathProfile, ProfileError
from fibo_qp.path_timing import fastest_velocity
from fibo_qp.robot import Robot
from fibo_qp.scheduling.plan import build_plan, time_plan
from fibo_qp.scheduling.proximity import ProximityDetector
from fibo_qp.timing import TimingSettings, path_grid, time_linear, time_linear_uniform
from fibo_qp.trace_io import read_trace

CANVAS = np.array([0.19, -0.065, 0.0])  # defaults.yaml canvas origin [m]
DT = 1e-4  # [s] sampling step of the dense checks


def vec(x: float, y: float, z: float = 0.0) -> np.ndarray:
    """A 3-vector [m]."""
    return np.array([x, y, z])


@pytest.fixture(scope="module")
def kin(lab_arm: Robot) -> AnalyticKinematics:
    return AnalyticKinematics(lab_arm)


@pytest.fixture(scope="module")
def settings() -> TimingSettings:
    return TimingSettings.default()


def bowl(origin: np.ndarray) -> list:
    """B's lower stroke shape at a 40 mm cap height: line, half circle (r = 10.8 mm), line, tangent-continuous."""
    a, b, c, d = origin, origin + vec(0.016, 0.0), origin + vec(0.016, -0.0216), origin + vec(0.0, -0.0216)
    return [Line(a, b), Arc(b, origin + vec(0.0268, -0.0108), c), Line(c, d)]


def timed_plan(text: str, lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings, **plan_kw: object) -> list:
    job = drawing.prepare(text)
    p_home = ForwardKinematics(lab_arm).position(lab_arm.q_home)
    moves = build_plan(job.strokes, job.canvas.normal, job.canvas.lift, p_home, **plan_kw)  # type: ignore[arg-type]
    return time_plan(moves, kin.ipk, kin.jacobian, lab_arm, settings)


def joint_extremes(move: object, kin: AnalyticKinematics, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Peak |q̇_j| and |q̈_j| of IPK(p_r(t)) by finite differences, as fractions of each joint's limit."""
    t = np.arange(0.0, move.duration + DT, DT)  # type: ignore[attr-defined]
    q = np.array([kin.ipk(move.reference(ti).p) for ti in t])  # type: ignore[attr-defined]
    dq = np.diff(q, axis=0) / DT
    ddq = np.diff(q, 2, axis=0) / DT**2
    return np.abs(dq).max(axis=0) / robot.velocity_limit, np.abs(ddq).max(axis=0) / robot.acceleration_limit


# --- composite paths -------------------------------------------------------------------------------------------


def test_path_chain_is_parametrised_by_arc_length_and_matches_its_derivatives() -> None:
    chain = PathChain(bowl(CANVAS))
    L = sum(seg.length for seg in bowl(CANVAS))
    assert chain.length == pytest.approx(L, rel=1e-12)
    np.testing.assert_allclose(chain.point(0.0), CANVAS, atol=1e-15)
    np.testing.assert_allclose(chain.point(1.0), CANVAS + vec(0.0, -0.0216), atol=1e-15)
    s = np.linspace(0.0, 1.0, 401)
    np.testing.assert_allclose([np.linalg.norm(chain.d1(x)) for x in s], L, rtol=1e-9)  # |p′| = L everywhere
    h = 1e-6
    for x in np.linspace(0.01, 0.99, 37):
        if min(abs(x - b) for b in chain.breaks) < 2 * h:
            continue
        np.testing.assert_allclose(chain.d1(x), (chain.point(x + h) - chain.point(x - h)) / (2 * h), atol=1e-8)
        np.testing.assert_allclose(chain.d2(x), (chain.d1(x + h) - chain.d1(x - h)) / (2 * h), atol=1e-5)
    # The tangent is continuous across the joins; the curvature jumps there (line into arc).
    for b in chain.joins:
        np.testing.assert_allclose(chain.d1(b - 1e-12), chain.d1(b), atol=1e-6 * L)
    assert np.linalg.norm(chain.d2(chain.joins[0] - 1e-9)) < 1e-9
    assert np.linalg.norm(chain.d2(chain.joins[0])) == pytest.approx(L**2 / 0.0108, rel=1e-6)


def test_path_chain_rejects_segments_that_do_not_meet() -> None:
    with pytest.raises(ValueError, match=r"starts .* away"):
        PathChain([Line(CANVAS, CANVAS + vec(0.01, 0.0)), Line(CANVAS + vec(0.011, 0.0), CANVAS + vec(0.02, 0.0))])
    with pytest.raises(ValueError, match="at least one"):
        PathChain([])


def test_smooth_runs_cut_at_corners_only() -> None:
    a, b, c = CANVAS, CANVAS + vec(0.0, 0.04), CANVAS + vec(0.0144, 0.04)
    stem, bar = Line(a, b), Line(b, c)  # 90° corner
    arc = Arc(c, c + vec(0.0092, -0.0092), c + vec(0.0, -0.0184))  # leaves c along +x, as the bar arrives
    assert tangent_angle(stem, bar) == pytest.approx(math.pi / 2)
    assert tangent_angle(bar, arc) < 1e-9
    runs = smooth_runs([stem, bar, arc])
    assert [len(r) for r in runs] == [1, 2]
    # A kink of 1° is a corner at the default 0.5° tolerance, and smooth at 2°.
    d = Line(b, b + 0.01 * vec(math.sin(math.radians(1.0)), math.cos(math.radians(1.0))))
    assert [len(r) for r in smooth_runs([stem, d])] == [1, 1]
    assert [len(r) for r in smooth_runs([stem, d], tolerance=math.radians(2.0))] == [2]


def test_closed_loop_is_cut_where_it_is_farthest_from_its_end() -> None:
    top, bottom = CANVAS + vec(0.0, 0.04), CANVAS
    left = Arc(top, CANVAS + vec(-0.02, 0.02), bottom)
    right = Arc(bottom, CANVAS + vec(0.02, 0.02), top)
    parts = split_near_end([left, right], guard=1e-3)
    assert [len(p) for p in parts] == [1, 1]
    np.testing.assert_allclose(parts[0][-1].point(1.0), bottom, atol=1e-15)
    open_run = bowl(CANVAS)
    assert [[id(s) for s in p] for p in split_near_end(open_run, guard=1e-3)] == [[id(s) for s in open_run]]
    # A single arc that nearly closes on itself is halved.
    c, r = CANVAS, 0.02
    nearly = Arc(c + vec(r, 0.0), c + vec(-r, 0.0), c + vec(r * math.cos(-0.02), r * math.sin(-0.02)))
    assert len(split_near_end([nearly], guard=1e-3)) == 2


# --- the profile -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("tau", [0.0, 0.03])
def test_path_profile_is_consistent_rest_to_rest_and_jerk_bounded(tau: float) -> None:
    s = np.linspace(0.0, 1.0, 401)
    v = np.minimum(np.minimum(np.sqrt(2 * 8.0 * s), np.sqrt(2 * 8.0 * (1 - s))), 2.0 - 0.8 * np.sin(math.pi * s) ** 8)
    prof = PathProfile(s, v, tau)
    T = prof.duration
    assert prof.at(0.0) == (0.0, 0.0, 0.0) and prof.at(T) == (1.0, 0.0, 0.0) and prof.at(T + 1) == (1.0, 0.0, 0.0)
    t = np.linspace(0.0, T, 40001)
    pts = np.array([prof.at(x) for x in t])
    np.testing.assert_allclose(np.column_stack(prof.sample(t)), pts, atol=1e-12)  # vectorised = scalar
    h = t[1] - t[0]
    # Trapezoid rule on α̇: exact on each piece, off by ~|Δα̈|·h/8 across a jump of α̈ (τ = 0).
    np.testing.assert_allclose(np.diff(pts[:, 0]) / h, 0.5 * (pts[1:, 1] + pts[:-1, 1]), atol=1e-6 if tau else 1e-4)
    assert np.all(np.diff(pts[:, 0]) >= -1e-15) and np.all(pts[:, 1] >= -1e-12)
    assert pts[:, 1].max() <= v.max() * (1 + 1e-9)
    raw_acc = np.diff(v**2) / (2 * np.diff(s))
    assert np.abs(pts[:, 2]).max() <= np.abs(raw_acc).max() * (1 + 1e-9)
    if tau > 0:
        np.testing.assert_allclose(np.diff(pts[:, 1]) / h, 0.5 * (pts[1:, 2] + pts[:-1, 2]), atol=1e-3)
        jerk = np.abs(np.diff(pts[:, 2]) / h).max()
        assert jerk <= (raw_acc.max() - raw_acc.min()) / tau * (1 + 1e-6)
        assert abs(prof.at(1e-6)[2]) < 1e-3 and abs(prof.at(T - 1e-6)[2]) < 1e-3  # α̈ ramps in and out
    stretched = PathProfile(s, v, tau, minimum_duration=2 * T)
    assert stretched.duration == pytest.approx(2 * T) and not stretched.lengthened
    assert stretched.at(T)[1] == pytest.approx(0.5 * prof.at(T / 2)[1])


def test_path_profile_rejects_a_stop_inside() -> None:
    s = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ProfileError, match="never zero at two neighbours"):
        PathProfile(s, np.array([0.0, 1.0, 0.0, 0.0, 0.0]))


def test_fastest_velocity_matches_the_closed_form_trapezoid() -> None:
    # |α̇| ≤ V, |α̈| ≤ A: the time-optimal rest-to-rest profile takes 1/V + V/A (a trapezoid, V² < A).
    V, A = 2.0, 10.0
    s = np.linspace(0.0, 1.0, 2001)
    a = np.tile([1.0, -1.0], (len(s), 1))
    x = fastest_velocity(s, a, np.zeros_like(a), np.full_like(a, A), np.full(len(s), V * V))
    assert PathProfile(s, np.sqrt(x)).duration == pytest.approx(1 / V + V / A, rel=2e-3)
    assert x.max() == pytest.approx(V * V)


# --- timing along the joint path -------------------------------------------------------------------------------


def test_stroke_past_the_singular_pose_keeps_every_joint_within_its_limits(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    # A line into an arc whose middle passes 0.5 mm short of full reach (the stretched, singular pose).
    shoulder = np.array([kin.a0, 0.0, kin.h])
    d_mid, th = kin.reach_max - 0.0005, 0.1
    d_end = d_mid - 0.01
    a0 = shoulder + vec(d_end * math.cos(-th), 0.0, d_end * math.sin(-th))
    arc = Arc(a0, shoulder + vec(d_mid, 0.0, 0.0), shoulder + vec(d_end * math.cos(th), 0.0, d_end * math.sin(th)))
    lead = Line(a0 - 0.04 * arc.d1(0.0) / arc.length, a0)  # 40 mm straight into the arc, tangent to it
    chain = PathChain([lead, arc])
    assert len(smooth_runs([lead, arc])) == 1
    assert abs(kin.ipk(arc.point(0.5))[2]) < 0.15  # within 0.15 rad of stretched
    move = time_linear(chain, kin.ipk, kin.jacobian, lab_arm, settings)
    vel, acc = joint_extremes(move, kin, lab_arm)
    m = settings.joint_limit_margin
    assert vel.max() <= m * 1.01 and acc.max() <= m * 1.01
    assert max(acc.max(), vel.max()) >= 0.95 * m  # a limit binds: not needlessly slow
    # The slow stretch slows only itself: the pen is far faster on the lead-in line than at the stretched pose.
    t = np.linspace(0.0, move.duration, 2001)
    s = np.array([move.profile.at(x)[0] for x in t])
    speed = np.array([np.linalg.norm(move.reference(x).dp) for x in t])
    on_line = speed[(s > 0.05) & (s < chain.joins[0])].max()
    near_singular = speed[np.abs(s - (chain.joins[0] + 1) / 2) < 0.02].max()
    assert on_line > 2.0 * near_singular
    uniform = sum(time_linear_uniform(seg, kin.ipk, kin.jacobian, lab_arm, settings).duration for seg in (lead, arc))
    assert move.duration < 0.8 * uniform


def test_grid_samples_both_sides_of_every_join(settings: TimingSettings) -> None:
    chain = PathChain(bowl(CANVAS))
    s = path_grid(chain, settings)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
    for b in chain.joins:
        assert b in s and np.any((s < b) & (s > b - 1e-8))
    assert np.diff(s).max() * chain.length <= 5e-4 + 1e-12


@pytest.mark.parametrize("text", ["B", "O"])
def test_smooth_stretches_are_drawn_without_a_stop(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings, text: str
) -> None:
    draws = [m for m in timed_plan(text, lab_arm, kin, settings, proximity_guard=None) if m.kind == "draw"]
    job = drawing.prepare(text)
    assert len(draws) == sum(len(smooth_runs(ws.segments)) for ws in job.strokes)  # one move per smooth stretch
    assert len(draws) == {"B": 3, "O": 1}[text]
    joins = 0
    for m in draws:
        T = m.duration
        t = np.linspace(0.02 * T, 0.98 * T, 2001)
        speed = np.array([np.linalg.norm(m.motion.reference(x).dp) for x in t])
        assert speed.min() > 1e-3  # [m/s]: strictly moving inside
        for b in getattr(m.motion.path, "joins", ()):
            joins += 1
            # At each join, where the plan used to stop, the pen keeps at least 30 % of the move's top speed.
            i = int(np.argmin([abs(m.motion.profile.at(x)[0] - b) for x in t]))
            assert speed[i] >= 0.3 * speed.max()
    assert joins == {"B": 3, "O": 1}[text]


def test_faster_than_one_uniform_profile_per_segment(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    job = drawing.prepare("FIBO")
    new = sum(m.duration for m in job.moves if m.kind == "draw")
    old = sum(
        time_linear_uniform(seg, kin.ipk, kin.jacobian, lab_arm, settings).duration
        for ws in job.strokes
        for seg in ws.segments
    )
    assert new < 0.85 * old


# --- closed loop -----------------------------------------------------------------------------------------------


class LeavingProximity(ProximityDetector):
    """Reports a via point only once the pen has been more than 2ε away from it: a closed loop can be one move."""

    def set_target(self, p_f: np.ndarray, q_f: np.ndarray | None = None) -> None:
        super().set_target(p_f, q_f)
        self._armed = False

    def check(self, p: np.ndarray, q: np.ndarray) -> bool:
        if not self._armed:
            self._armed = self.distance(p, q) > 2 * self.epsilon
            return False
        return super().check(p, q)


def draw(tmp: Path, text: str, ik: str = "analytic") -> tuple[dict, object]:
    assert main(["draw", text, "--ik", ik, "--out", str(tmp)]) == 0
    return json.loads((tmp / "report.json").read_text()), read_trace(tmp / "trace.csv")


@pytest.mark.parametrize("ik", ["qp", "analytic"])
def test_closed_loop_draw_of_o_keeps_the_budgets(tmp_path: Path, ik: str) -> None:
    report, _ = draw(tmp_path, "O", ik)
    assert report["ok"], report["violations"]
    assert report["max_path_error_mm"] <= 0.3 and report["max_off_plane_mm"] <= 0.2
    assert max(j["peak_ratio"] for j in report["joints"].values()) <= 1.02
    assert 1.2 < report["pen_down_s"] < 1.9  # [s] two half circles, 0.126 m in all, at up to 0.1 m/s


def test_closed_loop_o_in_one_move_does_not_stop(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(drawing, "build_plan", functools.partial(build_plan, proximity_guard=None))
    monkeypatch.setattr(drawing, "ProximityDetector", LeavingProximity)
    report, trace = draw(tmp_path, "O")
    assert report["ok"], report["violations"]
    down = np.flatnonzero(trace.state == "DRAW")  # type: ignore[attr-defined]
    assert np.all(np.diff(down) == 1)  # one draw move
    t, p = trace.t[down], trace.p[down]  # type: ignore[attr-defined]
    speed = np.linalg.norm(np.gradient(p, t, axis=0), axis=1)
    inner = (t > t[0] + 0.1 * (t[-1] - t[0])) & (t < t[-1] - 0.1 * (t[-1] - t[0]))
    # Measured, the pen never slows below 60 % of its top speed between the first and the last tenth of the loop.
    assert speed[inner].min() >= 0.6 * speed.max()
    assert report["pen_down_s"] < 1.55


def test_benchmark_skips_cleanly_without_toppra(monkeypatch: pytest.MonkeyPatch) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    try:
        import bench_timing
    finally:
        sys.path.pop(0)
    monkeypatch.setitem(sys.modules, "toppra", None)
    res = bench_timing.run("I")
    assert "skipped" in res and "pip install" in res["skipped"]
    assert bench_timing.markdown(res) == res["skipped"]
