"""Near-time-optimal drawing: composite paths, timing along the joint path, no stop where the stroke is smooth."""

from __future__ import annotations

import functools
import itertools
import json
import math
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
from ruckig import Trajectory
from support import vec

from fibo_qp.cli import main
from fibo_qp.errors import ConfigError
from fibo_qp.kinematics import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.paths.chain import PathChain, smooth_runs, tangent_angle
from fibo_qp.paths.segments import Arc, Line
from fibo_qp.planning import prepare as drawing
from fibo_qp.planning.plan import build_plan
from fibo_qp.record.trace import read_trace
from fibo_qp.robot import Robot
from fibo_qp.timing import path as path_timing
from fibo_qp.timing.linear import TimingSettings, path_grid, time_linear, time_linear_uniform
from fibo_qp.timing.path import fastest_velocity
from fibo_qp.timing.pieces import change_distance
from fibo_qp.trajectory.chained import ChainedRuckigProfile, PieceLimits, ProfileError, plan_piece
from fibo_qp.trajectory.moves import LinearMove

CANVAS = np.array([0.19, -0.065, 0.0])  # defaults.yaml canvas origin [m]
DT = 1e-4  # [s] sampling step of the dense checks


def bowl(origin: np.ndarray) -> list:
    """B's lower stroke shape at a 40 mm cap height: line, half circle (r = 10.8 mm), line, tangent-continuous."""
    a, b, c, d = origin, origin + vec(0.016, 0.0), origin + vec(0.016, -0.0216), origin + vec(0.0, -0.0216)
    return [Line(a, b), Arc(b, origin + vec(0.0268, -0.0108), c), Line(c, d)]


class Timed(NamedTuple):
    """A planned move and its timing."""

    kind: str
    letter: str
    motion: LinearMove

    @property
    def duration(self) -> float:
        return self.motion.duration


def timed_plan(text: str, lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings, **plan_kw: object) -> list:
    """Every move of the plan of ``text``, timed along its joint path (as the plan's preflight times it)."""
    job = drawing.prepare(text)
    p_home = ForwardKinematics(lab_arm).position(lab_arm.q_home)
    moves = build_plan(job.strokes, job.canvas.normal, job.canvas.lift, p_home, **plan_kw)  # type: ignore[arg-type]
    return [Timed(m.kind, m.letter, time_linear(m.segment, kin.ipk, kin.jacobian, lab_arm, settings)) for m in moves]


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


# --- the profile ---------------------------------------------------------------------------------------------

CHAIN_BREAKS = [0.0, 0.3, 0.6, 1.0]
CHAIN_VELOCITIES = [0.0, 1.2, 0.5, 0.0]  # [1/s]
CHAIN_LIMITS = [
    PieceLimits(2.0, 10.0, 8.0, 300.0),
    PieceLimits(1.2, 6.0, 6.0, 300.0),
    PieceLimits(1.5, 10.0, 5.0, 200.0),
]


def dense(prof: ChainedRuckigProfile, h: float = 1e-5) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, prof.duration + h, h)
    return t, np.array([prof.at(x) for x in t])


def test_chained_profile_is_ruckig_pieces_joined_continuously_at_rest_at_both_ends() -> None:
    prof = ChainedRuckigProfile(CHAIN_BREAKS, CHAIN_VELOCITIES, CHAIN_LIMITS)
    T = prof.duration
    assert len(prof.pieces) == 3
    t_start = 0.0
    for i, p in enumerate(prof.pieces):
        assert isinstance(p.trajectory, Trajectory) and p.duration == p.trajectory.duration > 0
        assert p.start_time == pytest.approx(t_start, abs=1e-15)
        assert (p.s_start, p.s_end) == (CHAIN_BREAKS[i], CHAIN_BREAKS[i + 1])
        assert (p.v_start, p.v_end, p.limits) == (CHAIN_VELOCITIES[i], CHAIN_VELOCITIES[i + 1], CHAIN_LIMITS[i])
        pos, vel, acc = p.trajectory.at_time(p.duration)  # each piece reaches its end state exactly
        assert abs(pos[0] - p.s_end) < 1e-12 and abs(vel[0] - p.v_end) < 1e-12 and abs(acc[0]) < 1e-12
        t_start += p.duration
    assert T == pytest.approx(t_start, abs=1e-15)
    np.testing.assert_array_equal(prof.breaks, CHAIN_BREAKS)
    assert prof.at(0.0) == (0.0, 0.0, 0.0) and prof.at(T) == (1.0, 0.0, 0.0) and prof.at(T + 1) == (1.0, 0.0, 0.0)
    assert prof.at(-1.0) == (0.0, 0.0, 0.0)
    # At each join α and α̇ are continuous, α̈ is zero, and α̇ is the join velocity (not a stop).
    for p, v in zip(prof.pieces[1:], CHAIN_VELOCITIES[1:-1], strict=True):
        before, after = np.array(prof.at(p.start_time - 1e-9)), np.array(prof.at(p.start_time + 1e-9))
        np.testing.assert_allclose(before[:2], after[:2], atol=1e-8)
        assert before[1] == pytest.approx(v, abs=1e-6) and abs(before[2]) < 1e-6 and abs(after[2]) < 1e-6
    # Just inside the ends the chain is at rest to first order.
    for x in (1e-9, T - 1e-9):
        assert abs(prof.at(x)[1]) < 1e-6 and abs(prof.at(x)[2]) < 1e-5
    t, pts = dense(prof)
    np.testing.assert_allclose(np.column_stack(prof.sample(t)), pts, atol=0)  # vectorised = scalar
    h = t[1] - t[0]
    np.testing.assert_allclose(np.diff(pts[:, 0]) / h, 0.5 * (pts[1:, 1] + pts[:-1, 1]), atol=1e-6)
    np.testing.assert_allclose(np.diff(pts[:, 1]) / h, 0.5 * (pts[1:, 2] + pts[:-1, 2]), atol=1e-3)
    assert np.all(np.diff(pts[:, 0]) >= -1e-15) and pts[:, 1].min() >= -1e-12  # never back along the path
    # Each piece within its own limits.
    jerk = np.diff(pts[:, 2]) / h
    for p in prof.pieces:
        inside = (t >= p.start_time) & (t <= p.start_time + p.duration)
        lim = p.limits
        assert pts[inside, 1].max() <= lim.velocity * (1 + 1e-9)
        assert pts[inside, 2].max() <= lim.acceleration * (1 + 1e-9)
        assert pts[inside, 2].min() >= -lim.deceleration * (1 + 1e-9)
        assert np.abs(jerk[inside[1:] & inside[:-1]]).max() <= lim.jerk * (1 + 1e-6)


def test_chained_profile_stretched_to_a_requested_duration_scales_its_limits() -> None:
    fast = ChainedRuckigProfile(CHAIN_BREAKS, CHAIN_VELOCITIES, CHAIN_LIMITS)
    T = fast.duration
    slow = ChainedRuckigProfile(CHAIN_BREAKS, CHAIN_VELOCITIES, CHAIN_LIMITS, minimum_duration=2 * T)
    assert slow.duration == pytest.approx(2 * T, abs=1e-9) and not slow.lengthened
    assert slow.natural_duration == pytest.approx(T, abs=1e-12) and slow.time_scale == pytest.approx(0.5)
    for p, q in zip(slow.pieces, fast.pieces, strict=True):
        assert p.duration == pytest.approx(2 * q.duration, rel=1e-9)
        assert p.limits.velocity == pytest.approx(q.limits.velocity / 2) and p.v_start == pytest.approx(q.v_start / 2)
        assert p.limits.acceleration == pytest.approx(q.limits.acceleration / 4)
        assert p.limits.jerk == pytest.approx(q.limits.jerk / 8)
    for x in np.linspace(0.0, T, 17):
        a_fast, v_fast, acc_fast = fast.at(x)
        a_slow, v_slow, acc_slow = slow.at(2 * x)
        assert a_slow == pytest.approx(a_fast, abs=1e-9) and v_slow == pytest.approx(v_fast / 2, abs=1e-9)
        assert acc_slow == pytest.approx(acc_fast / 4, abs=1e-8)
    rushed = ChainedRuckigProfile(CHAIN_BREAKS, CHAIN_VELOCITIES, CHAIN_LIMITS, minimum_duration=T / 2)
    assert rushed.lengthened and rushed.duration == pytest.approx(T, abs=1e-12)
    slowed = ChainedRuckigProfile(CHAIN_BREAKS, CHAIN_VELOCITIES, CHAIN_LIMITS, slowdown=1.5)
    assert slowed.duration == pytest.approx(1.5 * T, rel=1e-9) and slowed.requested_duration is None


def test_chained_profile_rejects_bad_chains() -> None:
    with pytest.raises(ProfileError, match="zero at both ends"):
        ChainedRuckigProfile(CHAIN_BREAKS, [0.0, 1.2, 0.5, 0.1], CHAIN_LIMITS)
    with pytest.raises(ProfileError, match="increase strictly"):
        ChainedRuckigProfile([0.0, 0.6, 0.3, 1.0], CHAIN_VELOCITIES, CHAIN_LIMITS)
    with pytest.raises(ProfileError, match="n = 2 piece limits"):
        ChainedRuckigProfile(CHAIN_BREAKS, CHAIN_VELOCITIES, CHAIN_LIMITS[:2])
    # Braking from 1.2 to 0.5 1/s takes more than 0.01 of the path under these limits: Ruckig has no profile.
    with pytest.raises(ProfileError, match="piece 1 of 3") as info:
        ChainedRuckigProfile([0.0, 0.3, 0.31, 1.0], CHAIN_VELOCITIES, CHAIN_LIMITS)
    assert info.value.piece == 1
    with pytest.raises(ConfigError, match="minimum_duration"):
        ChainedRuckigProfile(CHAIN_BREAKS, CHAIN_VELOCITIES, CHAIN_LIMITS, minimum_duration=-1.0)


def test_change_distance_is_enough_for_ruckig() -> None:
    rng = np.random.default_rng(3)
    for _ in range(300):
        v0, v1 = rng.uniform(0.0, 2.0, 2)
        lim = PieceLimits(2.0, rng.uniform(1.0, 20.0), rng.uniform(1.0, 20.0), rng.uniform(20.0, 2000.0))
        d = change_distance(v0, v1, lim.acceleration if v1 > v0 else lim.deceleration, lim.jerk)
        traj = plan_piece(0.2, 0.2 + d * (1 + 1e-7), v0, v1, lim)
        assert traj.duration > 0
    assert change_distance(1.0, 0.5, 5.0, 100.0) == pytest.approx(0.75 * (0.5 / 5.0 + 5.0 / 100.0))
    assert change_distance(1.0, 1.1, 5.0, 100.0) == pytest.approx(1.05 * 2 * math.sqrt(0.1 / 100.0))


def test_fastest_velocity_matches_the_closed_form_trapezoid() -> None:
    # |α̇| ≤ V, |α̈| ≤ A: the time-optimal rest-to-rest profile takes 1/V + V/A (a trapezoid, V² < A).
    V, A = 2.0, 10.0
    s = np.linspace(0.0, 1.0, 2001)
    a = np.tile([1.0, -1.0], (len(s), 1))
    x = fastest_velocity(s, a, np.zeros_like(a), np.full_like(a, A), np.full(len(s), V * V))
    v = np.sqrt(x)
    assert float(np.sum(2 * np.diff(s) / (v[:-1] + v[1:]))) == pytest.approx(1 / V + V / A, rel=2e-3)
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
    # The slow stretch has pieces of its own: the piece over the stretched pose has the lowest α̇ limit, well below
    # that of the lead-in line's pieces.
    pieces = move.profile.pieces
    assert len(pieces) >= 3
    mid = (chain.joins[0] + 1) / 2
    slow = next(p for p in pieces if p.s_start <= mid <= p.s_end)
    assert slow.limits.velocity == min(p.limits.velocity for p in pieces)
    assert max(p.limits.velocity for p in pieces if p.s_end <= chain.joins[0]) > 2.0 * slow.limits.velocity
    assert max(move.limits.peaks.values()) <= 1.0 + 1e-3


def test_an_excess_found_by_the_check_tightens_the_limits_or_slows_the_move(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings, monkeypatch: pytest.MonkeyPatch
) -> None:
    seg = Arc(CANVAS, CANVAS + vec(0.02, 0.02), CANVAS + vec(0.0, 0.04))
    base = time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings)
    assert base.limits.rounds == 1 and base.limits.slowdown == 1.0
    real = path_timing.usage
    calls: list[int] = []

    def inflated(*args: object, every: bool) -> tuple[np.ndarray, list[str]]:
        share, names = real(*args)  # type: ignore[arg-type]
        calls.append(1)
        return (share * 1.05 if every or len(calls) == 1 else share), names

    # Once: the limits are tightened around the excess and the chain planned again, a little slower.
    monkeypatch.setattr(path_timing, "usage", functools.partial(inflated, every=False))
    once = time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings)
    assert once.limits.rounds == 2 and once.limits.slowdown == 1.0
    assert base.duration < once.duration < 1.06 * base.duration
    # Always (an excess tightening does not reduce): time is stretched uniformly instead.
    calls.clear()
    monkeypatch.setattr(path_timing, "usage", functools.partial(inflated, every=True))
    always = time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings)
    assert always.limits.slowdown > 1.0 and always.duration > base.duration
    assert always.profile.time_scale == pytest.approx(1.0 / always.limits.slowdown)


def test_grid_samples_both_sides_of_every_join(settings: TimingSettings) -> None:
    chain = PathChain(bowl(CANVAS))
    s = path_grid(chain, settings)
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
    for b in chain.joins:
        assert b in s and np.any((s < b) & (s > b - 1e-8))
    assert np.diff(s).max() * chain.length <= 5e-4 + 1e-12


def test_every_move_is_a_chain_of_ruckig_pieces(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    moves = timed_plan("FIBO", lab_arm, kin, settings)
    for m in moves:
        prof = m.motion.profile
        assert isinstance(prof, ChainedRuckigProfile)
        pieces = prof.pieces
        assert pieces[0].s_start == 0.0 and pieces[-1].s_end == 1.0
        assert pieces[0].v_start == 0.0 and pieces[-1].v_end == 0.0  # at rest at both ends
        assert prof.at(0.0) == (0.0, 0.0, 0.0) and prof.at(prof.duration) == (1.0, 0.0, 0.0)
        for p, q in itertools.pairwise(pieces):
            assert isinstance(p.trajectory, Trajectory) and p.duration == p.trajectory.duration > 0
            assert p.s_end == q.s_start and p.v_end == q.v_start
            assert q.start_time == pytest.approx(p.start_time + p.duration, abs=1e-12)
            end, start = p.trajectory.at_time(p.duration), q.trajectory.at_time(0.0)
            assert abs(end[0][0] - start[0][0]) < 1e-12 and abs(end[1][0] - start[1][0]) < 1e-12  # α, α̇
            assert abs(end[2][0]) < 1e-9 and start[2][0] == 0.0  # α̈ = 0 at the join
        assert prof.duration == pytest.approx(pieces[-1].start_time + pieces[-1].duration, abs=1e-12)
        if m.kind == "draw" and getattr(m.motion.path, "joins", ()):  # B's bowls, the O: the limit varies
            assert len(pieces) >= 3 and min(p.v_start for p in pieces[1:]) > 0  # no stop at a join
        assert max(m.motion.limits.peaks.values()) <= 1.0 + 1e-3


@pytest.mark.parametrize("text", ["B", "O"])
def test_smooth_stretches_are_drawn_without_a_stop(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings, text: str
) -> None:
    draws = [m for m in timed_plan(text, lab_arm, kin, settings) if m.kind == "draw"]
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


def test_closed_loop_o_in_one_move_does_not_stop(tmp_path: Path) -> None:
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


def test_pen_down_time_within_a_quarter_of_the_time_optimal_bound() -> None:
    pytest.importorskip("toppra")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    try:
        import bench_timing
    finally:
        sys.path.pop(0)
    res = bench_timing.run("FIBO")
    assert res["total"]["ratio"] <= 1.25, bench_timing.markdown(res)
    assert max(r["ratio"] for r in res["letters"].values()) <= 1.25, bench_timing.markdown(res)
    assert res["total"]["ratio"] >= 1.0  # the bound is a bound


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
