"""Regenerate the README's pictures with the project's own command line.

    python docs/make_figures.py            # writes docs/fibo_drawing.png, docs/fibo_frame.png, docs/alphabet.png

The FIBO drawing and a video frame come from ``fibo-qp draw FIBO --video``; the alphabet is drawn by the lab arm in
four rows (four runs of ``fibo-qp draw`` on canvases one above the other), and the rows' ``drawing.png`` are
stacked into one picture.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt

DOCS = Path(__file__).resolve().parent
ROWS = ["ABCDEFG", "HIJKLMN", "OPQRSTU", "VWXYZ"]


def fibo_qp(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "fibo_qp.cli", *args], check=True, stdout=subprocess.DEVNULL)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "fibo"
        fibo_qp("draw", "FIBO", "--video", "--out", str(out))
        shutil.copy(out / "drawing.png", DOCS / "fibo_drawing.png")
        from fibo_qp.record.trace import read_trace
        from fibo_qp.robot import Robot
        from fibo_qp.strokes import Strokes
        from fibo_qp.viz.video import render_frame

        trace = read_trace(out / "trace.csv")
        render_frame(
            Robot.load("lab_arm"),
            trace,
            Strokes.read(out / "strokes.json"),
            DOCS / "fibo_frame.png",
            t=float(trace.t[-1]) * 0.8,
        )
        pictures = []
        for i, row in enumerate(ROWS):
            cfg = Path(tmp) / f"row{i}.yaml"
            cfg.write_text(f"canvas:\n  origin: [{0.205 - 0.03 * i:.3f}, -0.065, 0.0]\n  letter_height: 0.02\n")
            out = Path(tmp) / f"row{i}"
            fibo_qp("draw", row, "--config", str(cfg), "--out", str(out))
            pictures.append(mpimg.imread(out / "drawing.png"))
        fig, axes = plt.subplots(len(pictures), 1, figsize=(9, 4.2 * len(pictures)))
        for ax, pic in zip(axes, pictures, strict=True):
            ax.imshow(pic)
            ax.axis("off")
        fig.tight_layout()
        fig.savefig(DOCS / "alphabet.png", dpi=110)


if __name__ == "__main__":
    main()
