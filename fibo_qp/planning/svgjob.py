"""``fibo-qp draw --svg FILE``: an SVG drawing prepared as a job, like a text (docs/svg.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fibo_qp.canvas import Canvas
from fibo_qp.planning.prepare import ConfigSource, Job, planned_job, setup
from fibo_qp.strokes import Stroke
from fibo_qp.text.svg import read_svg, svg_strokes


def prepare_svg(
    svg_path: Path | str,
    config_path: ConfigSource = None,
    overrides: dict[str, Any] | None = None,
) -> Job:
    """Read, place, order, plan, preflight and time an SVG drawing (fitted to the reach: ``svg.height`` shrinks).

    ``strokes.json`` gets ``"svg": {"file", "height"}`` with the height used [m]; ``report.json``'s ``fit`` has
    ``svg_height`` beside ``letter_height`` when fitting changed it.

    Raises:
        FiboQPError: Bad config or robot, an SVG that is not SVG, holds nothing drawable or has zero height, or a
            point out of reach.
    """
    config, robot, canvas = setup(config_path, overrides)
    height = float(config["svg"]["height"])
    drawing = read_svg(svg_path, height)

    def make(c: Canvas, h: float) -> list[Stroke]:
        return svg_strokes(drawing, c, h)

    job, used = planned_job(Path(svg_path).name, config, robot, canvas, make, height)
    job.extra["svg"] = {"file": str(svg_path), "height": used}
    if "fit" in job.report_extras:
        fit = job.report_extras["fit"]
        job.report_extras["fit"] = {
            "letter_height": canvas.letter_height,
            "svg_height": fit["scale"],
            "origin": fit["origin"],
            "reason": fit["reason"],
        }
    return job
