"""End to end over ROS 2: frames used by the friction loop and frame-stamp-to-loop latency.

Starts ``sim-node`` in real time (its own process, an isolated localhost
domain), runs the tube routine over DDS with ``cavs-tasks``' ROS 2 backend,
and records, for every frame the loop acts on, its age when the loop took it
(frame stamp to loop step, on the ROS clock). The baseline, in the same run,
is the loop looking for frames once a camera period; the candidate looks
8 times a period (what ``cavs-tasks run --backend ros2`` does). About two
minutes; never fails on time. The issue's goal: >= 99.9 % of frames used and
p99 <= 5 ms.

Run: ``.venv/bin/python -m benchmarks.bench_ros2_loop [--size 320x240]``.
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
from pathlib import Path

import numpy as np

from cavs_tasks.drivers.base import FINGERS


def _run(oversample: int, size: str, domain: int) -> dict[str, float]:
    from cavs_tasks.drivers.ros2.commands import ros2_runner
    from cavs_tasks.runtime.runner import RunSettings

    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    sim = subprocess.Popen(
        [sys.executable, "-m", "cavs_tasks.drivers.ros2.sim_node", "--camera-size", size],
        stderr=subprocess.DEVNULL,
    )
    try:
        runner, backend = ros2_runner(
            task="tube-routine",
            tree_file=None,
            scene_file=None,
            controller="model",
            config_file=None,
            manual=False,
            record=False,
            on_tick=None,
            settings=RunSettings(loop_oversample=oversample),
        )
        ages: list[float] = []
        stamps = {f: math.nan for f in FINGERS}
        step = runner.loop.step

        def timed_step() -> None:
            step()
            for f in FINGERS:
                state = runner.loop.state(f)
                if state.stamp != stamps[f]:
                    stamps[f] = state.stamp
                    ages.append(state.frame_age)

        runner.loop.step = timed_step  # type: ignore[method-assign]
        first = {f: backend.cameras.stats(f).accepted for f in FINGERS}
        result = runner.run()
        accepted = min(backend.cameras.stats(f).accepted - first[f] for f in FINGERS)
        backend.close()
    finally:
        sim.send_signal(signal.SIGINT)
        sim.wait(10)
    a = np.array([x for x in ages if math.isfinite(x)]) * 1000.0
    sent = 30.0 * result.sim_time_s
    return {
        "ok": float(result.outcome == "success"),
        "delivered": accepted / sent,
        "used": result.frames / (2 * sent),
        "p50": float(np.percentile(a, 50)),
        "p99": float(np.percentile(a, 99)),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="320x240", help="camera size, e.g. 640x480")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(Path(tmp))
        domain = random.randint(120, 230)
        base = _run(1, args.size, domain)
        fast = _run(8, args.size, domain + 1 if domain < 230 else 120)
    print(f"ROS 2 end to end, {args.size}, two cameras at 30 Hz, real time")
    for name, r in (("look 1x a period (baseline)", base), ("look 8x a period", fast)):
        print(
            f"  {name:<28} success {bool(r['ok'])}  delivered {r['delivered']:.1%}  "
            f"used {r['used']:.1%}  stamp->step p50 {r['p50']:.1f} ms  p99 {r['p99']:.1f} ms"
        )
    print(
        f"  p50 ratio {fast['p50'] / base['p50']:.2f}, p99 ratio {fast['p99'] / base['p99']:.2f} "
        "(goal: >= 99.9 % used, p99 <= 5 ms)"
    )
    print(
        f"RESULT ros2_loop size={args.size} used={fast['used']:.4f} p50_ms={fast['p50']:.2f} "
        f"p99_ms={fast['p99']:.2f} baseline_p50_ms={base['p50']:.2f} "
        f"baseline_p99_ms={base['p99']:.2f}"
    )


if __name__ == "__main__":
    main()
