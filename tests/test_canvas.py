"""The canvas: its frame on a table, a wall and a tilted plane, and every way its config can be wrong."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from fibo_qp.canvas import Canvas
from fibo_qp.errors import ConfigError

DEFAULTS = Path(__file__).resolve().parents[1] / "fibo_qp" / "defaults.yaml"
S30, C30 = math.sin(math.radians(30.0)), math.cos(math.radians(30.0))


def section(**changes: Any) -> dict[str, Any]:
    """The default canvas section with some values changed."""
    d: dict[str, Any] = {
        "origin": [0.19, -0.065, 0.0],
        "u": [0.0, 1.0, 0.0],
        "normal": [0.0, 0.0, 1.0],
        "letter_height": 0.04,
        "letter_spacing": 0.25,
        "lift": 0.01,
    }
    d.update(changes)
    return d


def test_defaults_load_and_round_trip() -> None:
    d = yaml.safe_load(DEFAULTS.read_text())["canvas"]
    canvas = Canvas.from_config(d, "defaults.yaml")
    assert canvas.as_dict() == d  # exact: the defaults are already unit and orthogonal
    np.testing.assert_array_equal(canvas.v, [-1.0, 0.0, 0.0])  # normal × u = z × y


@pytest.mark.parametrize(
    ("u", "normal", "v"),
    [
        ([0, 1, 0], [0, 0, 1], [-1, 0, 0]),  # table
        ([0, 1, 0], [1, 0, 0], [0, 0, 1]),  # wall facing +x: letters upright
        ([0, -1, 0], [-1, 0, 0], [0, 0, 1]),  # wall facing -x
        ([1, 0, 0], [0, -S30, C30], [0, C30, S30]),  # tilted 30° about x: up the slope
    ],
)
def test_frame_is_orthonormal_and_right_handed(u: list[float], normal: list[float], v: list[float]) -> None:
    canvas = Canvas.from_config(section(u=u, normal=normal), "test")
    np.testing.assert_allclose(canvas.v, v, atol=1e-15)
    frame = np.stack([canvas.u, canvas.v, canvas.normal])
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(frame) == pytest.approx(1.0, abs=1e-15)


def test_to_world_to_canvas_and_distance() -> None:
    canvas = Canvas.from_config(section(u=[1, 0, 0], normal=[0, -S30, C30]), "test")
    abc = np.array([0.03, 0.02, 0.005])  # [m] along u, v, normal
    p = canvas.to_world(abc)
    np.testing.assert_allclose(p, [0.19 + 0.03, -0.065 + 0.02 * C30 - 0.005 * S30, 0.02 * S30 + 0.005 * C30])
    np.testing.assert_allclose(canvas.to_canvas(p), abc, atol=1e-15)
    assert canvas.distance(p) == pytest.approx(0.005, abs=1e-15)
    assert canvas.distance(canvas.origin - 0.002 * canvas.normal) == pytest.approx(-0.002, abs=1e-15)
    # (k, 2) in, (k, 3) out; the points are on the plane
    many = canvas.to_world(np.array([[0.0, 0.0], [0.01, -0.02], [0.5, 0.3]]))
    assert many.shape == (3, 3)
    assert np.max(np.abs(canvas.distance(many))) < 1e-15
    np.testing.assert_allclose(canvas.to_canvas(many)[:, :2], [[0.0, 0.0], [0.01, -0.02], [0.5, 0.3]], atol=1e-15)


def test_normal_is_normalised_and_u_cleaned_within_tolerance() -> None:
    # a 30° tilt written with rounded numbers: |normal| = 0.99998, accepted and made unit
    canvas = Canvas.from_config(section(u=[1, 0, 0], normal=[0, -0.5, 0.866]), "test")
    assert np.linalg.norm(canvas.normal) == pytest.approx(1.0, abs=1e-15)
    canvas = Canvas.from_config(section(normal=[0, 0, 2.5]), "test")
    np.testing.assert_array_equal(canvas.normal, [0, 0, 1])
    # u within 1e-6 of unit and of the plane: accepted, then exactly unit and in the plane
    canvas = Canvas.from_config(section(u=[0.0, 1.0 + 5e-7, 5e-7]), "test")
    assert abs(canvas.u @ canvas.normal) < 1e-15
    assert np.linalg.norm(canvas.u) == pytest.approx(1.0, abs=1e-15)
    # the stored arrays cannot be changed behind the canvas's back
    with pytest.raises(ValueError):
        canvas.origin[0] = 1.0


@pytest.mark.parametrize(
    ("changes", "expected"),
    [
        ({"u": [0.0, 2.0, 0.0]}, ["canvas.u = [0, 2, 0]", "not a unit vector (|u| = 2)", "e.g. [0, 1, 0]"]),
        ({"u": [0.0, 1.0 + 2e-6, 0.0]}, ["canvas.u", "not a unit vector"]),
        ({"u": [0.0, 0.0, 0.0]}, ["canvas.u", "|u| = 0", "e.g."]),
        (
            {"u": [0.0, 0.6, 0.8]},
            ["canvas.u = [0, 0.6, 0.8]", "not in the canvas plane", "u·normal = 0.8", "[0, 1, 0]"],
        ),
        ({"u": [0.0, math.sqrt(1 - 4e-12), 2e-6]}, ["canvas.u", "not in the canvas plane"]),
        ({"u": [0.0, 0.0, 1.0]}, ["canvas.u = [0, 0, 1]", "parallel to canvas.normal = [0, 0, 1]", "in the plane"]),
        ({"u": [0.0, 0.0, -1.0]}, ["parallel to canvas.normal"]),
        ({"normal": [0.0, 0.0, 0.0]}, ["canvas.normal = [0, 0, 0]", "non-zero"]),
        ({"normal": [0.0, float("nan"), 1.0]}, ["canvas.normal", "not finite"]),
        ({"origin": [0.0, float("inf"), 0.0]}, ["canvas.origin", "not finite"]),
        ({"origin": [0.2, 0.0]}, ["canvas.origin = [0.2, 0]", "expected a list of 3 numbers"]),
        ({"origin": "here"}, ["canvas.origin = 'here'", "expected a list of 3 numbers"]),
        ({"u": [0, True, 0]}, ["canvas.u", "expected a list of 3 numbers"]),
        ({"letter_height": 0.0}, ["canvas.letter_height = 0", "must be > 0", "cap height [m]"]),
        ({"letter_height": -0.04}, ["canvas.letter_height = -0.04", "must be > 0"]),
        ({"letter_height": float("nan")}, ["canvas.letter_height", "not finite"]),
        ({"letter_height": "big"}, ["canvas.letter_height = 'big'", "expected a number"]),
        ({"letter_spacing": -0.1}, ["canvas.letter_spacing = -0.1", "must be >= 0"]),
        ({"lift": 0.0}, ["canvas.lift = 0", "must be > 0"]),
        ({"lift": True}, ["canvas.lift = True", "expected a number"]),
        ({"lift": float("inf")}, ["canvas.lift", "not finite"]),
    ],
)
def test_bad_values_give_one_line_naming_source_key_value_and_fix(changes: dict[str, Any], expected: list[str]) -> None:
    with pytest.raises(ConfigError) as info:
        Canvas.from_config(section(**changes), "my.yaml")
    message = str(info.value)
    assert message.startswith("my.yaml: canvas.")
    assert "\n" not in message
    for part in expected:
        assert part in message


def test_bad_section_shape() -> None:
    with pytest.raises(ConfigError, match=r"my.yaml: unknown key canvas.nomal \(did you mean canvas.normal\?\)"):
        Canvas.from_config({**section(), "nomal": [0, 0, 1]}, "my.yaml")
    d = section()
    del d["lift"]
    with pytest.raises(ConfigError, match=r"my.yaml: missing key canvas.lift: add how far the pen retreats"):
        Canvas.from_config(d, "my.yaml")
    with pytest.raises(ConfigError, match=r"my.yaml: canvas = \[1, 2\]: expected a mapping"):
        Canvas.from_config([1, 2], "my.yaml")  # type: ignore[arg-type]


def test_suggested_u_is_accepted() -> None:
    """The u that a "not in the plane" message proposes builds a canvas (the fix works)."""
    with pytest.raises(ConfigError) as info:
        Canvas.from_config(section(u=[0.6, 0.0, 0.8], normal=[0, 0, 1]), "my.yaml")
    suggested = yaml.safe_load(str(info.value).split("use u = ")[1].split(" (")[0])
    assert suggested == [1, 0, 0]
    Canvas.from_config(section(u=suggested), "my.yaml")
