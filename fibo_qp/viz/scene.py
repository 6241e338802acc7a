"""The scene of the video: a copy of the robot's model with the canvas plate under the text, and its camera.

:func:`camera_pose` gives the camera that :func:`~fibo_qp.viz.video.render_video` uses for a run: it is chosen by
:func:`~fibo_qp.viz.camera.frame_view` from the text, the arm's geoms over the run, and rays cast from each
candidate camera to the text (MuJoCo's ``mj_multiRay``) that tell how much of it the arm hides.
"""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING, Any

import numpy as np

from fibo_qp.analysis.ink import ink_mask
from fibo_qp.record.trace import Trace
from fibo_qp.strokes import Strokes
from fibo_qp.viz.camera import CameraPose, frame_view
from fibo_qp.viz.gl import RenderError

if TYPE_CHECKING:
    from fibo_qp.robot import Robot


def stage(robot: Robot, strokes: Strokes, width: int, height: int) -> tuple[Any, np.ndarray]:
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


def _arm_points(model: Any, data: Any, trace: Trace, qadr: np.ndarray) -> np.ndarray:
    """Corners of the arm's geoms' bounding boxes at 16 moments of the run [m, world], shape (16, g, 8, 3)."""
    import mujoco

    canvas_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "canvas")
    arm = np.flatnonzero((model.geom_bodyid > 0) & (model.geom_bodyid != canvas_body))
    box = model.geom_aabb[arm]  # (g, 6): centre and half sizes in the geom frame [m]
    signs = np.array([[a, b, d] for a in (-1, 1) for b in (-1, 1) for d in (-1, 1)], dtype=float)  # (8, 3)
    local = box[:, None, :3] + signs[None] * box[:, None, 3:]  # (g, 8, 3)
    parts = []
    for i in np.linspace(0, len(trace.t) - 1, 16).astype(int):
        data.qpos[qadr] = trace.q[i]
        mujoco.mj_kinematics(model, data)
        rot = data.geom_xmat[arm].reshape(-1, 3, 3)
        parts.append(data.geom_xpos[arm][:, None] + np.einsum("gij,gkj->gki", rot, local))
    return np.array(parts).reshape(16, len(arm), 8, 3)


def _text_points(trace: Trace, strokes: Strokes, corners: np.ndarray) -> np.ndarray:
    """What the camera must show whole: the plate's corners, the strokes and the ink [m, world], shape (k, 3)."""
    ink = trace.p[ink_mask(trace, strokes.canvas)]
    return np.concatenate([corners, ink, *(s.points for s in strokes.strokes)])


def camera_pose(robot: Robot, trace: Trace, strokes: Strokes, width: int = 640, height: int = 480) -> CameraPose:
    """The camera of :func:`~fibo_qp.viz.video.render_video` for this run and frame size [px]."""
    import mujoco

    model, corners = stage(robot, strokes, width, height)
    return camera(model, mujoco.MjData(model), trace, strokes, corners, width / height)


def _hidden_share(model: Any, data: Any, trace: Trace, qadr: np.ndarray, points: np.ndarray) -> Any:
    """A function of a camera pose: the share of ``points`` [m, world], shape (k, 3), that the arm's geoms hide
    from it (a ray from the camera meets one first), on average over 8 moments of the run."""
    import mujoco

    canvas_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "canvas")
    pts = points[:: max(1, len(points) // 120)]
    ticks = np.linspace(0, len(trace.t) - 1, 8).astype(int)
    geomid, dist = np.zeros(len(pts), dtype=np.int32), np.zeros(len(pts))

    def share(pose: CameraPose) -> float:
        origin = pose.position
        vec = pts - origin
        length = np.linalg.norm(vec, axis=1)
        unit = np.ascontiguousarray((vec / length[:, None]).ravel())
        hidden = 0
        for tick in ticks:
            data.qpos[qadr] = trace.q[tick]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_multiRay(model, data, origin, unit, None, 0, canvas_body, geomid, dist, None, len(pts), 10.0)
            hidden += int(np.count_nonzero((dist >= 0) & (dist < length - 1e-3)))
        return hidden / (len(pts) * len(ticks))

    return share


def camera(model: Any, data: Any, trace: Trace, strokes: Strokes, corners: np.ndarray, aspect: float) -> CameraPose:
    """The camera for a staged ``model`` (see :func:`stage`) whose plate has ``corners`` [m, world], shape (4, 3)."""
    qadr = robot_qpos(model, trace)
    arm = _arm_points(model, data, trace, qadr).reshape(-1, 3)
    text = _text_points(trace, strokes, corners)
    strokes_pts = np.concatenate([s.points for s in strokes.strokes]) if strokes.strokes else corners
    hidden = _hidden_share(model, data, trace, qadr, strokes_pts)
    return frame_view(strokes.canvas, text, arm, float(model.vis.global_.fovy), aspect, hidden)


def robot_qpos(model: Any, trace: Trace) -> np.ndarray:
    """``qpos`` addresses of the trace's joints in ``model``, shape (n,)."""
    import mujoco

    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in trace.joint_names]
    missing = [j for j, i in zip(trace.joint_names, ids, strict=True) if i < 0]
    if missing:
        raise RenderError(f"the trace's joints {missing} are not in the model; use the robot the trace came from")
    return model.jnt_qposadr[ids]
