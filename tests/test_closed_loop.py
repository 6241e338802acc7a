"""Closed loop, both IK backends: a 40 mm line and a 20 mm-radius half circle on the canvas (the motion chain's
acceptance figures), through the small segments API."""

from __future__ import annotations

import numpy as np
import pytest

from fibo_qp.analysis.report import build_report
from fibo_qp.paths.segments import Arc, Line
from fibo_qp.planning.prepare import prepare_segments
from fibo_qp.sim.runner import simulate as run


@pytest.mark.parametrize("ik", ["qp", "analytic"])
def test_line_and_half_circle(ik: str) -> None:
    z = 0.0
    line = Line(np.array([0.17, -0.04, z]), np.array([0.17, 0.0, z]))  # 40 mm along the writing direction
    half = Arc(np.array([0.19, 0.01, z]), np.array([0.17, 0.03, z]), np.array([0.15, 0.01, z]))  # r = 20 mm
    job = prepare_segments([[line], [half]], overrides={"ik": {"backend": ik}})
    assert half.radius == pytest.approx(0.02) and half.sweep == pytest.approx(np.pi)
    result = run(job)
    report = build_report(job, result).to_dict()
    assert report["final_state"] == "DONE"
    assert report["max_path_error_mm"] <= 0.3
    assert report["max_off_plane_mm"] <= 0.2
    for name, j in report["joints"].items():
        assert j["peak"] <= 1.02 * j["limit"], name
    # Both strokes were drawn pen-down, for about as long as their length at no more than the pen speed allows.
    assert report["stroke_time_s"][":0"] >= 0.04 / 0.1
    assert report["stroke_time_s"][":1"] >= np.pi * 0.02 / 0.1


def test_qp_velocity_bound_counted_when_it_binds() -> None:
    """Timed for the full limits, then run by a QP allowed only half of them: the bound binds, the report says so.

    (The preparation keeps ``ik.velocity_limit_scale`` in the timing; the scale is changed after it, on purpose.)
    """
    line = Line(np.array([0.17, -0.04, 0.0]), np.array([0.17, 0.0, 0.0]))
    job = prepare_segments([[line]], overrides={"ik": {"backend": "qp"}})
    job.config["ik"]["velocity_limit_scale"] = 0.5
    result = run(job)
    report = build_report(job, result).to_dict()
    assert report["ik_limited_steps"]["velocity"] > 50
    nominal = prepare_segments([[line]], overrides={"ik": {"backend": "qp"}})
    nominal_report = build_report(nominal, run(nominal)).to_dict()
    assert nominal_report["ik_limited_steps"] == {"velocity": 0, "range": 0}
    assert report["max_path_error_mm"] > nominal_report["max_path_error_mm"]
