"""The weighted rows that each recognised task adds to its frame (see :mod:`fibo_qp.ik.objective`).

Every recognised task's rows are C·T·[J_p; J_r] with [J_p; J_r] the frame's world-aligned Jacobian and C·α·e its
weighted error: each function below appends its rows L = C·T (6 floats each) and their right-hand sides r = C·α·e
to the frame's lists from a few floats, and returns its Levenberg-Marquardt term μ = lm_damping·‖C α e‖² (the frame
task returns None when its shortcut does not hold). The frame then writes its rows L·J (one product) into the
stacked rows W of all tasks, whose Gram product WᵀW keeps the directions that no task weighs (the pen's roll) at
zero to rounding, as mink's own does.
"""

from __future__ import annotations

from typing import Any

import mink
import mujoco
import numpy as np
from mink.constants import FRAME_TO_JAC_FUNC, FRAME_TO_POS_ATTR, FRAME_TO_XMAT_ATTR
from mink.exceptions import TargetNotSet

from fibo_qp.tasks import PlaneTask

#: Largest quaternion difference (per component) under which a frame task's target attitude counts as the
#: frame's own: a rotation error below ~2e-12 rad, whose effect on the step is below 1e-11 of it.
SAME_ATTITUDE = 1e-12


class Frame:
    """One frame's shared Jacobian, views of its pose, and its rows being assembled.

    Attributes:
        L: The rows C·T, 6 floats each (position, rotation), flattened.
        r: Their right-hand sides C·α·e.
        turns: Whether a row weighs the rotation (else only J_p is computed).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, frame_type: str, frame_id: int):
        nv = model.nv
        self.model, self.data, self.frame_id, self.nv = model, data, frame_id, nv
        self.jac_func = FRAME_TO_JAC_FUNC[frame_type]
        self.pos = getattr(data, FRAME_TO_POS_ATTR[frame_type])[frame_id]
        self.xmat = getattr(data, FRAME_TO_XMAT_ATTR[frame_type])[frame_id]
        self.jac = np.zeros((6, nv))  # [J_p; J_r]
        self.jac_p, self.jac_r = self.jac[:3], self.jac[3:]
        self.jacp = np.zeros((3, nv))  # J_p alone, when no row turns the frame
        self._buffers: dict[int, list[Any]] = {}  # by row count: L, its position columns, what L holds
        self.quat = np.zeros(4)
        self.normal_array: np.ndarray | None = None  # a plane task's normal, and its values
        self.normal: list[float] = []
        self._last: list[Any] | None = None
        self._last_m = -1
        self.start()

    def start(self) -> None:
        """Clear the rows for a new assembly, and read the frame's position [m, world]."""
        self.p: list[float] = self.pos.tolist()
        self.L: list[float] = []
        self.r: list[float] = []
        self.turns = False

    def write(self, W: np.ndarray, r: np.ndarray) -> None:
        """Write the rows L·J into ``W`` and their right-hand sides into ``r`` (blocks of len(self.r) rows)."""
        self.write_rows(W)
        r[:] = self.r

    def write_rows(self, W: np.ndarray) -> None:
        """Write the rows L·J into ``W`` (a block of len(self.r) rows)."""
        m = len(self.r)
        buffers = self._last if m == self._last_m else self._buffers.get(m)
        if buffers is None:
            buffers = self._buffers[m] = [np.zeros((m, 6)), np.zeros((m, 3)), []]
        self._last, self._last_m = buffers, m
        L6, L3, held = buffers
        if self.L != held:
            L6.reshape(-1)[:] = buffers[2] = self.L
            L3[:] = L6[:, :3]
        if self.turns:
            self.jac_func(self.model, self.data, self.jac_p, self.jac_r, self.frame_id)
            np.dot(L6, self.jac, out=W)
        else:
            self.jac_func(self.model, self.data, self.jacp, None, self.frame_id)
            np.dot(L3, self.jacp, out=W)


def frame_term(task: mink.FrameTask, frame: Frame, same_attitude: bool = False) -> float | None:
    """A ``FrameTask`` whose target attitude is the frame's, with isotropic costs: T = I, e = (p − p*, 0).

    ``same_attitude``: the caller has just set the target attitude to the frame's own (else it is compared).
    """
    target = task.transform_target_to_world
    if target is None:
        raise TargetNotSet(task.__class__.__name__)
    c = task.cost.tolist()
    t = target.wxyz_xyz.tolist()
    if not same_attitude:
        mujoco.mju_mat2Quat(frame.quat, frame.xmat)
        w = frame.quat.tolist()
        same_attitude = (t[0] == w[0] and t[1] == w[1] and t[2] == w[2] and t[3] == w[3]) or (
            max(abs(t[0] - w[0]), abs(t[1] - w[1]), abs(t[2] - w[2]), abs(t[3] - w[3])) <= SAME_ATTITUDE
            or max(abs(t[0] + w[0]), abs(t[1] + w[1]), abs(t[2] + w[2]), abs(t[3] + w[3])) <= SAME_ATTITUDE
        )
    if not (same_attitude and c[0] == c[1] == c[2] and c[3] == c[4] == c[5]):
        return None
    p = frame.p
    cp, cr, a = c[0], c[3], task.gain
    s = a * cp
    dx, dy, dz = p[0] - t[4], p[1] - t[5], p[2] - t[6]
    frame.L += [cp, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, cp, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, cp, 0.0, 0.0, 0.0]
    frame.r += [s * dx, s * dy, s * dz]
    if cr != 0.0:  # rows of zero error: they resist turning within the step
        frame.L += [0.0, 0.0, 0.0, cr, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, cr, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, cr]
        frame.r += [0.0, 0.0, 0.0]
        frame.turns = True
    return task.lm_damping * s * s * (dx * dx + dy * dy + dz * dz) if task.lm_damping else 0.0


def plane_term(task: PlaneTask, frame: Frame) -> float:
    """A :class:`~fibo_qp.tasks.PlaneTask`: T = [nᵀ, 0], e = n·p − offset − d*."""
    n = task.normal
    if n is None:
        raise TargetNotSet(task.__class__.__name__)
    if n is not frame.normal_array:  # set_plane makes a new array: its values are read once
        frame.normal_array, frame.normal = n, n.tolist()
    nx, ny, nz = frame.normal
    p = frame.p
    e = nx * p[0] + ny * p[1] + nz * p[2] - task.offset - task.target_distance
    c = task.cost.tolist()[0]
    frame.L += [c * nx, c * ny, c * nz, 0.0, 0.0, 0.0]
    s = c * task.gain * e
    frame.r.append(s)
    return task.lm_damping * s * s if task.lm_damping else 0.0


def axis_term(task: mink.AxisAlignTask, frame: Frame) -> float:
    """mink's ``AxisAlignTask`` (axis a toward the world direction t): T = [0, −[t]ₓ], e = Ra − t."""
    t = task.target_dir
    if t is None:
        raise TargetNotSet(task.__class__.__name__)
    c = task.cost.tolist()[0]
    if c == 0.0:
        return 0.0
    tx, ty, tz = t.tolist()
    R = frame.xmat.tolist()
    ax, ay, az = task.axis.tolist()
    zx = R[0] * ax + R[1] * ay + R[2] * az  # z = R a, the frame's axis in the world
    zy = R[3] * ax + R[4] * ay + R[5] * az
    zz = R[6] * ax + R[7] * ay + R[8] * az
    # rows c·[0, −[t]ₓ], right-hand sides c·α·(z − t)
    frame.L += [
        0.0,
        0.0,
        0.0,
        0.0,
        c * tz,
        -c * ty,
        0.0,
        0.0,
        0.0,
        -c * tz,
        0.0,
        c * tx,
        0.0,
        0.0,
        0.0,
        c * ty,
        -c * tx,
        0.0,
    ]
    s = c * task.gain
    ex, ey, ez = zx - tx, zy - ty, zz - tz
    frame.r += [s * ex, s * ey, s * ez]
    frame.turns = True
    return task.lm_damping * s * s * (ex * ex + ey * ey + ez * ez) if task.lm_damping else 0.0
