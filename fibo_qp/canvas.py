"""The canvas: the plane the pen writes on, and where text lands on it (config key ``canvas``, docs/canvas.md).

The canvas frame is (u, v, normal): ``u`` the writing direction, ``normal`` the plane normal pointing from the surface
toward the pen, and ``v = normal × u`` the glyphs' "up". A glyph point (x, y) [cap heights] of glyph i lands at
``origin + letter_height · ((x + offset_i)·u + y·v)`` (see :func:`fibo_qp.text.layout.layout`).

Checks (each failure a one-line :class:`~fibo_qp.errors.ConfigError` naming the source, the key, the value and the
fix): vectors of 3 finite numbers; ``normal`` non-zero; ``u`` a unit vector (| |u| − 1 | ≤ 1e-6), not parallel to
``normal`` and in the plane (|u·n̂| ≤ 1e-6); ``letter_height`` > 0, ``letter_spacing`` ≥ 0, ``lift`` > 0.

Normalisation: ``normal`` may have any non-zero length and is stored as a unit vector (so ``[0, -0.5, 0.866]`` is
fine for a 30° tilt). ``u`` is stored projected onto the plane and renormalised, which changes it by at most the
tolerances above (and not at all for exact inputs such as the defaults): (u, v, normal) is then orthonormal to
rounding and every laid-out point lies on the plane to rounding.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from fibo_qp.errors import ConfigError

UNIT_TOLERANCE = 1e-6  # allowed | |u| − 1 | and |u·normal| (docs/canvas.md: u is a unit vector in the plane)

KEYS: dict[str, str] = {
    "origin": "the world position [m] of the first glyph's baseline-left corner, e.g. [0.19, -0.065, 0.0]",
    "u": "the writing direction, a unit vector in the plane, e.g. [0.0, 1.0, 0.0]",
    "normal": "the plane normal from the surface toward the pen, e.g. [0.0, 0.0, 1.0]",
    "letter_height": "the cap height [m], e.g. 0.04",
    "letter_spacing": "the gap between glyphs [letter heights], e.g. 0.25",
    "lift": "how far the pen retreats from the plane between strokes [m], e.g. 0.01",
}


def format_value(value: Any) -> str:
    """A value as it would be written in YAML, numbers in short form (for error messages)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in value) + "]"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {_fmt(v)}" for k, v in value.items()) + "}"
    return str(value)


_fmt = format_value


def _is_real(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def _unit(x: np.ndarray) -> np.ndarray:
    return x / float(np.linalg.norm(x))


def _in_plane_example(n: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector ``n``: the world axis least aligned with n, projected."""
    axis = np.eye(3)[int(np.argmin(np.abs(n)))]
    return _unit(axis - (axis @ n) * n)


@dataclass(frozen=True, eq=False)
class Canvas:
    """The drawing plane and the size of the text on it.

    Constructing one checks every value (see the module docstring); arrays are stored read-only.

    Attributes:
        origin: World position [m] of the first glyph's baseline-left corner, shape (3,).
        u: Writing direction, unit, in the plane, shape (3,).
        normal: Plane normal from the surface toward the pen, unit, shape (3,).
        letter_height: Cap height [m].
        letter_spacing: Gap between glyphs [letter heights].
        lift: How far the pen retreats from the plane between strokes [m].
        source: Where the values come from (a file name), for error messages.
    """

    origin: np.ndarray
    u: np.ndarray
    normal: np.ndarray
    letter_height: float
    letter_spacing: float
    lift: float
    source: str = field(default="canvas", repr=False)
    _v: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        src = self.source
        origin = self._vector("origin", self.origin)
        u = self._vector("u", self.u)
        normal = self._vector("normal", self.normal)
        letter_height = self._scalar("letter_height", self.letter_height)
        letter_spacing = self._scalar("letter_spacing", self.letter_spacing)
        lift = self._scalar("lift", self.lift)

        n_len = float(np.linalg.norm(normal))
        if not n_len > 1e-9:
            raise ConfigError(
                f"{src}: canvas.normal = {_fmt(normal)}: the plane normal must be non-zero: give the direction "
                "from the surface toward the pen, e.g. [0, 0, 1] for a table"
            )
        n = normal / n_len
        u_len = float(np.linalg.norm(u))
        example = _in_plane_example(n)
        if u_len == 0.0:
            raise ConfigError(
                f"{src}: canvas.u = {_fmt(u)}: not a unit vector (|u| = 0): give a unit vector in the plane "
                f"of canvas.normal = {_fmt(normal)}, e.g. {_fmt(np.round(example, 6))}"
            )
        if float(np.linalg.norm(np.cross(u / u_len, n))) <= UNIT_TOLERANCE:
            raise ConfigError(
                f"{src}: canvas.u = {_fmt(u)}: parallel to canvas.normal = {_fmt(normal)}: u is the writing "
                f"direction and must lie in the plane, e.g. {_fmt(np.round(example, 6))}"
            )
        projected = _unit(u - (u @ n) * n)
        if abs(u_len - 1.0) > UNIT_TOLERANCE:
            raise ConfigError(
                f"{src}: canvas.u = {_fmt(u)}: not a unit vector (|u| = {u_len:.6g}): give a unit vector, "
                f"e.g. {_fmt(np.round(projected, 6))}"
            )
        off = float(u @ n)
        if abs(off) > UNIT_TOLERANCE:
            raise ConfigError(
                f"{src}: canvas.u = {_fmt(u)}: not in the canvas plane (u·normal = {off:.6g}, at most "
                f"{UNIT_TOLERANCE:g} allowed): use u = {_fmt(np.round(projected, 6))} (u projected onto the plane)"
            )
        if not letter_height > 0.0:
            raise ConfigError(
                f"{src}: canvas.letter_height = {_fmt(letter_height)}: must be > 0: give {KEYS['letter_height']}"
            )
        if not letter_spacing >= 0.0:
            raise ConfigError(
                f"{src}: canvas.letter_spacing = {_fmt(letter_spacing)}: must be >= 0: give {KEYS['letter_spacing']}"
            )
        if not lift > 0.0:
            raise ConfigError(f"{src}: canvas.lift = {_fmt(lift)}: must be > 0: give {KEYS['lift']}")

        v = np.cross(n, projected)
        for name, value in (("origin", origin), ("u", projected), ("normal", n), ("_v", v)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "letter_height", letter_height)
        object.__setattr__(self, "letter_spacing", letter_spacing)
        object.__setattr__(self, "lift", lift)

    def _vector(self, key: str, value: Any) -> np.ndarray:
        ok = (isinstance(value, (list, tuple)) and len(value) == 3 and all(_is_real(x) for x in value)) or (
            isinstance(value, np.ndarray) and value.shape == (3,) and value.dtype.kind in "iuf"
        )
        if not ok:
            raise ConfigError(
                f"{self.source}: canvas.{key} = {_fmt(value)}: expected a list of 3 numbers: give {KEYS[key]}"
            )
        arr = np.array(value, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise ConfigError(
                f"{self.source}: canvas.{key} = {_fmt(value)}: not finite: give {KEYS[key]} (no .nan or .inf)"
            )
        return arr

    def _scalar(self, key: str, value: Any) -> float:
        if not _is_real(value):
            raise ConfigError(f"{self.source}: canvas.{key} = {_fmt(value)}: expected a number: give {KEYS[key]}")
        x = float(value)
        if not math.isfinite(x):
            raise ConfigError(
                f"{self.source}: canvas.{key} = {_fmt(value)}: not finite: give {KEYS[key]} (no .nan or .inf)"
            )
        return x

    @classmethod
    def from_config(cls, d: Mapping[str, Any], source: str) -> Canvas:
        """The canvas described by a config's ``canvas`` section.

        Args:
            d: The section: keys ``origin``, ``u``, ``normal`` ([m] / unit vectors, 3 numbers each),
                ``letter_height`` [m], ``letter_spacing`` [letter heights], ``lift`` [m].
            source: Where the section comes from (a file name), named in error messages.

        Raises:
            ConfigError: A key is missing or unknown, or a value is invalid (one line: source, key, value, fix).
        """
        if not isinstance(d, Mapping):
            raise ConfigError(f"{source}: canvas = {_fmt(d)}: expected a mapping with keys {', '.join(KEYS)}")
        for key in d:
            if key not in KEYS:
                close = difflib.get_close_matches(str(key), list(KEYS), n=1)
                hint = f" (did you mean canvas.{close[0]}?)" if close else ""
                raise ConfigError(f"{source}: unknown key canvas.{key}{hint}: the canvas keys are {', '.join(KEYS)}")
        for key, meaning in KEYS.items():
            if key not in d:
                raise ConfigError(f"{source}: missing key canvas.{key}: add {meaning}")
        return cls(
            origin=d["origin"],
            u=d["u"],
            normal=d["normal"],
            letter_height=d["letter_height"],
            letter_spacing=d["letter_spacing"],
            lift=d["lift"],
            source=source,
        )

    @property
    def v(self) -> np.ndarray:
        """The glyphs' "up", ``normal × u`` (unit, in the plane), shape (3,)."""
        return self._v

    def to_world(self, uv: ArrayLike) -> np.ndarray:
        """World points [m] from canvas coordinates [m].

        Args:
            uv: Coordinates along (u, v) from the origin [m], shape (2,) or (k, 2); or along (u, v, normal),
                shape (3,) or (k, 3).

        Returns:
            ``origin + a·u + b·v (+ c·normal)`` [m], shape (3,) or (k, 3).
        """
        c = np.asarray(uv, dtype=float)
        if c.ndim not in (1, 2) or c.shape[-1] not in (2, 3):
            raise ValueError(f"canvas coordinates must have shape (2,), (3,), (k, 2) or (k, 3), got {c.shape}")
        basis = np.stack([self.u, self._v, self.normal])[: c.shape[-1]]  # (2 or 3, 3)
        return self.origin + c @ basis

    def to_canvas(self, p: ArrayLike) -> np.ndarray:
        """Canvas coordinates (a, b, c) [m] of world points: ``p = origin + a·u + b·v + c·normal``.

        Args:
            p: World points [m], shape (3,) or (k, 3).

        Returns:
            Coordinates along u, v and normal from the origin [m], shape (3,) or (k, 3).
        """
        d = np.asarray(p, dtype=float) - self.origin
        return d @ np.stack([self.u, self._v, self.normal]).T

    def to_plane(self, p: ArrayLike) -> np.ndarray:
        """In-plane coordinates (a, b) [m] along (u, v) of world points [m], shape (2,) or (k, 2)."""
        d = np.asarray(p, dtype=float) - self.origin
        return d @ np.stack([self.u, self._v]).T

    def distance(self, p: ArrayLike) -> float | np.ndarray:
        """Signed distance from the plane along ``normal`` [m] (positive on the pen's side).

        Args:
            p: A world point [m], shape (3,), or points, shape (k, 3).

        Returns:
            A float for one point, an array of shape (k,) for several.
        """
        d = (np.asarray(p, dtype=float) - self.origin) @ self.normal
        return float(d) if np.ndim(d) == 0 else d

    def as_dict(self) -> dict[str, Any]:
        """The canvas as a config section (plain lists and floats, for ``strokes.json``), the stored values."""
        return {
            "origin": self.origin.tolist(),
            "u": self.u.tolist(),
            "normal": self.normal.tolist(),
            "letter_height": self.letter_height,
            "letter_spacing": self.letter_spacing,
            "lift": self.lift,
        }
