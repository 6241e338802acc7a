"""``sweep.png``: every figure of a sweep against the swept values (:mod:`fibo_qp.sweep`).

One panel per figure. The first swept key is the x axis (its values in order, evenly spaced when they are not
all numbers); each combination of the other keys is one line. When both the job time and the path error vary
across the combinations, a last panel plots the path error against the job time: the trade-off a faster drawing
makes.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

PANELS = (
    ("duration_s", "job time [s]"),
    ("pen_down_s", "pen-down time [s]"),
    ("max_path_error_mm", "max path error [mm]"),
    ("rms_path_error_mm", "RMS path error [mm]"),
    ("max_off_plane_mm", "max off-plane [mm]"),
    ("ik_step_us_median", "IK step median [µs]"),
    ("real_time_factor", "real-time factor [x]"),
)


def _label(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def render_sweep(
    keys: Sequence[str],
    combinations: Sequence[Sequence[Any]],
    results: Sequence[dict[str, Any] | str],
    path: Path,
) -> None:
    """Draw ``sweep.png`` (module docstring); a combination that could not be drawn (a string in ``results``) or
    did not finish (``final_state`` not ``DONE``: its figures cover part of the job) is left out and counted.

    Args:
        keys: The swept keys.
        combinations: Each combination's values, in the order of ``keys``.
        results: Each combination's figures, or its error.
        path: The PNG to write.
    """
    import matplotlib

    matplotlib.use("Agg")
    results = [r if isinstance(r, dict) and r.get("final_state", "DONE") == "DONE" else "" for r in results]
    import matplotlib.pyplot as plt

    first = list(dict.fromkeys(c[0] for c in combinations))  # the x values, in order
    numeric = _numeric(first)
    x_of = {_label(v): (float(v) if numeric else float(i)) for i, v in enumerate(first)}
    groups: dict[str, list[int]] = {}
    for i, c in enumerate(combinations):
        rest = ", ".join(f"{k}={_label(v)}" for k, v in zip(keys[1:], c[1:], strict=True))
        groups.setdefault(rest, []).append(i)
    good = [r for r in results if isinstance(r, dict)]
    trade = len(good) > 1 and all(len({r[name] for r in good}) > 1 for name in ("duration_s", "max_path_error_mm"))
    n = len(PANELS) + (1 if trade else 0)
    cols = 4
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.0 * cols, 3.0 * rows), squeeze=False)
    for ax, (name, title) in zip(axes.flat, PANELS, strict=False):
        for rest, idx in groups.items():
            pts = [(x_of[_label(combinations[i][0])], r[name]) for i in idx if isinstance(r := results[i], dict)]
            if pts:
                ax.plot(*zip(*pts, strict=True), marker="o", label=rest or None)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(keys[0], fontsize=9)
        if not numeric:
            ax.set_xticks(list(x_of.values()), list(x_of), fontsize=8)
        ax.grid(alpha=0.3)
    if trade:
        ax = axes.flat[len(PANELS)]
        for rest, idx in groups.items():
            pts = [(r["duration_s"], r["max_path_error_mm"]) for i in idx if isinstance(r := results[i], dict)]
            if pts:
                ax.plot(*zip(*pts, strict=True), marker="o", linestyle="none", label=rest or None)
        ax.set_title("max path error [mm] against job time", fontsize=10)
        ax.set_xlabel("job time [s]", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    if len(groups) > 1:
        handles, labels = axes.flat[0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8, title=", ".join(keys[1:]))
    failed = sum(1 for r in results if isinstance(r, str))
    note = f" ({failed} of {len(results)} did not finish, left out)" if failed else ""
    fig.suptitle(f"sweep of {', '.join(keys)}: {len(results)} combinations{note}", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=90, bbox_inches="tight")
    plt.close(fig)
