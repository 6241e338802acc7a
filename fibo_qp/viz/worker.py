"""The two PNGs drawn in processes of their own, one each, so that their cost overlaps the rest of a run.

``fibo-qp draw`` starts a :class:`PictureWorker` (``later=True``) first thing: its process for ``plots.png`` (the
larger picture) imports matplotlib and :mod:`fibo_qp.viz.render` while the run imports the rest and plans. Once the
plan is made, :meth:`PictureWorker.planned` starts the process for ``drawing.png``, whose imports then overlap the
simulation, and has the first lay ``plots.png`` out meanwhile (:mod:`fibo_qp.viz.plots_layout`). :meth:`Drawing.save
<fibo_qp.api.Drawing.save>` hands both the trace and the strokes, writes ``trace.csv``, ``strokes.json`` and
``report.json`` meanwhile, and waits for the two pictures, drawn side by side, before it moves the outputs in. The
pictures are the same files :func:`~fibo_qp.viz.render.render_drawing` and :func:`~fibo_qp.viz.render.render_plots`
write in-process. Each worker is a fresh interpreter (``spawn``): nothing of the parent's state, threads or GL
context is copied into it.
"""

from __future__ import annotations

import multiprocessing
import os
from pathlib import Path
from types import TracebackType
from typing import Any

from fibo_qp.errors import FiboQPError

PICTURES = ("plots.png", "drawing.png")  # one process each, started in this order


class PictureError(FiboQPError):
    """A picture worker failed or died; the message says how."""


def _serve(conn: Any, name: str) -> None:
    """A worker: import the renderer, then draw the picture ``name`` of one run (``plots.png``: on the layout it was
    sent beforehand, if any)."""
    from fibo_qp.viz.render import render_drawing, render_plots

    layout = None
    try:
        message = conn.recv()
        if message[0] == "layout":
            from fibo_qp.viz.plots_layout import plots_layout

            try:
                layout = plots_layout(*message[1:])
            except Exception:  # only a head start: the picture is laid out again below, and its error reported
                layout = None
            message = conn.recv()
    except EOFError:  # the run ended (failed, or was killed) before it had pictures to draw
        return
    _, trace, strokes, folder, report, pen_axis = message
    try:
        if name == "plots.png":
            render_plots(trace, strokes, Path(folder) / name, report, pen_axis, layout)
        else:
            render_drawing(trace, strokes, Path(folder) / name, report)
    except Exception as exc:  # reported to the parent, which raises it as its own error
        conn.send(f"{type(exc).__name__}: {exc}")
    else:
        conn.send("ok")
        conn.close()
        # The picture is written and told: end now, without tearing matplotlib's interpreter down, which the parent
        # would wait for (~0.1 s) when it stops the worker.
        os._exit(0)


class _Process:
    """One worker process and the parent's end of its pipe."""

    def __init__(self, name: str) -> None:
        context = multiprocessing.get_context("spawn")
        self.name = name
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, name), daemon=True, name=f"fibo-qp {name}")
        self.process.start()
        child.close()
        self.done = False

    def submit(self, job: tuple[Any, ...]) -> None:
        try:
            self.conn.send(job)
        except OSError:  # the worker is gone (its import failed, or it was killed): wait() says so
            pass

    def wait(self) -> str | None:
        """None once the picture is written, else why not."""
        try:
            answer = self.conn.recv()
        except (EOFError, OSError):
            answer = f"the picture process ended (exit code {self.process.exitcode})"
        self.done = answer == "ok"
        return None if self.done else f"{self.name}: {answer}"

    def close(self) -> None:
        if not self.done:
            self.process.terminate()
        self.process.join()
        self.conn.close()


class PictureWorker:
    """The processes that draw one run's ``plots.png`` and ``drawing.png`` (module docstring).

    Use it as a context manager (the processes are stopped on exit), :meth:`submit` the run, then :meth:`wait`.

    Args:
        later: Start the second process only at :meth:`planned` (or :meth:`submit`), so that its imports do not
            compete with the planning for the CPU (``fibo-qp draw``); by default both start at once.
    """

    def __init__(self, later: bool = False) -> None:
        self._processes = [_Process(PICTURES[0])]
        if not later:
            self.start_second()

    def start_second(self) -> None:
        """Start the process for the second picture now (else :meth:`submit` does), e.g. once the plan is made."""
        if len(self._processes) < len(PICTURES):
            self._processes.append(_Process(PICTURES[len(self._processes)]))

    def planned(self, joint_names: list[str], pen_axis: bool, text: str) -> None:
        """The plan is made: start the second process, and have the first lay ``plots.png`` out (the part of it that
        the trace does not change, :mod:`fibo_qp.viz.plots_layout`) while the simulation runs.

        Args:
            joint_names: The arm's joints, in the trace's order.
            pen_axis: The pictures will have a pen-axis panel (the arm holds its pen's axis).
            text: The text drawn (``strokes.json``'s).
        """
        self._processes[0].submit(("layout", list(joint_names), bool(pen_axis), text))
        self.start_second()

    def submit(self, trace: Any, strokes: Any, folder: Path, report: Any = None, pen_axis: Any = None) -> None:
        """Start drawing the pictures of ``trace`` and ``strokes`` into ``folder`` (a dead worker: see :meth:`wait`);
        ``report`` and ``pen_axis`` as :func:`~fibo_qp.viz.render.render_plots` takes them."""
        self.start_second()
        for process in self._processes:
            process.submit(("draw", trace, strokes, str(folder), report, pen_axis))

    def wait(self) -> None:
        """Wait until both pictures are written.

        Raises:
            PictureError: A worker failed (its error) or died.
        """
        errors = [e for e in (p.wait() for p in self._processes) if e is not None]
        if errors:
            raise PictureError("; ".join(errors))

    def close(self) -> None:
        """Stop the workers: at once unless they have finished (the run failed before or while they drew)."""
        for process in self._processes:
            process.close()

    def __enter__(self) -> PictureWorker:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
