"""The scene around the arm: the canvas plate placed under the text."""

from __future__ import annotations

import mujoco
import numpy as np

from fibo_qp.canvas import Canvas


def place_canvas(model: mujoco.MjModel, data: mujoco.MjData, canvas: Canvas, extent: np.ndarray) -> None:
    """Move the scene's ``canvas`` plate to the configured plane, under the text.

    Args:
        extent: Text bounding box in canvas coordinates [[u_min, v_min], [u_max, v_max]] [m].
    """
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "canvas")
    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "canvas")
    if body < 0 or geom < 0 or model.body_mocapid[body] < 0:
        return
    margin = 0.5 * canvas.letter_height
    lo, hi = extent[0] - margin, extent[1] + margin
    centre = 0.5 * (lo + hi)
    rot = np.column_stack([canvas.u, canvas.v, canvas.normal])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rot.flatten())
    mocap = model.body_mocapid[body]
    data.mocap_pos[mocap] = canvas.origin + centre[0] * canvas.u + centre[1] * canvas.v
    data.mocap_quat[mocap] = quat
    model.geom_size[geom, :2] = 0.5 * (hi - lo)
