"""Pictures and video of a run, from a synthetic trace.csv + strokes.json written per docs/outputs.md.

The synthetic run draws a straight line and a half circle on the default canvas. The pen reference p_ref moves at
constant speed (travel and lowering at the lift height, then along each stroke); the measured pen p lags it by two
ticks and wobbles by 0.2 mm across the path; q and q_ref come from the lab arm's closed-form IK of p and p_ref.
"""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from matplotlib.image import imread

from fibo_qp.analysis.ink import ink_mask
from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.record.trace import TraceFormatError, read_trace
from fibo_qp.robot import Robot
from fibo_qp.strokes import Strokes
from fibo_qp.viz import gl, video
from fibo_qp.viz.render import DPI, drawing_figure, path_errors, render_drawing, render_plots

CANVAS = {
    "origin": [0.19, -0.065, 0.0],
    "u": [0.0, 1.0, 0.0],
    "normal": [0.0, 0.0, 1.0],
    "letter_height": 0.04,
    "letter_spacing": 0.25,
    "lift": 0.01,
}
WOBBLE = 0.0002  # measured pen's wobble across the path [m]


def _dense(points: np.ndarray, step: float) -> np.ndarray:
    """Resample a polyline [m], shape (k, 3), at equal arc length no more than ``step`` [m] apart."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(2, math.ceil(s[-1] / step) + 1)
    s_new = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(s_new, s, points[:, i]) for i in range(3)], axis=1)


def glyph_strokes(glyphs: list[tuple[str, float, list[np.ndarray]]], canvas: dict) -> list[dict]:
    """World strokes of glyphs laid out per docs/canvas.md: [(letter, advance, [stroke (k, 2) in glyph units])]."""
    origin, u, n = (np.asarray(canvas[k], dtype=float) for k in ("origin", "u", "normal"))
    v, h = np.cross(n, u), canvas["letter_height"]
    out, offset = [], 0.0
    for letter, advance, glyph in glyphs:
        for i, xy in enumerate(glyph):
            world = origin + h * ((xy[:, :1] + offset) * u + xy[:, 1:] * v)
            out.append({"letter": letter, "stroke": i, "points": _dense(world, 0.0009).tolist()})
        offset += advance + canvas["letter_spacing"]
    return out


def write_run(out: Path, robot: Robot, strokes: list[dict], text: str, dt: float = 0.01) -> tuple[Path, Path]:
    """Write ``trace.csv`` and ``strokes.json`` for a run that draws ``strokes``; return their paths."""
    ik = AnalyticKinematics(robot)
    n = np.asarray(CANVAS["normal"])
    up = CANVAS["lift"] * n
    speed = 0.05  # pen speed [m/s]
    rows: list[tuple[str, str, int, int, np.ndarray]] = []  # state, letter, stroke, pen_down, p_ref

    def move(path: np.ndarray, state: str, letter: str, stroke: int, pen: int) -> None:
        for p in _dense(path, speed * dt)[1:]:
            rows.append((state, letter, stroke, pen, p))

    first = np.asarray(strokes[0]["points"][0])
    for _ in range(10):
        rows.append(("idle", "", -1, 0, first + up))
    for s in strokes:
        pts = np.asarray(s["points"])
        move(np.stack([rows[-1][4], pts[0] + up]), "travel", s["letter"], s["stroke"], 0)
        move(np.stack([pts[0] + up, pts[0]]), "lower", s["letter"], s["stroke"], 0)
        move(pts, "draw", s["letter"], s["stroke"], 1)
        move(np.stack([pts[-1], pts[-1] + up]), "lift", s["letter"], s["stroke"], 0)
    for _ in range(10):
        rows.append(("done", "", -1, 0, rows[-1][4]))

    t = dt * np.arange(len(rows))
    p_ref = np.array([r[4] for r in rows])
    p = np.concatenate([p_ref[:1], p_ref[:1], p_ref[:-2]])  # two ticks late
    p = p + WOBBLE * np.sin(2 * np.pi * 3 * t)[:, None] * np.cross(n, CANVAS["u"])
    q_ref = np.array([ik.ipk(x) for x in p_ref])
    q = np.array([ik.ipk(x) for x in p])
    dq_ref, dq = np.gradient(q_ref, t, axis=0), np.gradient(q, t, axis=0)
    dq_cmd = np.clip(dq_ref + 20.0 * (q_ref - q), -robot.velocity_limit, robot.velocity_limit)

    names = robot.joint_names
    header = ["t", "state", "letter", "stroke", "pen_down"]
    for group in ("q", "dq", "dq_cmd", "q_ref", "dq_ref"):
        header += [f"{group}_{j}" for j in names]
    header += ["px", "py", "pz", "px_ref", "py_ref", "pz_ref"]
    trace_path = out / "trace.csv"
    with trace_path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for k, (state, letter, stroke, pen, _) in enumerate(rows):
            nums = np.concatenate([q[k], dq[k], dq_cmd[k], q_ref[k], dq_ref[k], p[k], p_ref[k]])
            w.writerow([f"{t[k]:.4f}", state, letter, stroke, pen, *(f"{x:.9g}" for x in nums)])
    joints = {
        j: {
            "velocity_limit": float(robot.velocity_limit[i]),
            "acceleration_limit": float(robot.acceleration_limit[i]),
            "range": [float(robot.q_lower[i]), float(robot.q_upper[i])],
        }
        for i, j in enumerate(names)
    }
    doc = {
        "text": text,
        "model": str(robot.scene_path),
        "pen_site": "pen_tip",
        "joints": joints,
        "canvas": CANVAS,
        "strokes": strokes,
    }
    strokes_path = out / "strokes.json"
    strokes_path.write_text(json.dumps(doc))
    return trace_path, strokes_path


LINE_AND_ARC = [
    ("I", 0.2, [np.array([[0.1, 0.0], [0.1, 1.0]])]),
    ("C", 0.8, [np.array([[0.5 + 0.4 * math.cos(a), 0.5 + 0.4 * math.sin(a)] for a in np.linspace(0.5, 5.8, 40)])]),
]


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory, lab_arm: Robot) -> tuple[Path, Path]:
    out = tmp_path_factory.mktemp("run")
    return write_run(out, lab_arm, glyph_strokes(LINE_AND_ARC, CANVAS), "IC")


def test_read_trace_columns(run: tuple[Path, Path], lab_arm: Robot) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    n, T = lab_arm.nq, len(trace.t)
    assert trace.joint_names == lab_arm.joint_names
    assert trace.q.shape == trace.dq_cmd.shape == trace.q_ref.shape == (T, n)
    assert trace.p.shape == trace.p_ref.shape == (T, 3)
    assert set(trace.state) == {"idle", "travel", "lower", "draw", "lift", "done"}
    assert set(trace.letter) == {"", "I", "C"}
    assert trace.pen_down.dtype == bool and trace.pen_down.any() and not trace.pen_down.all()
    assert strokes.text == "IC" and len(strokes.strokes) == 2
    np.testing.assert_allclose(strokes.canvas.v, [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(strokes.velocity_limits(trace.joint_names), lab_arm.velocity_limit)


def test_read_trace_rejects_bad_header(tmp_path: Path) -> None:
    bad = tmp_path / "trace.csv"
    bad.write_text("t,state,letter,stroke,pen_down,q_a,px,py,pz,px_ref,py_ref,pz_ref\n")
    with pytest.raises(TraceFormatError, match="joint columns must be"):
        read_trace(bad)


def test_path_errors_are_distances_in_the_plane(run: tuple[Path, Path]) -> None:
    strokes = Strokes.read(run[1])
    c = strokes.canvas
    start = np.asarray(strokes.strokes[0].points[0])  # bottom of the "I" stroke, which runs along v
    on_line = start + 0.02 * c.v
    pts = np.array([on_line + 0.0005 * c.u, on_line - 0.0005 * c.u + 0.0008 * c.normal, start - 0.003 * c.v])
    np.testing.assert_allclose(path_errors(pts, strokes), [0.0005, 0.0005, 0.003], atol=1e-9)


def _saturated(img: np.ndarray) -> np.ndarray:
    """Pixels whose colour is not a grey [bool], shape (H, W)."""
    rgb = img[..., :3]
    return (rgb.max(axis=-1) - rgb.min(axis=-1)) > 0.2


def test_drawing_shows_ink_where_the_strokes_are(run: tuple[Path, Path], tmp_path: Path) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    out = render_drawing(trace, strokes, tmp_path / "drawing.png")
    img = imread(out)
    fig = drawing_figure(trace, strokes)
    fig.savefig(tmp_path / "again.png", dpi=DPI)  # lays the figure out as render_drawing did
    w, h = (fig.get_size_inches() * DPI).round().astype(int)
    assert img.shape[:2] == (h, w) and w >= 900
    ax = fig.axes[0]
    ink = _saturated(img)
    for s in strokes.strokes:
        xy = ax.transData.transform(strokes.canvas.to_plane(s.points[::5]) * 1000.0)
        cols, rows = xy[:, 0].round().astype(int), (h - xy[:, 1]).round().astype(int)
        near = [ink[r - 2 : r + 3, c - 2 : c + 3].any() for r, c in zip(rows, cols, strict=True)]
        assert np.mean(near) > 0.95, f"no ink drawn along stroke {s.letter}{s.stroke}"
    # Between the two letters and above them, the canvas is blank.
    x0, y0 = ax.transData.transform([8.0, 35.0])
    x1, y1 = ax.transData.transform([18.0, 5.0])
    assert not ink[int(h - y0) : int(h - y1), int(x0) : int(x1)].any()


def test_plots_are_not_blank(run: tuple[Path, Path], tmp_path: Path, lab_arm: Robot) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    img = imread(render_plots(trace, strokes, tmp_path / "plots.png"))
    assert img.shape[1] >= 1000 and img.shape[0] >= 800
    assert 0.02 < _saturated(img).mean() < 0.6  # curves and the state band, on a white background


def test_frame_count_is_ceil_of_duration_times_fps_over_speed() -> None:
    assert video.frame_count(2.0, 30, 1.0) == 60
    assert video.frame_count(1.0, 25, 2.0) == 13
    assert video.frame_count(0.0, 30, 1.0) == 1
    t = np.arange(0.0, 1.0 + 1e-9, 0.002)
    ticks = video.frame_ticks(t, 25, 2.0)
    assert len(ticks) == 13 and ticks[0] == 0 and ticks[-1] == len(t) - 1
    np.testing.assert_allclose(t[ticks[:-1]], 0.08 * np.arange(12), atol=1e-9)
    with pytest.raises(ValueError, match="positive"):
        video.frame_count(1.0, 0, 1.0)


def test_choose_gl_backend_respects_mujoco_gl(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    monkeypatch.setattr(gl, "_probe", lambda b: pytest.fail("must not probe when MUJOCO_GL is set"))
    assert video.choose_gl_backend() == "osmesa"


def test_choose_gl_backend_falls_back_to_osmesa(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    tried = []
    monkeypatch.setattr(gl, "_probe", lambda b: tried.append(b) or (None if b == "osmesa" else "no EGL"))
    assert video.choose_gl_backend() == "osmesa"
    assert tried == ["egl", "osmesa"]
    assert os.environ["MUJOCO_GL"] == "osmesa"


def test_choose_gl_backend_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(gl, "_probe", lambda b: f"cannot load lib{b}")
    with pytest.raises(video.RenderError) as info:
        video.choose_gl_backend()
    msg = str(info.value)
    assert "\n" not in msg
    assert "libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1" in msg and "libosmesa6" in msg
    assert info.value.reasons == {"egl": "cannot load libegl", "osmesa": "cannot load libosmesa"}


def test_ink_segments_follow_the_ink_within_tolerance(run: tuple[Path, Path]) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    c = strokes.canvas
    ends, start, end = video.ink_segments(trace, strokes)
    ink = np.flatnonzero(ink_mask(trace, c))
    assert np.all(start < end) and np.all(np.diff(end) > 0)
    assert 10 < len(ends) < len(ink) / 5  # straight runs merge; the arc keeps a vertex every few mm
    np.testing.assert_allclose(c.distance(ends.reshape(-1, 3)), 0.0, atol=1e-12)
    on_plane = trace.p - np.outer(c.distance(trace.p), c.normal)
    np.testing.assert_allclose(ends[:, 0], on_plane[start])
    for i in ink:  # every ink sample is within INK_TOL of the segment being drawn at its tick
        k = int(np.searchsorted(end, i))
        a, b = ends[k]
        s_ = np.clip((on_plane[i] - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        assert np.linalg.norm(on_plane[i] - a - s_ * (b - a)) <= video.INK_TOL + 1e-12


def test_video_has_the_expected_frame_count(run: tuple[Path, Path], lab_arm: Robot, tmp_path: Path) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    fps, speed = 25, 4.0  # a ~3.5 s run in under a second of video
    out = video.render_video(
        lab_arm, trace, strokes, tmp_path / "video.mp4", fps=fps, speed=speed, width=160, height=120
    )
    n_frames, _ = imageio_ffmpeg.count_frames_and_secs(str(out))
    assert n_frames == video.frame_count(trace.duration, fps, speed) == math.ceil(trace.duration * fps / speed)
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert meta["size"] == (160, 120) and meta["fps"] == pytest.approx(fps)
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(120, 160, 3) for f in reader]
    assert len(frames) == n_frames
    assert frames[-1].std() > 10  # a picture, not a blank frame
    assert np.abs(frames[-1].astype(int) - frames[0]).mean() > 0.5  # the arm moved and ink appeared


def test_video_without_gl_fails_cleanly(
    run: tuple[Path, Path], lab_arm: Robot, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.setattr(gl, "_probe", lambda b: "no GL here")
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    out = tmp_path / "video.mp4"
    with pytest.raises(video.RenderError, match="install the Debian packages"):
        video.render_video(lab_arm, trace, strokes, out, width=160, height=120)
    assert not out.exists()
