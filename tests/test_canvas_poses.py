"""The lab arm writes on a table, a wall and a 30°-tilted plane, with both IK backends, within the budgets."""

from __future__ import annotations

import math

import pytest

from fibo_qp.analysis.report import build_report
from fibo_qp.planning.prepare import prepare
from fibo_qp.sim.runner import simulate as run

S30, C30 = math.sin(math.pi / 6), math.cos(math.pi / 6)
CANVASES = {
    # A wall in front of the arm, facing it; text upright (v = normal × u = +z).
    "wall": {"origin": [0.20, 0.065, 0.05], "u": [0.0, -1.0, 0.0], "normal": [-1.0, 0.0, 0.0]},
    # The table tilted 30° toward the arm about the writing direction.
    "tilted": {"origin": [0.19, -0.065, 0.02], "u": [0.0, 1.0, 0.0], "normal": [-S30, 0.0, C30]},
}


@pytest.mark.parametrize("ik", ["qp", "analytic"])
@pytest.mark.parametrize("pose", list(CANVASES))
def test_lab_arm_on_any_canvas(pose: str, ik: str) -> None:
    job = prepare("FI", overrides={"canvas": CANVASES[pose], "ik": {"backend": ik}})
    result = run(job)
    report = build_report(job, result).to_dict()
    assert report["ok"], report["violations"]
    assert report["max_path_error_mm"] <= 0.3
    assert report["max_off_plane_mm"] <= 0.2
    assert report["min_travel_clearance_mm"] >= job.canvas.lift * 1e3 - 0.2
    assert report["max_pen_axis_error_deg"] is None  # the 3-joint arm does not hold its pen's axis
