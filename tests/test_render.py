"""The pictures of a run (drawing.png, plots.png), from a synthetic trace.csv + strokes.json (see synthetic_run)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.image import imread
from synthetic_run import CANVAS, LINE_AND_ARC, glyph_strokes, write_run

from fibo_qp.analysis.ink import ink_mask
from fibo_qp.analysis.nearest import point_to_polyline
from fibo_qp.record.trace import Trace, TraceFormatError, read_trace
from fibo_qp.robot import Robot
from fibo_qp.strokes import Strokes
from fibo_qp.viz.figure import decimate, letter_spans
from fibo_qp.viz.plots_layout import plots_layout
from fibo_qp.viz.render import DPI, drawing_figure, path_errors, plots_figure, render_drawing, render_plots


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory, lab_arm: Robot) -> tuple[Path, Path]:
    out = tmp_path_factory.mktemp("run")
    return write_run(out, lab_arm, glyph_strokes(LINE_AND_ARC, CANVAS), "IC")


def test_read_trace_columns(run: tuple[Path, Path], lab_arm: Robot) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    n, T = lab_arm.nq, len(trace.t)
    assert trace.joint_names == lab_arm.joint_names
    assert trace.q.shape == trace.dq_cmd.shape == trace.q_ref.shape == (T, n)
    assert trace.p.shape == trace.p_ref.shape == (T, 3)
    assert set(trace.state) == {"idle", "travel", "lower", "draw", "lift", "done"}
    assert set(trace.letter) == {"", "I", "C"}
    assert trace.pen_down.dtype == bool and trace.pen_down.any() and not trace.pen_down.all()
    assert strokes.text == "IC" and len(strokes.strokes) == 2
    np.testing.assert_allclose(strokes.canvas.v, [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(strokes.velocity_limits(trace.joint_names), lab_arm.velocity_limit)


def test_read_trace_rejects_bad_header(tmp_path: Path) -> None:
    bad = tmp_path / "trace.csv"
    bad.write_text("t,state,letter,stroke,pen_down,q_a,px,py,pz,px_ref,py_ref,pz_ref\n")
    with pytest.raises(TraceFormatError, match="joint columns must be"):
        read_trace(bad)


def test_path_errors_are_distances_in_the_plane(run: tuple[Path, Path]) -> None:
    strokes = Strokes.read(run[1])
    c = strokes.canvas
    start = np.asarray(strokes.strokes[0].points[0])  # bottom of the "I" stroke, which runs along v
    on_line = start + 0.02 * c.v
    pts = np.array([on_line + 0.0005 * c.u, on_line - 0.0005 * c.u + 0.0008 * c.normal, start - 0.003 * c.v])
    np.testing.assert_allclose(path_errors(pts, strokes), [0.0005, 0.0005, 0.003], atol=1e-9)


def _saturated(img: np.ndarray) -> np.ndarray:
    """Pixels whose colour is not a grey [bool], shape (H, W)."""
    rgb = img[..., :3]
    return (rgb.max(axis=-1) - rgb.min(axis=-1)) > 0.2


def test_drawing_shows_ink_where_the_strokes_are(run: tuple[Path, Path], tmp_path: Path) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    out = render_drawing(trace, strokes, tmp_path / "drawing.png")
    img = imread(out)
    fig = drawing_figure(trace, strokes)
    fig.savefig(tmp_path / "again.png", dpi=DPI)  # lays the figure out as render_drawing did
    w, h = (fig.get_size_inches() * DPI).round().astype(int)
    assert img.shape[:2] == (h, w) and w >= 900
    ax = fig.axes[0]
    ink = _saturated(img)
    for s in strokes.strokes:
        xy = ax.transData.transform(strokes.canvas.to_plane(s.points[::5]) * 1000.0)
        cols, rows = xy[:, 0].round().astype(int), (h - xy[:, 1]).round().astype(int)
        near = [ink[r - 2 : r + 3, c - 2 : c + 3].any() for r, c in zip(rows, cols, strict=True)]
        assert np.mean(near) > 0.95, f"no ink drawn along stroke {s.letter}{s.stroke}"
    # Between the two letters and above them, the canvas is blank.
    x0, y0 = ax.transData.transform([8.0, 35.0])
    x1, y1 = ax.transData.transform([18.0, 5.0])
    assert not ink[int(h - y0) : int(h - y1), int(x0) : int(x1)].any()


def test_plots_are_not_blank(run: tuple[Path, Path], tmp_path: Path, lab_arm: Robot) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    img = imread(render_plots(trace, strokes, tmp_path / "plots.png"))
    assert img.shape[1] >= 1000 and img.shape[0] >= 800
    assert 0.02 < _saturated(img).mean() < 0.6  # curves and the state band, on a white background


def _ink_collection(fig) -> LineCollection:  # type: ignore[no-untyped-def]
    """The ink: the drawing's LineCollection coloured by an array."""
    return next(c for c in fig.axes[0].collections if isinstance(c, LineCollection) and c.get_array() is not None)


def test_colour_scale_spans_the_runs_errors(run: tuple[Path, Path]) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    ink = ink_mask(trace, strokes.canvas)
    top = 1000.0 * float(path_errors(trace.p[ink], strokes).max())  # [mm], from the wobble and the lag
    assert 0.15 < top < 1.0  # the old fixed 0..1 mm scale would show this run in the lower half only
    lc = _ink_collection(drawing_figure(trace, strokes, {"budgets": {"max_path_error_mm": 5.0}}))
    assert lc.norm.vmin == 0.0 and top <= lc.norm.vmax <= 1.1 * top
    colours = lc.to_rgba(lc.get_array())
    assert len(np.unique(np.round(colours[:, :3], 2), axis=0)) > 20  # a gradient over the run, not one colour
    assert np.ptp(colours[:, :3], axis=0).max() > 0.4


def test_ink_over_the_budget_is_red(run: tuple[Path, Path]) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    budget = 0.1  # [mm], below the run's largest error
    fig = drawing_figure(trace, strokes, {"budgets": {"max_path_error_mm": budget}})
    lc = _ink_collection(fig)
    err, rgb = np.asarray(lc.get_array()), lc.to_rgba(lc.get_array())[:, :3]
    red = (rgb[:, 0] > 0.35) & (rgb[:, 1] < 0.2) & (rgb[:, 2] < 0.2)
    assert (err > budget).any() and (err <= budget).any()
    assert red[err > 1.02 * budget].all() and not red[err < 0.98 * budget].any()
    cbar_ax = fig.axes[1]  # the colour bar marks the budget with a line at its value
    assert any(np.allclose(line.get_ydata(), budget) for line in cbar_ax.lines)


def test_repeated_letters_get_one_label_each(tmp_path: Path, lab_arm: Robot) -> None:
    three = [("I", 0.2, [np.array([[0.1, 0.0], [0.1, 1.0]])])] * 3
    two_strokes = [("T", 0.8, [np.array([[0.0, 1.0], [0.8, 1.0]]), np.array([[0.4, 1.0], [0.4, 0.0]])])]
    trace_path, strokes_path = write_run(tmp_path, lab_arm, glyph_strokes(three + two_strokes, CANVAS), "IIIT")
    trace, strokes = read_trace(trace_path), Strokes.read(strokes_path)
    spans = letter_spans(trace)
    assert [letter for letter, _ in spans] == ["I", "I", "I", "T"]
    assert [len(s) for _, s in spans] == [1, 1, 1, 2]  # the T's two strokes are one occurrence
    fig = drawing_figure(trace, strokes)
    labels = [t.get_text() for t in fig.axes[2].texts]  # the error panel's letter labels
    assert labels.count("I") == 3 and labels.count("T") == 1


def _with_fault(trace: Trace, at: float) -> Trace:
    """The trace with the scheduler in FAULT from ``at`` [s] on."""
    state = trace.state.astype(object)
    state[trace.t >= at] = "FAULT"
    return Trace(**{**trace.__dict__, "state": np.array(state, dtype=str)})


def test_plots_show_acceleration_range_axis_and_faults(run: tuple[Path, Path], lab_arm: Robot) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    n = len(trace.joint_names)
    fault_at, push = 2.5, (1.0, 1.3)
    trace = _with_fault(trace, fault_at)
    report = {
        "fault_reason": "missed via point",
        "push": {"start_s": push[0], "duration_s": push[1] - push[0]},
        "budgets": {"max_pen_axis_error_deg": 2.0},
    }
    axis = np.where(trace.pen_down, 0.5 + 0.1 * np.sin(trace.t), np.nan)  # [deg]
    fig = plots_figure(trace, strokes, report, axis)
    labels = [ax.get_ylabel() for ax in fig.axes]
    acc_axes = [ax for ax in fig.axes if "[rad/s\u00b2]" in ax.get_ylabel()]
    assert len(acc_axes) == n
    for ax, lim in zip(acc_axes, lab_arm.acceleration_limit, strict=True):  # ± the limit, as red dotted lines
        levels = {round(float(line.get_ydata()[0]), 9) for line in ax.lines if np.ptp(line.get_ydata()) == 0}
        assert {round(lim, 9), round(-lim, 9)} <= levels
        assert ax.get_ylim()[1] > lim
    assert sum("range" in label for label in labels) == 1
    assert sum("pen axis" in label for label in labels) == 1
    time_axes = [ax for ax in fig.axes if ax.get_xlim() == (trace.t[0], trace.t[-1])]
    assert len(time_axes) >= 2 * n + 4
    for ax in time_axes:  # the fault's moment is a vertical line on every panel over time
        assert any(np.allclose(line.get_xdata(), fault_at, atol=0.011) for line in ax.lines)
    assert any("FAULT" in t.get_text() for ax in fig.axes for t in ax.texts)
    assert len(plots_figure(trace, strokes).axes) == len(fig.axes) - 1  # no pen-axis error given: no such panel


def test_plots_on_a_layout_made_beforehand_are_the_same_picture(run: tuple[Path, Path], tmp_path: Path) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    axis = np.where(trace.pen_down, 0.5 + 0.1 * np.sin(trace.t), np.nan)  # [deg]
    report = {"budgets": {"max_pen_axis_error_deg": 2.0}}
    one_go = render_plots(trace, strokes, tmp_path / "one_go.png", report, axis)
    layout = plots_layout(trace.joint_names, True, strokes.text)
    laid_out = render_plots(trace, strokes, tmp_path / "laid_out.png", report, axis, layout)
    assert one_go.read_bytes() == laid_out.read_bytes()
    other = plots_layout(trace.joint_names, False, strokes.text)  # made for no pen-axis panel: not used
    fig = plots_figure(trace, strokes, report, axis, other)
    assert fig is not other.fig and len(fig.axes) == len(other.fig.axes) + 1


def test_pictures_are_written_and_not_blank(run: tuple[Path, Path], tmp_path: Path) -> None:
    trace, strokes = read_trace(run[0]), Strokes.read(run[1])
    for render, name in ((render_drawing, "drawing.png"), (render_plots, "plots.png")):
        path = render(trace, strokes, tmp_path / name)
        assert path.stat().st_size > 20_000
        img = imread(path)
        assert 0.01 < _saturated(img).mean() < 0.6


def test_decimate_keeps_every_columns_extremes() -> None:
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 10.0, 100_001)
    y = np.sin(t) + 0.1 * rng.standard_normal(len(t))
    y[40_000:41_000] = np.nan  # a gap
    td, yd = decimate(t, y, 500)
    assert len(td) <= 4 * 500 + 8
    assert np.nanmax(yd) == np.nanmax(y) and np.nanmin(yd) == np.nanmin(y)
    col, cold = (t / 10.0 * 500).astype(int).clip(0, 499), (td / 10.0 * 500).astype(int).clip(0, 499)
    for c in (3, 250, 499):  # per pixel column, the same extent
        assert np.nanmax(yd[cold == c]) == np.nanmax(y[col == c])
        assert np.nanmin(yd[cold == c]) == np.nanmin(y[col == c])
    assert np.isnan(yd).any() and np.isnan(yd[(td > t[40_000]) & (td < t[40_999])]).all()  # the gap stays one
    short = np.arange(100.0)
    assert len(decimate(short, short, 500)[0]) == 100  # short series as they are


def test_pruned_path_errors_equal_the_brute_force(run: tuple[Path, Path]) -> None:
    strokes = Strokes.read(run[1])
    c = strokes.canvas
    rng = np.random.default_rng(7)
    lo = np.min([c.to_plane(s.points).min(axis=0) for s in strokes.strokes], axis=0) - 0.01
    hi = np.max([c.to_plane(s.points).max(axis=0) for s in strokes.strokes], axis=0) + 0.01
    uv = rng.uniform(lo, hi, size=(3000, 2))  # [m], around and between the strokes
    world = c.origin + uv[:, :1] * c.u + uv[:, 1:] * c.v + rng.normal(0.0, 0.001, (3000, 1)) * c.normal
    brute = np.min([point_to_polyline(uv, c.to_plane(s.points)) for s in strokes.strokes], axis=0)
    np.testing.assert_allclose(path_errors(world, strokes), brute, rtol=0, atol=1e-12)


@pytest.mark.parametrize("vmax", [6.44123215558968, 0.3, 0.25, 1e3])
def test_ink_colormap_takes_any_largest_error(vmax: float) -> None:
    """The colour stops rise from 0 to 1 whatever the run's largest error [mm]: with 6.44123215558968 mm against a
    0.3 mm budget, budget/vmax·3/3 came out one ulp above budget/vmax and matplotlib refused the map."""
    from matplotlib.colors import to_rgba

    from fibo_qp.viz.drawing import INK, OVER, error_colormap

    cmap = error_colormap(vmax, 0.3)
    f = min(1.0, 0.3 / vmax)
    np.testing.assert_allclose(cmap(0.0), to_rgba(INK[0]))
    if f < 1.0:
        np.testing.assert_allclose(cmap(1.0), to_rgba(OVER[1]))
