"""The ``fibo-qp`` command line's arguments: every subcommand and its options (docs/cli.md)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import NoReturn

from fibo_qp import __version__

EXIT_BAD_INPUT = 2


def _path(text: str) -> Path:
    """A path argument; an empty one is a usage error (``Path("")`` would silently be the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty; give a path, e.g. --out out/fibo")
    return Path(text)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (and exit 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"fibo-qp: error: {message} (see: {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The parser of all subcommands."""
    parser = _Parser(
        prog="fibo-qp",
        description="A simulated arm writes text on a plane: Ruckig trajectories, analytic or QP inverse "
        "kinematics, PI tracking in MuJoCo.",
    )
    parser.add_argument("--version", action="version", version=f"fibo-qp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    draw = sub.add_parser("draw", help="draw TEXT and write its trace, limit report and pictures")
    draw.add_argument("text", metavar="TEXT", nargs="?", help="the text to draw, e.g. FIBO (a newline starts a line)")
    draw.add_argument("--svg", type=Path, metavar="FILE", help="draw this SVG drawing instead of a text")
    run = sub.add_parser("run", help="execute a via-point file (as written by 'fibo-qp plan') like draw")
    run.add_argument("plan", metavar="FILE", type=Path, help="the via-point YAML file")
    for p in (draw, run):
        p.add_argument("--config", type=Path, metavar="FILE", help="YAML merged over the defaults")
        if p is draw:
            p.add_argument("--letters", type=Path, metavar="DIR", action="append", help="glyphs that add or replace")
            p.add_argument("--font", metavar="NAME", help="fibo (default) or a Hershey font, e.g. futural")
        p.add_argument("--robot", metavar="NAME", help="model folder under models/ (default: lab_arm)")
        p.add_argument("--ik", choices=("qp", "analytic"), help="inverse kinematics backend (default: qp)")
        p.add_argument("--out", type=_path, metavar="DIR", default=Path("out"), help="output folder (default: out)")
        p.add_argument("--video", action="store_true", help="also write video.mp4")
        p.add_argument(
            "--video-speed",
            type=float,
            metavar="X",
            help="video plays X times real speed (default 1; only with --video)",
        )
        p.add_argument("--viewer", action="store_true", help="replay the drawing in the interactive MuJoCo viewer")
        p.add_argument("--bag", type=Path, metavar="DIR", help="also write the run as a ROS 2 bag (rosbag2, MCAP)")
        p.add_argument(
            "--no-pictures", action="store_true", help="do not write drawing.png and plots.png (faster, for batches)"
        )

    sweep = sub.add_parser("sweep", help="draw TEXT under every combination of config values, in parallel")
    sweep.add_argument("text", metavar="TEXT", help="the text to draw, e.g. FIBO")
    sweep.add_argument(
        "--set",
        dest="sets",
        metavar="KEY=V1,V2,...",
        action="append",
        required=True,
        help="a config key (dotted, e.g. tracker.kp) and its values in YAML; repeat for more keys",
    )
    sweep.add_argument("--workers", type=int, metavar="N", help="worker processes (default: the number of cores)")
    sweep.add_argument("--config", type=Path, metavar="FILE", help="YAML merged over the defaults")
    sweep.add_argument("--robot", metavar="NAME", help="model folder under models/ (default: lab_arm)")
    sweep.add_argument("--out", type=Path, metavar="DIR", required=True, help="folder for sweep.csv and sweep.png")

    plan = sub.add_parser("plan", help="write the via points that 'fibo-qp draw TEXT' would execute")
    plan.add_argument("text", metavar="TEXT", help="the text to plan, e.g. FIBO")
    plan.add_argument("--config", type=Path, metavar="FILE", help="YAML merged over the defaults")
    plan.add_argument("--letters", type=Path, metavar="DIR", action="append", help="glyphs that add or replace")
    plan.add_argument("--font", metavar="NAME", help="fibo (default) or a Hershey font, e.g. futural")
    plan.add_argument("--robot", metavar="NAME", help="model folder under models/ (default: lab_arm)")
    plan.add_argument("--out", type=_path, metavar="FILE", required=True, help="the via-point YAML file to write")

    config = sub.add_parser("config", help="print the full default config, every key with its meaning and unit")
    config.add_argument("--robot", metavar="NAME", help="show the defaults of this model folder's robot")

    bench = sub.add_parser("bench", help="benchmark analytic against QP inverse kinematics, side by side")
    bench.add_argument(
        "--out", type=_path, metavar="FILE", help="write the figures as JSON (a Markdown table goes to stdout)"
    )

    letters = sub.add_parser("letters", help="list the glyphs available")
    letters.add_argument("--letters", type=Path, metavar="DIR", action="append", help="glyphs that add or replace")
    letters.add_argument("--font", metavar="NAME", default="fibo", help="fibo (default) or a Hershey font")
    return parser
