"""The two PNGs drawn in a process of their own, so that their cost overlaps the rest of a run.

``fibo-qp draw`` starts a :class:`PictureWorker` before it plans: the worker imports matplotlib and
:mod:`fibo_qp.viz.render` while the run plans and simulates; :meth:`Drawing.save <fibo_qp.api.Drawing.save>` then
hands it the trace and the strokes, writes ``trace.csv``, ``strokes.json`` and ``report.json`` meanwhile, and waits
for ``drawing.png`` and ``plots.png`` before it moves the outputs in. The pictures are the same files
:func:`~fibo_qp.viz.render.render_drawing` and :func:`~fibo_qp.viz.render.render_plots` write in-process. The worker
is a fresh interpreter (``spawn``): nothing of the parent's state, threads or GL context is copied into it.
"""

from __future__ import annotations

import multiprocessing
from pathlib import Path
from types import TracebackType
from typing import Any

from fibo_qp.errors import FiboQPError


class PictureError(FiboQPError):
    """The picture worker failed or died; the message says how."""


def _serve(conn: Any) -> None:
    """The worker: import the renderer, then draw the pictures of one run."""
    from fibo_qp.viz.render import render_drawing, render_plots

    try:
        trace, strokes, folder, report, pen_axis = conn.recv()
    except EOFError:  # the run ended (failed, or was killed) before it had pictures to draw
        return
    try:
        render_drawing(trace, strokes, Path(folder) / "drawing.png", report)
        render_plots(trace, strokes, Path(folder) / "plots.png", report, pen_axis)
    except Exception as exc:  # reported to the parent, which raises it as its own error
        conn.send(f"{type(exc).__name__}: {exc}")
    else:
        conn.send("ok")


class PictureWorker:
    """A process that draws one run's ``drawing.png`` and ``plots.png`` (module docstring).

    Use it as a context manager (it is stopped on exit), :meth:`submit` the run, then :meth:`wait`.
    """

    def __init__(self) -> None:
        context = multiprocessing.get_context("spawn")
        self._conn, child = context.Pipe()
        self._process = context.Process(target=_serve, args=(child,), daemon=True, name="fibo-qp pictures")
        self._process.start()
        child.close()
        self._done = False

    def submit(self, trace: Any, strokes: Any, folder: Path, report: Any = None, pen_axis: Any = None) -> None:
        """Start drawing the pictures of ``trace`` and ``strokes`` into ``folder`` (a dead worker: see :meth:`wait`);
        ``report`` and ``pen_axis`` as :func:`~fibo_qp.viz.render.render_plots` takes them."""
        try:
            self._conn.send((trace, strokes, str(folder), report, pen_axis))
        except OSError:  # the worker is gone (its import failed, or it was killed): wait() says so
            pass

    def wait(self) -> None:
        """Wait until both pictures are written.

        Raises:
            PictureError: The worker failed (its error) or died.
        """
        try:
            answer = self._conn.recv()
        except (EOFError, OSError):
            answer = f"the picture process ended (exit code {self._process.exitcode})"
        self._done = answer == "ok"
        if not self._done:
            raise PictureError(f"drawing.png, plots.png: {answer}")

    def close(self) -> None:
        """Stop the worker: at once unless it has finished (the run failed before or while it drew)."""
        if not self._done:
            self._process.terminate()
        self._process.join()
        self._conn.close()

    def __enter__(self) -> PictureWorker:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
