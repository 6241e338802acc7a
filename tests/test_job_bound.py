"""The lower bound of the job time: its pieces against closed forms, finite differences and dense samples."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from fibo_qp.analysis.hop_bound import NormalLadder, hop_time, reach_radius, rest_to_rest, rise_time
from fibo_qp.analysis.normal_accel import NormalAccel, NormalAccelBound, box_max_quadratic
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.robot import Robot

N = np.array([0.0, 0.0, 1.0])
ORIGIN = np.array([0.19, -0.065, 0.0])


@pytest.fixture(scope="module")
def arm() -> tuple[Robot, NormalAccel, AnalyticKinematics]:
    robot = Robot.load("lab_arm")
    return robot, NormalAccel(robot, N, ORIGIN), AnalyticKinematics(robot, branch="up")


def test_box_max_quadratic_is_the_maximum_over_the_box() -> None:
    rng = np.random.default_rng(3)
    v = np.array([1.0, 0.7, 1.3])
    grid = np.array(list(itertools.product(*(np.linspace(-vi, vi, 41) for vi in v))))
    for _ in range(30):
        m = rng.normal(size=(3, 3))
        h = (m + m.T) / 2
        sampled = float(np.max(np.einsum("ki,ij,kj->k", grid, h, grid)))
        exact = box_max_quadratic(h, v)
        assert sampled <= exact + 1e-12
        assert exact - sampled <= 0.01 * max(1.0, abs(exact))


def test_normal_derivatives_match_the_closed_form_and_finite_differences(arm: tuple) -> None:
    _, accel, kin = arm
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform(-2.0, 2.0, 3)
        z, g, h = accel.derivatives(q)
        assert z == pytest.approx(kin.position(q)[2] - ORIGIN[2], abs=1e-12)
        np.testing.assert_allclose(g, kin.jacobian(q)[2], atol=1e-12)
        e = 1e-5
        fd = np.array([(kin.jacobian(q + e * d)[2] - kin.jacobian(q - e * d)[2]) / (2 * e) for d in np.eye(3)])
        np.testing.assert_allclose(h, fd, atol=1e-8)


@pytest.mark.parametrize("normal", [(0.0, 0.0, 1.0), (0.0, 0.6, 0.8)])
def test_certified_bound_is_above_the_normal_acceleration_of_sampled_motions(arm: tuple, normal: tuple) -> None:
    robot, _, kin = arm
    n, o = np.array(normal), np.array([0.17, -0.03, 0.0])
    accel = NormalAccel(robot, n, o)  # a tilted canvas: the yaw joint moves the pen along the normal too
    q0 = kin.ipk(o)
    d = reach_radius(0.15, accel.v, accel.a)
    tol = 0.01 if normal[2] == 1.0 else 0.05
    b = accel.bound([(q0 - d, q0 + d)], (0.0, 0.03), tol=tol)
    assert b.up() >= b.found[0] + b.found[1] - 1e-12 and b.linear - b.found[0] <= tol + 1e-12
    rng = np.random.default_rng(1)
    worst_up = worst_down = 0.0
    for _ in range(4000):
        q = q0 + rng.uniform(-1, 1, 3) * d
        if not 0.0 <= (kin.position(q) - o) @ n <= 0.03:
            continue
        dq = rng.choice([-1.0, 1.0], 3) * accel.v * rng.uniform(0.5, 1.0, 3)
        g = n @ kin.jacobian(q)
        for sign in (1.0, -1.0):
            ddq = sign * np.sign(g) * accel.a
            e = 1e-4  # z̈ of q(t) = q + dq t + ddq t²/2 at t = 0, by central differences of the position
            zs = [n @ kin.position(q + dq * t + ddq * t * t / 2) for t in (-e, 0.0, e)]
            zdd = (zs[0] - 2 * zs[1] + zs[2]) / e**2
            worst_up, worst_down = max(worst_up, zdd), max(worst_down, -zdd)
    assert 0.4 < worst_up <= b.up() + 1e-6
    assert 0.4 < worst_down <= b.down() + 1e-6
    assert b.up() - worst_up < 0.3  # the bound is not vacuous: near what sampled motions reach


class _Constant(NormalLadder):
    """A ladder whose every rung is the same constant bound."""

    def rung(self, k: int) -> NormalAccelBound:
        return self._cache[0]


@pytest.mark.parametrize(("up", "down"), [(0.6, 0.6), (1.2, 0.7)])
def test_hop_time_is_the_bang_bang_time_under_constant_limits(arm: tuple, up: float, down: float) -> None:
    _, accel, _ = arm
    ladder = _Constant(accel, np.zeros((1, 3)), z_top=1.0)
    low = min(up, down)  # L; the joint speeds add the rest once σ = 1 (from t = 1/4 s on the lab arm)
    ladder._cache[0] = NormalAccelBound(low, up - low, down - low, (0.0, 0.0, 0.0), 0)
    h = 0.01
    t = hop_time(ladder, h)
    if up == down:
        exact = 4 * math.sqrt(h / up)
        assert exact - 2e-3 <= t <= exact  # below it (the grid errs on the safe side), by at most two cells
    else:  # a rise at A₊ until σ grows, a stop at A₋: the time lies between the bang-bang times of the extremes
        lo = 2 * math.sqrt(2 * h * (up + down) / (up * down))
        hi = 2 * math.sqrt(2 * h * (2 * min(up, down)) / min(up, down) ** 2)
        assert lo - 2e-3 <= t <= hi
    with pytest.raises(ValueError, match="band"):
        rise_time(ladder, 2.0)


def test_rest_to_rest_is_the_slowest_joints_time() -> None:
    v, a = np.array([1.0, 1.0]), np.array([4.0, 4.0])
    assert rest_to_rest(np.array([0.16, 0.0]), v, a) == pytest.approx(2 * math.sqrt(0.16 / 4))  # triangle
    assert rest_to_rest(np.array([0.1, -1.0]), v, a) == pytest.approx(1.0 / 1.0 + 1.0 / 4.0)  # trapezoid
