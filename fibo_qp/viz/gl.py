"""The offscreen OpenGL backend for rendering: which one to use (``MUJOCO_GL``) and its GL context.

:func:`choose_gl_backend` settles ``MUJOCO_GL`` without the user's help: a value already set is respected;
otherwise EGL is used if it works, else OSMesa. Each is tried in a subprocess, so the check neither imports MuJoCo
here nor touches GLFW, and it can run before ``import mujoco``. :func:`offscreen` creates the chosen backend's
GL context itself, so rendering works whatever MuJoCo picked when it was first imported.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from fibo_qp.errors import FiboQPError

BACKENDS = ("egl", "osmesa")  # tried in this order
GL_PACKAGES = {"egl": "libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1", "osmesa": "libosmesa6"}  # Debian
_NO_DISPLAY = (
    "MUJOCO_GL=glfw needs a display and there is none; for offscreen rendering set MUJOCO_GL=egl (Debian packages "
    f"{GL_PACKAGES['egl']}) or MUJOCO_GL=osmesa ({GL_PACKAGES['osmesa']})"
)
_PROBE = """
import mujoco
m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='0.1'/></worldbody></mujoco>")
d = mujoco.MjData(m)
mujoco.mj_forward(m, d)
r = mujoco.Renderer(m, 16, 16)
r.update_scene(d)
assert r.render().shape == (16, 16, 3)
r.close()
"""


class RenderError(FiboQPError):
    """The video cannot be made: no offscreen OpenGL backend works, or the renderer failed.

    Attributes:
        reasons: Why each backend that was tried failed, {backend: last line of its error}.
    """

    def __init__(self, message: str, reasons: dict[str, str] | None = None):
        super().__init__(message)
        self.reasons = dict(reasons or {})


def _probe(backend: str) -> str | None:
    """Try ``backend`` in a fresh interpreter: None when it renders, else the last line of its error."""
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env["MUJOCO_GL"] = backend
    try:
        res = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        return "timed out"
    if res.returncode == 0:
        return None
    lines = [ln for ln in res.stderr.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else f"exit code {res.returncode}"


def choose_gl_backend() -> str:
    """Settle ``MUJOCO_GL``: respect it if set, else the first of egl, osmesa that renders (and set it).

    Call it before ``import mujoco`` so that MuJoCo itself uses the same backend; :func:`offscreen` (and so
    :func:`~fibo_qp.viz.video.render_video`) works either way. The probe runs once per process: a working backend is
    remembered in ``MUJOCO_GL``.

    Returns:
        The backend name, e.g. ``"egl"``.

    Raises:
        RenderError: Neither backend works; the message names the Debian packages to install.
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen:
        return chosen
    reasons: dict[str, str] = {}
    for backend in BACKENDS:
        why = _probe(backend)
        if why is None:
            os.environ["MUJOCO_GL"] = backend
            return backend
        reasons[backend] = why
    raise RenderError(
        "no offscreen OpenGL backend works for the video: install the Debian packages "
        f"{GL_PACKAGES['egl']} (EGL) or {GL_PACKAGES['osmesa']} (OSMesa), or set MUJOCO_GL",
        reasons,
    )


def video_unavailable() -> str | None:
    """Why no video can be rendered here (one line, with what to install or set), or None when one can.

    Cheap and certain failures only: no backend works, or ``MUJOCO_GL=glfw`` without a display. A backend that
    passes may still fail when rendering (:class:`RenderError`).
    """
    try:
        backend = choose_gl_backend()
    except RenderError as exc:
        return str(exc)
    if backend == "glfw" and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        return _NO_DISPLAY
    return None


def import_mujoco_without_gl() -> None:
    """Import MuJoCo without the GL context it picks at import time, when ``MUJOCO_GL`` is not set.

    ``import mujoco`` otherwise loads GLFW, whose library search runs ``ldconfig`` and compilers in subprocesses
    (a few tenths of a second) for a context that a run without video or viewer never uses. ``MUJOCO_GL`` is set to
    ``disable`` for the import only; the video (:func:`offscreen` creates its own context) and the viewer (which
    loads GLFW itself) work afterwards all the same. Nothing happens if MuJoCo is already imported or ``MUJOCO_GL``
    is set.
    """
    if "mujoco" in sys.modules or os.environ.get("MUJOCO_GL", "").strip():
        return
    os.environ["MUJOCO_GL"] = "disable"
    try:
        import mujoco  # noqa: F401
    finally:
        del os.environ["MUJOCO_GL"]


@contextmanager
def offscreen(model: Any, width: int, height: int, max_geom: int) -> Iterator[tuple[Any, Any]]:
    """A GL context of the chosen backend, an ``MjvScene`` and an ``MjrContext`` on its offscreen buffer."""
    backend = choose_gl_backend()
    if backend == "glfw" and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise RenderError(_NO_DISPLAY)
    try:
        if backend == "egl":
            from mujoco.egl import GLContext
        elif backend == "osmesa":
            from mujoco.osmesa import GLContext
        else:
            from mujoco.glfw import GLContext
        import mujoco

        ctx = GLContext(width, height)
        ctx.make_current()
    except Exception as exc:  # the GL libraries raise many types; all mean "this backend does not work"
        raise RenderError(
            f"MUJOCO_GL={backend} does not work ({type(exc).__name__}: {exc}); install the Debian packages "
            f"{GL_PACKAGES.get(backend, GL_PACKAGES['egl'])}"
        ) from None
    try:
        scene = mujoco.MjvScene(model, maxgeom=max_geom)
        mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, mjr)
    except Exception as exc:  # mujoco.FatalError and the like: the context has no usable OpenGL
        ctx.free()
        raise RenderError(
            f"MUJOCO_GL={backend} gave no usable OpenGL ({type(exc).__name__}: {exc}); install the Debian packages "
            f"{GL_PACKAGES['egl']} and set MUJOCO_GL=egl"
        ) from None
    try:
        yield scene, mjr
    finally:
        with ctx.as_current():
            mjr.free()
        ctx.free()
