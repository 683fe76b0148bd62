"""Fingertip frames over Fast DDS: delivered fraction and stamp-to-command latency.

Two processes on this host, as on the robot PC: a camera process publishing two
640x480 bgr8 cameras at 30 Hz each, stamped with the send time, and a controller
process (keep-last-1 subscriptions, an executor in its own thread) that converts
each frame with ``image_from_msg``, computes a red-area stand-in for r_img and
publishes a finger command. Per configuration it reports the fraction of frames
sent that the controller used and the latency from frame stamp to command
publication (p50, p99, max), with ratios against the baseline measured in the
same run. Every run is in its own random ROS domain with localhost discovery.

Goal (the issue): >= 99.9 % of frames used and p99 <= 5 ms.

    .venv/bin/python -m benchmarks.bench_dds_frames [--seconds 10] [--configs a,b]

It also times ``image_from_msg`` on a 640x480 frame in this process. It never
fails on time; a configuration that cannot run is reported as failed.
"""

from __future__ import annotations

import argparse
import array
import json
import math
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.dds.common import HEIGHT, RATE_HZ, SIDES, WIDTH, RunSpec, synthetic_frames
from cavs_tasks.drivers.ros2.profiles import DEFAULT_PROFILE, fastdds_environment

REPO = Path(__file__).resolve().parents[1]

#: Variables that would leak a middleware setup of the calling shell into a run.
_SCRUBBED = (
    "FASTRTPS_DEFAULT_PROFILES_FILE",
    "FASTDDS_DEFAULT_PROFILES_FILE",
    "RMW_FASTRTPS_USE_QOS_FROM_XML",
    "RMW_FASTRTPS_PUBLICATION_MODE",
    "FASTDDS_BUILTIN_TRANSPORTS",
    "ROS_LOCALHOST_ONLY",
    "ROS_STATIC_PEERS",
    "ROS_DOMAIN_ID",
)

GOAL_DELIVERED = 0.999
GOAL_P99_MS = 5.0


@dataclass(frozen=True)
class Config:
    name: str
    description: str
    payload: str
    qos: str
    env: dict[str, str] = field(default_factory=dict)
    raw: bool = False


#: The issue's first option: a larger shared-memory segment (kept with the benchmark).
SHM_SEGMENT_PROFILE = Path(__file__).resolve().parent / "dds" / "profiles" / "shm_large_segment.xml"
_SHM_SEGMENT_ENV = {"FASTRTPS_DEFAULT_PROFILES_FILE": str(SHM_SEGMENT_PROFILE)}
_SHIPPED_ENV = fastdds_environment(DEFAULT_PROFILE)
_TWO_HOST_ENV = fastdds_environment("large_data")

CONFIGS: tuple[Config, ...] = (
    Config("baseline", "Fast DDS defaults, sensor-data QoS (best effort)", "image", "sensor_data"),
    Config("reliable", "Fast DDS defaults, reliable keep-last-1", "image", "reliable"),
    Config(
        "shm_segment",
        f"{SHM_SEGMENT_PROFILE.name}: SHM segment 16 MiB + UDP, reliable keep-last-1",
        "image",
        "reliable",
        _SHM_SEGMENT_ENV,
    ),
    Config(
        "local_shm_be",
        f"shipped {DEFAULT_PROFILE}.xml (the default), best effort keep-last-1",
        "image",
        "sensor_data",
        _SHIPPED_ENV,
    ),
    Config(
        "local_shm",
        f"shipped {DEFAULT_PROFILE}.xml (the default), reliable keep-last-1",
        "image",
        "reliable",
        _SHIPPED_ENV,
    ),
    Config(
        "local_shm_cdr",
        f"shipped {DEFAULT_PROFILE}.xml, reliable keep-last-1, CDR bytes both sides "
        "(image_to_cdr, raw subscription + image_from_cdr)",
        "image",
        "reliable",
        _SHIPPED_ENV,
        raw=True,
    ),
    Config(
        "large_data",
        "shipped large_data.xml (two hosts: adds TCP), reliable keep-last-1",
        "image",
        "reliable",
        _TWO_HOST_ENV,
    ),
    Config(
        "large_data_cdr",
        "shipped large_data.xml, reliable keep-last-1, CDR bytes both sides",
        "image",
        "reliable",
        _TWO_HOST_ENV,
        raw=True,
    ),
    Config(
        "camera_r_img",
        "r_img computed camera-side, 3 float64 per frame, Fast DDS defaults, reliable",
        "r_img",
        "reliable",
    ),
)
BASELINE = "baseline"


@dataclass
class Result:
    config: Config
    domain: int
    sent: int = 0
    used: int = 0
    latency_ms: list[float] = field(default_factory=list)
    transport_ms: list[float] = field(default_factory=list)
    act_ms: list[float] = field(default_factory=list)
    publish_ms: list[float] = field(default_factory=list)
    commands_received: int = 0
    late: int = 0
    error: str = ""

    @property
    def delivered(self) -> float:
        return self.used / self.sent if self.sent else math.nan

    def pct(self, q: float, values: list[float] | None = None) -> float:
        data = self.latency_ms if values is None else values
        return float(np.percentile(data, q)) if data else math.nan

    @property
    def meets_goal(self) -> bool:
        return self.delivered >= GOAL_DELIVERED and self.pct(99) <= GOAL_P99_MS


def _environment(config: Config, domain: int) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in _SCRUBBED}
    env.update(
        {
            "ROS_DOMAIN_ID": str(domain),
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
            "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
            "PYTHONPATH": os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(
                os.pathsep
            ),
        }
    )
    env.update(config.env)
    return env


def _last_json(text: str) -> dict[str, Any]:
    for line in reversed(text.strip().splitlines()):
        if line.startswith("{"):
            parsed: dict[str, Any] = json.loads(line)
            return parsed
    raise ValueError("no JSON line in the output")


def _stop(process: subprocess.Popen[str]) -> None:
    """End a child that is still running: SIGINT first, so Fast DDS removes its shared memory."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def _child(module: str, spec: str, env: dict[str, str], workdir: Path, err: Any) -> Any:
    return subprocess.Popen(
        [sys.executable, "-m", module, spec],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=err,
        text=True,
        env=env,
        cwd=workdir,
    )


def run_config(config: Config, frames: int, warmup: int, workdir: Path) -> Result:
    """Run the camera and controller processes for one configuration."""
    domain = random.randint(1, 101)
    result = Result(config, domain)
    spec = RunSpec(
        config.name, config.payload, config.qos, frames, warmup, extra={"raw": config.raw}
    ).to_json()
    env = _environment(config, domain)
    logs = {role: workdir / f"{config.name}.{role}.stderr" for role in ("controller", "camera")}
    with open(logs["controller"], "w") as c_err, open(logs["camera"], "w") as k_err:
        controller = _child("benchmarks.dds.controller", spec, env, workdir, c_err)
        camera = None
        try:
            if controller.stdout.readline().strip() != "READY":
                result.error = f"controller did not start: {logs['controller'].read_text()[-300:]}"
                return result
            camera = _child("benchmarks.dds.camera", spec, env, workdir, k_err)
            camera_out, _ = camera.communicate(timeout=(frames + warmup) / RATE_HZ + 30.0)
            out, _ = controller.communicate("stop\n", timeout=30)
        except subprocess.TimeoutExpired:
            result.error = "a process did not finish in time"
            return result
        finally:
            for process in (camera, controller):
                if process is not None:
                    _stop(process)
    for role, process in (("camera", camera), ("controller", controller)):
        if process.returncode != 0:
            result.error = f"{role} exited {process.returncode}: {logs[role].read_text()[-300:]}"
            return result
    sent_report = _last_json(camera_out)
    if not sent_report["matched"]:
        result.error = "discovery did not match the endpoints in time"
        return result
    records = _last_json(out)["records"]
    sent = {side: set(sent_report["sent"][side]) for side in SIDES}
    result.sent = sum(len(s) for s in sent.values())
    seen: set[tuple[str, int]] = set()
    for side, stamp, received, commanded in records:
        if stamp in sent[side] and (side, stamp) not in seen:
            seen.add((side, stamp))
            result.latency_ms.append((commanded - stamp) / 1e6)
            result.transport_ms.append((received - stamp) / 1e6)
            result.act_ms.append((commanded - received) / 1e6)
    result.used = len(seen)
    result.commands_received = int(sent_report["commands_received"])
    result.late = int(sent_report["late"])
    result.publish_ms = [ns / 1e6 for ns in sent_report["publish_ns"]]
    return result


def conversion_timings(repeats: int = 300) -> list[tuple[str, float]]:
    """Microseconds per ``image_from_msg`` on 640x480, against a copying reader."""
    from cavs_tasks.drivers.ros2.conversions import image_from_msg, image_to_msg

    image = synthetic_frames(1)[0]
    bgr = image_to_msg(image, 1.0, "camera")
    padded = image_to_msg(image, 1.0, "camera")
    step = WIDTH * 3 + 64
    rows = np.zeros((HEIGHT, step), dtype=np.uint8)
    rows[:, : WIDTH * 3] = image.reshape(HEIGHT, -1)
    padded.step = step
    padded.data = array.array("B", rows.tobytes())
    rgb = image_to_msg(image, 1.0, "camera", "rgb8")
    mono = image_to_msg(image[:, :, 1].copy(), 1.0, "camera", "mono8")

    def copying_reader() -> None:
        # What a reader without views does: copy the buffer, then reshape.
        np.array(bgr.data, dtype=np.uint8).reshape(HEIGHT, WIDTH, 3)

    cases: list[tuple[str, Any]] = [
        ("copying reader (baseline)", copying_reader),
        ("bgr8 view", lambda: image_from_msg(bgr)),
        ("bgr8 view, padded step", lambda: image_from_msg(padded)),
        ("bgr8 copy=True", lambda: image_from_msg(bgr, copy=True)),
        ("rgb8", lambda: image_from_msg(rgb)),
        ("mono8", lambda: image_from_msg(mono)),
    ]
    timings = []
    for label, fn in cases:
        fn()
        start = time.perf_counter()
        for _ in range(repeats):
            fn()
        timings.append((label, (time.perf_counter() - start) / repeats * 1e6))
    return timings


def _fmt(value: float, spec: str = ".2f") -> str:
    return "n/a" if math.isnan(value) else format(value, spec)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="measured s per config")
    parser.add_argument("--warmup", type=float, default=1.0, help="uncounted s per config")
    parser.add_argument(
        "--configs", default=",".join(c.name for c in CONFIGS), help="comma-separated names"
    )
    args = parser.parse_args(argv)
    wanted = [name.strip() for name in args.configs.split(",") if name.strip()]
    known = {c.name: c for c in CONFIGS}
    unknown = [n for n in wanted if n not in known]
    if unknown:
        parser.error(f"unknown configs {unknown}; valid: {list(known)}")
    if BASELINE not in wanted:
        wanted.insert(0, BASELINE)
    frames = max(1, round(args.seconds * RATE_HZ))
    warmup = max(0, round(args.warmup * RATE_HZ))

    print(f"image_from_msg on {WIDTH}x{HEIGHT} (this process):")
    timings = conversion_timings()
    base_us = timings[0][1]
    for label, us in timings:
        print(f"  {label:28s} {us:9.1f} us  ratio {us / base_us:6.3f}")
    print()
    print(
        f"{len(SIDES)} cameras x {RATE_HZ:.0f} Hz, {frames} measured frames per camera "
        f"(+{warmup} warm-up); goal: used >= {GOAL_DELIVERED:.1%}, p99 <= {GOAL_P99_MS} ms"
    )
    print(f"  load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    results: list[Result] = []
    with tempfile.TemporaryDirectory(prefix="bench_dds_") as tmp:
        for name in wanted:
            config = known[name]
            started = time.monotonic()
            result = run_config(config, frames, warmup, Path(tmp))
            took = time.monotonic() - started
            status = result.error or f"{result.used}/{result.sent} used"
            print(f"  ran {name} (domain {result.domain}, {took:.1f} s): {status}", flush=True)
            results.append(result)
    print(
        f"  load average after: {os.getloadavg()[0]:.2f} (other work on the host widens the tails)"
    )
    baseline = next(r for r in results if r.config.name == BASELINE)
    header = (
        f"{'config':16s} {'used':>8s} {'p50 ms':>8s} {'p99 ms':>8s} {'max ms':>8s} "
        f"{'pub p50':>8s} {'recv p50':>9s} {'act p50':>8s} {'late':>5s} {'cmds':>6s} "
        f"{'used/base':>9s} {'p99/base':>9s} goal"
    )
    print()
    print(header)
    print("-" * len(header))
    for r in results:
        used_ratio = r.delivered / baseline.delivered if baseline.delivered else math.nan
        p99_ratio = r.pct(99) / baseline.pct(99)
        print(
            f"{r.config.name:16s} {_fmt(r.delivered, '8.2%')} {_fmt(r.pct(50)):>8s} "
            f"{_fmt(r.pct(99)):>8s} {_fmt(r.pct(100)):>8s} "
            f"{_fmt(r.pct(50, r.publish_ms)):>8s} {_fmt(r.pct(50, r.transport_ms)):>9s} "
            f"{_fmt(r.pct(50, r.act_ms)):>8s} {r.late:5d} {r.commands_received:6d} "
            f"{_fmt(used_ratio, '.3f'):>9s} {_fmt(p99_ratio, '.3f'):>9s} "
            f"{'yes' if r.meets_goal else 'no'}"
        )
    print(
        "  latency: frame stamp (taken before the message is built) to the finger command's"
        " publish() returning;\n  pub: camera build + publish(); recv: stamp to controller"
        " callback; act: callback to command sent; ms"
    )
    print()
    for r in results:
        print(f"  {r.config.name}: {r.config.description}")
    print()
    for r in results:
        used_ratio = r.delivered / baseline.delivered if baseline.delivered else math.nan
        print(
            f"RESULT dds config={r.config.name} delivered={_fmt(r.delivered, '.4f')} "
            f"p50_ms={_fmt(r.pct(50))} p99_ms={_fmt(r.pct(99))} max_ms={_fmt(r.pct(100))} "
            f"delivered_vs_baseline={_fmt(used_ratio, '.3f')} "
            f"p99_vs_baseline={_fmt(r.pct(99) / baseline.pct(99), '.3f')} "
            f"meets_goal={'yes' if r.meets_goal else 'no'}"
            + (f" error={json.dumps(r.error)}" if r.error else "")
        )


if __name__ == "__main__":
    main()
