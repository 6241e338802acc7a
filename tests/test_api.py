"""The Python API: ``fibo_qp.draw`` -> Drawing, and the README's example run as written."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

import fibo_qp
from fibo_qp.errors import ConfigError
from fibo_qp.record.trace import read_trace

README = Path(__file__).resolve().parents[1] / "README.md"


def _readme_example() -> str:
    text = README.read_text()
    section = text[text.index("## From Python") :]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "README's 'From Python' section has no python block"
    return match.group(1)


def test_readme_example_runs_as_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        exec(compile(_readme_example(), "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("True ")
    out = tmp_path / "out" / "fi"
    for name in ("trace.csv", "strokes.json", "report.json", "drawing.png", "plots.png"):
        assert (out / name).is_file(), name


@pytest.fixture(scope="module")
def drawing() -> fibo_qp.Drawing:
    return fibo_qp.draw("I", ik="analytic")


def test_report_attributes_are_report_json_keys(drawing: fibo_qp.Drawing, tmp_path: Path) -> None:
    report = drawing.report
    data = report.to_dict()
    for key in ("ok", "text", "ik", "duration_s", "max_path_error_mm", "rms_path_error_mm", "max_off_plane_mm"):
        assert getattr(report, key) == data[key]
    assert report.text == "I" and report.ik == "analytic" and report.ok is True
    assert report.max_path_error_mm <= 0.3
    with pytest.raises(AttributeError, match="no field"):
        _ = report.no_such_field
    with pytest.raises(AttributeError, match="built once"):
        report.ok = False
    data["ok"] = "changed"  # to_dict is a copy
    assert report.ok is True
    out = drawing.save(tmp_path / "o", pictures=False)
    assert json.loads((out / "report.json").read_text()) == report.to_dict()
    assert not (out / "drawing.png").exists()


def test_trace_columns_equal_trace_csv(drawing: fibo_qp.Drawing, tmp_path: Path) -> None:
    out = drawing.save(tmp_path / "o", pictures=False)
    header = (out / "trace.csv").read_text().splitlines()[0].split(",")
    assert list(drawing.trace) == header
    back = read_trace(out / "trace.csv").columns()
    for name in header:
        a, b = drawing.trace[name], back[name]
        assert a.shape == b.shape == (len(drawing.trace["t"]),), name
        if a.dtype.kind in "fi":
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12, err_msg=name)
        else:
            np.testing.assert_array_equal(a, b, err_msg=name)


def test_config_as_dict_or_path_are_the_same(tmp_path: Path) -> None:
    cfg = {"tracker": {"kp": 12.0}, "canvas": {"letter_height": 0.03}}
    path = tmp_path / "c.yaml"
    path.write_text("tracker:\n  kp: 12.0\ncanvas:\n  letter_height: 0.03\n")
    a = fibo_qp.draw("I", config=cfg, ik="analytic")
    b = fibo_qp.draw("I", config=str(path), ik="analytic")
    np.testing.assert_array_equal(a.trace["q_joint_1"], b.trace["q_joint_1"])
    assert a.job.canvas.letter_height == 0.03
    assert a.job.config["tracker"]["kp"] == 12.0


def test_bad_config_dict_is_a_config_error() -> None:
    with pytest.raises(ConfigError, match="letter_hieght"):
        fibo_qp.draw("I", config={"canvas": {"letter_hieght": 0.03}})
