"""Where the robot model folders live and which exist, without loading a model (no MuJoCo import).

:class:`fibo_qp.robot.Robot` loads a folder; this module only finds it, so that ``fibo-qp config`` and the config
check can name the robots without the cost of importing MuJoCo.
"""

from __future__ import annotations

from pathlib import Path

from fibo_qp.data import data_dir
from fibo_qp.errors import ModelError

MODELS_DIR = data_dir("models")  # the built-in model folders (in the package, or the checkout's models/)
DEFAULT_ROBOT = "lab_arm"


def available_robots(models_dir: Path = MODELS_DIR) -> list[str]:
    """Names of the model folders under ``models_dir`` that hold a ``scene.xml``."""
    if not models_dir.is_dir():
        return []
    return sorted(p.name for p in models_dir.iterdir() if (p / "scene.xml").is_file())


def scene_path(name: str, models_dir: Path = MODELS_DIR) -> Path:
    """The ``scene.xml`` of the model folder ``name``.

    Raises:
        ModelError: There is no such folder (or it has no ``scene.xml``); the message lists the robots there are.
    """
    scene = models_dir / name / "scene.xml"
    if not scene.is_file():
        names = ", ".join(available_robots(models_dir)) or "none"
        raise ModelError(
            f"unknown robot '{name}': no {scene}; available robots: {names} (choose one with --robot NAME)"
        )
    return scene
