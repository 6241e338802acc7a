"""A synthetic run for the picture and video tests: trace.csv + strokes.json as docs/outputs.md defines them.

The run draws glyph strokes on a canvas. The pen reference p_ref moves at constant speed (travel and lowering at the
lift height, then along each stroke); the measured pen p lags it by two ticks and wobbles by 0.2 mm across the path;
q and q_ref come from the lab arm's closed-form IK of p and p_ref.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from fibo_qp.kinematics.analytic import AnalyticKinematics
from fibo_qp.robot import Robot

CANVAS = {
    "origin": [0.19, -0.065, 0.0],
    "u": [0.0, 1.0, 0.0],
    "normal": [0.0, 0.0, 1.0],
    "letter_height": 0.04,
    "letter_spacing": 0.25,
    "lift": 0.01,
}
WOBBLE = 0.0002  # measured pen's wobble across the path [m]


def _dense(points: np.ndarray, step: float) -> np.ndarray:
    """Resample a polyline [m], shape (k, 3), at equal arc length no more than ``step`` [m] apart."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(2, math.ceil(s[-1] / step) + 1)
    s_new = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(s_new, s, points[:, i]) for i in range(3)], axis=1)


def glyph_strokes(glyphs: list[tuple[str, float, list[np.ndarray]]], canvas: dict) -> list[dict]:
    """World strokes of glyphs laid out per docs/canvas.md: [(letter, advance, [stroke (k, 2) in glyph units])]."""
    origin, u, n = (np.asarray(canvas[k], dtype=float) for k in ("origin", "u", "normal"))
    v, h = np.cross(n, u), canvas["letter_height"]
    out, offset = [], 0.0
    for letter, advance, glyph in glyphs:
        for i, xy in enumerate(glyph):
            world = origin + h * ((xy[:, :1] + offset) * u + xy[:, 1:] * v)
            out.append({"letter": letter, "stroke": i, "points": _dense(world, 0.0009).tolist()})
        offset += advance + canvas["letter_spacing"]
    return out


def write_run(out: Path, robot: Robot, strokes: list[dict], text: str, dt: float = 0.01) -> tuple[Path, Path]:
    """Write ``trace.csv`` and ``strokes.json`` for a run that draws ``strokes``; return their paths."""
    ik = AnalyticKinematics(robot)
    n = np.asarray(CANVAS["normal"])
    up = CANVAS["lift"] * n
    speed = 0.05  # pen speed [m/s]
    rows: list[tuple[str, str, int, int, np.ndarray]] = []  # state, letter, stroke, pen_down, p_ref

    def move(path: np.ndarray, state: str, letter: str, stroke: int, pen: int) -> None:
        for p in _dense(path, speed * dt)[1:]:
            rows.append((state, letter, stroke, pen, p))

    first = np.asarray(strokes[0]["points"][0])
    for _ in range(10):
        rows.append(("idle", "", -1, 0, first + up))
    for s in strokes:
        pts = np.asarray(s["points"])
        move(np.stack([rows[-1][4], pts[0] + up]), "travel", s["letter"], s["stroke"], 0)
        move(np.stack([pts[0] + up, pts[0]]), "lower", s["letter"], s["stroke"], 0)
        move(pts, "draw", s["letter"], s["stroke"], 1)
        move(np.stack([pts[-1], pts[-1] + up]), "lift", s["letter"], s["stroke"], 0)
    for _ in range(10):
        rows.append(("done", "", -1, 0, rows[-1][4]))

    t = dt * np.arange(len(rows))
    p_ref = np.array([r[4] for r in rows])
    p = np.concatenate([p_ref[:1], p_ref[:1], p_ref[:-2]])  # two ticks late
    p = p + WOBBLE * np.sin(2 * np.pi * 3 * t)[:, None] * np.cross(n, CANVAS["u"])
    q_ref = np.array([ik.ipk(x) for x in p_ref])
    q = np.array([ik.ipk(x) for x in p])
    dq_ref, dq = np.gradient(q_ref, t, axis=0), np.gradient(q, t, axis=0)
    dq_cmd = np.clip(dq_ref + 20.0 * (q_ref - q), -robot.velocity_limit, robot.velocity_limit)

    names = robot.joint_names
    header = ["t", "state", "letter", "stroke", "pen_down"]
    for group in ("q", "dq", "dq_cmd", "q_ref", "dq_ref"):
        header += [f"{group}_{j}" for j in names]
    header += ["px", "py", "pz", "px_ref", "py_ref", "pz_ref"]
    trace_path = out / "trace.csv"
    with trace_path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for k, (state, letter, stroke, pen, _) in enumerate(rows):
            nums = np.concatenate([q[k], dq[k], dq_cmd[k], q_ref[k], dq_ref[k], p[k], p_ref[k]])
            w.writerow([f"{t[k]:.4f}", state, letter, stroke, pen, *(f"{x:.9g}" for x in nums)])
    joints = {
        j: {
            "velocity_limit": float(robot.velocity_limit[i]),
            "acceleration_limit": float(robot.acceleration_limit[i]),
            "range": [float(robot.q_lower[i]), float(robot.q_upper[i])],
        }
        for i, j in enumerate(names)
    }
    doc = {
        "text": text,
        "model": str(robot.scene_path),
        "pen_site": "pen_tip",
        "joints": joints,
        "canvas": CANVAS,
        "strokes": strokes,
    }
    strokes_path = out / "strokes.json"
    strokes_path.write_text(json.dumps(doc))
    return trace_path, strokes_path


LINE_AND_ARC = [
    ("I", 0.2, [np.array([[0.1, 0.0], [0.1, 1.0]])]),
    ("C", 0.8, [np.array([[0.5 + 0.4 * math.cos(a), 0.5 + 0.4 * math.sin(a)] for a in np.linspace(0.5, 5.8, 40)])]),
]
