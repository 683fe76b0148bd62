"""End to end over ROS 2: frames used by the friction loop and frame-stamp-to-loop latency.

Starts ``sim-node`` in real time (its own process, an isolated localhost
domain), runs the tube routine over DDS with ``cavs-tasks``' ROS 2 backend,
and records, for every frame the loop acts on, its age when the loop took it
(frame stamp to loop step, on the ROS clock). Configurations (``--configs``,
all by default; the first one run is the baseline of the ratios):

- ``look1``: the loop looks for frames once a camera period;
- ``look8``: 8 times a period;
- ``wake``: 8 times, and the run's wait ends when a frame arrives
  (``cameras.wake_on_frames``): the shipped raw-image path;
- ``camera``: as ``wake``, but sim-node measures each frame's red area
  (``--camera-side``) and the backend reads only that
  (``cameras.measure: camera``): no image crosses to the loop's process.

Each configuration repeats the routine, a fresh sim-node each time, until
``--min-seconds`` of sim time are covered (the issue asks for 2 minutes).
Frames are counted by number, not by a nominal rate: sim-node captures a frame
every 1/30 s of sim time exactly (to a physics step), so a frame's number is
its capture stamp (from the first) times the rate, and "used" is the distinct frames the loop
took over the frames numbered from the first it took to the last, per camera.
"delivered" is the frames the backend accepted over that same count. The
load average is printed before and after each configuration. Never fails on
time. The issue's goal: >= 99.9 % of frames used and p99 <= 5 ms.

Run: ``.venv/bin/python -m benchmarks.bench_ros2_loop [--size 640x480] [--configs wake,camera]``.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cavs_tasks.drivers.base import FINGERS, Finger

#: The cameras' rate, Hz (sim-node's, from the shipped config).
RATE_HZ = 30.0

#: Sim time each configuration covers at least, s (the issue: >= 2 minutes).
MIN_SECONDS = 120.0


@dataclass(frozen=True)
class Variant:
    """One configuration: looks a camera period, wait ends on a frame, measured at the camera."""

    looks: int
    wake: bool
    camera_side: bool
    label: str


VARIANTS = {
    "look1": Variant(1, False, False, "look 1x a period"),
    "look8": Variant(8, False, False, "look 8x a period"),
    "wake": Variant(8, True, False, "look 8x, wake on frames (images)"),
    "camera": Variant(8, True, True, "camera-side red area, wake"),
}


@dataclass
class Tally:
    """What the runs of one configuration saw."""

    runs: int = 0
    successes: int = 0
    sim_time_s: float = 0.0
    ages_ms: list[float] = field(default_factory=list)
    used: int = 0
    numbered: int = 0
    accepted: int = 0
    load: list[tuple[float, float, float]] = field(default_factory=list)


def _run_once(variant: Variant, size: str, domain: int, tally: Tally) -> None:
    from cavs_tasks.runtime.runner import RunSettings
    from cavs_tasks.runtime.session import ros2_runner

    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    args = [sys.executable, "-m", "cavs_tasks.nodes.sim_node", "--camera-size", size]
    sim = subprocess.Popen(
        args + (["--camera-side"] if variant.camera_side else []), stderr=subprocess.DEVNULL
    )
    try:
        runner, backend = ros2_runner(
            config_file=_config(variant),
            settings=RunSettings(loop_oversample=variant.looks),
        )
        stamps: dict[Finger, list[float]] = {f: [] for f in FINGERS}
        step = runner.loop.step

        def timed_step() -> None:
            step()
            for f in FINGERS:
                state = runner.loop.state(f)
                seen = stamps[f]
                if math.isfinite(state.stamp) and (not seen or state.stamp != seen[-1]):
                    seen.append(state.stamp)
                    tally.ages_ms.append(state.frame_age * 1000.0)

        runner.loop.step = timed_step  # type: ignore[method-assign]
        first = {f: backend.cameras.stats(f).accepted for f in FINGERS}
        result = runner.run()
        accepted = {f: backend.cameras.stats(f).accepted - first[f] for f in FINGERS}
        backend.close()
    finally:
        sim.send_signal(signal.SIGINT)
        sim.wait(10)
    tally.runs += 1
    tally.successes += result.outcome == "success"
    tally.sim_time_s += result.sim_time_s
    for f in FINGERS:
        seen = stamps[f]
        # Relative to the first: a stamp's jitter (a physics step) stays far below half a period.
        numbers = {round((s - seen[0]) * RATE_HZ) for s in seen}
        if numbers:
            span = max(numbers) - min(numbers) + 1
            tally.used += len(numbers)
            tally.numbered += span
            tally.accepted += min(accepted[f], span)


def _config(variant: Variant) -> str:
    """A ROS 2 config file for ``variant`` (in the working directory)."""
    path = Path(f"{'camera' if variant.camera_side else 'frames'}_{variant.wake}.yaml")
    path.write_text(
        "cameras:\n"
        f"  wake_on_frames: {'true' if variant.wake else 'false'}\n"
        f"  measure: {'camera' if variant.camera_side else 'frames'}\n"
    )
    return str(path)


def _measure(variant: Variant, size: str, min_s: float, domain: int) -> Tally:
    tally = Tally()
    tally.load.append(os.getloadavg())
    while tally.sim_time_s < min_s:
        _run_once(variant, size, domain + tally.runs, tally)
    tally.load.append(os.getloadavg())
    return tally


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="320x240", help="camera size, e.g. 640x480")
    parser.add_argument(
        "--configs",
        default=",".join(VARIANTS),
        help=f"comma-separated, from {', '.join(VARIANTS)}; the first is the baseline",
    )
    parser.add_argument(
        "--min-seconds",
        type=float,
        default=MIN_SECONDS,
        help=f"sim time each configuration covers at least, s (default {MIN_SECONDS:g})",
    )
    args = parser.parse_args(argv)
    names = [n.strip() for n in args.configs.split(",") if n.strip()]
    unknown = sorted(set(names) - set(VARIANTS))
    if unknown or not names:
        parser.error(f"--configs: unknown {unknown}; choose from {', '.join(VARIANTS)}")
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(Path(tmp))
        domain = random.randint(120, 200)
        tallies = [
            _measure(VARIANTS[n], args.size, args.min_seconds, domain + 10 * i)
            for i, n in enumerate(names)
        ]
    print(f"ROS 2 end to end, {args.size}, two cameras at {RATE_HZ:g} Hz, real time")
    rows = []
    for name, t in zip(names, tallies, strict=True):
        a = np.array([x for x in t.ages_ms if math.isfinite(x)])
        rows.append((name, t, float(np.percentile(a, 50)), float(np.percentile(a, 99))))
    base_p99 = rows[0][3]
    for name, t, p50, p99 in rows:
        before, after = t.load[0], t.load[-1]
        print(
            f"  {VARIANTS[name].label:<34} {t.successes}/{t.runs} succeeded, "
            f"{t.sim_time_s:.0f} s  delivered {t.accepted / t.numbered:.2%}  "
            f"used {t.used / t.numbered:.2%} ({t.used} of {t.numbered})  "
            f"stamp->step p50 {p50:.2f} ms  p99 {p99:.2f} ms ({p99 / base_p99:.2f}x baseline)  "
            f"load {before[0]:.2f} -> {after[0]:.2f}"
        )
    print("  goal: >= 99.9 % used, p99 <= 5 ms")
    for name, t, p50, p99 in rows:
        print(
            f"RESULT ros2_loop size={args.size} config={name} used={t.used / t.numbered:.5f} "
            f"p50_ms={p50:.2f} p99_ms={p99:.2f} sim_s={t.sim_time_s:.1f}"
        )


if __name__ == "__main__":
    main()
