"""``campaign``'s figure: the success rate against each drawn parameter of the band.

Drawn into the campaign folder as ``success_by_parameter.png``
(:data:`cavs_tasks.campaign.report.PLOT_NAME`), in bins with their 95 % Wilson
intervals.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from cavs_tasks.band import PENDING, WorldBand
from cavs_tasks.campaign.report import BINS
from cavs_tasks.campaign.stats import binned_share, wilson_interval
from cavs_tasks.campaign.worker import Row

__all__ = ["plot_success"]


def plot_success(rows: Sequence[Row], band: WorldBand, path: Path) -> None:
    """Success rate against each drawn parameter: binned, with 95 % Wilson intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(band.drawn)
    judged = [r for r in rows if "values" in r]
    cols = 4
    nrows = max(1, math.ceil(len(names) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(3.2 * cols, 2.4 * nrows), dpi=100, squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        q = band.quantities[name]
        bins = binned_share(
            [r["values"][name] for r in judged],
            [r["outcome"] == "success" for r in judged],
            q.low,
            q.high,
            2 * BINS,
        )
        mids, rates, err_lo, err_hi = [], [], [], []
        for a, b, k, n in bins:
            if n == 0:
                continue
            lo, hi = wilson_interval(k, n)
            mids.append((a + b) / 2)
            rates.append(100 * k / n)
            err_lo.append(max(0.0, 100 * (k / n - lo)))  # >= 0 up to rounding
            err_hi.append(max(0.0, 100 * (hi - k / n)))
        ax.errorbar(mids, rates, yerr=[err_lo, err_hi], fmt="o-", ms=3, lw=1, capsize=2)
        ax.axvline(q.nominal, color="grey", ls=":", lw=1)
        ax.set_ylim(-5, 105)
        pending = " (not simulated yet)" if name in PENDING else ""
        ax.set_title(f"{name} [{q.spec.unit}]{pending}", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(names) :]:
        ax.axis("off")
    fig.suptitle(
        f"success against each drawn parameter ({len(judged)} runs; dotted: nominal)", fontsize=9
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
