"""The video of a run: frame times, GL backend choice, ink on the plate, the camera, and a failing video that keeps
the run's other outputs."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from synthetic_run import CANVAS, LINE_AND_ARC, glyph_strokes, write_run

import fibo_qp
from fibo_qp.analysis.ink import ink_mask
from fibo_qp.cli import main
from fibo_qp.planning.prepare import prepare
from fibo_qp.record.trace import Trace, read_trace
from fibo_qp.robot import Robot
from fibo_qp.strokes import Strokes
from fibo_qp.viz import gl, video

WALL = {"origin": [0.20, 0.065, 0.05], "u": [0.0, -1.0, 0.0], "normal": [-1.0, 0.0, 0.0]}  # as test_canvas_poses
OUTPUTS = ("trace.csv", "strokes.json", "report.json", "drawing.png", "plots.png")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory, lab_arm: Robot) -> tuple[Path, Path]:
    out = tmp_path_factory.mktemp("run")
    return write_run(out, lab_arm, glyph_strokes(LINE_AND_ARC, CANVAS), "IC")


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


def _still(robot: Robot, strokes: Strokes) -> Trace:
    """A trace of the arm at home while the pen 'draws' every stroke point: enough to place the camera."""
    p = np.concatenate([s.points for s in strokes.strokes])
    n, T = robot.nq, len(p)
    q = np.tile(robot.q_home, (T, 1))
    zeros = np.zeros((T, n))
    return Trace(
        t=0.01 * np.arange(T),
        state=np.full(T, "DRAW"),
        letter=np.full(T, "A"),
        stroke=np.zeros(T, dtype=int),
        pen_down=np.ones(T, dtype=bool),
        q=q,
        dq=zeros,
        dq_cmd=zeros,
        q_ref=q,
        dq_ref=zeros,
        p=p,
        p_ref=p,
        joint_names=list(robot.joint_names),
    )


@pytest.mark.parametrize(
    ("robot_name", "text", "canvas"), [("lab_arm", "FIBO", None), ("lab_arm", "FI", WALL), ("ur5e", "FIBO", None)]
)
def test_camera_frames_the_text_from_the_normals_side(robot_name: str, text: str, canvas: dict | None) -> None:
    overrides = {"robot": robot_name} | ({"canvas": canvas} if canvas else {})
    job = prepare(text, overrides=overrides)
    strokes = job.drawing_strokes()
    trace = _still(job.robot, strokes)
    pose = video.camera_pose(job.robot, trace, strokes, 640, 480)
    c = strokes.canvas
    assert (pose.position - c.origin) @ c.normal > 0.05  # in front of the canvas, on the pen's side [m]
    assert pose.position[2] > 0.05  # above the floor [m]
    assert pose.forward @ c.normal < -0.3  # looking into the canvas
    xy = pose.project(np.concatenate([s.points for s in strokes.strokes]))
    assert np.abs(xy).max() <= 1.0  # the whole text is in the frame
    assert max(np.ptp(xy[:, 0]), np.ptp(xy[:, 1])) >= 0.3  # and not tiny: 15 % of the frame or more
    up = pose.project(c.origin + c.letter_height * c.v) - pose.project(c.origin)  # the text's v in the image
    assert up[0, 1] > 0  # reads upright: v points up the frame


def _no_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MUJOCO_GL", "glfw")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)


def test_failing_video_keeps_the_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture
) -> None:
    _no_display(monkeypatch)
    out = tmp_path / "out"
    code = main(["draw", "I", "--video", "--out", str(out)])
    captured = capfd.readouterr()
    report = json.loads((out / "report.json").read_text())
    assert code == (0 if report["ok"] else 1)
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 1000, name
    assert not (out / "video.mp4").exists()
    lines = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("fibo-qp: no video.mp4: MUJOCO_GL=glfw needs a display")
    assert "MUJOCO_GL=egl" in lines[0] and "libegl1" in lines[0] and "libosmesa6" in lines[0]
    assert "No frames have been written" not in captured.out + captured.err
    assert "Traceback" not in captured.err


def test_render_error_while_saving_keeps_the_other_outputs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    drawing = fibo_qp.draw("I")

    def broken(*args: object, **kwargs: object) -> None:
        raise video.RenderError("the renderer failed (test)")

    monkeypatch.setattr(video, "render_video", broken)
    out = drawing.save(tmp_path / "out", video=True)
    assert drawing.video_error == "the renderer failed (test)"
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == sorted(OUTPUTS)
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 1000, name


def test_gl_context_failure_opens_no_video_file(
    run: tuple[Path, Path], lab_arm: Robot, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _no_display(monkeypatch)
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    out = tmp_path / "video.mp4"
    with pytest.raises(video.RenderError, match="MUJOCO_GL=egl"):
        video.render_video(lab_arm, trace, strokes, out, width=160, height=120)
    assert not out.exists()
    assert "needs a display" in (gl.video_unavailable() or "")
