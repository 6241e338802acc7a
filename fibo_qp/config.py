"""Configuration: the defaults (``defaults.yaml``), the robot folder's ``config.yaml``, and the user's file.

Later layers are merged over earlier ones key by key, so a user's file names only what it changes. Every key is
validated against :data:`SPEC` (type, sign, allowed values); a wrong key, type or value raises
:class:`~fibo_qp.errors.ConfigError` with one line naming the file, the key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import functools
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from fibo_qp.config_spec import LARGEST, SECTIONS, SPEC, Key, validate
from fibo_qp.errors import ConfigError

__all__ = ["LARGEST", "SECTIONS", "SPEC", "Key", "load_config", "merge", "read_yaml", "validate"]
from fibo_qp.yaml_text import load_yaml_text

DEFAULTS_PATH = Path(__file__).resolve().parent / "defaults.yaml"


# --- loading and merging ----------------------------------------------------------------------------------------
def read_yaml_document(path: Path) -> Any:
    """The parsed YAML of ``path``, whatever its top level (None for an empty file).

    Raises:
        ConfigError: The file cannot be read or is not YAML (one line naming the file, and where in it).
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read it ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not UTF-8 text; save it as UTF-8") from None
    try:
        return load_yaml_text(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(f"{path}: malformed YAML{where}: {problem}") from None


def read_yaml(path: Path) -> dict[str, Any]:
    """Read a YAML mapping from ``path`` (an empty file is an empty mapping).

    Raises:
        ConfigError: The file cannot be read, is not YAML, or its top level is not a mapping.
    """
    data = read_yaml_document(path)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(
            f"{path}: the top level must be a mapping of keys ('key: value' lines), not a {type(data).__name__}"
        )
    return data


@functools.cache
def _packaged_defaults() -> dict[str, Any]:
    return read_yaml(DEFAULTS_PATH)


def packaged_defaults() -> dict[str, Any]:
    """The packaged defaults (``defaults.yaml``), read once per process; a new copy on each call."""
    return copy.deepcopy(_packaged_defaults())


def merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """Deep-merge ``over`` into a copy of ``base`` (mappings merge key by key; anything else replaces)."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def load_config(
    user_path: Path | Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
    robot_from: str = "--robot",
) -> dict[str, Any]:
    """The full, validated config: defaults ← robot folder's ``config.yaml`` ← ``user_path`` ← ``overrides``.

    A ``robot`` in the user's file that disagrees with the one of ``overrides`` is an error (the file's canvas,
    gains and costs were meant for its own robot).

    Args:
        user_path: The user's YAML file (``--config``), partial; or a mapping of the same shape (the Python API).
        overrides: Values from the command line, e.g. ``{"robot": "lab_arm", "ik": {"backend": "analytic"}}``.
        robot_from: Where ``overrides``' robot came from, as errors name it (``--robot``, or a via-point file).

    Raises:
        ConfigError: Any layer is invalid; the message names the layer's file.
    """
    from fibo_qp.model_folders import MODELS_DIR

    defaults = packaged_defaults()
    if isinstance(user_path, Mapping):
        user, user_source = copy.deepcopy(dict(user_path)), "config"
    else:
        user = read_yaml(user_path) if user_path is not None else {}
        user_source = str(user_path) if user_path is not None else "config"
    validate(user, user_source)
    cli = dict(overrides or {})
    validate(cli, "command line")
    if "robot" in cli and "robot" in user and cli["robot"] != user["robot"]:
        raise ConfigError(
            f"{user_source}: robot = {user['robot']!r}, but {robot_from} {cli['robot']}: a config holds one robot's "
            f"canvas and gains; use 'fibo-qp config --robot {cli['robot']}' for that robot's, or drop {robot_from}"
        )
    robot = cli.get("robot", user.get("robot", defaults["robot"]))
    robot_cfg_path = MODELS_DIR / robot / "config.yaml"
    robot_cfg = read_yaml(robot_cfg_path) if robot_cfg_path.is_file() else {}
    validate(robot_cfg, str(robot_cfg_path))
    config = merge(merge(merge(defaults, robot_cfg), user), cli)
    config["robot"] = robot
    validate(config, "config")
    control, physics = config["sim"]["control_rate"], config["sim"]["physics_rate"]
    ratio = physics / control
    if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError(
            f"{user_source}: sim.physics_rate = {physics} must be a whole multiple of sim.control_rate = {control}"
        )
    return config


def commented_defaults(robot: str | None = None) -> str:
    """The full default config as YAML text, every key with its comment (meaning and unit), for ``fibo-qp config``.

    Values that the robot folder's ``config.yaml`` sets are shown in place of the package defaults, so that the text
    is what ``fibo-qp draw --robot NAME`` starts from.
    """
    from fibo_qp.model_folders import DEFAULT_ROBOT, MODELS_DIR

    robot = robot or DEFAULT_ROBOT
    path = MODELS_DIR / robot / "config.yaml"
    over = read_yaml(path) if path.is_file() else {}
    validate(over, str(path))
    over["robot"] = robot
    lines: list[str] = []
    section = ""
    for line in DEFAULTS_PATH.read_text().splitlines():
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if stripped and not stripped.startswith("#") and ":" in stripped:
            key, rest = stripped.split(":", 1)
            if indent == 0:
                section = key
            table = over if indent == 0 else over.get(section, {})
            if isinstance(table, Mapping) and key in table and not isinstance(table[key], Mapping):
                comment = rest[rest.index("#") :] if "#" in rest else ""
                value = yaml.safe_dump(table[key], default_flow_style=True).strip()
                value = value.removesuffix("...").strip()
                line = f"{' ' * indent}{key}: {value}".ljust(len(line) - len(comment)) + comment
        lines.append(line.rstrip())
    header = [
        "# fibo_qp configuration: the full defaults"
        + (f" for robot '{robot}'" if robot else "")
        + ". Copy what you want to change into a file",
        "# and pass it with --config FILE: a partial file is merged over these defaults key by key.",
    ]
    return "\n".join(header + lines[2:]) + "\n"


def default_section(name: str) -> dict[str, Any]:
    """One section of the packaged defaults (``defaults.yaml``), as a new dict."""
    return dict(packaged_defaults()[name])
