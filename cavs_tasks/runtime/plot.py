"""The r_img time series of a run, in the manner of Fig. 11 of the paper."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cavs_tasks.runtime.recorder import TickRow

__all__ = ["plot_r_img"]

_STEP_COLOURS = ("#f2e6d9", "#dde8f2", "#e3f2dd", "#f2dde9", "#eeeeda", "#dedaf2", "#e8e8e8")


def plot_r_img(rows: Sequence[TickRow], path: Path) -> None:
    """Plot both fingers' r_img (%) over time, the desired mode's target, and the steps shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = [row.t for row in rows]
    fig, ax = plt.subplots(figsize=(10, 4.2), dpi=110)
    # Shade each step.
    start = 0
    colour_of: dict[str, str] = {}
    for i in range(1, len(rows) + 1):
        if i == len(rows) or rows[i].step != rows[start].step:
            name = rows[start].step
            colour = colour_of.setdefault(name, _STEP_COLOURS[len(colour_of) % len(_STEP_COLOURS)])
            t0, t1 = rows[start].t, rows[i - 1].t
            ax.axvspan(t0, t1, color=colour, lw=0)
            ax.text((t0 + t1) / 2, 131, name, ha="center", va="bottom", fontsize=7, rotation=0)
            start = i
    target = [{"LC": 40.0, "SC": 100.0}.get(row.fingers["left"][2], math.nan) for row in rows]
    ax.plot(
        t,
        target,
        color="black",
        lw=2.2,
        alpha=0.35,
        drawstyle="steps-post",
        label="desired (LC 40 %, SC 100 %)",
    )
    for finger, style, colour in (("left", "-", "tab:red"), ("right", "--", "tab:blue")):
        r = [row.fingers[finger][0] * 100 for row in rows]
        ax.plot(t, r, style, lw=1.0, color=colour, label=f"r_img {finger}", zorder=3)
    ax.axhline(44, color="red", lw=0.8, ls=":", label="LC/SC boundary 44 %")
    ax.set_ylim(0, 140)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("red area r_img [%]")
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title("Red area and desired contact state (cf. Fig. 11)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
