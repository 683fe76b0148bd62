"""Simulator speed: the nominal tube sequence, rendering and perceiving both cameras at 30 Hz.

Runs the scripted nominal sequence of Sec. V-C (no tree) on one core and
reports simulated time over wall time (the issue asks for >= 200x), with a
breakdown measured in the same run: the cost of one frame render, one
red-area detection, and one frame copy (the physical floor of touching a
frame), so the ratio can be read against the machine's speed.

Run: ``.venv/bin/python -m benchmarks.bench_sim``. Never fails on time.
"""

from __future__ import annotations

import statistics
import time

from cavs_tasks.drivers.base import Finger
from cavs_tasks.drivers.sim import SimConfig, SimWorld
from cavs_tasks.drivers.sim.sequence import run_sequence, tube_steps
from cavs_tasks.perception.detector import RedAreaDetector
from cavs_tasks.plan import Planner
from cavs_tasks.runtime.session import friction_loop_for, sim_calibration
from cavs_tasks.scene import load_scene


def _sequence() -> tuple[float, float, int, bool]:
    scene = load_scene()
    config = SimConfig()
    world = SimWorld(scene, config)
    loop = friction_loop_for(
        world.robot, "model", config.geometry, sim_calibration(world, RedAreaDetector())
    )
    t0 = time.perf_counter()
    result = run_sequence(world, loop, Planner(scene), tube_steps())
    wall = time.perf_counter() - t0
    return world.clock.t, wall, loop.frames_used, result.verdict.success


def _per_call(fn: object, n: int = 400) -> float:
    call = fn  # type: ignore[assignment]
    call()  # type: ignore[operator]
    samples = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            call()  # type: ignore[operator]
        samples.append((time.perf_counter() - t0) / n)
    return statistics.median(samples)


def main() -> None:
    runs = [_sequence() for _ in range(3)]
    sim, wall, frames, ok = min(runs, key=lambda r: r[1])
    world = SimWorld(load_scene(), SimConfig())
    cameras = world.cameras
    frame = cameras.calibration_frame(Finger.LEFT, 2.0).image
    detector = RedAreaDetector()
    t_render = _per_call(lambda: cameras.calibration_frame(Finger.LEFT, 2.0))
    t_detect = _per_call(lambda: detector.red_area(frame))
    t_copy = _per_call(frame.copy)
    per_sim_s = wall / sim
    frames_per_sim_s = frames / sim
    print("simulator, nominal tube sequence (render + perception at 30 Hz on both fingers)")
    print(
        f"  sim time {sim:.1f} s, wall {wall:.3f} s (best of 3), frames used {frames}, "
        f"referee success {ok}"
    )
    print(f"  speed: {sim / wall:.0f}x real time (target >= 200x)")
    print(
        f"  per 320x240 frame: render {t_render * 1e6:.1f} us, detect {t_detect * 1e6:.1f} us, "
        f"copy {t_copy * 1e6:.1f} us (render+detect = "
        f"{(t_render + t_detect) / t_copy:.1f} frame copies)"
    )
    share = frames_per_sim_s * (t_render + t_detect) / per_sim_s
    print(f"  rendering and perception take {share:.0%} of the wall time")
    print(
        f"RESULT sim realtime_ratio={sim / wall:.1f} render_us={t_render * 1e6:.1f} "
        f"detect_us={t_detect * 1e6:.1f} copy_us={t_copy * 1e6:.1f} success={ok}"
    )


if __name__ == "__main__":
    main()
