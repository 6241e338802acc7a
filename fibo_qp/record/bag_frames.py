"""What the ROS 2 bag shows in 3-D: the arm's body frames (``/tf``) and the ink (``/ink``), from the trace.

- :class:`BodyFrames`: every body of the arm as a transform from its parent body (the root from ``world``), plus the
  pen tip (``pen_tip``, from the body that carries it), by MuJoCo forward kinematics at the trace's measured q;
- :func:`ink_strips`: the pen's path where it leaves ink (within 1 mm of the plane, as ``drawing.png`` draws it),
  as the trace's ticks of each continuous mark, at least :data:`INK_SPACING` apart.
"""

from __future__ import annotations

import mujoco
import numpy as np

from fibo_qp.analysis.ink import ink_mask, runs
from fibo_qp.canvas import Canvas
from fibo_qp.record.trace import Trace
from fibo_qp.robot import Robot


class BodyFrames:
    """The arm's bodies and the pen tip, each relative to its parent, at any configuration.

    Args:
        robot: The arm; its bodies are those of the kinematic tree that holds its joints.

    Attributes:
        names: Child frame names (the bodies', then ``pen_tip``).
        parents: Their parent frame names (``world`` for the tree's root).
    """

    def __init__(self, robot: Robot):
        self.robot = robot
        m = robot.model
        self.data = mujoco.MjData(m)
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, robot.joint_names[0])
        root = int(m.body_rootid[m.jnt_bodyid[jid]])
        self._bodies = [b for b in range(1, m.nbody) if int(m.body_rootid[b]) == root]
        self._parents = [int(m.body_parentid[b]) for b in self._bodies]
        self._site_body = int(m.site_bodyid[robot.pen_site_id])

        def name(b: int) -> str:
            return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or ("world" if b == 0 else f"body_{b}")

        self.names = [name(b) for b in self._bodies] + ["pen_tip"]
        self.parents = [name(p) for p in self._parents] + [name(self._site_body)]

    def transforms(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each frame relative to its parent at ``q`` [rad]: translations [m], shape (k, 3), and unit quaternions
        (w, x, y, z), shape (k, 4)."""
        m, d = self.robot.model, self.data
        d.qpos[self.robot.qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        k = len(self.names)
        pos, quat = np.zeros((k, 3)), np.zeros((k, 4))
        inv = np.zeros(4)
        site_quat = np.zeros(4)
        mujoco.mju_mat2Quat(site_quat, d.site_xmat[self.robot.pen_site_id])
        children = [(b, d.xpos[b], d.xquat[b]) for b in self._bodies]
        children.append((self._site_body, d.site_xpos[self.robot.pen_site_id], site_quat))
        for i, ((_, x, qc), parent) in enumerate(zip(children, [*self._parents, self._site_body], strict=True)):
            mujoco.mju_negQuat(inv, d.xquat[parent])
            mujoco.mju_rotVecQuat(pos[i], x - d.xpos[parent], inv)
            mujoco.mju_mulQuat(quat[i], inv, qc)
        return pos, quat


INK_SPACING = 5e-4
"""Least distance [m] between two points of an ink mark kept in the bag (its ends always kept)."""


def ink_strips(trace: Trace, canvas: Canvas, spacing: float = INK_SPACING) -> list[np.ndarray]:
    """The ticks that draw each ink mark, in order: of the ticks where the pen leaves ink (a run of them is a mark),
    the first, then each at least ``spacing`` [m] from the last kept, and the last."""
    out = []
    for a, b in runs(ink_mask(trace, canvas)):
        keep = [a]
        for i in range(a + 1, b):
            if float(np.linalg.norm(trace.p[i] - trace.p[keep[-1]])) >= spacing:
                keep.append(i)
        if keep[-1] != b - 1:
            keep.append(b - 1)
        out.append(np.array(keep, dtype=int))
    return out
