"""α profiles, linear and joint moves, arcs, and timing that keeps every joint within its limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support import vec

from fibo_qp.errors import ConfigError, ReachabilityError
from fibo_qp.kinematics import AnalyticKinematics
from fibo_qp.paths.segments import Arc, Line
from fibo_qp.robot import Robot
from fibo_qp.timing.linear import (
    TimingSettings,
    sample_joint_path,
    time_linear,
)
from fibo_qp.trajectory.moves import AlphaProfile, LinearMove, TrajectoryError

CANVAS = np.array([0.19, -0.065, 0.0])  # defaults.yaml canvas origin [m]
DT = 1e-4  # [s] sampling step of the dense checks


def joint_extremes(move: LinearMove, kin: AnalyticKinematics, robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Peak |q̇_j| and |q̈_j| of IPK(p_r(t)) by finite differences, as fractions of each joint's limit."""
    t = np.arange(0.0, move.duration + DT, DT)
    q = np.array([kin.ipk(move.reference(ti).p) for ti in t])
    dq = np.diff(q, axis=0) / DT
    ddq = np.diff(q, 2, axis=0) / DT**2
    return np.abs(dq).max(axis=0) / robot.velocity_limit, np.abs(ddq).max(axis=0) / robot.acceleration_limit


def near_reach_arc(kin: AnalyticKinematics, gap: float) -> Arc:
    """An arc in the arm's x-z plane whose middle is ``gap`` [m] short of full reach (the stretched, singular pose)."""
    shoulder = np.array([kin.a0, 0.0, kin.h])
    d_mid = kin.reach_max - gap
    d_end, th = d_mid - 0.01, 0.1
    return Arc(
        shoulder + vec(d_end * math.cos(-th), 0.0, d_end * math.sin(-th)),
        shoulder + vec(d_mid, 0.0, 0.0),
        shoulder + vec(d_end * math.cos(th), 0.0, d_end * math.sin(th)),
    )


# --- α profile -------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("v", "a", "j", "t_min"),
    [(2.5, 25.0, 750.0, None), (1.0, 3.0, math.inf, None), (2.0, 10.0, 200.0, 3.0), (0.7, 50.0, 5000.0, 0.2)],
)
def test_alpha_profile_rest_to_rest_monotone_within_limits(v: float, a: float, j: float, t_min: float | None) -> None:
    prof = AlphaProfile(v, a, j, t_min)
    T = prof.duration
    assert prof.at(0.0) == (0.0, 0.0, 0.0)
    assert prof.at(T) == (1.0, 0.0, 0.0)
    assert prof.at(-1.0) == (0.0, 0.0, 0.0) and prof.at(T + 1.0) == (1.0, 0.0, 0.0)
    # Just inside the ends the profile is already (still) at rest to first order.
    for t_end in (1e-9, T - 1e-9):
        _, da, dda = prof.at(t_end)
        assert abs(da) < 1e-6 and (math.isinf(j) or abs(dda) < 1e-5)
    times = np.linspace(0.0, T, 20001)
    s = np.array([prof.at(ti) for ti in times])  # (k, 3): α, α̇, α̈
    assert np.all(np.diff(s[:, 0]) >= -1e-12), "α must not decrease"
    assert np.all(s[:, 1] >= -1e-9)
    assert np.abs(s[:, 1]).max() <= v * (1 + 1e-9)
    assert np.abs(s[:, 2]).max() <= a * (1 + 1e-9)
    if not math.isinf(j):
        jerk = np.diff(s[:, 2]) / np.diff(times)
        assert np.abs(jerk).max() <= j * (1 + 1e-6)
    if t_min is not None:
        assert T >= t_min - 1e-9
        assert prof.lengthened == (T > t_min + 1e-9)


def test_alpha_profile_honours_a_feasible_duration_and_records_a_lengthened_one() -> None:
    fastest = AlphaProfile(2.0, 10.0, 200.0).duration
    slow = AlphaProfile(2.0, 10.0, 200.0, minimum_duration=2 * fastest)
    assert slow.duration == pytest.approx(2 * fastest, abs=1e-9) and not slow.lengthened
    rushed = AlphaProfile(2.0, 10.0, 200.0, minimum_duration=0.5 * fastest)
    assert rushed.duration == pytest.approx(fastest, abs=1e-9) and rushed.lengthened
    assert rushed.requested_duration == 0.5 * fastest


@pytest.mark.parametrize(
    "args",
    [(0.0, 1.0), (-1.0, 1.0), (math.nan, 1.0), (math.inf, 1.0), (1.0, 0.0), (1.0, 1.0, -5.0), (1.0, 1.0, 0.0)],
)
def test_alpha_profile_rejects_bad_limits(args: tuple[float, ...]) -> None:
    with pytest.raises(ConfigError, match="α profile"):
        AlphaProfile(*args)


@pytest.mark.parametrize("t_min", [-0.1, math.inf, math.nan])
def test_alpha_profile_rejects_bad_duration(t_min: float) -> None:
    with pytest.raises(ConfigError, match="minimum_duration"):
        AlphaProfile(1.0, 1.0, 10.0, t_min)


# --- settings --------------------------------------------------------------------------------------------------


def test_timing_settings_from_config_and_errors(settings: TimingSettings) -> None:
    assert TimingSettings.from_mapping({}) == settings
    assert TimingSettings.from_mapping({"pen_speed": 0.2}).pen_speed == 0.2
    with pytest.raises(ConfigError, match="unknown key"):
        TimingSettings.from_mapping({"pen_sped": 0.2})
    with pytest.raises(ConfigError, match="joint_limit_margin"):
        TimingSettings.from_mapping({"joint_limit_margin": 1.5})
    with pytest.raises(ConfigError, match="samples_per_segment"):
        TimingSettings.from_mapping({"samples_per_segment": 0})
    with pytest.raises(ConfigError, match="pen_jerk"):
        TimingSettings.from_mapping({"pen_jerk": -1.0})


# --- arcs ------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_arc_lies_on_the_circle_through_its_points_and_sweeps_through_via(seed: int) -> None:
    rng = np.random.default_rng(seed)
    center, radius = rng.normal(size=3) * 0.1, 0.02
    u, w = np.linalg.qr(rng.normal(size=(3, 2)))[0].T  # orthonormal in-plane axes
    for a0, a_via, a_end in [(0.3, 1.0, 2.0), (0.0, 2.5, 5.5), (1.0, -1.0, -2.5)]:  # 1.7 rad, 5.5 rad (> π), cw
        pts = [center + radius * (math.cos(x) * u + math.sin(x) * w) for x in (a0, a_via, a_end)]
        arc = Arc(*pts)
        assert arc.sweep == pytest.approx(abs(a_end - a0), abs=1e-9)
        assert arc.length == pytest.approx(radius * abs(a_end - a0), rel=1e-9)
        s = np.linspace(0.0, 1.0, 201)
        p = np.array([arc.point(x) for x in s])
        np.testing.assert_allclose(np.linalg.norm(p - center, axis=1), radius, atol=1e-12)
        np.testing.assert_allclose(p[0], pts[0], atol=1e-12)
        np.testing.assert_allclose(p[-1], pts[2], atol=1e-12)
        # The angle advances monotonically in the sense start → via → end, and via is on the way.
        ang = np.unwrap(np.arctan2((p - center) @ w, (p - center) @ u))
        steps = np.diff(ang) * np.sign(a_end - a0)
        assert np.all(steps > 0)
        s_via = abs(a_via - a0) / abs(a_end - a0)
        np.testing.assert_allclose(arc.point(s_via), pts[1], atol=1e-12)


def test_arc_move_on_the_canvas_stays_on_its_circle(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    # A 20 mm-radius half circle on the canvas, from the origin, bulging toward +x.
    c = CANVAS + vec(0.0, 0.02, 0.0)
    arc = Arc(CANVAS, c + vec(0.02, 0.0, 0.0), CANVAS + vec(0.0, 0.04, 0.0))
    move = time_linear(arc, kin.ipk, kin.jacobian, lab_arm, settings)
    for t in np.linspace(0.0, move.duration, 101):
        ref = move.reference(t)
        assert np.linalg.norm(ref.p - c) == pytest.approx(0.02, abs=1e-12)
        assert abs(ref.p[2] - CANVAS[2]) < 1e-12
        assert abs((ref.p - c) @ ref.dp) < 1e-12  # tangent to the circle
    assert move.reference(move.duration / 2).p[0] > CANVAS[0] + 0.019  # sweeps through the via side
    assert np.linalg.norm(move.reference(move.duration).p - arc.end) < 1e-15


# --- linear moves ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["line", "arc"])
def test_linear_reference_velocity_and_acceleration_match_finite_differences(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings, kind: str
) -> None:
    seg = (
        Line(CANVAS, CANVAS + vec(0.03, 0.03, 0.0))
        if kind == "line"
        else Arc(CANVAS, CANVAS + vec(0.02, 0.02, 0.0), CANVAS + vec(0.0, 0.04, 0.0))
    )
    move = time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings)
    h = 1e-6
    for t in np.linspace(h, move.duration - h, 97):
        fd_v = (move.reference(t + h).p - move.reference(t - h).p) / (2 * h)
        np.testing.assert_allclose(move.reference(t).dp, fd_v, atol=1e-7)  # [m/s]
        fd_a = (move.reference(t + h).dp - move.reference(t - h).dp) / (2 * h)
        np.testing.assert_allclose(move.acceleration(t), fd_a, atol=1e-4)  # [m/s²]
    ref0, ref1 = move.reference(0.0), move.reference(move.duration)
    np.testing.assert_array_equal(ref0.p, seg.point(0.0))
    np.testing.assert_array_equal(ref1.p, move.end)
    assert not ref0.dp.any() and not ref1.dp.any()
    np.testing.assert_allclose(move.end, seg.point(1.0), atol=1e-15)


def test_linear_move_respects_pen_limits(lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings) -> None:
    move = time_linear(Line(CANVAS, CANVAS + vec(0.0, 0.04, 0.0)), kin.ipk, kin.jacobian, lab_arm, settings)
    t = np.arange(0.0, move.duration, DT)
    speed = np.array([np.linalg.norm(move.reference(ti).dp) for ti in t])
    acc = np.array([np.linalg.norm(move.acceleration(ti)) for ti in t])
    assert speed.max() <= settings.pen_speed * (1 + 1e-9)
    assert speed.max() >= 0.99 * settings.pen_speed  # the pen speed limit is what binds this line
    assert acc.max() <= settings.pen_acceleration * (1 + 1e-9)


def test_requested_duration_that_overdrives_a_joint_is_lengthened(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    seg = Line(CANVAS, CANVAS + vec(0.04, 0.0, 0.0))  # radial: joint_3 does most of the work
    requested = 0.05  # [s]
    samples = sample_joint_path(seg, kin.ipk, kin.jacobian, 64)
    # Even at constant speed over the requested time, some joint would exceed its limit.
    assert (np.abs(samples.dq).max(axis=0) / requested > lab_arm.velocity_limit).any()
    move = time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings, requested_duration=requested)
    assert move.lengthened and move.requested_duration == requested and move.duration > 10 * requested
    vel, acc = joint_extremes(move, kin, lab_arm)
    margin = settings.joint_limit_margin
    assert vel.max() <= margin * 1.01 and acc.max() <= margin * 1.01
    assert max(vel.max(), acc.max()) >= 0.5 * margin  # and it is not needlessly slow
    # A feasible request is kept.
    slower = time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings, requested_duration=2.0)
    assert slower.duration == pytest.approx(2.0, abs=1e-9) and not slower.lengthened


def test_segment_near_the_stretched_singular_pose_is_slowed_within_limits(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    near = near_reach_arc(kin, gap=0.0005)
    far = near_reach_arc(kin, gap=0.05)
    assert abs(kin.ipk(near.point(0.5))[2]) < 0.15  # within 0.15 rad of stretched
    move_near = time_linear(near, kin.ipk, kin.jacobian, lab_arm, settings)
    move_far = time_linear(far, kin.ipk, kin.jacobian, lab_arm, settings)
    assert move_near.duration > 1.5 * move_far.duration
    assert move_near.limits is not None and move_near.limits.binding == "joint_3 acceleration"
    vel, acc = joint_extremes(move_near, kin, lab_arm)
    assert vel.max() <= settings.joint_limit_margin * 1.01
    assert acc.max() <= settings.joint_limit_margin * 1.01
    # Timed by the pen limits alone, the same arc would overdrive a joint.
    L = near.length
    naive = LinearMove(near, AlphaProfile(settings.pen_speed / L, settings.pen_acceleration / L, settings.pen_jerk / L))
    vel_n, acc_n = joint_extremes(naive, kin, lab_arm)
    assert max(vel_n.max(), acc_n.max()) > 1.0


def test_random_segments_keep_every_joint_within_its_limit(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    rng = np.random.default_rng(7)
    peaks: list[float] = []
    while len(peaks) < 12:
        a = rng.uniform([0.08, -0.12, 0.0], [0.26, 0.12, 0.2])
        b = a + rng.normal(size=3) * 0.03
        seg = Line(a, b) if len(peaks) % 2 else Arc(a, (a + b) / 2 + rng.normal(size=3) * 0.015, b)
        try:
            move = time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings)
        except ReachabilityError:
            continue
        vel, acc = joint_extremes(move, kin, lab_arm)
        peaks.append(float(max(vel.max(), acc.max())))
    # Sampled at 33 points, checked densely: between samples a joint may pass its margin by a hair, never more.
    assert max(peaks) <= settings.joint_limit_margin * 1.01
    assert min(peaks) >= 0.3 * settings.joint_limit_margin


def test_sampled_joint_derivatives_match_finite_differences_of_ipk(kin: AnalyticKinematics) -> None:
    arc = Arc(CANVAS, CANVAS + vec(0.02, 0.02, 0.0), CANVAS + vec(0.0, 0.04, 0.0))
    smp = sample_joint_path(arc, kin.ipk, kin.jacobian, 16)
    h = 1e-5
    for i, s in enumerate(smp.s[1:-1], start=1):
        qm, q0, qp = (kin.ipk(arc.point(s + d)) for d in (-h, 0.0, h))
        np.testing.assert_allclose(smp.q[i], q0, atol=1e-12)
        np.testing.assert_allclose(smp.dq[i], (qp - qm) / (2 * h), atol=1e-7)
        np.testing.assert_allclose(smp.d2q[i], (qp - 2 * q0 + qm) / h**2, atol=1e-3)


def test_path_through_the_singular_pose_is_an_error(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    shoulder = np.array([kin.a0, 0.0, kin.h])
    seg = Line(shoulder + vec(0.2, 0.0, 0.0), shoulder + vec(kin.reach_max, 0.0, 0.0))  # ends fully stretched
    with pytest.raises(TrajectoryError, match="singular"):
        time_linear(seg, kin.ipk, kin.jacobian, lab_arm, settings)


# --- zero-length moves -----------------------------------------------------------------------------------------


def test_zero_length_moves_are_short_and_still(
    lab_arm: Robot, kin: AnalyticKinematics, settings: TimingSettings
) -> None:
    line = time_linear(Line(CANVAS, CANVAS.copy()), kin.ipk, kin.jacobian, lab_arm, settings)
    assert line.duration < 0.05
    np.testing.assert_array_equal(line.reference(line.duration / 2).p, CANVAS)
