"""``--viewer``: replay a drawing in MuJoCo's interactive viewer (needs a display)."""

from __future__ import annotations

import os
import time

import numpy as np

from fibo_qp.errors import FiboQPError
from fibo_qp.record.trace import Trace
from fibo_qp.robot import Robot


def check_display() -> None:
    """Fail early, before anything is simulated, when ``--viewer`` cannot open a window.

    Raises:
        FiboQPError: There is no display (no ``DISPLAY`` or ``WAYLAND_DISPLAY``).
    """
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise FiboQPError(
            "--viewer needs a display, and DISPLAY is not set: run it on a desktop, or use --video to get a video"
        )


def replay(robot: Robot, trace: Trace) -> None:
    """Show the trace's joint motion at real speed in the passive viewer until the window is closed.

    Raises:
        FiboQPError: There is no display (no ``DISPLAY`` or ``WAYLAND_DISPLAY``).
    """
    check_display()
    import mujoco
    import mujoco.viewer

    model = robot.model
    data = mujoco.MjData(model)
    with mujoco.viewer.launch_passive(model, data) as viewer:
        start = time.perf_counter()
        k = 0
        while viewer.is_running() and k < len(trace.t):
            now = time.perf_counter() - start
            k = int(np.searchsorted(trace.t, now))
            if k >= len(trace.t):
                break
            data.qpos[robot.qpos_adr] = trace.q[k]
            mujoco.mj_kinematics(model, data)
            viewer.sync()
            time.sleep(0.01)
