"""fibo_qp: a simulated arm writes text on a plane.

The lab's trajectory-tracking chain — scheduler, generator (Ruckig), inverse kinematics (analytic or a QP on mink),
PI tracker and proximity detector — on a velocity-controlled MuJoCo arm.

``fibo_qp.draw(text, ...)`` runs what ``fibo-qp draw`` runs and returns a :class:`~fibo_qp.api.Drawing`
(docs/python-api.md). The names below are imported on first use, so that ``import fibo_qp`` stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

_API = ("Drawing", "Report", "draw", "draw_svg", "run_file", "run_job")

if TYPE_CHECKING:
    from fibo_qp.api import Drawing, Report, draw, draw_svg, run_file, run_job


def __getattr__(name: str) -> Any:
    if name in _API:
        from fibo_qp import api

        return getattr(api, name)
    raise AttributeError(f"module 'fibo_qp' has no attribute {name!r}")


__all__ = ["Drawing", "Report", "__version__", "draw", "draw_svg", "run_file", "run_job"]
