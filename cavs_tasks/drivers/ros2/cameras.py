"""The fingertip cameras over ROS 2: the newest frame of each, as a Frame.

A camera is read one of two ways (the config's ``cameras.measure``):

- ``frames``: its sensor_msgs/Image topic; the friction loop measures each
  frame's red area itself;
- ``camera``: its red-area topic (geometry_msgs/Vector3Stamped of
  :func:`~cavs_tasks.drivers.ros2.conversions.red_area_to_msg`, measured at
  the camera): each message becomes a Frame with no image and its
  ``red_area_px``, stamped with the capture time. The camera's own r_img and
  SC reference are not used: the loop divides by its own calibration.

Each camera is one keep-last subscription (depth 1 by default). Its callback
converts the image (:mod:`~cavs_tasks.drivers.ros2.conversions`: bgr8, rgb8
and mono8, row ``step`` padding honoured) and keeps it as the camera's newest
frame; the friction loop reads it once per camera period and never waits.
A frame's stamp is its header stamp in seconds on the ROS clock; its ``seq``
counts the frames this camera accepted, so the loop's skipped-frame count is
the frames that arrived but were overtaken before it looked.

A malformed image (unknown encoding, zero size, ``step`` shorter than a row,
data length other than height x step) or red area (NaN, infinite or negative)
is rejected: it is counted, its reason kept for ``/diagnostics``, and the
newest good frame stays as it was (so a stream of nothing but bad ones goes
stale and stops the loop).
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from geometry_msgs.msg import Vector3Stamped
from rclpy.qos import QoSProfile
from sensor_msgs.msg import Image

from cavs_tasks.drivers.base import FINGERS, Finger, Frame
from cavs_tasks.drivers.ros2.conversions import (
    image_from_cdr,
    image_from_msg,
    red_area_from_msg,
    time_from_msg,
)
from cavs_tasks.drivers.ros2.node import RosSession
from cavs_tasks.errors import DriverError

__all__ = ["CameraStats", "Ros2Cameras"]


@dataclass(frozen=True)
class CameraStats:
    """What one camera's subscription has seen.

    Args:
        topic: The image (or red-area) topic.
        accepted: Frames accepted.
        rejected: Malformed images (or red areas) rejected.
        last_rejection: Why the last one was rejected ("" if none was).
        delivery_rate_hz: Frames accepted per wall second over the delivery window.
        newest_stamp: Stamp of the newest frame, s (NaN before the first).
    """

    topic: str
    accepted: int
    rejected: int
    last_rejection: str
    delivery_rate_hz: float
    newest_stamp: float


class _Camera:
    """The newest frame of one camera, and its counters, behind one lock."""

    def __init__(self, topic: str, window_s: float, arrival: threading.Condition) -> None:
        self.topic = topic
        self.lock = threading.Lock()
        self._arrival = arrival
        self.frame: Frame | None = None
        self.accepted = 0
        self.rejected = 0
        self.last_rejection = ""
        self.arrivals: deque[float] = deque()
        self.window_s = window_s

    def accept(self, image: Frame) -> None:
        now = time.monotonic()
        with self.lock:
            self.frame = image
            self.accepted += 1
            self.arrivals.append(now)
            self._prune(now)
        with self._arrival:
            self._arrival.notify_all()

    def reject(self, reason: str) -> None:
        with self.lock:
            self.rejected += 1
            self.last_rejection = reason

    def _prune(self, now: float) -> None:
        while self.arrivals and self.arrivals[0] < now - self.window_s:
            self.arrivals.popleft()

    def stats(self) -> CameraStats:
        now = time.monotonic()
        with self.lock:
            self._prune(now)
            return CameraStats(
                topic=self.topic,
                accepted=self.accepted,
                rejected=self.rejected,
                last_rejection=self.last_rejection,
                delivery_rate_hz=len(self.arrivals) / self.window_s,
                newest_stamp=self.frame.stamp if self.frame is not None else math.nan,
            )


class Ros2Cameras:
    """Implements :class:`cavs_tasks.drivers.base.FingertipCameras` over ROS 2 topics.

    Args:
        session: The node that subscribes.
        topics: The image topic of each finger (its red-area topic with
            ``measure="camera"``).
        qos: The subscriptions' QoS (keep-last; the config's ``qos.images``).
        rate_hz: The cameras' nominal rate, Hz (the loop's period).
        decode: ``cdr`` to read the serialized bytes (no message object, bgr8
            pixels not copied) or ``message`` for sensor_msgs/Image objects.
        measure: ``frames`` (sensor_msgs/Image) or ``camera`` (red areas
            measured at the camera; ``decode`` is then unused).
        window_s: Window of the delivery-rate count, s (wall).
        arrival: Notified after every accepted frame (a run's wait listens to it).
    """

    def __init__(
        self,
        session: RosSession,
        topics: Mapping[Finger, str],
        qos: QoSProfile,
        rate_hz: float,
        decode: str = "cdr",
        window_s: float = 2.0,
        arrival: threading.Condition | None = None,
        measure: str = "frames",
    ) -> None:
        self._rate_hz = rate_hz
        arrival = arrival or threading.Condition()
        self._cameras = {f: _Camera(topics[f], window_s, arrival) for f in FINGERS}
        for f in FINGERS:
            topic = topics[f]
            if measure == "camera":
                callback = session.guard(topic, self._red_area_callback(f))
                session.node.create_subscription(Vector3Stamped, topic, callback, qos)
            elif decode == "cdr":
                callback = session.guard(topic, self._cdr_callback(f))
                session.node.create_subscription(Image, topic, callback, qos, raw=True)
            else:
                callback = session.guard(topic, self._message_callback(f))
                session.node.create_subscription(Image, topic, callback, qos)

    def _cdr_callback(self, finger: Finger) -> Callable[[bytes], None]:
        camera = self._cameras[finger]

        def on_image(data: bytes) -> None:
            try:
                stamped = image_from_cdr(data)
            except ValueError as exc:  # FrameError, or a frame_id that is not UTF-8
                camera.reject(str(exc))
                return
            camera.accept(Frame(image=stamped.image, stamp=stamped.stamp, seq=camera.accepted + 1))

        return on_image

    def _message_callback(self, finger: Finger) -> Callable[[Image], None]:
        camera = self._cameras[finger]

        def on_image(msg: Image) -> None:
            try:
                image = image_from_msg(msg)
            except ValueError as exc:  # FrameError
                camera.reject(str(exc))
                return
            stamp = time_from_msg(msg.header.stamp)
            camera.accept(Frame(image=image, stamp=stamp, seq=camera.accepted + 1))

        return on_image

    def _red_area_callback(self, finger: Finger) -> Callable[[Vector3Stamped], None]:
        camera = self._cameras[finger]

        def on_red_area(msg: Vector3Stamped) -> None:
            try:
                reading = red_area_from_msg(msg)
            except DriverError as exc:  # a NaN, infinite or negative area
                camera.reject(str(exc))
                return
            camera.accept(
                Frame(
                    image=None,
                    stamp=reading.stamp,
                    seq=camera.accepted + 1,
                    red_area_px=reading.red_area_px,
                )
            )

        return on_red_area

    @property
    def rate_hz(self) -> float:
        """Nominal frame rate, Hz."""
        return self._rate_hz

    def latest(self, finger: Finger) -> Frame | None:
        """The newest accepted frame of ``finger``'s camera, or None before the first."""
        camera = self._cameras[finger]
        with camera.lock:
            return camera.frame

    def accepted(self) -> int:
        """Frames accepted so far, both cameras together."""
        return sum(camera.accepted for camera in self._cameras.values())

    def topic(self, finger: Finger) -> str:
        """The topic ``finger``'s camera is read from (image or red area)."""
        return self._cameras[finger].topic

    def stats(self, finger: Finger) -> CameraStats:
        """Counters of ``finger``'s camera."""
        return self._cameras[finger].stats()
