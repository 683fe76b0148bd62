"""The controller process: keep-last-1 subscriptions, act on each frame, command the fingers.

A SingleThreadedExecutor spins in its own thread. Each image is converted with
:func:`cavs_tasks.drivers.ros2.conversions.image_from_msg` (or, for a raw
subscription, :func:`~cavs_tasks.drivers.ros2.conversions.image_from_cdr`), reduced to a red
fraction (the stand-in for r_img), and answered with a finger command
(std_msgs/Float64MultiArray). The process prints ``READY`` once its endpoints
exist, runs until a line arrives on stdin, then prints one JSON line with, per
frame used, ``[side, stamp_ns, received_ns, commanded_ns]``.
"""

from __future__ import annotations

import json
import sys
import threading
import time
from collections.abc import Callable

from rclpy.node import Node
from sensor_msgs.msg import Image
from std_msgs.msg import Float64MultiArray

from benchmarks.dds.common import (
    COMMAND_TOPIC,
    GAIN_M,
    SIDES,
    TARGET_R_IMG,
    RunSpec,
    image_topic,
    r_img_topic,
    red_fraction,
    stamp_ns,
)
from benchmarks.dds.session import spinning_node
from cavs_tasks.drivers.base import Finger
from cavs_tasks.drivers.ros2.conversions import (
    finger_command_to_msg,
    image_from_cdr,
    image_from_msg,
)
from cavs_tasks.drivers.ros2.qos import qos_profile


def main() -> None:
    spec = RunSpec.from_json(sys.argv[1])
    with spinning_node("bench_friction_controller") as node:
        records = subscribe(node, spec)
        print("READY", flush=True)
        sys.stdin.readline()
        with records.lock:
            print(json.dumps({"records": records.rows}), flush=True)


class Records:
    """Per frame used: (side, stamp_ns, received_ns, commanded_ns), filled by callbacks."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.rows: list[tuple[str, int, int, int]] = []


def subscribe(node: Node, spec: RunSpec) -> Records:
    """Create the controller's endpoints; callbacks act on each frame and record it."""
    command_pub = node.create_publisher(Float64MultiArray, COMMAND_TOPIC, qos_profile("reliable"))
    positions = {Finger.LEFT: 0.004, Finger.RIGHT: 0.004}
    records = Records()

    def act(side: str, stamp: int, received: int, r_img: float) -> None:
        finger = Finger(side)
        # Stand-in for eq. (12): step the finger toward the target red fraction.
        positions[finger] += GAIN_M * (r_img - TARGET_R_IMG)
        command_pub.publish(finger_command_to_msg(positions))
        done = time.time_ns()
        with records.lock:
            records.rows.append((side, stamp, received, done))

    def on_image(side: str) -> Callable[[Image], None]:
        def callback(msg: Image) -> None:
            received = time.time_ns()
            image = image_from_msg(msg)
            stamp = msg.header.stamp
            act(side, stamp_ns(stamp.sec, stamp.nanosec), received, red_fraction(image))

        return callback

    def on_image_raw(side: str) -> Callable[[bytes], None]:
        def callback(data: bytes) -> None:
            received = time.time_ns()
            frame = image_from_cdr(data)
            act(side, frame.stamp_ns, received, red_fraction(frame.image))

        return callback

    def on_r_img(side: str) -> Callable[[Float64MultiArray], None]:
        def callback(msg: Float64MultiArray) -> None:
            received = time.time_ns()
            sec, nanosec, r_img = msg.data
            act(side, stamp_ns(int(sec), int(nanosec)), received, float(r_img))

        return callback

    qos = qos_profile(spec.qos)
    for side in SIDES:
        if spec.payload == "image" and spec.extra.get("raw"):
            node.create_subscription(Image, image_topic(side), on_image_raw(side), qos, raw=True)
        elif spec.payload == "image":
            node.create_subscription(Image, image_topic(side), on_image(side), qos)
        else:
            node.create_subscription(Float64MultiArray, r_img_topic(side), on_r_img(side), qos)
    return records


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:  # stopped by the benchmark: rclpy already shut down
        sys.exit(130)
