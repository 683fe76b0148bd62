"""Operator mode's success rate against the simulated person's placement error (Sec. V-C).

Runs a task in operator mode on the simulator, with ``--operator auto``'s
operator (each step confirmed at once) and the simulated person moving the
arm, on seeds 0..N-1 of the nominal world (the seed draws the camera noise
and the person's errors), for each scale of the placement error's sigmas
(1 mm and 1.5 deg at 1x). It prints, per scale, the successes with a 95 %
Wilson interval and the failures by reason, and the person's placement
errors before and after the correction. The issue's goal: at least 95 % of
200 at 1x.

    python -m benchmarks.bench_operator --runs 200 --scales 0.5 1 2

One process, one core: each run is the same assembly as ``cavs-tasks run
TASK --manual --operator auto`` (``sim_runner(manual=True)``). It never
fails on a figure; it reports them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from cavs_tasks.campaign.stats import reason_kind, wilson_interval
from cavs_tasks.drivers.sim.hand_motion import PersonSettings
from cavs_tasks.drivers.sim.person import AutoOperator, SimulatedPerson
from cavs_tasks.runtime.session import sim_runner


def one_scale(task: str, scale: float, runs: int, residual: float | None = None) -> dict[str, Any]:
    """``runs`` seeded manual runs of ``task`` with the person's sigmas times ``scale``.

    ``residual``: the correction's residual instead of the default (1: no correction).
    """
    base = PersonSettings()
    if residual is not None:
        base = dataclasses.replace(base, correction_residual=residual)
    person = base.scaled(scale)
    successes, failures = 0, Counter[str]()
    before, after = [], []
    wall0 = time.perf_counter()
    for seed in range(runs):
        runner, _ = sim_runner(
            task=task, seed=seed, manual=True, operator=AutoOperator(), person=person
        )
        result = runner.run()
        if result.outcome == "success":
            successes += 1
        else:
            failures[reason_kind(result.reasons[0]) if result.reasons else "no reason"] += 1
        hands = runner.hands
        assert isinstance(hands, SimulatedPerson)
        before += [p.placement.before_correction for p in hands.paths]
        after += [p.placement.after_correction for p in hands.paths]
    low, high = wilson_interval(successes, runs)
    b, a = np.array(before), np.array(after)
    return {
        "scale": scale,
        "correction_residual": person.correction_residual,
        "sigma_mm": round(person.position_sigma_m * 1000, 3),
        "sigma_deg": round(math.degrees(person.angle_sigma_rad), 3),
        "runs": runs,
        "successes": successes,
        "rate": successes / runs,
        "wilson95": [round(low, 4), round(high, 4)],
        "failures_by_reason": dict(failures.most_common()),
        "placement_mm_p95_before": round(float(np.percentile(b[:, 0], 95)) * 1000, 3),
        "placement_mm_p95_after": round(float(np.percentile(a[:, 0], 95)) * 1000, 3),
        "placement_deg_p95_after": round(math.degrees(float(np.percentile(a[:, 1], 95))), 3),
        "wall_s": round(time.perf_counter() - wall0, 1),
    }


def main(argv: list[str] | None = None) -> int:
    """Run each scale and print the rates (and write them as JSON with ``--out``)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="tube-routine")
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--scales", type=float, nargs="+", default=[0.5, 1.0, 2.0])
    parser.add_argument(
        "--residual", type=float, default=None, help="the correction's residual (1: none)"
    )
    parser.add_argument("--out", type=Path, default=None, help="write the report as JSON")
    args = parser.parse_args(argv)
    report = []
    for scale in args.scales:
        row = one_scale(args.task, scale, args.runs, args.residual)
        report.append(row)
        low, high = row["wilson95"]
        print(
            f"{args.task} --manual --operator auto, sigma x{scale:g} "
            f"({row['sigma_mm']} mm, {row['sigma_deg']} deg; residual "
            f"{row['correction_residual']:g}): "
            f"{row['successes']}/{row['runs']} succeed ({100 * row['rate']:.1f} %, "
            f"95 % Wilson {low:.3f}-{high:.3f}); placement p95 {row['placement_mm_p95_before']} mm "
            f"before the correction, {row['placement_mm_p95_after']} mm / "
            f"{row['placement_deg_p95_after']} deg after; {row['wall_s']} s wall",
            flush=True,
        )
        for reason, count in row["failures_by_reason"].items():
            print(f"    {count:4d}  {reason}", flush=True)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(report, indent=2), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
