"""Campaign throughput: ``cavs-tasks campaign`` on one worker and on two, the same seeds.

Runs the command users run (a subprocess of the CLI, start-up included) over
the default world band, first with ``--workers 1`` (the baseline) and then
with ``--workers 2``, and reports each one's wall time, runs per second and
the speed-up of two workers over one, measured in the same invocation. It
also checks that both gave the same table (determinism) and prints the
success rate with its 95 % Wilson interval.

Run: ``.venv/bin/python -m benchmarks.bench_campaign [--runs N] [--task NAME]``
(default 100 runs of tube-routine).
Never fails on time. On a shared machine the speed-up is bounded by the
cores the other work leaves free: read it with the machine's load.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

#: Columns that legitimately differ between two runs of the same seeds.
_TIMING = ("wall_time_s",)


def _campaign(
    runs: int, workers: int, out: Path, task: str = "tube-routine"
) -> tuple[float, dict[str, Any], list[dict[str, str]], float]:
    cmd = [
        sys.executable,
        "-m",
        "cavs_tasks.cli",
        "campaign",
        task,
        "--runs",
        str(runs),
        "--workers",
        str(workers),
        "--out",
        str(out),
        "--json",
    ]
    cpu0 = _children_cpu()
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    cpu = _children_cpu() - cpu0
    if done.returncode != 0:
        raise RuntimeError(f"campaign exited {done.returncode}: {done.stderr[-2000:]}")
    summary: dict[str, Any] = json.loads(done.stdout)
    with (out / "runs.csv").open(encoding="utf-8") as fh:
        rows = [{k: v for k, v in r.items() if k not in _TIMING} for r in csv.DictReader(fh)]
    return wall, summary, rows, cpu


def _children_cpu() -> float:
    """CPU seconds used by finished child processes (the command and its workers)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--task", default="tube-routine", help="a named task")
    args = parser.parse_args(argv)
    load = os.getloadavg()[0]
    print(
        f"{args.runs} draws of the default band; load average {load:.2f} on {os.cpu_count()} cores"
    )
    with tempfile.TemporaryDirectory() as tmp:
        one = _campaign(args.runs, 1, Path(tmp) / "one", args.task)
        two = _campaign(args.runs, 2, Path(tmp) / "two", args.task)
    # Cores obtained = CPU seconds / wall seconds: on a shared machine two workers
    # can only be faster if the other work leaves them a second core.
    print(
        f"{'workers':>8} {'wall s':>8} {'in-campaign s':>14} {'runs/s':>8} {'cores obtained':>15}"
    )
    for workers, (wall, summary, _, cpu) in ((1, one), (2, two)):
        inner = summary["wall_time_s"]
        print(f"{workers:>8} {wall:8.1f} {inner:14.1f} {args.runs / wall:8.2f} {cpu / wall:15.2f}")
    print(
        f"speed-up of 2 workers over 1: {one[0] / two[0]:.2f}x (command), "
        f"{one[1]['wall_time_s'] / two[1]['wall_time_s']:.2f}x (campaign only)"
    )
    print(f"same table on 1 and 2 workers: {one[2] == two[2]}")
    rate = two[1]["all"]
    feasible = two[1]["feasible"]
    print(
        f"success {rate['successes']}/{rate['runs']} = {rate['rate']:.3f} "
        f"(95 % Wilson {rate['wilson95'][0]:.3f}-{rate['wilson95'][1]:.3f}); feasible draws "
        f"{feasible['successes']}/{feasible['runs']}; unsafe runs {two[1]['unsafe']['runs']}; "
        f"load average now {os.getloadavg()[0]:.2f}"
    )


if __name__ == "__main__":
    main()
