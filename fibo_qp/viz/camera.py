"""The video's camera: from which side it looks at the canvas, and what it frames.

The camera stands on the normal's side of the canvas (where the pen is), above the text: tilted ``CAMERA_TILT``
from the normal toward the uphill direction of the plane (for a table, the reader's side across the text from the
arm, so the text reads upright) and turned ``CAMERA_TURN`` about the normal toward the start of the text. It frames
the text first: the whole arm too when that keeps the text at least ``1/ARM_ZOOM_LIMIT`` of the frame's size,
else as much of the arm as it can while the text stays in the frame, whole.

:class:`CameraPose` is MuJoCo's free camera (``lookat``, ``distance``, ``azimuth``, ``elevation``) with the
projection that the renderer applies, so that what a frame shows can be computed without rendering.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from fibo_qp.canvas import Canvas

CAMERA_TILT = 50.0  # camera's angle from the canvas normal [deg]
CAMERA_TURN = 35.0  # camera's turn about the normal, from straight across the text toward its start [deg]
CAMERA_MARGIN = 1.08  # camera distance over the closest that frames everything
ARM_ZOOM_LIMIT = 2.2  # the camera stands at most this much farther than the closest that frames the text
TEXT_EXTENT = 0.9  # the text stays within this fraction of the frame's half sizes
CAMERA_TURNS = (CAMERA_TURN, -CAMERA_TURN, 60.0, -60.0, 80.0, -80.0)  # turns tried, in order [deg]
MAX_HIDDEN = 0.15  # the first turn from which the arm hides at most this share of the text (on average) is taken
_FLAT = math.sin(math.radians(10.0))  # a plane within 10° of level has no uphill: use the reader's side


@dataclass(frozen=True)
class CameraPose:
    """A free camera, as MuJoCo's ``MjvCamera`` holds it.

    Attributes:
        lookat: The point looked at [m, world], shape (3,).
        distance: From the camera to ``lookat`` [m].
        azimuth: Heading of the viewing direction, from +x toward +y [deg].
        elevation: Pitch of the viewing direction (negative: looking down) [deg].
        fovy: Vertical field of view [deg].
        aspect: Frame width over height.
    """

    lookat: np.ndarray
    distance: float
    azimuth: float
    elevation: float
    fovy: float
    aspect: float

    @property
    def forward(self) -> np.ndarray:
        """Unit viewing direction, camera toward ``lookat`` [world], shape (3,)."""
        az, el = math.radians(self.azimuth), math.radians(self.elevation)
        return np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])

    @property
    def position(self) -> np.ndarray:
        """The camera's position [m, world], shape (3,)."""
        return self.lookat - self.distance * self.forward

    def project(self, points: np.ndarray) -> np.ndarray:
        """Image coordinates of world points [m], shape (k, 3): (x right, y up), each -1..1 inside the frame.

        Raises:
            ValueError: A point is behind the camera.
        """
        xy, depth = self.image(points)
        if np.any(depth <= 0):
            raise ValueError("a point is behind the camera")
        return xy

    def image(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Image coordinates (as :meth:`project`; meaningless where the depth is not positive), shape (k, 2), and
        depth along the viewing direction [m], shape (k,), of world points [m], shape (k, 3)."""
        fwd = self.forward
        right, up = _image_axes(fwd)
        rel = np.atleast_2d(points) - self.position
        depth = rel @ fwd
        scale = np.where(depth > 1e-9, depth, 1e-9) * math.tan(math.radians(self.fovy) / 2)
        return np.column_stack([rel @ right / (scale * self.aspect), rel @ up / scale]), depth

    def mjv_camera(self) -> Any:
        """This pose as a ``mujoco.MjvCamera``."""
        import mujoco

        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = self.lookat
        cam.distance = self.distance
        cam.azimuth = self.azimuth
        cam.elevation = self.elevation
        return cam


def _image_axes(fwd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The image's right and up directions [world] for a viewing direction, world +z up (MuJoCo's free camera)."""
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return right, np.cross(right, fwd)


def view_direction(canvas: Canvas, turn_deg: float = CAMERA_TURN) -> np.ndarray:
    """Unit viewing direction [world], shape (3,): into the canvas from its normal's side, from above the text,
    turned ``turn_deg`` about the normal toward the start of the text (negative: toward its end)."""
    n = canvas.normal
    uphill = np.array([0.0, 0.0, 1.0]) - n[2] * n  # world up, in the plane
    side = uphill / np.linalg.norm(uphill) if np.linalg.norm(uphill) > _FLAT else -canvas.v
    across = np.cross(n, side)  # in the plane, across ``side``
    across = -across if across @ canvas.u > 0 else across  # toward the start of the text
    tilt, turn = math.radians(CAMERA_TILT), math.radians(turn_deg)
    offset = math.cos(tilt) * n + math.sin(tilt) * (math.cos(turn) * side + math.sin(turn) * across)
    if abs(offset[2]) > 0.999:  # straight down or up has no azimuth: lean a little
        offset = offset + 0.05 * side
    return -offset / np.linalg.norm(offset)


def _fit(pts: np.ndarray, fwd: np.ndarray, tan_x: float, tan_y: float) -> tuple[np.ndarray, float]:
    """The look-at point and the least distance [m] at which a camera looking along ``fwd`` frames ``pts``."""
    right, up = _image_axes(fwd)
    lookat = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    dist = 0.0
    for _ in range(4):  # centre the points in the image, then fit the distance; converges in a few rounds
        rel = pts - lookat
        dist = float(np.max(np.maximum(np.abs(rel @ right) / tan_x, np.abs(rel @ up) / tan_y) - rel @ fwd))
        depth = dist + rel @ fwd
        x, y = rel @ right / depth, rel @ up / depth  # image coordinates [tan of the angle]
        lookat = lookat + dist * (0.5 * (x.max() + x.min()) * right + 0.5 * (y.max() + y.min()) * up)
    return lookat, dist


def _pose(canvas: Canvas, turn: float, text: np.ndarray, arm: np.ndarray, fovy: float, aspect: float) -> CameraPose:
    """The camera turned ``turn`` [deg] that frames the text and as much of the arm as sensible."""
    fwd = view_direction(canvas, turn)
    tan_y = math.tan(math.radians(fovy) / 2)
    tan_x = tan_y * aspect
    azimuth = math.degrees(math.atan2(fwd[1], fwd[0]))
    elevation = math.degrees(math.asin(float(np.clip(fwd[2], -1.0, 1.0))))
    text_at, text_dist = _fit(text, fwd, tan_x, tan_y)
    all_at, all_dist = _fit(np.concatenate([text, arm]), fwd, tan_x, tan_y)
    if CAMERA_MARGIN * all_dist <= ARM_ZOOM_LIMIT * text_dist:
        return CameraPose(all_at, CAMERA_MARGIN * all_dist, azimuth, elevation, fovy, aspect)
    dist = ARM_ZOOM_LIMIT * text_dist
    for share in np.linspace(1.0, 0.0, 11):  # lean toward the arm as far as the text stays in the frame
        shifted = CameraPose(text_at + share * (all_at - text_at), dist, azimuth, elevation, fovy, aspect)
        xy, depth = shifted.image(text)
        if np.all(depth > 0) and np.abs(xy).max() <= TEXT_EXTENT:
            return shifted
    return CameraPose(text_at, dist, azimuth, elevation, fovy, aspect)


def frame_view(
    canvas: Canvas,
    text_points: np.ndarray,
    arm_points: np.ndarray,
    fovy: float,
    aspect: float,
    hidden: Callable[[CameraPose], float] | None = None,
) -> CameraPose:
    """The camera that frames the text and as much of the arm as sensible (see the module docstring): turned by
    the first of :data:`CAMERA_TURNS` from which the arm hides at most :data:`MAX_HIDDEN` of the text, else by the
    one from which it hides the least.

    Args:
        canvas: The canvas (its normal and axes set the viewing direction).
        text_points: What must be seen whole: the strokes and the plate [m, world], shape (k, 3).
        arm_points: What is seen if it fits: points on the arm over the run [m, world], shape (m, 3).
        fovy: Vertical field of view [deg].
        aspect: Frame width over height.
        hidden: The share of the text that the arm hides from a camera pose, on average over the run (None: the
            first turn is taken).
    """
    best, best_hidden = None, 2.0
    for turn in CAMERA_TURNS:
        pose = _pose(canvas, turn, text_points, arm_points, fovy, aspect)
        share = 0.0 if hidden is None else hidden(pose)
        if share <= MAX_HIDDEN:
            return pose
        if share < best_hidden:
            best, best_hidden = pose, share
    assert best is not None
    return best
