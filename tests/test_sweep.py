"""``fibo-qp sweep``: rows equal single draws, bad ``--set`` is exit 2 naming the key, outputs as documented."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

import fibo_qp
from fibo_qp.cli import main
from fibo_qp.errors import ConfigError
from fibo_qp.sweep import DETERMINISTIC, FIGURES, make_sweep, parse_set

TEXT = "I"  # one stroke: a short drawing


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, Path]:
    out = tmp_path_factory.mktemp("sweep") / "kp"
    code = main(["sweep", TEXT, "--set", "tracker.kp=10,40", "--workers", "2", "--out", str(out)])
    return code, out


def test_sweep_rows_equal_single_draws(swept: tuple[int, Path]) -> None:
    code, out = swept
    assert code == 0
    with (out / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["tracker.kp"] for r in rows] == ["10", "40"]
    figures = {}
    for row in rows:
        single = fibo_qp.draw(TEXT, config={"tracker": {"kp": int(row["tracker.kp"])}}).report
        assert row["ok"] == str(single.ok)
        for name in DETERMINISTIC[1:]:
            assert float(row[name]) == single[name], name  # repr round-trips: the very same float
        assert float(row["ik_step_us_median"]) > 0 and float(row["real_time_factor"]) > 0
        figures[row["tracker.kp"]] = single
    # The two gains drew differently: the rows are not one run written twice.
    assert figures["10"].max_path_error_mm != figures["40"].max_path_error_mm
    assert figures["10"].duration_s == figures["40"].duration_s  # the plan does not depend on the tracker


def test_sweep_writes_csv_header_and_png(swept: tuple[int, Path]) -> None:
    _, out = swept
    with (out / "sweep.csv").open() as f:
        header = next(csv.reader(f))
    assert header == ["tracker.kp", *FIGURES]
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in out.iterdir()) == ["sweep.csv", "sweep.png"]


@pytest.mark.parametrize(
    ("spec", "named"),
    [
        ("tracker.kpp=1,2", "tracker.kpp"),  # unknown key
        ("tracker.kp=10,-5", "tracker.kp"),  # a value of the wrong sign
        ("tracker.kp=10,abc", "tracker.kp"),  # not a number
        ("tracker.kp=[1,2]", "tracker.kp"),  # two gains for a 3-joint arm
        ("ik.solver=daqp,nosuch", "ik.solver"),
        ("tracker.kp", "tracker.kp"),  # no values
    ],
)
def test_bad_set_is_exit_2_naming_the_key(
    spec: str, named: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sw"
    code = main(["sweep", TEXT, "--set", spec, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err.startswith("fibo-qp: error: ") and "\n" not in err
    assert named in err
    assert not out.exists()  # checked before any worker started: nothing written


def test_parse_set_reads_yaml_values() -> None:
    assert parse_set("tracker.kp=5,10.5") == ("tracker.kp", (5, 10.5))
    assert parse_set("tracker.kp=[5, 5, 5],[10,10,10]") == ("tracker.kp", ([5, 5, 5], [10, 10, 10]))
    assert parse_set("ik.solver=daqp") == ("ik.solver", ("daqp",))


def test_combinations_are_the_product_in_order() -> None:
    sweep = make_sweep(TEXT, ["tracker.kp=5,10", "tracker.ki=0,50,100"])
    assert sweep.combinations() == [(5, 0), (5, 50), (5, 100), (10, 0), (10, 50), (10, 100)]
    assert sweep.overrides((5, 50)) == {"tracker": {"kp": 5, "ki": 50}}
    with pytest.raises(ConfigError, match="given twice"):
        make_sweep(TEXT, ["tracker.kp=5", "tracker.kp=10"])
