"""What the camera and controller processes of the DDS benchmark share.

Both processes stamp and time with ``time.time_ns()`` (CLOCK_REALTIME, the clock
behind ROS system time), so a frame's header stamp and the controller's
command time are on one clock.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

SIDES: tuple[str, str] = ("left", "right")
WIDTH, HEIGHT = 640, 480
RATE_HZ = 30.0
COMMAND_TOPIC = "/gripper/finger_position_controller/commands"

#: The red-area stand-in counts pixels in this BGR box (a saturated red).
RED_LOWER = (0, 0, 120)
RED_UPPER = (90, 90, 255)

#: The stand-in controller's target r_img (the LC band of the paper, 0.40) and gain.
TARGET_R_IMG = 0.40
GAIN_M = 1e-4


def image_topic(side: str) -> str:
    return f"/fingertip/{side}/image_raw"


def r_img_topic(side: str) -> str:
    return f"/fingertip/{side}/r_img"


@dataclass(frozen=True)
class RunSpec:
    """One configuration's run, as both processes receive it (JSON on argv)."""

    name: str
    payload: str  # "image" (sensor_msgs/Image) or "r_img" (camera-side, tiny)
    qos: str  # a cavs_tasks.drivers.ros2.qos profile name
    frames: int  # measured frames per camera
    warmup: int  # frames per camera sent first and not counted
    discovery_timeout_s: float = 20.0
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @staticmethod
    def from_json(text: str) -> RunSpec:
        return RunSpec(**json.loads(text))


def red_fraction(image: npt.NDArray[np.uint8]) -> float:
    """Fraction of pixels in the red box: a cheap stand-in for perception's r_img."""
    mask = cv2.inRange(image, RED_LOWER, RED_UPPER)
    return float(cv2.countNonZero(mask)) / float(image.shape[0] * image.shape[1])


def synthetic_frames(count: int) -> list[npt.NDArray[np.uint8]]:
    """Grey frames with a red disc of growing radius (fractions ~0.05 to ~0.5)."""
    frames = []
    for i in range(count):
        image = np.full((HEIGHT, WIDTH, 3), 90, dtype=np.uint8)
        radius = int(math.sqrt((0.05 + 0.45 * i / max(count - 1, 1)) * WIDTH * HEIGHT / math.pi))
        cv2.circle(image, (WIDTH // 2, HEIGHT // 2), radius, (30, 30, 220), thickness=-1)
        frames.append(image)
    return frames


def stamp_ns(sec: int, nanosec: int) -> int:
    return int(sec) * 1_000_000_000 + int(nanosec)
