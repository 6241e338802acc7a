"""Configuration: the defaults (``defaults.yaml``), the robot folder's ``config.yaml``, and the user's file.

Later layers are merged over earlier ones key by key, so a user's file names only what it changes. Every key is
validated against :data:`SPEC` (type, sign, allowed values); a wrong key, type or value raises
:class:`~fibo_qp.errors.ConfigError` with one line naming the file, the key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from fibo_qp.errors import ConfigError

DEFAULTS_PATH = Path(__file__).resolve().parent / "defaults.yaml"

try:  # libyaml's parser when PyYAML has it (about 10x faster), the same safe constructor either way
    from yaml import CSafeLoader as SafeLoader
except ImportError:  # pragma: no cover
    from yaml import SafeLoader  # type: ignore[assignment]


# --- key specifications -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Key:
    """What a config leaf may hold.

    Attributes:
        kind: ``"float"``, ``"int"``, ``"vec3"``, ``"floats"`` (a scalar or a list of floats) or ``"str"``.
        check: ``"positive"`` (> 0), ``"nonnegative"`` (≥ 0), ``"fraction"`` (0 < x ≤ 1) or ``""``.
        choices: Allowed strings (for ``"str"``; none: any string); a callable returning them is evaluated lazily.
    """

    kind: str
    check: str = ""
    choices: tuple[str, ...] | Callable[[], list[str]] = ()


def _installed_solvers() -> list[str]:
    import qpsolvers

    return sorted(s for s in qpsolvers.available_solvers if s in ("daqp", "osqp", "proxqp", "quadprog"))


def _robots() -> list[str]:
    from fibo_qp.robot import available_robots

    return available_robots()


SPEC: dict[str, Key] = {
    "robot": Key("str", choices=_robots),
    "canvas.origin": Key("vec3"),
    "canvas.u": Key("vec3"),
    "canvas.normal": Key("vec3"),
    "canvas.letter_height": Key("float", "positive"),
    "canvas.letter_spacing": Key("float", "nonnegative"),
    "canvas.lift": Key("float", "positive"),
    "sim.control_rate": Key("float", "positive"),
    "sim.physics_rate": Key("float", "positive"),
    "tracker.kp": Key("floats", "positive"),
    "tracker.ki": Key("floats", "nonnegative"),
    "ik.backend": Key("str", choices=("qp", "analytic")),
    "ik.solver": Key("str", choices=_installed_solvers),
    "ik.branch": Key("str", choices=("up", "down")),
    "ik.position_cost": Key("float", "positive"),
    "ik.orientation_cost": Key("float", "nonnegative"),
    "ik.axis_cost": Key("float", "nonnegative"),
    "ik.plane_cost": Key("float", "nonnegative"),
    "ik.posture_cost": Key("float", "nonnegative"),
    "ik.damping": Key("float", "nonnegative"),
    "ik.velocity_limit_scale": Key("float", "fraction"),
    "trajectory.pen_speed": Key("float", "positive"),
    "trajectory.travel_speed": Key("float", "positive"),
    "trajectory.pen_acceleration": Key("float", "positive"),
    "trajectory.pen_jerk": Key("float", "positive"),
    "trajectory.joint_limit_margin": Key("float", "fraction"),
    "trajectory.samples_per_segment": Key("int", "positive"),
    "trajectory.hops": Key("str", choices=("blended", "straight")),
    "trajectory.corner_tolerance": Key("float", "nonnegative"),
    "trajectory.corner_max_angle": Key("float", "nonnegative"),
    "scheduler.proximity": Key("str", choices=("task", "joint")),
    "scheduler.epsilon": Key("float", "positive"),
    "scheduler.epsilon_joint": Key("float", "positive"),
    "scheduler.timeout": Key("float", "positive"),
    "report.max_path_error_mm": Key("float", "positive"),
    "report.max_off_plane_mm": Key("float", "positive"),
    "report.velocity_tolerance": Key("float", "positive"),
    "report.clearance_tolerance_mm": Key("float", "nonnegative"),
    "report.max_pen_axis_error_deg": Key("float", "positive"),
    "run.offset": Key("vec3"),
    "faults.push_force": Key("vec3"),
    "faults.push_start": Key("float", "nonnegative"),
    "faults.push_duration": Key("float", "nonnegative"),
    "faults.joint_noise": Key("float", "nonnegative"),
    "faults.joint_velocity_noise": Key("float", "nonnegative"),
    "faults.noise_seed": Key("int", "nonnegative"),
    "faults.actuator_lag": Key("float", "nonnegative"),
    "faults.actuator_limit": Key("float", "fraction"),
    "faults.ik_failure_at": Key("float"),
    "faults.stall_joint": Key("str"),
    "faults.stall_at": Key("float", "nonnegative"),
}
SECTIONS = sorted({k.split(".")[0] for k in SPEC if "." in k})
LARGEST = 1e9
"""The largest magnitude of a number in a config or via-point file (SI units): beyond it, squares overflow."""


# --- loading and merging ----------------------------------------------------------------------------------------
def read_yaml(path: Path) -> dict[str, Any]:
    """Read a YAML mapping from ``path`` (an empty file is an empty mapping).

    Raises:
        ConfigError: The file cannot be read, is not YAML, or its top level is not a mapping.
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read it ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not UTF-8 text; save it as UTF-8") from None
    try:
        data = yaml.load(text, Loader=SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(f"{path}: malformed YAML{where}: {problem}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(
            f"{path}: the top level must be a mapping of keys ('key: value' lines), not a {type(data).__name__}"
        )
    return data


def merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """Deep-merge ``over`` into a copy of ``base`` (mappings merge key by key; anything else replaces)."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _closest(key: str, options: list[str]) -> str:
    near = difflib.get_close_matches(key, options, n=1, cutoff=0.5)
    return f"; did you mean '{near[0]}'?" if near else f"; known keys: {', '.join(options)}"


def validate(data: Mapping[str, Any], source: str) -> None:
    """Check every key of ``data`` (a full or partial config) against :data:`SPEC`.

    Args:
        data: The parsed config.
        source: Where it came from (a file path), named in errors.

    Raises:
        ConfigError: Unknown key, wrong type, non-finite number, wrong sign or a value not allowed.
    """
    sections = [k for k in SPEC if "." not in k] + SECTIONS
    for top, value in data.items():
        if not isinstance(top, str) or top not in sections:
            raise ConfigError(f"{source}: unknown key '{top}'{_closest(str(top), sections)}")
        if top in SECTIONS:
            if not isinstance(value, Mapping):
                raise ConfigError(f"{source}: '{top}' must be a mapping of keys, not {value!r}")
            keys = [k.split(".", 1)[1] for k in SPEC if k.startswith(top + ".")]
            for sub, leaf in value.items():
                if sub not in keys:
                    raise ConfigError(f"{source}: unknown key '{top}.{sub}'{_closest(str(sub), keys)}")
                _check_leaf(f"{top}.{sub}", leaf, SPEC[f"{top}.{sub}"], source)
        else:
            _check_leaf(top, value, SPEC[top], source)


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _check_leaf(key: str, value: Any, spec: Key, source: str) -> None:
    where = f"{source}: {key} = {value!r}"
    if spec.kind == "str":
        choices = spec.choices() if callable(spec.choices) else list(spec.choices)
        if not isinstance(value, str):
            allowed = f", one of {', '.join(choices)}" if choices else ""
            raise ConfigError(f"{where}: must be a string{allowed}")
        if choices and value not in choices:
            if key == "robot":
                raise ConfigError(
                    f"{where}: unknown robot; available robots (model folders under models/): {', '.join(choices)}"
                )
            raise ConfigError(f"{where}: not allowed; choose one of: {', '.join(choices)}")
        return
    if spec.kind == "vec3":
        if not (isinstance(value, list) and len(value) == 3 and all(_is_number(x) for x in value)):
            raise ConfigError(f"{where}: must be a list of 3 numbers, e.g. [0.0, 0.0, 1.0]")
        numbers = list(value)
    elif spec.kind == "floats":
        if _is_number(value):
            numbers = [value]
        elif isinstance(value, list) and value and all(_is_number(x) for x in value):
            numbers = list(value)
        else:
            raise ConfigError(f"{where}: must be a number or a list of numbers (one per joint)")
    elif spec.kind == "int":
        if not (isinstance(value, int) and not isinstance(value, bool)):
            raise ConfigError(f"{where}: must be a whole number")
        numbers = [value]
    else:
        if not _is_number(value):
            raise ConfigError(f"{where}: must be a number")
        numbers = [value]
    if not all(math.isfinite(x) for x in numbers):
        raise ConfigError(f"{where}: must be finite (no NaN or inf)")
    if spec.kind != "int" and any(abs(x) > LARGEST for x in numbers):
        raise ConfigError(f"{where}: too large; no setting needs more than {LARGEST:g} in magnitude")
    bad = {
        "positive": (lambda x: x <= 0, "must be > 0"),
        "nonnegative": (lambda x: x < 0, "must be >= 0"),
        "fraction": (lambda x: not 0 < x <= 1, "must be in (0, 1]"),
    }.get(spec.check)
    if bad is not None and any(bad[0](x) for x in numbers):
        raise ConfigError(f"{where}: {bad[1]}")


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
    from fibo_qp.robot import MODELS_DIR

    defaults = read_yaml(DEFAULTS_PATH)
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
    from fibo_qp.robot import DEFAULT_ROBOT, MODELS_DIR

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
    return dict(read_yaml(DEFAULTS_PATH)[name])
