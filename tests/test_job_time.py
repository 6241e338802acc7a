"""Job time: blended hops, cornering within a tolerance, the clearance rule and the ratio to the TOPP-RA bound.

The drawings are run once per module (FIBO and a polyline text like a Hershey font's, from
``benchmarks/polyline_letters.py``); every check on them is recomputed here from ``trace.csv`` and
``strokes.json``, independently of the report's own code.
"""

from __future__ import annotations

import itertools
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fibo_qp.cli import main
from fibo_qp.paths.blend import corner_radius, round_polyline
from fibo_qp.paths.chain import smooth_runs, tangent_angle
from fibo_qp.paths.corners import round_corners
from fibo_qp.paths.segments import Line, sample
from fibo_qp.planning.hops import NORMAL_LEG, home_candidates, hop_candidates
from fibo_qp.record.trace import read_trace

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))
from polyline_letters import write_letters  # noqa: E402

N = np.array([0.0, 0.0, 1.0])
LIFT = 0.01
DELTA = 5e-5  # [m] the default corner tolerance


def _dist_to_polyline(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(np.einsum("kij,ij->ki", points[:, None] - a, ab) / np.einsum("ij,ij->i", ab, ab), 0.0, 1.0)
    return np.linalg.norm(points[:, None] - (a + t[..., None] * ab), axis=2).min(axis=1)


# --- geometry ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("d", [1e-5, 0.001, 0.0029, 0.004, 0.014, 0.0208, 0.035, 0.071])
def test_hops_keep_the_clearance_rule_and_leave_along_the_normal(d: float) -> None:
    a = np.array([0.15, -0.02, 0.0])
    b = a + d * np.array([0.6, 0.8, 0.0])
    paths = hop_candidates(a, b, N, LIFT)
    assert paths, "a hop of this length has a blended candidate"
    for path in paths:
        np.testing.assert_allclose(path.point(0.0), a, atol=1e-12)
        np.testing.assert_allclose(path.point(1.0), b, atol=1e-12)
        assert all(tangent_angle(x, y) < 1e-6 for x, y in zip(path.segments, path.segments[1:], strict=False))
        pts = np.vstack([sample(seg, 1e-4) for seg in path.segments])
        h = pts[:, 2]
        ra = np.linalg.norm(pts[:, :2] - a[:2], axis=1)
        rb = np.linalg.norm(pts[:, :2] - b[:2], axis=1)
        far = (ra > LIFT) & (rb > LIFT)
        assert np.all(h[far] >= LIFT - 1e-9)  # farther than lift from both ends: at least lift up
        assert np.all(h >= -1e-12)
        low = h < NORMAL_LEG - 1e-9  # the last 1.5 mm at either end: straight along the normal
        assert np.all(np.minimum(ra, rb)[low] < 1e-9)
        assert not np.any((h <= 1e-3 + 1e-9) & (np.minimum(ra, rb) > 1e-9))  # no ink off the stroke ends


def test_way_from_and_back_home_keeps_the_rule() -> None:
    home, b = np.array([0.15, 0.0, 0.08]), np.array([0.15, -0.043, 0.0])
    for arrive in (True, False):
        (path,) = home_candidates(home, b, N, LIFT, arrive)
        pts = np.vstack([sample(seg, 1e-4) for seg in path.segments])
        r = np.linalg.norm(pts[:, :2] - b[:2], axis=1)
        assert np.all(pts[r > LIFT, 2] >= LIFT - 1e-9)
        assert np.all(r[pts[:, 2] < NORMAL_LEG - 1e-9] < 1e-9)


def test_corner_arc_deviation_is_within_tolerance_at_every_corner() -> None:
    rng = np.random.default_rng(7)
    pts = [np.zeros(3)]
    heading = 0.0
    for _ in range(25):  # turns of 5-55 degrees, either way, on 2-6 mm segments
        heading += math.radians(rng.uniform(5, 55)) * rng.choice([-1, 1])
        pts.append(pts[-1] + rng.uniform(0.002, 0.006) * np.array([math.cos(heading), math.sin(heading), 0.0]))
    poly = np.array(pts)
    lines = [Line(p, q) for p, q in itertools.pairwise(poly)]
    rounded = round_corners(lines, DELTA, math.radians(60), math.radians(0.5))
    assert len(smooth_runs(rounded)) == 1  # one smooth run: drawn without a stop
    dense = np.vstack([sample(seg, 2e-5) for seg in rounded])
    assert _dist_to_polyline(dense, poly).max() <= DELTA + 1e-9
    mids = np.array([seg.point(0.5) for seg in rounded if not isinstance(seg, Line)])
    assert len(mids) == len(poly) - 2  # every corner rounded
    for corner in poly[1:-1]:  # each arc's middle is within δ of its corner
        assert np.linalg.norm(mids - corner, axis=1).min() <= DELTA + 1e-12
    theta = math.radians(30)  # the radius formula: deviation R·(1/cos(θ/2) − 1) = δ
    r = corner_radius(theta, DELTA)
    assert r * (1 / math.cos(theta / 2) - 1) == pytest.approx(DELTA, rel=1e-12)
    (arc,) = [
        s
        for s in round_polyline([np.zeros(3), np.array([0.01, 0, 0]), np.array([0.02, 0.01 * math.tan(theta), 0])], [r])
        if hasattr(s, "radius")
    ]
    assert arc.radius == pytest.approx(r, rel=1e-9)


def test_a_cusp_and_a_sharp_corner_still_stop_while_gentle_corners_flow() -> None:
    o = np.array([0.16, -0.02, 0.0])
    x, y = np.array([1.0, 0, 0]), np.array([0, 1.0, 0])
    gentle = [o, o + 0.01 * x, o + 0.01 * x + 0.01 * (x * math.cos(0.3) + y * math.sin(0.3))]  # 17 deg
    sharp = [gentle[-1], gentle[-1] + 0.01 * y]  # then about 73 deg
    cusp = [sharp[-1], sharp[-1] - 0.008 * y]  # then a reversal
    pts = [*gentle, sharp[1], cusp[1]]
    from fibo_qp.planning.prepare import prepare_segments

    job = prepare_segments(
        [[Line(p, q) for p, q in itertools.pairwise(pts)]], overrides={"ik": {"backend": "analytic"}}
    )
    draws = [m for m in job.moves if m.kind == "draw"]
    assert len(draws) == 3  # gentle corner rounded into the first run; stops at the sharp corner and the cusp
    for m, corner in zip(draws[:2], (pts[2], pts[3]), strict=True):
        np.testing.assert_allclose(m.end, corner, atol=1e-12)
        assert np.linalg.norm(m.reference(m.duration).dp) < 1e-9  # at rest there
    first = draws[0]
    t = np.linspace(0, first.duration, 2001)
    p = np.array([first.reference(ti).p for ti in t])
    k = int(np.argmin(np.linalg.norm(p - pts[1], axis=1)))
    assert np.linalg.norm(p[k] - pts[1]) <= DELTA + 1e-6  # sampled every 1/2000 of the move
    assert np.linalg.norm(first.reference(t[k]).dp) > 0.01  # passes the gentle corner at > 10 mm/s


# --- whole drawings, recomputed from the trace ----------------------------------------------------------------


def _run(tmp: Path, text: str, letters: Path | None) -> tuple[dict, object, dict]:
    out = tmp / "out"
    args = ["draw", text, "--out", str(out)] + (["--letters", str(letters)] if letters else [])
    assert main(args) == 0
    report = json.loads((out / "report.json").read_text())
    strokes = json.loads((out / "strokes.json").read_text())
    return report, read_trace(out / "trace.csv"), strokes


@pytest.fixture(scope="module")
def fibo(tmp_path_factory: pytest.TempPathFactory) -> tuple:
    return ("FIBO", None, *_run(tmp_path_factory.mktemp("fibo"), "FIBO", None))


@pytest.fixture(scope="module")
def polyline(tmp_path_factory: pytest.TempPathFactory) -> tuple:
    folder = tmp_path_factory.mktemp("letters")
    text = write_letters(folder)
    return (text, folder, *_run(tmp_path_factory.mktemp("poly"), text, folder))


def _check_trace(report: dict, trace: object, strokes: dict) -> float:
    """The rules, recomputed from trace.csv / strokes.json; returns the least clearance where lift is required [m]."""
    tr = trace
    lift = strokes["canvas"]["lift"]
    h = tr.p[:, 2] - strokes["canvas"]["origin"][2]  # the default canvas is horizontal
    ends: dict[tuple[str, int], list[np.ndarray]] = {}  # a label may name several strokes (a repeated letter)
    for s in strokes["strokes"]:
        pts = np.array(s["points"])
        ends.setdefault((s["letter"], s["stroke"]), []).extend([pts[0], pts[-1]])
    draw = tr.state == "DRAW"
    edges = np.flatnonzero(np.diff(draw.astype(int)))
    starts, stops = edges[draw[edges + 1]] + 1, edges[~draw[edges + 1]] + 1
    least = np.inf
    for i in range(len(tr.t)):
        if draw[i]:
            continue
        near = []
        before = stops[stops <= i]
        after = starts[starts > i]
        if len(before):
            k = before[-1] - 1
            near.append(min(ends[(tr.letter[k], int(tr.stroke[k]))], key=lambda e: np.linalg.norm(e[:2] - tr.p[k, :2])))
        if len(after):
            k = after[0]
            near.append(min(ends[(tr.letter[k], int(tr.stroke[k]))], key=lambda e: np.linalg.norm(e[:2] - tr.p[k, :2])))
        r = min((np.linalg.norm(tr.p[i, :2] - e[:2]) for e in near), default=np.inf)
        if r > lift:
            least = min(least, h[i])
            assert h[i] >= lift - 0.2e-3, f"t = {tr.t[i]:.3f}: {h[i] * 1e3:.2f} mm up, {r * 1e3:.1f} mm from the ends"
        if h[i] <= 1e-3:
            assert r <= 0.3e-3, f"stray ink at t = {tr.t[i]:.3f}: {r * 1e3:.2f} mm from the stroke ends"
    vmax = np.array([report["joints"][j]["limit"] for j in tr.joint_names])
    assert np.all(np.abs(tr.dq).max(axis=0) <= 1.02 * vmax)
    assert report["max_path_error_mm"] <= 0.3 and report["ok"]
    assert report["min_travel_clearance_mm"] == pytest.approx(least * 1e3, abs=1e-6)
    assert report["off_paper_s"] == pytest.approx(report["duration_s"] - report["pen_down_s"], abs=1e-9)
    return least


def _bound(text: str, letters: Path | None) -> float:
    pytest.importorskip("toppra")
    import bench_timing

    return bench_timing.run(text, letters_dirs=[letters] if letters else None)["total"]["bound_s"]


def test_fibo_blended_hops_keep_the_rule_and_the_job_time_ratio(fibo: tuple) -> None:
    text, letters, report, trace, strokes = fibo
    assert not {"RAISE", "LOWER", "PEN_UP", "PEN_DOWN"} & set(trace.state)  # every hop blended
    _check_trace(report, trace, strokes)
    ratio = report["duration_s"] / _bound(text, letters)
    assert ratio <= 2.18  # measured 2.10 (2.67 with straight hops)


def test_hershey_text_job_time_ratio_and_the_rules(tmp_path: Path) -> None:
    """A Hershey text (futural, 20 mm letters): the rules recomputed from the trace, and the whole job within 1.6×
    its pen-down bound (TOPP-RA, full joint limits, rest at the glyphs' corners)."""
    import bench_timing

    config = tmp_path / "small.yaml"
    config.write_text("canvas:\n  letter_height: 0.02\n")
    out = tmp_path / "out"
    assert main(["draw", "FRA333 LAB4", "--font", "futural", "--config", str(config), "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    strokes = json.loads((out / "strokes.json").read_text())
    _check_trace(report, read_trace(out / "trace.csv"), strokes)
    overrides = {"text": {"font": "futural"}, "canvas": {"letter_height": 0.02}}
    bound = bench_timing.run("FRA333 LAB4", overrides=overrides)["total"]["bound_s"]
    assert report["max_path_error_mm"] <= 0.1  # measured 0.083
    assert report["duration_s"] / bound <= 1.6  # measured 1.59 (2.83 with straight hops, no cornering)


def test_polyline_text_flows_through_its_corners(polyline: tuple) -> None:
    text, letters, report, trace, strokes = polyline
    _check_trace(report, trace, strokes)
    ratio = report["duration_s"] / _bound(text, letters)
    assert ratio <= 1.10  # measured 1.02 (1.67 stopping at every corner, with straight hops)


@pytest.mark.parametrize("hops", ["blended", "straight"])
def test_a_stroke_starting_where_the_last_ended_is_drawn_on_without_a_hop(hops: str) -> None:
    from fibo_qp.planning.plan import build_plan
    from fibo_qp.strokes import Stroke

    a = np.array([0.15, -0.02, 0.0])
    b, c = a + np.array([0.01, 0, 0]), a + np.array([0.01, 0.01, 0])
    home = a + np.array([0, 0.05, 0.08])
    strokes = [Stroke("L", 0, [Line(a, b)]), Stroke("L", 1, [Line(b + 1e-7, c)])]  # within JOIN_DISTANCE
    moves = build_plan(strokes, N, LIFT, home, blend_hops=hops == "blended")
    kinds = [m.kind for m in moves]
    if hops == "blended":
        assert kinds == ["travel", "draw", "draw", "home"]
    else:
        assert kinds == ["travel", "lower", "draw", "draw", "raise", "home"]
    first, second = (m for m in moves if m.kind == "draw")
    assert (first.letter, first.stroke, second.letter, second.stroke) == ("L", 0, "L", 1)


def test_a_stroke_starting_a_millimetre_away_is_reached_by_a_low_arch_clear_of_the_ink() -> None:
    from fibo_qp.planning.blended import blended_plan
    from fibo_qp.strokes import Stroke

    a = np.array([0.15, -0.02, 0.0])
    b, c = a + np.array([0.01, 0, 0]), a + np.array([0.01, 0.01, 0])
    b2 = b + np.array([0, 0.001, 0])
    moves = blended_plan(
        [Stroke("L", 0, [Line(a, b)]), Stroke("L", 1, [Line(b2, c)])], N, LIFT, a + np.array([0, 0.05, 0.08]), 0.01
    )
    kinds = [m.kind for m in moves]
    assert kinds == ["travel", "draw", "travel", "draw", "home"]  # one move: no stop above the paper
    hop = moves[2]
    heights = []
    for path in (hop.segment, *hop.alternatives):  # the plan times each and keeps the fastest
        pts = np.vstack([sample(seg, 1e-5) for seg in path.segments])
        np.testing.assert_allclose(pts[[0, -1]], [b, b2], atol=1e-12)
        r = np.minimum(np.linalg.norm(pts[:, :2] - b[:2], axis=1), np.linalg.norm(pts[:, :2] - b2[:2], axis=1))
        assert not np.any((pts[:, 2] < NORMAL_LEG - 1e-9) & (r > 1e-9))  # along the normal for the first/last 1.5 mm
        heights.append(pts[:, 2].max())
    assert min(heights) == pytest.approx(2 * NORMAL_LEG, abs=1e-9)  # the lowest: 3 mm up (the rule allows any)
    assert 2 * NORMAL_LEG > 1e-3 + 1e-3  # more than the ink distance plus a millimetre of tracking margin


def test_joined_strokes_keep_the_pen_on_the_paper_and_the_rules(tmp_path: Path) -> None:
    """A 'V' of two strokes that meet at the bottom (the order draws one into the other): one run of DRAW ticks
    through the join, no tick off the paper there, and the rules recomputed from the trace hold."""
    folder = tmp_path / "letters"
    folder.mkdir()
    (folder / "V.yaml").write_text(
        'name: "V"\nadvance: 0.75\nstrokes:\n  - [[0, 1], [0.35, 0]]\n  - [[0.35, 0], [0.7, 1]]\n'
    )
    report, trace, strokes = _run(tmp_path, "V", folder)
    draw = trace.state == "DRAW"
    first, last = np.flatnonzero(draw)[[0, -1]]
    assert draw[first : last + 1].all()  # one run: the pen stays down from the first stroke into the second
    assert set(trace.stroke[draw]) == {0, 1}
    _check_trace(report, trace, strokes)


def test_fibo_job_lower_bound_is_below_the_simulation_and_comes_from_the_model_limits(fibo: tuple) -> None:
    from fibo_qp.analysis.job_bound import job_lower_bound
    from fibo_qp.kinematics.analytic import AnalyticKinematics
    from fibo_qp.planning.prepare import prepare

    text, letters, report, trace, _ = fibo
    job = prepare(text)
    bound = job_lower_bound(job, _bound(text, letters), step=0.05, tol=0.02)
    assert bound.total_s < report["duration_s"]  # 8.7 s against 11.0 s
    assert bound.best_order_s is not None and bound.any_order_s <= bound.best_order_s <= bound.total_s
    assert bound.best_order_s / bound.pen_down_bound_s > 1.6  # 1.65: no order or direction reaches the goal
    assert sorted(k for k, _ in bound.best_order) == list(range(len(job.strokes)))
    import bench_job_bound

    seams = bench_job_bound.seam_sweep(job, bound.pen_down_bound_s, bound, per_segment=4)
    assert seams is not None and seams["closed_strokes_swept"] == 1 and seams["seams_tried"] == 12  # the O
    assert 0 < seams["goal_margin_s"] <= bound.best_order_s - 1.6 * bound.pen_down_bound_s + 1e-12  # its seam too
    assert seams["ratio"] > 1.6  # 1.65: nor from any seam of the O
    draw = trace.state == "DRAW"
    edges = np.flatnonzero(np.diff(draw.astype(int)))
    starts, stops = trace.t[edges[draw[edges + 1]] + 1], trace.t[edges[~draw[edges + 1]] + 1]
    assert len(stops) - 1 == len(bound.hops) == 4  # B:1 is drawn into B:0 without a hop
    for t_stop, t_start, hop in zip(stops[:-1], starts[1:], bound.hops, strict=True):
        assert t_start - t_stop >= hop["bound_s"]  # every hop of the simulation takes at least its bound
    assert starts[0] - trace.t[0] >= bound.start_s and trace.t[-1] - stops[-1] >= bound.home_s
    assert sum(h["far"] for h in bound.hops) == 4 and 0.3 < bound.hop_s < 0.66  # TOPP-RA on our own hop: 0.66 s
    # From the model: velocity limits = the actuators' ctrlrange, accelerations = its custom numeric.
    m = job.robot.model
    v, a = m.actuator_ctrlrange[:, 1], m.numeric("acceleration_limit").data
    kin = AnalyticKinematics(job.robot)
    first = next(mv for mv in job.moves if mv.kind == "draw")
    d = np.abs(kin.ipk(first.start) - m.key("home").qpos[:3])
    expected = max(
        2 * math.sqrt(x / ai) if x <= vi**2 / ai else x / vi + vi / ai for x, vi, ai in zip(d, v, a, strict=True)
    )
    assert bound.start_s == pytest.approx(expected, rel=1e-9)
    pts = [p for s in job.strokes for p in (s.start, s.end)]
    at_rest = max(float(np.abs(kin.jacobian(kin.ipk(p))[2]) @ a) for p in pts)
    assert bound.accel["at_rest"] == pytest.approx(at_rest, rel=1e-9) and 0.55 < at_rest < 0.75
