"""A campaign's records: the per-run CSV, the summary JSON and a progress line.

A campaign folder holds

- ``runs.csv``: one row per run, by seed: its drawn values, whether the draw
  is feasible (:mod:`cavs_tasks.band.feasibility`), outcome, reasons, unsafe
  events, sim and wall time;
- ``summary.json``: the success rate with its 95 % Wilson interval (over all
  draws and over the feasible ones), failures counted by reason, unsafe
  events, the infeasible share by parameter, and the command that reproduces
  each failed run; ``partial`` is true if it was interrupted;
- ``success_by_parameter.png`` (``PLOT_NAME``, drawn by
  :mod:`cavs_tasks.plots.campaign`): the success rate against each drawn
  parameter, in bins with their Wilson intervals;
- ``errors/seed-N.txt``: the traceback of each errored run.
"""

from __future__ import annotations

import csv
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from cavs_tasks.band import PENDING, WorldBand
from cavs_tasks.campaign.executor import CampaignResult
from cavs_tasks.campaign.stats import binned_share, count_by, reason_kind, wilson_interval
from cavs_tasks.campaign.worker import CampaignSpec, Row

__all__ = ["BINS", "CSV_NAME", "PLOT_NAME", "Progress", "csv_rows", "summarise", "write_campaign"]

CSV_NAME = "runs.csv"
SUMMARY_NAME = "summary.json"
PLOT_NAME = "success_by_parameter.png"
#: Bins per parameter in the plot and the infeasible-share table.
BINS = 4


def _columns(band: WorldBand) -> list[str]:
    return [
        "seed",
        "outcome",
        "feasible",
        *band.drawn,
        "hook_pull_needed_n",
        "best_grip_n",
        "reasons",
        "unsafe",
        "sim_time_s",
        "wall_time_s",
        "traceback_file",
    ]


def _csv_row(row: Row, band: WorldBand) -> dict[str, Any]:
    values = row.get("values", {})
    out: dict[str, Any] = {
        "seed": row["seed"],
        "outcome": row["outcome"],
        "feasible": row.get("feasible", ""),
        "hook_pull_needed_n": row.get("hook_pull_needed_n", ""),
        "best_grip_n": row.get("best_grip_n", ""),
        "reasons": " | ".join(row.get("reasons", [])),
        "unsafe": " | ".join(row.get("unsafe", [])),
        "sim_time_s": row.get("sim_time_s", ""),
        "wall_time_s": row.get("wall_time_s", ""),
        "traceback_file": f"errors/seed-{row['seed']}.txt" if "traceback" in row else "",
    }
    for name in band.drawn:
        out[name] = f"{values[name]:.6g}" if name in values else ""
    return out


def csv_rows(rows: Sequence[Row], band: WorldBand) -> list[dict[str, Any]]:
    """The CSV form of ``rows`` (what ``runs.csv`` holds)."""
    return [_csv_row(r, band) for r in rows]


def _write_csv(path: Path, rows: Sequence[Row], band: WorldBand) -> None:
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=_columns(band))
        writer.writeheader()
        writer.writerows(csv_rows(rows, band))


def _rate(rows: Sequence[Row]) -> dict[str, Any]:
    n = len(rows)
    k = sum(r["outcome"] == "success" for r in rows)
    lo, hi = wilson_interval(k, n)
    return {
        "runs": n,
        "successes": k,
        "rate": round(k / n, 4) if n else None,
        "wilson95": [round(lo, 4), round(hi, 4)],
    }


def summarise(
    result: CampaignResult, spec: CampaignSpec, band: WorldBand, planned: int
) -> dict[str, Any]:
    """The campaign's summary (what ``summary.json`` holds)."""
    rows = result.rows
    feasible = [r for r in rows if r.get("feasible") is True]
    failed = [r for r in rows if r["outcome"] != "success"]
    judged = [r for r in rows if "feasible" in r]
    by_parameter: dict[str, list[dict[str, Any]]] = {}
    for name in band.drawn:
        q = band.quantities[name]
        bins = binned_share(
            [r["values"][name] for r in judged],
            [not r["feasible"] for r in judged],
            q.low,
            q.high,
            BINS,
        )
        by_parameter[name] = [
            {"range": [round(a, 6), round(b, 6)], "infeasible": k, "draws": n}
            for a, b, k, n in bins
        ]
    unsafe = [{"seed": r["seed"], "events": r["unsafe"]} for r in rows if r.get("unsafe")]
    return {
        "schema_version": 1,
        "task": spec.tree_file or spec.task,
        "controller": spec.controller,
        "band": {"name": band.name, "source": band.source, "drawn": list(band.drawn)},
        "pending_quantities": [p for p in PENDING if p in band.drawn],
        "planned_runs": planned,
        "completed_runs": len(rows),
        "partial": result.partial,
        "workers": result.workers,
        "wall_time_s": round(result.wall_time_s, 2),
        "all": _rate(rows),
        "feasible": _rate(feasible),
        "infeasible": {
            "criterion": "seating hook B needs more pull than the best grip below overload",
            "count": len(judged) - len(feasible),
            "share": round((len(judged) - len(feasible)) / len(judged), 4) if judged else None,
            "by_parameter": by_parameter,
        },
        "errors": sum(r["outcome"] == "error" for r in rows),
        "failures_by_reason": dict(
            count_by([reason_kind(x) for r in failed for x in dict.fromkeys(r["reasons"])])
        ),
        "unsafe": {"runs": len(unsafe), "events": unsafe},
        "failed_runs": [
            {
                "seed": r["seed"],
                "outcome": r["outcome"],
                "feasible": r.get("feasible"),
                "reasons": r["reasons"],
                "reproduce": spec.reproduce(r["seed"]),
            }
            for r in failed
        ],
    }


def write_campaign(
    out: Path, result: CampaignResult, spec: CampaignSpec, band: WorldBand, planned: int
) -> dict[str, Any]:
    """Write the campaign folder (CSV, summary, tracebacks); return the summary.

    The plot (``PLOT_NAME``) is drawn apart, by :func:`cavs_tasks.plots.campaign.plot_success`.
    """
    out.mkdir(parents=True, exist_ok=True)
    _write_csv(out / CSV_NAME, result.rows, band)
    errors = out / "errors"
    for row in result.rows:
        if "traceback" in row:
            errors.mkdir(exist_ok=True)
            (errors / f"seed-{row['seed']}.txt").write_text(row["traceback"], encoding="utf-8")
    summary = summarise(result, spec, band, planned)
    summary["run_dir"] = str(out)
    (out / SUMMARY_NAME).write_text(json.dumps(summary, indent=2, sort_keys=True), encoding="utf-8")
    return summary


class Progress:
    """A progress bar with the success count, the rate and an ETA, on a terminal or a log.

    On a terminal it redraws one line; otherwise it prints a line every 5 %.

    Args:
        total: Runs planned.
        stream: Where to write (stderr by default).
    """

    def __init__(self, total: int, stream: TextIO | None = None) -> None:
        self.total = total
        self.done = 0
        self.successes = 0
        self._stream = stream or sys.stderr
        self._tty = self._stream.isatty()
        self._t0 = time.monotonic()
        self._next_log = 0

    def __call__(self, row: Row) -> None:
        """Count one finished run and redraw."""
        self.done += 1
        self.successes += row["outcome"] == "success"
        if not self._tty and self.done < self._next_log and self.done != self.total:
            return
        self._next_log = self.done + max(1, self.total // 20)
        elapsed = time.monotonic() - self._t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        width = 30
        filled = int(width * self.done / max(1, self.total))
        bar = "#" * filled + "." * (width - filled)
        eta_text = f"{int(eta // 60)}m{int(eta % 60):02d}s" if math.isfinite(eta) else "--"
        line = (
            f"[{bar}] {self.done}/{self.total} runs, {self.successes} succeeded, "
            f"{rate:.2f} runs/s, ETA {eta_text}"
        )
        end = "\r" if self._tty and self.done != self.total else "\n"
        self._stream.write(line + end)
        self._stream.flush()
