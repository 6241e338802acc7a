"""The ``fibo-qp`` command line.

Exit codes (docs/cli.md): 0 the drawing finished; 1 it finished but the limit report found a violation; 2 bad
input (usage, config, letters, unreachable canvas): one line ``fibo-qp: error: ...`` on stderr, no traceback, no
output files left behind.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, NoReturn

from fibo_qp import __version__
from fibo_qp.errors import FiboQPError

EXIT_OK, EXIT_VIOLATION, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143  # 128 + SIGINT, 128 + SIGTERM
COMMANDS = ("draw", "run", "plan", "config", "bench", "letters")


class Terminated(BaseException):
    """SIGTERM arrived: unwinds like Ctrl-C, so that every ``finally`` (the temporary output folder's) runs."""


@contextmanager
def _sigterm_unwinds() -> Iterator[None]:
    """While inside, SIGTERM raises :class:`Terminated` in the main thread (elsewhere signals cannot be set)."""

    def handler(signum: int, frame: object) -> None:
        raise Terminated

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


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
    draw.add_argument("text", metavar="TEXT", help="the text to draw, e.g. FIBO")
    run = sub.add_parser("run", help="execute a via-point file (as written by 'fibo-qp plan') like draw")
    run.add_argument("plan", metavar="FILE", type=Path, help="the via-point YAML file")
    for p in (draw, run):
        p.add_argument("--config", type=Path, metavar="FILE", help="YAML merged over the defaults")
        if p is draw:
            p.add_argument("--letters", type=Path, metavar="DIR", action="append", help="glyphs that add or replace")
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

    plan = sub.add_parser("plan", help="write the via points that 'fibo-qp draw TEXT' would execute")
    plan.add_argument("text", metavar="TEXT", help="the text to plan, e.g. FIBO")
    plan.add_argument("--config", type=Path, metavar="FILE", help="YAML merged over the defaults")
    plan.add_argument("--letters", type=Path, metavar="DIR", action="append", help="glyphs that add or replace")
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
    return parser


def _fail(message: str) -> int:
    print(f"fibo-qp: error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_letters(args: argparse.Namespace) -> int:
    from fibo_qp.text.glyphs import LETTERS_DIR, load_glyphs

    glyphs = load_glyphs([LETTERS_DIR, *(args.letters or [])])
    names = sorted(glyphs)
    shown = " ".join("' '" if n == " " else n for n in names)
    print(f"{len(names)} glyphs: {shown}")
    return EXIT_OK


def cmd_bench(args: argparse.Namespace) -> int:
    from fibo_qp.bench import main_bench

    if args.out is not None:
        from fibo_qp.record.outputs import check_writable

        check_writable(args.out.parent if str(args.out.parent) else Path("."))
    return main_bench(args.out)


def cmd_config(args: argparse.Namespace) -> int:
    from fibo_qp.config import commented_defaults
    from fibo_qp.robot import Robot

    if args.robot is not None:
        Robot.load(args.robot)  # an unknown robot is an error that lists the model folders
    sys.stdout.write(commented_defaults(args.robot))
    return EXIT_OK


def _overrides(args: argparse.Namespace) -> dict[str, Any]:
    overrides: dict[str, Any] = {}
    if getattr(args, "robot", None) is not None:
        overrides["robot"] = args.robot
    if getattr(args, "ik", None) is not None:
        overrides["ik"] = {"backend": args.ik}
    return overrides


def cmd_plan(args: argparse.Namespace) -> int:
    from fibo_qp.kinematics import ForwardKinematics
    from fibo_qp.planning.prepare import prepare
    from fibo_qp.planning.viafile import plan_document, write_plan
    from fibo_qp.record.outputs import check_writable

    out: Path = args.out
    if out.is_dir():
        return _fail(f"--out {out}: is a folder; give the path of the YAML file to write")
    check_writable(out.parent if str(out.parent) else Path("."))
    job = prepare(args.text, args.config, args.letters, _overrides(args))
    start = ForwardKinematics(job.robot).position(job.robot.q_home)
    doc = plan_document(job.moves, job.text, job.robot.name, start)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        write_plan(tmp, doc)
        tmp.replace(out)
    finally:
        tmp.unlink(missing_ok=True)
    total = sum(m.duration for m in job.moves)
    print(f"{len(job.moves)} moves, {total:.2f} s planned, written to {out}")
    return EXIT_OK


def cmd_draw(args: argparse.Namespace) -> int:
    from fibo_qp.api import run_job
    from fibo_qp.planning.labjob import prepare_file
    from fibo_qp.planning.prepare import prepare
    from fibo_qp.record.outputs import check_writable
    from fibo_qp.viz.terminal import Progress, print_report

    if args.video_speed is not None and not args.video:
        return _fail(f"--video-speed {args.video_speed:g}: only with --video (add --video, or drop --video-speed)")
    video_speed = 1.0 if args.video_speed is None else args.video_speed
    if not 0 < video_speed < float("inf"):
        return _fail(f"--video-speed {video_speed}: must be a number > 0")
    overrides = _overrides(args)
    check_writable(args.out)
    if args.bag is not None:
        from fibo_qp.record.bag import check_bag_target

        check_bag_target(args.bag, args.out)
    if args.viewer:
        from fibo_qp.viz.viewer import check_display

        check_display()
    if args.video:
        from fibo_qp.viz.gl import choose_gl_backend

        choose_gl_backend()
    if args.command == "run":
        if not args.plan.is_file():
            return _fail(f"{args.plan}: no such via-point file")
        job = prepare_file(args.plan, args.config, overrides)
    else:
        job = prepare(args.text, args.config, args.letters, overrides)
    with Progress(total=sum(m.duration for m in job.moves), label=f"drawing {job.text!r}") as bar:
        drawing = run_job(job, progress=bar.update)
    if args.bag is not None:
        from fibo_qp.record.bag import discard_bag, move_bag_into_place, write_bag

        bag = write_bag(args.bag, job, drawing.result)  # beside DIR; moved in once the outputs are written
        try:
            drawing.save(args.out, video=args.video, video_speed=video_speed)
        except BaseException:
            discard_bag(bag)
            raise
        move_bag_into_place(bag, args.bag)
    else:
        drawing.save(args.out, video=args.video, video_speed=video_speed)
    from fibo_qp.analysis.labreport import lab_notes

    report = drawing.report.to_dict()
    for note in lab_notes(report):
        print(note)
    print_report(report, args.out)
    if args.viewer:
        from fibo_qp.viz.viewer import replay

        replay(job.robot, drawing.result.trace)
    return EXIT_OK if drawing.ok else EXIT_VIOLATION


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error (already printed on one line)
        return int(exc.code or 0)
    if args.command is None:
        return _fail(f"a command is needed: one of {', '.join(COMMANDS)} (see: fibo-qp --help)")
    handlers = {
        "draw": cmd_draw,
        "run": cmd_draw,
        "plan": cmd_plan,
        "letters": cmd_letters,
        "config": cmd_config,
        "bench": cmd_bench,
    }
    try:
        with _sigterm_unwinds():
            return handlers[args.command](args)
    except FiboQPError as exc:
        return _fail(str(exc).replace("\n", " "))
    except KeyboardInterrupt:
        print("fibo-qp: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Terminated:
        print("fibo-qp: terminated (SIGTERM); no outputs written", file=sys.stderr)
        return EXIT_TERMINATED


if __name__ == "__main__":
    sys.exit(main())
