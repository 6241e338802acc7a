"""The video of a run, replayed from its trace after the simulation.

:func:`render_video` sets the recorded joint positions at each frame time, places the canvas plate under the
text, adds the ink drawn so far to the scene (after ``mjv_updateScene``: thin flat boxes on the plate along the
ink, the last one reaching the pen) and encodes H.264 (yuv420p) with imageio-ffmpeg.
Frame k shows the state at ``t0 + k·speed/fps`` [s of simulation]; there are :func:`frame_count` frames, the last
of which shows the last tick, so the video ends on the finished drawing. Shadows, reflections and multisampling
are off. On a 2-core machine without a GPU (Mesa llvmpipe through EGL), a 640×480 frame takes ~10 ms in
``mjr_render`` and ~15 ms in all, ~25 ms with the H.264 encoding running alongside.

The frames are rendered offscreen in the GL backend chosen by :func:`~fibo_qp.viz.gl.choose_gl_backend`;
:class:`~fibo_qp.viz.gl.RenderError` and :func:`~fibo_qp.viz.gl.choose_gl_backend` are re-exported here.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterator
from itertools import pairwise
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fibo_qp.analysis.ink import ink_mask, runs
from fibo_qp.record.trace import Trace
from fibo_qp.strokes import Strokes
from fibo_qp.viz.gl import RenderError, choose_gl_backend, offscreen

if TYPE_CHECKING:
    from fibo_qp.robot import Robot

__all__ = [
    "CAMERA_MARGIN",
    "CAMERA_TILT",
    "CAMERA_TURN",
    "INK_RGBA",
    "INK_TOL",
    "INK_WIDTH",
    "RenderError",
    "choose_gl_backend",
    "frame_count",
    "frame_ticks",
    "ink_segments",
    "render_frame",
    "render_video",
    "robot_qpos",
]

INK_RGBA = (0.08, 0.19, 0.48, 1.0)  # the ink's colour, as in drawing.png
INK_TOL = 0.00005  # the ink's straight segments stay this close to every ink sample [m]
INK_WIDTH = 0.05  # width of the ink line in the video [letter heights]
CAMERA_TILT = 50.0  # camera's angle from the canvas normal [deg]
CAMERA_TURN = 35.0  # camera's turn about the normal, from straight across the text toward its start [deg]
CAMERA_MARGIN = 1.08  # camera distance over the closest that frames everything


def frame_count(duration: float, fps: float, speed: float = 1.0) -> int:
    """Number of frames of a video of ``duration`` [s of simulation]: ``ceil(duration·fps/speed)``, at least 1."""
    if fps <= 0 or speed <= 0:
        raise ValueError(f"fps and speed must be positive, not fps={fps}, speed={speed}")
    return max(1, math.ceil(round(duration * fps / speed, 9)))


def frame_ticks(t: np.ndarray, fps: float, speed: float = 1.0) -> np.ndarray:
    """Trace tick shown by each frame, shape (frame_count,): the last tick at or before the frame's time."""
    n = frame_count(float(t[-1] - t[0]), fps, speed)
    times = t[0] + np.arange(n) * (speed / fps)
    ticks = np.clip(np.searchsorted(t, times + 1e-9, side="right") - 1, 0, len(t) - 1)
    ticks[-1] = len(t) - 1
    return ticks


def _simplify(points: np.ndarray, tol: float) -> list[int]:
    """Indices of the vertices of a polyline through some of ``points`` [m], shape (k, 3), such that each point lies
    within ``tol`` [m] of the segment that spans it (greedy: each vertex as far along as the tolerance allows)."""
    keep, start, k = [0], 0, len(points)
    while start < k - 1:
        end = start + 1
        while end + 1 < k and end - start < 256:  # bounded work per vertex
            chord = points[end + 1] - points[start]
            between = points[start + 1 : end + 1] - points[start]
            along = np.clip(between @ chord / max(float(chord @ chord), 1e-30), 0.0, 1.0)
            if np.linalg.norm(between - along[:, None] * chord, axis=1).max() > tol:  # distance to the segment
                break
            end += 1
        keep.append(end)
        start = end
    return keep


def ink_segments(trace: Trace, strokes: Strokes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ink as straight segments on the plane, within ``INK_TOL`` of every ink sample.

    Returns:
        ``(ends, start_tick, end_tick)``: segment end points [m, world], shape (m, 2, 3), projected onto the plane;
        the ticks of each segment's first and last sample, shape (m,) each, increasing.
    """
    canvas = strokes.canvas
    mask = ink_mask(trace, canvas)
    on_plane = trace.p - np.outer(canvas.distance(trace.p), canvas.normal)
    ends, start_tick, end_tick = [], [], []
    for a, b in runs(mask):
        vertices = [a + i for i in _simplify(on_plane[a:b], INK_TOL)] if b - a > 1 else [a, a]  # a touch: a dot
        for i, j in pairwise(vertices):
            ends.append((on_plane[i], on_plane[j]))
            start_tick.append(i)
            end_tick.append(j)
    if not ends:
        return np.zeros((0, 2, 3)), np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    return np.array(ends), np.array(start_tick), np.array(end_tick)


def _boxes(a: np.ndarray, b: np.ndarray, normal: np.ndarray, half_w: float) -> tuple[np.ndarray, ...]:
    """Thin flat boxes on the plane from ``a`` to ``b`` [m], shape (m, 3) each: 12 triangles each, where a capsule
    has hundreds, and they overlap by ``half_w`` [m] at the ends so that corners have no notch.

    Returns:
        ``(size, pos, mat)``: half sizes [m], shape (m, 3); centres [m, world], shape (m, 3); orientations (row-major
        3×3, the columns the box's axes in world), shape (m, 9).
    """
    d = b - a
    length = np.linalg.norm(d, axis=1)
    any_dir = np.cross(normal, [1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.cross(normal, [0.0, 1.0, 0.0])
    z = np.where(length[:, None] > 1e-12, d / np.maximum(length, 1e-12)[:, None], any_dir / np.linalg.norm(any_dir))
    x = np.cross(normal, z)  # across the segment, in the plane
    y = np.broadcast_to(normal, x.shape)
    mat = np.stack([x, y, z], axis=-1).reshape(-1, 9)
    size = np.column_stack([np.full(len(d), half_w), np.full(len(d), 0.1 * half_w), length / 2 + half_w])
    pos = (a + b) / 2 + 0.1 * half_w * normal  # the box sits on the plate's top face
    return size, pos, mat


def _stage(robot: Robot, strokes: Strokes, width: int, height: int) -> Any:
    """A copy of the robot's model for rendering: fast flags, a large enough buffer, the canvas under the text."""
    import mujoco

    model = copy.deepcopy(robot.model)
    model.vis.quality.offsamples = 0
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    c = strokes.canvas
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "canvas")
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "canvas")
    pts = np.concatenate([s.points for s in strokes.strokes]) if strokes.strokes else c.origin[None]
    uv = c.to_plane(pts)
    margin = 0.5 * c.letter_height
    lo, hi = uv.min(axis=0) - margin, uv.max(axis=0) + margin
    mid = c.origin + 0.5 * (lo[0] + hi[0]) * c.u + 0.5 * (lo[1] + hi[1]) * c.v
    half_u, half_v = (hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2
    if body >= 0 and geom >= 0 and model.body_mocapid[body] >= 0:
        # As fibo_qp.sim.loop.place_canvas does: plate axes (u, v, normal), top face on the plane.
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, np.column_stack([c.u, c.v, c.normal]).ravel())
        model.geom_pos[geom] = [0.0, 0.0, -float(model.geom_size[geom, 2])]
        model.geom_quat[geom] = [1.0, 0.0, 0.0, 0.0]
        model.geom_size[geom, :2] = [half_u, half_v]
        model.body_pos[body] = mid
        model.body_quat[body] = quat
    corners = np.array([mid + a * half_u * c.u + b * half_v * c.v for a in (-1, 1) for b in (-1, 1)])
    return model, corners


def _camera(model: Any, data: Any, trace: Trace, strokes: Strokes, corners: np.ndarray, aspect: float) -> Any:
    """A free camera on the far side of the canvas from the arm, tilted ``CAMERA_TILT`` from the normal and turned
    ``CAMERA_TURN`` about it, that frames the plate, the pen path and the arm's geoms over the whole run."""
    import mujoco

    c = strokes.canvas
    tilt, turn = math.radians(CAMERA_TILT), math.radians(CAMERA_TURN)
    side = math.cos(turn) * -c.v + math.sin(turn) * -c.u  # in the plane, from the text toward the camera
    fwd = -(math.cos(tilt) * c.normal + math.sin(tilt) * side)  # camera -> lookat, unit
    right = np.cross(fwd, c.normal)
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    canvas_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "canvas")
    arm = np.flatnonzero((model.geom_bodyid > 0) & (model.geom_bodyid != canvas_body))
    box = model.geom_aabb[arm]  # (g, 6): centre and half sizes in the geom frame [m]
    signs = np.array([[a, b, d] for a in (-1, 1) for b in (-1, 1) for d in (-1, 1)], dtype=float)  # (8, 3)
    local = box[:, None, :3] + signs[None] * box[:, None, 3:]  # (g, 8, 3)
    parts = [trace.p, corners]
    qadr = robot_qpos(model, trace)
    for i in np.linspace(0, len(trace.t) - 1, 16).astype(int):  # the arm's geoms over the run
        data.qpos[qadr] = trace.q[i]
        mujoco.mj_kinematics(model, data)
        rot = data.geom_xmat[arm].reshape(-1, 3, 3)
        parts.append((data.geom_xpos[arm][:, None] + np.einsum("gij,gkj->gki", rot, local)).reshape(-1, 3))
    pts = np.concatenate(parts)
    tan_y = math.tan(math.radians(model.vis.global_.fovy) / 2)
    tan_x = tan_y * aspect
    lookat = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    for _ in range(4):  # centre the points in the image, then fit the distance; converges in a few rounds
        rel = pts - lookat
        dist = float(np.max(np.maximum(np.abs(rel @ right) / tan_x, np.abs(rel @ up) / tan_y) - rel @ fwd))
        depth = dist + rel @ fwd
        x, y = rel @ right / depth, rel @ up / depth  # image coordinates [tan of the angle]
        lookat = lookat + dist * (0.5 * (x.max() + x.min()) * right + 0.5 * (y.max() + y.min()) * up)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = lookat
    cam.distance = CAMERA_MARGIN * dist
    cam.azimuth = math.degrees(math.atan2(fwd[1], fwd[0]))
    cam.elevation = math.degrees(math.asin(float(np.clip(fwd[2], -1.0, 1.0))))
    return cam


def robot_qpos(model: Any, trace: Trace) -> np.ndarray:
    """``qpos`` addresses of the trace's joints in ``model``, shape (n,)."""
    import mujoco

    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in trace.joint_names]
    missing = [j for j, i in zip(trace.joint_names, ids, strict=True) if i < 0]
    if missing:
        raise RenderError(f"the trace's joints {missing} are not in the model; use the robot the trace came from")
    return model.jnt_qposadr[ids]


def _frames(
    robot: Robot, trace: Trace, strokes: Strokes, ticks: np.ndarray, width: int, height: int, speed: float
) -> Iterator[np.ndarray]:
    """Render the frames that show ``ticks``: RGB arrays, shape (height, width, 3), uint8 (reused buffers)."""
    import mujoco

    model, corners = _stage(robot, strokes, width, height)
    data = mujoco.MjData(model)
    qadr = robot_qpos(model, trace)
    cam = _camera(model, data, trace, strokes, corners, width / height)
    normal = strokes.canvas.normal
    half_w = INK_WIDTH * strokes.canvas.letter_height / 2  # [m]
    on_plane = trace.p - np.outer(strokes.canvas.distance(trace.p), normal)
    ends, start_tick, end_tick = ink_segments(trace, strokes)
    ink_size, ink_pos, ink_mat = _boxes(ends[:, 0], ends[:, 1], normal, half_w)
    option = mujoco.MjvOption()
    option.sitegroup[:] = 0  # no site markers (the pen tip's red dot)
    rect = mujoco.MjrRect(0, 0, width, height)
    rgb = np.empty((height, width, 3), dtype=np.uint8)
    rgba = np.array(INK_RGBA, dtype=np.float32)
    box = mujoco.mjtGeom.mjGEOM_BOX
    speed_note = "" if speed == 1 else f"  (x{speed:g})"
    with offscreen(model, width, height, max_geom=model.ngeom + len(end_tick) + 100) as (scene, mjr):
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        for tick in ticks:
            data.qpos[qadr] = trace.q[tick]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
            mujoco.mjv_updateScene(model, data, option, None, cam, mujoco.mjtCatBit.mjCAT_ALL, scene)
            done = int(np.searchsorted(end_tick, tick, side="right"))  # segments complete by this tick
            geoms, first = scene.geoms, scene.ngeom
            n_ink = min(done, scene.maxgeom - first - 1)
            for k in range(n_ink):
                mujoco.mjv_initGeom(geoms[first + k], box, ink_size[k], ink_pos[k], ink_mat[k], rgba)
            if done < len(end_tick) and start_tick[done] < tick:  # the segment being drawn, up to the pen
                size, pos, mat = _boxes(ends[done, :1], on_plane[tick][None], normal, half_w)
                mujoco.mjv_initGeom(geoms[first + n_ink], box, size[0], pos[0], mat[0], rgba)
                n_ink += 1
            scene.ngeom = first + n_ink
            mujoco.mjr_render(rect, scene, mjr)
            mujoco.mjr_overlay(
                mujoco.mjtFont.mjFONT_NORMAL,
                mujoco.mjtGridPos.mjGRID_TOPRIGHT,
                rect,
                f"{strokes.text}\ntime\nletter\nstate",
                f"\n{trace.t[tick]:.2f} s{speed_note}\n{trace.letter[tick] or '-'}\n{trace.state[tick]}",
                mjr,
            )
            mujoco.mjr_readPixels(rgb, None, rect, mjr)
            yield rgb[::-1]


def render_video(
    robot: Robot,
    trace: Trace,
    strokes: Strokes,
    out_path: str | Path,
    fps: float = 30.0,
    speed: float = 1.0,
    width: int = 640,
    height: int = 480,
) -> Path:
    """Write ``video.mp4``: the arm replaying the trace, the ink appearing on the canvas as it is drawn.

    Args:
        robot: The robot the trace came from (its model is copied, not changed).
        trace: The run's trace.
        strokes: The run's strokes (canvas pose and text).
        out_path: Where to write the MP4.
        fps: Frames per second of video [1/s]; 25 or more is smooth.
        speed: Simulation seconds per video second (> 1 for long texts).
        width: Frame width [px], even.
        height: Frame height [px], even.

    Returns:
        The path written; the video has ``frame_count(trace.duration, fps, speed)`` frames.

    Raises:
        RenderError: No GL backend works (see :func:`choose_gl_backend`).
        ValueError: ``fps`` or ``speed`` is not positive, or a frame size is odd.
    """
    if width % 2 or height % 2 or width <= 0 or height <= 0:
        raise ValueError(f"width and height must be positive and even (H.264, yuv420p), not {width}x{height}")
    ticks = frame_ticks(trace.t, fps, speed)
    choose_gl_backend()  # fail before any file is written
    import imageio_ffmpeg

    out_path = Path(out_path)
    writer = imageio_ffmpeg.write_frames(
        str(out_path),
        (width, height),
        fps=fps,
        codec="libx264",
        pix_fmt_out="yuv420p",
        quality=7,
        macro_block_size=2,
        ffmpeg_log_level="error",
        output_params=["-preset", "veryfast"],
    )
    writer.send(None)
    try:
        for rgb in _frames(robot, trace, strokes, ticks, width, height, speed):
            writer.send(np.ascontiguousarray(rgb))
    except BaseException:
        writer.close()
        out_path.unlink(missing_ok=True)  # no partial video left behind
        raise
    writer.close()
    return out_path


def render_frame(
    robot: Robot,
    trace: Trace,
    strokes: Strokes,
    out_path: str | Path,
    t: float | None = None,
    width: int = 640,
    height: int = 480,
) -> Path:
    """Write one video frame as a PNG: the state at time ``t`` [s] (default: the last tick, the finished drawing).

    Returns:
        The path written.
    """
    from matplotlib.image import imsave

    tick = len(trace.t) - 1 if t is None else int(np.clip(np.searchsorted(trace.t, t, side="right") - 1, 0, None))
    out_path = Path(out_path)
    for rgb in _frames(robot, trace, strokes, np.array([tick]), width, height, 1.0):
        imsave(out_path, rgb)
    return out_path
