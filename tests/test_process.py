"""The draw process's own costs: imports deferred to where they are needed, ``--no-pictures``, pictures in a worker.

No timings are asserted (they depend on the machine: ``fibo-qp bench`` measures them); what is asserted is what
each command imports, which files are written, and that the worker's pictures are the in-process ones.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import fibo_qp
from fibo_qp.cli import main
from fibo_qp.viz.worker import PictureWorker


def _modules_after(code: str) -> set[str]:
    """The modules imported by a fresh interpreter after ``code`` (MUJOCO_GL unset, as a user's shell has it)."""
    probe = f"import sys\n{code}\nprint('MODULES', ' '.join(sorted(sys.modules)))"
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=env).stdout
    return set(out.splitlines()[-1].split()[1:])


@pytest.mark.parametrize(
    ("argv", "absent"),
    [
        (["--help"], {"numpy", "yaml", "mujoco", "mink", "matplotlib", "rich"}),
        (["config"], {"numpy", "mujoco", "mink", "qpsolvers", "matplotlib", "rich"}),
        (["config", "--robot", "ur5e"], {"numpy", "mujoco", "mink", "matplotlib"}),
        (["plan", "I", "--out", "PLAN"], {"mink", "qpsolvers", "scipy", "matplotlib", "rich", "glfw"}),
    ],
)
def test_commands_import_only_what_they_need(argv: list[str], absent: set[str], tmp_path: Path) -> None:
    argv = [str(tmp_path / "plan.yaml") if a == "PLAN" else a for a in argv]
    code = f"from fibo_qp.cli import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n    pass"
    modules = _modules_after(code)
    assert "fibo_qp.cli" in modules
    assert not absent & modules, sorted(absent & modules)


def test_draw_imports_no_glfw_and_no_matplotlib_without_pictures(tmp_path: Path) -> None:
    code = f"from fibo_qp.cli import main\nmain(['draw', 'I', '--no-pictures', '--out', {str(tmp_path)!r}])"
    modules = _modules_after(code)
    assert {"mujoco", "fibo_qp.sim.loop"} <= modules
    assert not {"glfw", "matplotlib", "PIL"} & modules


def test_no_pictures_writes_the_rest_and_removes_old_pictures(tmp_path: Path) -> None:
    out = tmp_path / "i"
    assert main(["draw", "I", "--out", str(out)]) == 0
    assert (out / "drawing.png").is_file() and (out / "plots.png").is_file()
    assert main(["draw", "I", "--no-pictures", "--out", str(out)]) == 0
    written = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))  # not the outputs' manifest
    assert written == ["report.json", "strokes.json", "trace.csv"]


@pytest.mark.parametrize("planned", [False, True])
def test_worker_pictures_are_the_in_process_ones(planned: bool, tmp_path: Path) -> None:
    drawing = fibo_qp.draw("I")
    here = drawing.save(tmp_path / "here")
    with PictureWorker() as worker:
        if planned:  # as fibo-qp draw does: plots.png laid out in its worker before the trace is sent
            job = drawing.job
            worker.planned(job.robot.joint_names, job.config["ik"]["axis_cost"] > 0, job.text)
        there = drawing.save(tmp_path / "there", picture_worker=worker)
    for name in ("drawing.png", "plots.png", "trace.csv", "report.json"):
        assert (here / name).read_bytes() == (there / name).read_bytes(), name


def test_a_dead_picture_process_is_an_error_that_names_its_picture(tmp_path: Path) -> None:
    from fibo_qp.viz.worker import PictureError

    drawing = fibo_qp.draw("I")
    with PictureWorker() as worker:
        worker._processes[0].process.kill()  # the plots.png process dies before the run is handed over
        with pytest.raises(PictureError, match=r"plots\.png: the picture process ended"):
            drawing.save(tmp_path / "out", picture_worker=worker)
    assert not (tmp_path / "out").exists()  # no half-written outputs
