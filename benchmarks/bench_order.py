"""Pen-up travel after stroke ordering: fibo_qp's order (greedy + 2-opt) against vpype's ``linesort``.

Both get the very same strokes (those fibo_qp draws, as polylines in the canvas plane, in units of the drawing's
height) and keep the first stroke first; the travel is the sum of the hops from each stroke's end to the next one's
start (vpype's ``pen_up_length``). Drawings: the SVG examples of docs/examples, 400 random short lines (seeded), and
two texts. vpype is a bench-only extra (``pip install -e '.[bench]'``); without it only our figures are printed.

    python benchmarks/bench_order.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from fibo_qp.canvas import Canvas
from fibo_qp.paths.segments import Line
from fibo_qp.planning.order import order_strokes, travel_length
from fibo_qp.strokes import Stroke
from fibo_qp.text.fonts import load_font
from fibo_qp.text.layout import layout
from fibo_qp.text.svg import read_svg, svg_strokes

ROOT = Path(__file__).resolve().parents[1]
CANVAS = Canvas(origin=np.zeros(3), u=np.array([1.0, 0.0, 0.0]), normal=np.array([0.0, 0.0, 1.0]),
                letter_height=1.0, letter_spacing=0.25, lift=0.01)  # fmt: skip


def drawings() -> dict[str, list[Stroke]]:
    out: dict[str, list[Stroke]] = {}
    for f in sorted((ROOT / "docs" / "examples").glob("*.svg")):
        out[f.name] = svg_strokes(read_svg(f, 1.0), CANVAS, 1.0)
    rng = np.random.default_rng(0)
    lines = []
    for k in range(400):
        a = np.array([*rng.uniform(0, 4, 2), 0.0])
        lines.append(Stroke(f"l{k}", 0, [Line(a, a + np.array([*rng.normal(0, 0.05, 2), 0.0]))]))
    out["400 random lines"] = lines
    out["HELLO, WORLD 42! (fibo)"] = layout("HELLO, WORLD 42!", load_font("fibo"), CANVAS)
    out["Hello, World 42! (futural)"] = layout("Hello, World 42!", load_font("futural"), CANVAS, "futural")
    return out


def vpype_travel(strokes: list[Stroke], two_opt: bool) -> tuple[float, float] | None:
    """vpype's linesort on the same strokes: (travel [drawing heights], time [s]), or None without vpype."""
    try:
        import vpype as vp
        import vpype_cli
    except ImportError:
        return None
    lc = vp.LineCollection()
    for ws in strokes:
        pts = ws.sample(0.01)
        lc.append(pts[:, 0] + 1j * pts[:, 1])
    doc = vp.Document()
    doc.add(lc, layer_id=1)
    t0 = time.perf_counter()
    doc = vpype_cli.execute("linesort --two-opt" if two_opt else "linesort", document=doc)
    dt = time.perf_counter() - t0
    return float(doc.layers[1].pen_up_length()[0]), dt


def main() -> int:
    rows = []
    for name, strokes in drawings().items():
        t0 = time.perf_counter()
        ours = order_strokes(strokes)
        dt = time.perf_counter() - t0
        rows.append((name, len(strokes), travel_length(strokes), travel_length(ours), dt,
                     vpype_travel(strokes, False), vpype_travel(strokes, True)))  # fmt: skip
    print(
        "| drawing | strokes | travel as given | fibo_qp order | vpype linesort | vpype linesort --two-opt "
        "| fibo_qp / vpype 2-opt | time fibo_qp / vpype 2-opt [s] |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, n, given, ours, dt, greedy, two in rows:
        g = f"{greedy[0]:.3f}" if greedy else "(no vpype)"
        t = f"{two[0]:.3f}" if two else "(no vpype)"
        ratio = f"{ours / two[0]:.3f}" if two and two[0] > 0 else "-"
        times = f"{dt:.3f} / {two[1]:.3f}" if two else f"{dt:.3f} / -"
        print(f"| {name} | {n} | {given:.3f} | {ours:.3f} | {g} | {t} | {ratio} | {times} |")
    print("\nTravel in drawing heights (letter heights for the texts).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
