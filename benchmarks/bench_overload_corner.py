"""How close a tree presses to the overload at the band's corner: the largest force of whole runs.

Each seed's world is moved to the corner the band's safe squeeze guards against
(:func:`cavs_tasks.band.feasibility.overload_corner`: both CAVS with the highest
calibration error and force factor), and the tree runs on it through
``sim_runner``, as ``cavs-tasks run --band`` would. It prints each run's outcome,
its largest true pressing force (the simulator's, for this report only) and any
overload, against the 2.0 N limit.

    python -m benchmarks.bench_overload_corner --task tube-routine-closed --seeds 12

It never fails on a figure; it reports them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cavs_tasks.band import load_band
from cavs_tasks.band.feasibility import band_safe_squeeze, overload_corner
from cavs_tasks.model import DEFAULT_OVERLOAD
from cavs_tasks.runtime.runner import RunSettings
from cavs_tasks.runtime.session import sim_runner


def main(argv: list[str] | None = None) -> int:
    """Run the corner worlds and print their largest forces; the exit code (0)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="tube-routine-closed")
    parser.add_argument("--tree", type=Path, help="a BT XML file instead of --task")
    parser.add_argument("--seeds", type=int, default=12, help="seeds 0..N-1 (default 12)")
    args = parser.parse_args(argv)
    band = load_band(None)
    print(
        f"{args.tree or args.task} at the default band's corner (safe squeeze "
        f"{band_safe_squeeze(band):.4f}); overload at {DEFAULT_OVERLOAD.force_n:.2f} N"
    )
    peaks = []
    for seed in range(args.seeds):
        runner, world = sim_runner(
            task=None if args.tree else args.task,
            tree_file=args.tree,
            seed=seed,
            draw=overload_corner(band, band.draw(seed)),
            settings=RunSettings(max_time_s=600.0),
        )
        world.trace = []
        result = runner.run()
        peak = max(max(row.force_n) for row in world.trace)
        peaks.append(peak)
        print(f"seed {seed}: {result.outcome}, largest force {peak:.3f} N, {world.overloads or ''}")
    print(f"largest forces {min(peaks):.3f}-{max(peaks):.3f} N over {len(peaks)} corner worlds")
    return 0


if __name__ == "__main__":
    sys.exit(main())
