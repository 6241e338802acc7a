"""Write the example via-point files in the lab's formats (``docs/via-points.md``, "The lab's via-point files").

- ``fibo_lab_arm.yaml`` (``via_point``, the pen state implied by height): F I B O on a table at the lab arm's
  shoulder height (z = 0.135 m, ``lab_arm_shoulder.yaml``), as the lab's students wrote theirs: it starts at the arm's
  zero pose (fully stretched), lifts the pen to 25 mm above the paper between strokes, descends onto most strokes
  diagonally, and repeats a point where a stroke starts and ends (zero-length moves, skipped by ``fibo-qp run``).
- ``lab_ur5e_wall.yaml`` (``Pentype`` on every point): L A B on a wall 0.2 m in front of a smaller arm's base, run on
  the ur5e with ``run.offset`` (``ur5e_wall.yaml``) to place the wall 0.5 m out.

The strokes are the project's glyphs laid out by :func:`fibo_qp.text.layout.layout`; arcs become chords of at most
4 mm (the lab's files hold only points). Run from the repository: ``python docs/examples/make_lab_files.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.paths.segments import Arc
from fibo_qp.text.layout import LETTERS_DIR, layout, load_glyphs

HERE = Path(__file__).resolve().parent
CHORD = 0.004  # longest chord of an arc [m]
UP = 0.025  # pen-up height above the paper [m]
SIDE = 0.005  # the diagonal descent starts this far before a stroke's first point, in the plane [m]
ZERO_POSE = [0.31, 0.0, 0.135]  # the lab arm's pen at q = 0: the stretched arm


def stroke_points(text: str, canvas: Canvas) -> list[np.ndarray]:
    """Each stroke of ``text`` as its via points [m, world], arcs as chords."""
    out = []
    for ws in layout(text, load_glyphs([LETTERS_DIR]), canvas):
        pts = [ws.segments[0].point(0.0)]
        for seg in ws.segments:
            n = max(1, math.ceil(seg.length / CHORD)) if isinstance(seg, Arc) else 1
            pts.extend(seg.point(k / n) for k in range(1, n + 1))
        out.append(np.array(pts))
    return out


def lab_points(text: str, canvas: Canvas, diagonal: bool) -> list[tuple[np.ndarray, bool]]:
    """(point, the move starting there is drawn) for every via point, pen-up moves 25 mm above the paper."""
    n = canvas.normal
    seq: list[tuple[np.ndarray, bool]] = []
    for k, pts in enumerate(stroke_points(text, canvas)):
        first, second = pts[0], pts[1]
        back = (first - second) / np.linalg.norm(first - second)
        if diagonal and k % 2 == 1:  # a diagonal descent onto the start, from SIDE before it
            seq.append((first + SIDE * back + UP * n, False))
        else:  # straight down onto it
            seq.append((first + UP * n, False))
        seq.append((first, True))
        if k % 2 == 0:
            seq.append((first, True))  # repeated: a zero-length move
        seq.extend((p, True) for p in pts[1:-1])
        seq.append((pts[-1], False))
        if k % 3 == 0:
            seq.append((pts[-1], False))  # repeated
        seq.append((pts[-1] + UP * n, False))
    return seq


def fmt(p: np.ndarray | list[float]) -> str:
    return "[" + ", ".join(f"{round(float(x), 6):.6g}" for x in p) + "]"


def write_fibo() -> None:
    canvas = Canvas(
        origin=np.array([0.19, -0.065, 0.135]),
        u=np.array([0.0, 1.0, 0.0]),
        normal=np.array([0.0, 0.0, 1.0]),
        letter_height=0.04,
        letter_spacing=0.25,
        lift=0.01,
    )
    seq = lab_points("FIBO", canvas, diagonal=True)
    lines = [
        "# F I B O on a table at the lab arm's shoulder height (z = 0.135 m), in the lab's via_point form.",
        "# Written by docs/examples/make_lab_files.py. Run: fibo-qp run docs/examples/fibo_lab_arm.yaml",
        "#   --config docs/examples/lab_arm_shoulder.yaml",
        "via_point:",
        f"- {fmt(ZERO_POSE)}  # the zero pose: the arm fully stretched",
    ]
    lines += [f"- {fmt(p)}" for p, _ in seq]
    (HERE / "fibo_lab_arm.yaml").write_text("\n".join(lines) + "\n")


def write_ur5e() -> None:
    canvas = Canvas(  # a wall 0.2 m in front of the base, facing it; text upright
        origin=np.array([0.20, 0.04, 0.33]),
        u=np.array([0.0, -1.0, 0.0]),
        normal=np.array([-1.0, 0.0, 0.0]),
        letter_height=0.04,
        letter_spacing=0.25,
        lift=0.01,
    )
    seq = lab_points("LAB", canvas, diagonal=False)
    lines = [
        "# L A B on a wall 0.2 m in front of the base, in the lab's Pentype form (the pen state of the move",
        "# that starts at each point). Written by docs/examples/make_lab_files.py. For the ur5e, the wall is",
        "# moved 0.3 m out: fibo-qp run docs/examples/lab_ur5e_wall.yaml --config docs/examples/ur5e_wall.yaml",
        f"- {{Pentype: PenUp, Position: {fmt([0.15, 0.0, 0.40])}}}",
    ]
    lines += [f"- {{Pentype: {'PenDown' if d else 'PenUp'}, Position: {fmt(p)}}}" for p, d in seq]
    (HERE / "lab_ur5e_wall.yaml").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    write_fibo()
    write_ur5e()
