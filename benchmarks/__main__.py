"""Run every benchmark in turn: ``python -m benchmarks`` (``make bench``). None fails on time."""

from __future__ import annotations

import importlib
import sys

BENCHMARKS = (
    "bench_model",
    "bench_red_area",
    "bench_tick",
    "bench_bt_nodes",
    "bench_cli",
    "bench_sim",
    "bench_controllers",
    "bench_mujoco",
    "bench_dds_frames",
    "bench_ros2_loop",
    "bench_frame_gaps",
    "bench_recording",
    "bench_campaign",
    "bench_operator",
)


def main() -> int:
    """Run each benchmark module's ``main`` and report which ones raised."""
    failed = []
    for name in BENCHMARKS:
        print(f"\n===== benchmarks.{name}", flush=True)
        try:
            importlib.import_module(f"benchmarks.{name}").main()
        except Exception as exc:  # a benchmark that cannot run is reported, not fatal
            print(f"{name} did not run: {type(exc).__name__}: {exc}", flush=True)
            failed.append(name)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
