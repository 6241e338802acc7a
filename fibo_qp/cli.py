"""The ``fibo-qp`` command line.

Exit codes (docs/cli.md): 0 the drawing finished; 1 it finished but the limit report found a violation; 2 bad
input (usage, config, letters, unreachable canvas): one line ``fibo-qp: error: ...`` on stderr, no traceback, no
output files left behind.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from fibo_qp.cli_args import EXIT_BAD_INPUT, build_parser
from fibo_qp.errors import FiboQPError

EXIT_OK, EXIT_VIOLATION = 0, 1  # and EXIT_BAD_INPUT = 2, a usage error or bad input
EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143  # 128 + SIGINT, 128 + SIGTERM
COMMANDS = ("draw", "run", "sweep", "plan", "config", "bench", "letters")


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


def _fail(message: str) -> int:
    print(f"fibo-qp: error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def cmd_letters(args: argparse.Namespace) -> int:
    from fibo_qp.text.fonts import load_font

    glyphs = load_font(args.font, args.letters or [])
    names = sorted(glyphs)
    shown = " ".join("' '" if n == " " else n for n in names)
    print(f"{len(names)} glyphs in font {args.font!r}: {shown}")
    return EXIT_OK


def cmd_bench(args: argparse.Namespace) -> int:
    from fibo_qp.bench import main_bench

    if args.out is not None:
        from fibo_qp.record.outputs import check_writable

        check_writable(args.out.parent if str(args.out.parent) else Path("."))
    return main_bench(args.out)


def cmd_config(args: argparse.Namespace) -> int:
    from fibo_qp.config import commented_defaults
    from fibo_qp.model_folders import scene_path

    if args.robot is not None:
        scene_path(args.robot)  # an unknown robot is an error that lists the model folders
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
    from fibo_qp.viz.gl import import_mujoco_without_gl

    import_mujoco_without_gl()  # planning renders nothing
    from fibo_qp.kinematics import ForwardKinematics
    from fibo_qp.planning.prepare import prepare
    from fibo_qp.planning.viafile import plan_document, write_plan
    from fibo_qp.record.outputs import check_writable

    out: Path = args.out
    if out.is_dir():
        return _fail(f"--out {out}: is a folder; give the path of the YAML file to write")
    check_writable(out.parent if str(out.parent) else Path("."))
    overrides = _overrides(args)
    overrides["trajectory"] = {"home_legs": "task"}  # a via-point file holds linear moves only (docs/via-points.md)
    job = prepare(args.text, args.config, args.letters, overrides, font=args.font)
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
    from fibo_qp.record.outputs import check_writable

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
    no_video = None  # why there will be no video.mp4; the run goes on without it
    if args.video:
        from fibo_qp.viz.gl import video_unavailable

        no_video = video_unavailable()
    if args.command == "run" and not args.plan.is_file():
        return _fail(f"{args.plan}: no such via-point file")
    if args.command == "draw" and args.svg is not None and args.text is not None:
        return _fail(f"give either TEXT or --svg FILE, not both (got {args.text!r} and --svg {args.svg})")
    if args.command == "draw" and args.svg is None and args.text is None:
        return _fail("give the TEXT to draw (e.g. fibo-qp draw FIBO) or --svg FILE")
    video = args.video and no_video is None
    with contextlib.ExitStack() as stack:
        worker = None
        if not args.no_pictures:  # started first: its imports overlap the others, the planning and the simulation
            from fibo_qp.viz.worker import PictureWorker

            worker = stack.enter_context(PictureWorker(later=True))
        if not args.video and not args.viewer:
            from fibo_qp.viz.gl import import_mujoco_without_gl

            import_mujoco_without_gl()
        from fibo_qp.api import run_job  # MuJoCo comes with it: after MUJOCO_GL is settled
        from fibo_qp.planning.labjob import prepare_file
        from fibo_qp.planning.prepare import prepare
        from fibo_qp.viz.terminal import Progress, print_report

        if args.command == "run":
            job = prepare_file(args.plan, args.config, overrides)
        elif args.svg is not None:
            from fibo_qp.planning.svgjob import prepare_svg

            job = prepare_svg(args.svg, args.config, overrides)
        else:
            job = prepare(args.text, args.config, args.letters, overrides, font=args.font)
        if "fit" in job.report_extras:
            from fibo_qp.viz.terminal import fit_line

            print(fit_line(job.report_extras["fit"]))
        if worker is not None:  # the second picture's imports and the first's layout overlap the simulation
            worker.planned(job.robot.joint_names, job.config["ik"]["axis_cost"] > 0, job.text)
        with Progress(total=sum(m.duration for m in job.moves), label=f"drawing {job.text!r}") as bar:
            drawing = run_job(job, progress=bar.update)

        def save() -> None:
            drawing.save(
                args.out,
                pictures=not args.no_pictures,
                video=video,
                video_speed=video_speed,
                picture_worker=worker,
            )

        if args.bag is not None:
            from fibo_qp.record.bag import discard_bag, move_bag_into_place, write_bag

            bag = write_bag(args.bag, job, drawing.result)  # beside DIR; moved in once the outputs are written
            try:
                save()
            except BaseException:
                discard_bag(bag)
                raise
            move_bag_into_place(bag, args.bag)
        else:
            save()
    from fibo_qp.analysis.labreport import lab_notes

    report = drawing.report.to_dict()
    for note in lab_notes(report):
        print(note)
    print_report(report, args.out)
    no_video = no_video or drawing.video_error
    if no_video:
        print(f"fibo-qp: no video.mp4: {no_video}".replace("\n", " "), file=sys.stderr)
    if args.viewer:
        from fibo_qp.viz.viewer import replay

        replay(job.robot, drawing.result.trace)
    return EXIT_OK if drawing.ok else EXIT_VIOLATION


def cmd_sweep(args: argparse.Namespace) -> int:
    from fibo_qp.record.outputs import check_writable
    from fibo_qp.sweep import make_sweep, run_sweep, save
    from fibo_qp.viz.gl import import_mujoco_without_gl
    from fibo_qp.viz.terminal import Progress

    if args.workers is not None and args.workers < 1:
        return _fail(f"--workers {args.workers}: must be a whole number >= 1")
    if args.config is not None and not args.config.is_file():
        return _fail(f"--config {args.config}: no such file")
    check_writable(args.out)
    import_mujoco_without_gl()
    sweep = make_sweep(args.text, args.sets, args.config, args.robot)
    combos = sweep.combinations()
    counter = "{task.completed:.0f}/{task.total:.0f} drawn"
    with Progress(total=len(combos), label=f"sweeping {', '.join(sweep.keys)}", counter=counter) as bar:
        results = run_sweep(sweep, args.workers, progress=bar.update)
    save(sweep, results, args.out)
    failed = [(c, r) for c, r in zip(combos, results, strict=True) if isinstance(r, str)]
    for c, r in failed:
        shown = ", ".join(f"{k}={v!r}" for k, v in zip(sweep.keys, c, strict=True))
        print(f"fibo-qp: {shown}: could not be drawn: {r}", file=sys.stderr)
    bad = sum(1 for r in results if isinstance(r, dict) and not r["ok"])
    print(
        f"{len(combos)} combinations drawn, {len(combos) - bad - len(failed)} ok, {bad} with violations, "
        f"{len(failed)} failed - {args.out}/sweep.csv, {args.out}/sweep.png"
    )
    return EXIT_OK if not bad and not failed else EXIT_VIOLATION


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
        "sweep": cmd_sweep,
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
