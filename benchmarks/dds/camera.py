"""The camera process: two fingertip cameras at 30 Hz each, stamped with the send time.

With ``raw`` set, frames are serialized by ``image_to_cdr`` and published as bytes.

Run by ``benchmarks.bench_dds_frames``; prints one JSON line with the stamps it
sent (after the warm-up) and the number of finger commands it received.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Mapping
from typing import Any

from rclpy.node import Node
from rclpy.publisher import Publisher
from sensor_msgs.msg import Image
from std_msgs.msg import Float64MultiArray

from benchmarks.dds.common import (
    COMMAND_TOPIC,
    RATE_HZ,
    SIDES,
    RunSpec,
    image_topic,
    r_img_topic,
    red_fraction,
    stamp_ns,
    synthetic_frames,
)
from benchmarks.dds.session import spinning_node
from cavs_tasks.drivers.ros2.conversions import image_to_cdr, image_to_msg, time_to_msg
from cavs_tasks.drivers.ros2.qos import qos_profile


def _wait_matched(node: Node, pubs: Mapping[str, Publisher], timeout_s: float) -> bool:
    """Wait until each publisher sees a subscriber and the command publisher is seen."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        ready = all(p.get_subscription_count() > 0 for p in pubs.values())
        if ready and node.count_publishers(COMMAND_TOPIC) > 0:
            return True
        time.sleep(0.05)
    return False


def main() -> None:
    spec = RunSpec.from_json(sys.argv[1])
    with spinning_node("bench_fingertip_cameras") as node:
        report = run(node, spec)
    print(json.dumps(report), flush=True)


def run(node: Node, spec: RunSpec) -> dict[str, object]:
    """Publish the frames of ``spec``; return what was sent and what came back."""
    qos = qos_profile(spec.qos)
    if spec.payload == "image":
        pubs = {s: node.create_publisher(Image, image_topic(s), qos) for s in SIDES}
    else:
        pubs = {s: node.create_publisher(Float64MultiArray, r_img_topic(s), qos) for s in SIDES}
    commands = [0]

    def on_command(_msg: Float64MultiArray) -> None:
        commands[0] += 1

    node.create_subscription(Float64MultiArray, COMMAND_TOPIC, on_command, qos_profile("reliable"))
    matched = _wait_matched(node, pubs, spec.discovery_timeout_s)
    # Let the readers match the writers too (discovery is not symmetric in time).
    time.sleep(0.5)
    frames = synthetic_frames(8)
    period = 1.0 / RATE_HZ
    raw = bool(spec.extra.get("raw"))
    sent: dict[str, list[int]] = {s: [] for s in SIDES}
    publish_ns: list[int] = []
    late = 0
    start = time.monotonic() + 0.1
    for k in range(spec.warmup + spec.frames if matched else 0):
        for j, side in enumerate(SIDES):
            # The right camera runs half a period after the left one.
            due = start + k * period + j * period / 2
            wait = due - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            elif wait < -period / 2:
                late += 1
            t0 = time.time_ns()
            image = frames[(k + j) % len(frames)]
            msg: Any
            if spec.payload == "image" and raw:
                # Serialized in one copy and published as bytes (see image_to_cdr).
                msg = image_to_cdr(image, t0 / 1e9, f"{side}_fingertip_camera")
            elif spec.payload == "image":
                msg = image_to_msg(image, t0 / 1e9, f"{side}_fingertip_camera")
            else:
                # Camera side: r_img computed here; the message is [sec, nanosec, r_img].
                r = red_fraction(image)
                msg = Float64MultiArray()
                msg.data = [float(t0 // 1_000_000_000), float(t0 % 1_000_000_000), r]
            pubs[side].publish(msg)
            publish_ns.append(time.time_ns() - t0)
            if k >= spec.warmup:
                if spec.payload == "image":
                    stamp = time_to_msg(t0 / 1e9)
                    sent[side].append(stamp_ns(stamp.sec, stamp.nanosec))
                else:
                    sent[side].append(t0)
    # Give reliable writers time to resend the last frames before the node goes.
    time.sleep(0.7)
    return {
        "matched": matched,
        "sent": sent,
        "commands_received": commands[0],
        "publish_ns": publish_ns,
        "late": late,
    }


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:  # stopped by the benchmark: rclpy already shut down
        sys.exit(130)
