"""The ``fibo-qp`` command line."""

from __future__ import annotations

import argparse
import sys

from fibo_qp import __version__


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fibo-qp",
        description="A simulated arm writes text on a plane: Ruckig trajectories, analytic or QP inverse "
        "kinematics, PI tracking in MuJoCo.",
    )
    parser.add_argument("--version", action="version", version=f"fibo-qp {__version__}")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    parser.parse_args(argv)
    parser.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
