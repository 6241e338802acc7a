"""The part of ``plots.png`` that the trace does not change: the figure, its axes laid out in inches, their fixed
labels and tick locators, and the headings (:mod:`fibo_qp.viz.plots` draws the rest).

It depends only on the joints' names, whether the arm holds its pen's axis, and the text, all known once the plan is
made: the picture worker builds it while the simulation runs (:mod:`fibo_qp.viz.worker`), and the picture is the same
as one built in a single go.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from fibo_qp.viz.figure import DPI, add_axes, figure

WIDTH = 12.0  # the figure's width [in]
LEFT, RIGHT, MID, TOP, GAP, BELOW_JOINTS, BOTTOM = 0.95, 0.25, 1.0, 0.95, 0.22, 0.62, 0.85  # margins and gaps [in]
STATE_H = 0.45  # height of the scheduler's state panel [in]


@dataclass
class PlotsLayout:
    """The figure of ``plots.png`` before any data: per joint a velocity and an acceleration panel (``vel``,
    ``acc``), the full-width panels (``full``: range use, joint error, pen error and, for an arm that holds its pen's
    axis, the pen-axis error) and the state panel ``state``.

    Attributes:
        key: What it was built for: (joint names, has the pen-axis panel, text).
        fig: The figure.
        vel: Velocity panels, one per joint.
        acc: Acceleration panels, one per joint.
        full: The full-width panels.
        state: The state panel.
        height: The figure's height [in].
        col_w: Width of a velocity or acceleration panel [in].
        full_w: Width of a full-width panel [in].
    """

    key: tuple[tuple[str, ...], bool, str]
    fig: Figure
    vel: list[Axes]
    acc: list[Axes]
    full: list[Axes]
    state: Axes
    height: float
    col_w: float
    full_w: float
    time_axes: list[Axes] = field(default_factory=list)

    @property
    def columns(self) -> int:
        """Pixel columns of a velocity or acceleration panel."""
        return int(self.col_w * DPI)

    @property
    def full_columns(self) -> int:
        """Pixel columns of a full-width panel."""
        return int(self.full_w * DPI)


def plots_layout(joint_names: list[str], has_axis: bool, text: str) -> PlotsLayout:
    """The figure of ``plots.png`` before any data (module docstring), for these joints and text."""
    n = len(joint_names)
    row_h, wide_h = (1.55, 1.45) if n <= 3 else (1.2, 1.3)
    wide = 3 + has_axis
    col_w, full_w = (WIDTH - LEFT - RIGHT - MID) / 2, WIDTH - LEFT - RIGHT
    height = BOTTOM + STATE_H + wide * (wide_h + GAP) + n * (row_h + GAP) + BELOW_JOINTS + TOP
    fig = figure(WIDTH, height)
    y = height - TOP
    vel, acc = [], []
    for _ in range(n):
        y -= row_h
        vel.append(add_axes(fig, LEFT, y, col_w, row_h))
        acc.append(add_axes(fig, LEFT + col_w + MID, y, col_w, row_h, ylabel_at=0.48))
        y -= GAP
    y -= BELOW_JOINTS
    full = []
    for _ in range(wide):
        y -= wide_h
        full.append(add_axes(fig, LEFT, y, full_w, wide_h))
        y -= GAP
    ax_s = add_axes(fig, LEFT, BOTTOM, full_w, STATE_H)
    time_axes = [*vel, *acc, *full, ax_s]
    for ax in time_axes:
        ax.yaxis.set_major_locator(MaxNLocator(nbins=4, steps=[1, 2, 2.5, 5, 10]))
    for name, v, a in zip(joint_names, vel, acc, strict=True):
        v.set_ylabel(f"{name}\n[rad/s]")
        a.set_ylabel(f"{name}\n[rad/s\u00b2]")
    labels = [
        "joint range\nuse [%]",
        "|q_ref \u2212 q|\n[mrad]",
        "pen error\n|p \u2212 p_ref| [mm]",
        "pen axis\nerror [deg]",
    ]
    for ax, label in zip(full, labels, strict=False):
        ax.set_ylabel(label)
    ax_s.set_yticks([])
    ax_s.set_ylabel("state\n(letter)", rotation=0, ha="right", va="center")
    ax_s.yaxis.set_label_coords(-0.1 / full_w, 0.5)
    ax_s.set_xlabel("time [s]", labelpad=2)
    heading = 1.0 - (TOP - 0.12) / height
    fig.text(LEFT / WIDTH, heading, "velocity", fontsize=9, fontweight="bold", va="bottom")
    fig.text((LEFT + col_w + MID) / WIDTH, heading, "acceleration", fontsize=9, fontweight="bold", va="bottom")
    fig.text(
        0.5,
        1.0 - 0.1 / height,
        f"\u201c{text}\u201d \u2014 joint velocity and acceleration, range, "
        "tracking and scheduler state (grey: pen down)",
        ha="center",
        va="top",
        fontsize=12,
    )
    key = (tuple(joint_names), has_axis, text)
    return PlotsLayout(key, fig, vel, acc, full, ax_s, height, col_w, full_w, time_axes)
