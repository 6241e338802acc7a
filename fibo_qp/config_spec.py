"""The keys of the configuration and their checks: :data:`SPEC` names every key with its type, sign and choices.

:func:`validate` checks a full or partial config against it and raises :class:`~fibo_qp.errors.ConfigError` with
one line naming the file, the key, the value and what is allowed.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from fibo_qp.errors import ConfigError


# --- key specifications -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Key:
    """What a config leaf may hold.

    Attributes:
        kind: ``"float"``, ``"int"``, ``"vec3"``, ``"floats"`` (a scalar or a list of floats) or ``"str"``.
        check: ``"positive"`` (> 0), ``"nonnegative"`` (≥ 0), ``"fraction"`` (0 < x ≤ 1) or ``""``.
        choices: Allowed strings (for ``"str"``; none: any string); a callable returning them is evaluated lazily.
        always: Strings allowed without evaluating ``choices`` (e.g. a solver that is a required dependency, so
            that checking the default does not import every solver qpsolvers knows).
    """

    kind: str
    check: str = ""
    choices: tuple[str, ...] | Callable[[], list[str]] = ()
    always: tuple[str, ...] = ()


def _installed_solvers() -> list[str]:
    import qpsolvers

    return sorted(s for s in qpsolvers.available_solvers if s in ("daqp", "osqp", "proxqp", "quadprog"))


def _robots() -> list[str]:
    from fibo_qp.model_folders import available_robots

    return available_robots()


def _fonts() -> list[str]:
    from fibo_qp.text.fonts import font_names

    return font_names()


SPEC: dict[str, Key] = {
    "robot": Key("str", choices=_robots),
    "canvas.origin": Key("vec3"),
    "canvas.u": Key("vec3"),
    "canvas.normal": Key("vec3"),
    "canvas.letter_height": Key("float", "positive"),
    "canvas.letter_spacing": Key("float", "nonnegative"),
    "canvas.lift": Key("float", "positive"),
    "canvas.line_spacing": Key("float", "positive"),
    "canvas.fit": Key("str", choices=("shrink", "none")),
    "canvas.min_letter_height": Key("float", "positive"),
    "text.font": Key("str", choices=_fonts),
    "text.stroke_order": Key("str", choices=("shortest", "given")),
    "svg.height": Key("float", "positive"),
    "sim.control_rate": Key("float", "positive"),
    "sim.physics_rate": Key("float", "positive"),
    "tracker.kp": Key("floats", "positive"),
    "tracker.ki": Key("floats", "nonnegative"),
    "ik.backend": Key("str", choices=("qp", "analytic")),
    "ik.solver": Key("str", choices=_installed_solvers, always=("daqp",)),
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
    "trajectory.travel_jerk": Key("float", "positive"),
    "trajectory.pen_acceleration": Key("float", "positive"),
    "trajectory.pen_jerk": Key("float", "positive"),
    "trajectory.joint_limit_margin": Key("float", "fraction"),
    "trajectory.samples_per_segment": Key("int", "positive"),
    "trajectory.hops": Key("str", choices=("blended", "straight")),
    "trajectory.corner_tolerance": Key("float", "nonnegative"),
    "trajectory.corner_max_angle": Key("float", "nonnegative"),
    "trajectory.home_legs": Key("str", choices=("joint", "task")),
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
        if isinstance(value, str) and value in spec.always:
            return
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
