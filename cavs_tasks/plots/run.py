"""``run --plot``: the r_img of every camera frame of a run, in the manner of Fig. 11."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from cavs_tasks.drivers.base import Finger

if TYPE_CHECKING:
    from cavs_tasks.runtime.recorder import FrameRow

__all__ = ["plot_r_img"]

_STEP_COLOURS = ("#f2e6d9", "#dde8f2", "#e3f2dd", "#f2dde9", "#eeeeda", "#dedaf2", "#e8e8e8")


def plot_r_img(rows: Sequence[FrameRow], path: Path) -> None:
    """Plot both fingers' r_img (%) at every frame, the desired mode's target, the steps shaded.

    Each frame is a point joined to the next, so a limit cycle of a few frames
    (eq. (12)'s) shows as the band it fills, not as a flat line.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.2), dpi=110)
    left = [row for row in rows if row.frame.finger is Finger.LEFT]
    shade = left or list(rows)
    start = 0
    colour_of: dict[str, str] = {}
    for i in range(1, len(shade) + 1):
        if i == len(shade) or shade[i].step != shade[start].step:
            name = shade[start].step
            colour = colour_of.setdefault(name, _STEP_COLOURS[len(colour_of) % len(_STEP_COLOURS)])
            t0, t1 = shade[start].frame.stamp, shade[i - 1].frame.stamp
            ax.axvspan(t0, t1, color=colour, lw=0)
            ax.text((t0 + t1) / 2, 131, name, ha="center", va="bottom", fontsize=7, rotation=0)
            start = i
    target = [
        {"LC": 40.0, "SC": 100.0}.get(r.frame.target.value if r.frame.target else "", math.nan)
        for r in shade
    ]
    ax.plot(
        [r.frame.stamp for r in shade],
        target,
        color="black",
        lw=2.2,
        alpha=0.35,
        drawstyle="steps-post",
        label="desired (LC 40 %, SC 100 %)",
    )
    for finger, style, colour in ((Finger.LEFT, "-", "tab:red"), (Finger.RIGHT, "--", "tab:blue")):
        mine = [row.frame for row in rows if row.frame.finger is finger]
        ax.plot(
            [f.stamp for f in mine],
            [f.r_img * 100 for f in mine],
            style,
            lw=0.6,
            marker=".",
            markersize=1.5,
            color=colour,
            label=f"r_img {finger.value} (every frame)",
            zorder=3,
        )
    ax.axhline(44, color="red", lw=0.8, ls=":", label="LC/SC boundary 44 %")
    ax.set_ylim(0, 140)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("red area r_img [%]")
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title(
        "Red area at every camera frame and desired contact state (cf. Fig. 11)", fontsize=9
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
