"""Fitting to the reach: the largest letter height on the 0.1 mm grid, an origin that reaches every point."""

from __future__ import annotations

import numpy as np
import pytest

from fibo_qp.errors import ReachabilityError
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.kinematics.forward import ForwardKinematics
from fibo_qp.planning.fit import GRID, _Search, _shape
from fibo_qp.planning.prepare import prepare
from fibo_qp.planning.reachtest import AXIS_CLEARANCE, REACH_MARGIN, AnalyticReach
from fibo_qp.robot import Robot
from fibo_qp.text.fonts import load_font
from fibo_qp.text.layout import layout

TEXT = "HELLO, WORLD 42!"  # out of the lab arm's reach at the default 4 cm, wherever it is put


@pytest.fixture(scope="module")
def fitted():  # type: ignore[no-untyped-def]
    return prepare(TEXT)


def margins(kin: AnalyticKinematics, ahead: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The lab arm's reach margin [m] written out here (docs/fitting.md): distance from the shoulder within
    [reach_min + 10 mm, reach_max − 10 mm] and at least 50 mm ahead of the yaw axis."""
    d = np.hypot(np.hypot(p[:, 0], p[:, 1]) - kin.a0, p[:, 2] - kin.h)
    front = p[:, :2] @ ahead - 0.05
    return np.minimum(np.minimum(kin.l1 + kin.l2 - 0.01 - d, d - abs(kin.l1 - kin.l2) - 0.01), front)


def plan_points(job) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Every point of the plan's paths, 1 mm apart or closer [m, world]."""
    pts = []
    for m in job.moves:
        seg = m.move.segment
        n = max(2, int(np.ceil(seg.length / 1e-3)) + 1)
        pts.append(np.array([seg.point(s) for s in np.linspace(0.0, 1.0, n)]))
    return np.concatenate(pts)


def test_the_constants_are_those_written_out_in_the_test() -> None:
    assert REACH_MARGIN == 0.01 and AXIS_CLEARANCE == 0.05


def test_fit_shrinks_moves_and_every_point_of_the_plan_is_reachable(fitted, lab_arm: Robot) -> None:  # type: ignore[no-untyped-def]
    fit = fitted.report_extras["fit"]
    assert set(fit) == {"letter_height", "origin", "reason"}
    assert 0.005 <= fit["letter_height"] < 0.04 and "out of reach" in fit["reason"] and "off by" in fit["reason"]
    assert "canvas.letter_height" not in fit["reason"]  # what was out of reach, not the advice the fit took
    assert fit["letter_height"] / GRID == pytest.approx(round(fit["letter_height"] / GRID), abs=1e-6)  # 0.1 mm grid
    assert fitted.canvas.letter_height == fit["letter_height"]
    np.testing.assert_allclose(fitted.canvas.origin, fit["origin"], atol=0)
    assert abs(fitted.canvas.distance(np.array(fit["origin"]))) < 1e-12  # moved within the plane
    kin = AnalyticKinematics(lab_arm)
    ahead = kin.position(lab_arm.q_home)[:2] / np.linalg.norm(kin.position(lab_arm.q_home)[:2])
    pts = plan_points(fitted)
    assert margins(kin, ahead, pts).min() >= -1e-5  # the search samples arcs at 0.25 mm: chords within 6 µm
    for p in pts[::7]:  # the closed form solves them, inside the joint ranges
        q = kin.ipk(p)
        assert np.all(q >= lab_arm.q_lower) and np.all(q <= lab_arm.q_upper)
    doc = fitted.drawing_strokes().to_dict()
    assert doc["canvas"]["letter_height"] == fit["letter_height"] and doc["canvas"]["origin"] == fit["origin"]


def test_a_letter_height_larger_by_a_tenth_of_a_mm_fits_nowhere(fitted, lab_arm: Robot) -> None:  # type: ignore[no-untyped-def]
    """At h + 0.1 mm, an exhaustive search of origins (2 mm grid, then 0.1 mm around the best) finds none that
    reaches every point of the drawing and of its travel."""
    h = fitted.report_extras["fit"]["letter_height"]
    canvas0 = prepare("FI").canvas  # the configured canvas (FI fits as configured)
    kin = AnalyticKinematics(lab_arm)
    p_home = ForwardKinematics(lab_arm).position(lab_arm.q_home)
    ahead = p_home[:2] / np.linalg.norm(p_home[:2])
    strokes = [ws for ws in fitted.strokes]  # the order drawn (similar at any size)
    shape = _shape(strokes, fitted.canvas, h, 1e-3)
    search = _Search(shape, canvas0, AnalyticReach(kin, p_home), p_home, (np.zeros(3), 0.6))
    assert search.shape.down.shape[0] > 500

    def best(scale: float) -> float:
        grid = np.arange(-0.4, 0.4, 0.002)
        top = []
        for a in grid:
            for b in grid[::4]:  # coarse in v first
                top.append((margins(kin, ahead, search.points(scale, np.array([a, b]))[::5]).min(), a, b))
        top.sort(reverse=True)
        value = -np.inf
        for _, a0, b0 in top[:8]:
            for a in np.arange(a0 - 0.004, a0 + 0.004, 1e-4 * 4):
                for b in np.arange(b0 - 0.008, b0 + 0.008, 1e-4 * 4):
                    value = max(value, margins(kin, ahead, search.points(scale, np.array([a, b]))).min())
        return value

    assert best(h + GRID) < 0.0
    assert best(h) >= -2e-4  # the same search finds h itself (nearly) feasible: it is not too blunt to see one


def test_fit_none_and_no_fit_at_the_smallest_height_are_errors() -> None:
    with pytest.raises(ReachabilityError, match=r"its farthest point \[.*\] m is off by \d+(\.\d+)? mm"):
        prepare(TEXT, overrides={"canvas": {"fit": "none"}})
    with pytest.raises(ReachabilityError, match=r"does not fit even at canvas.min_letter_height = 0.005 m"):
        prepare("FI", overrides={"canvas": {"origin": [0.1, 0.0, 0.5]}})


def test_multi_line_text_fits_as_a_block() -> None:
    job = prepare("HI\nHO", overrides={"canvas": {"letter_height": 0.09}})
    h = job.report_extras["fit"]["letter_height"]
    assert h < 0.09
    expected = layout("HI\nHO", load_font("fibo"), job.canvas)
    assert sorted((ws.letter, ws.stroke) for ws in job.strokes) == sorted((ws.letter, ws.stroke) for ws in expected)
