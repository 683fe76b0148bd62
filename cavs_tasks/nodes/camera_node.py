"""``cavs-tasks camera-node``: the fingertip cameras of the real robot as a ROS 2 node.

One node (``camera_node.node_name``, default ``fingertip_camera``) reads each
finger's camera through OpenCV (:mod:`cavs_tasks.nodes.capture`: a V4L2 device
asked for MJPG or YUYV, or a video file for tests; each camera in its own thread,
so a slow device never stalls the other). The PyPI OpenCV wheels are built without
GStreamer: GStreamer pipelines are not sources.

Published, per finger (names from the ROS 2 config, ``{finger}`` = left, right):

- ``topics.red_area`` (``/fingertip/{finger}/red_area``, geometry_msgs/Vector3Stamped,
  QoS ``qos.images``, as the backend subscribes with ``cameras.measure: camera``),
  every accepted frame, always at the full camera rate: x = r_img (eq. (11), a
  fraction; NaN until calibrated), y = the red area measured by
  :class:`~cavs_tasks.perception.detector.RedAreaDetector` (px), z = the SC
  reference (px; NaN until calibrated); ``header.stamp`` = the frame's capture
  time, ``frame_id`` = ``fingertip_{finger}``. It is not the backend's
  ``/fingertip/{finger}/r_img`` (std_msgs/Float64), which the ROS 2 backend
  publishes from its own friction loop.
- ``--images raw``: ``topics.image`` (sensor_msgs/Image, bgr8); ``--images jpeg``:
  ``topics.compressed_image`` (sensor_msgs/CompressedImage, format ``jpeg``,
  quality ``camera_node.jpeg_quality``); with each image ``topics.camera_info``
  (sensor_msgs/CameraInfo: size and stamp, intrinsics zero = uncalibrated). QoS
  ``qos.images``. ``--image-rate`` throttles them; ``--images off`` publishes none.
- ``topics.diagnostics`` (diagnostic_msgs/DiagnosticArray), every
  ``reporting.diagnostics_period_s``: one status per camera, named
  ``{node}: {finger} fingertip camera``, hardware id the source. OK; WARN for
  frames rejected since the last report (the named error in the message); ERROR
  for a camera that cannot be opened or stopped delivering (reopened every
  ``camera_node.reconnect_period_s``) or whose every frame is rejected; STALE for a
  video file that ended or a newest frame older than the stale limit.

Services (std_srvs/Trigger): ``camera_node.start`` opens the cameras again (a file
that ended plays from its start), ``camera_node.stop`` releases them,
``camera_node.calibrate`` takes the next ``calibration_frames`` frames of every
camera (press the fingertips into SC first), and stores each finger's SC
reference, the median red area (:func:`~cavs_tasks.perception.calibration.calibrate`),
as a calibration record ``{finger}.yaml`` in ``--calibration-dir``; it answers
with JSON ``{"reference_px": {finger: px}, "d_sc_mm": ..., "files": {finger: path}}``
(the ``reference_px`` of sim-node's calibration answer). It waits in the
executor's thread for the frames, so ``/diagnostics`` pauses for that long; the
cameras' streams do not. At start-up the records in ``--calibration-dir`` are
loaded; one for another finger, another size or another schema version is
refused with a :class:`~cavs_tasks.errors.CalibrationError` naming the file and
field. A finger without a record is uncalibrated until the service is called.

SIGINT and SIGTERM end the node cleanly.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from std_srvs.srv import Trigger

from cavs_tasks.drivers.base import FINGERS, STALE_AFTER_S, Finger
from cavs_tasks.drivers.ros2.config import Ros2Config, load_config
from cavs_tasks.drivers.ros2.conversions import (
    RedArea,
    camera_info_to_msg,
    image_to_cdr,
    jpeg_to_msg,
    red_area_to_msg,
    time_to_msg,
)
from cavs_tasks.drivers.ros2.node import RosClock, RosSession
from cavs_tasks.drivers.ros2.qos import qos_profile
from cavs_tasks.errors import CalibrationError, CavsError, ConfigError
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.nodes.capture import Camera, CameraState, CameraStatus, CaptureSettings
from cavs_tasks.nodes.process import node_main, stop_on_signals
from cavs_tasks.nodes.sources import CameraSource
from cavs_tasks.perception.calibration import (
    CalibrationRecord,
    calibrate,
    load_calibration,
    save_calibration,
)
from cavs_tasks.perception.image import BgrImage
from cavs_tasks.perception.sensor import FingertipSensor

__all__ = [
    "IMAGE_MODES",
    "SUMMARY",
    "CameraNode",
    "CameraNodeOptions",
    "ImageThrottle",
    "load_references",
    "main",
    "options_from_args",
    "run_camera_node",
]

SUMMARY = "The fingertip cameras as a ROS 2 node: images, red area and r_img at capture."

IMAGE_MODES = ("raw", "jpeg", "off")
"""What ``--images`` publishes: sensor_msgs/Image, CompressedImage (JPEG), or no image."""

#: Extra time a calibration waits beyond its frames' nominal duration, s (a
#: camera being reopened, a loaded machine; not in the paper).
_CALIBRATION_MARGIN_S = 2.0


@dataclass(frozen=True)
class CameraNodeOptions:
    """What ``cavs-tasks camera-node`` is asked to run.

    Args:
        config: The ROS 2 config (topics, QoS, the camera_node section).
        sources: Each camera's source, by finger (one or both).
        width: Frame width every frame must have, px.
        height: Frame height, px.
        rate_hz: Rate asked of a device and the pace of a file, Hz.
        images: One of :data:`IMAGE_MODES`.
        image_rate_hz: Most images per second per camera (None: every frame), Hz.
        fourcc: The encoding asked of a device (MJPG or YUYV).
        loop: A video file starts again at its end (else it ends and reports STALE).
        calibration_dir: Where calibration records are loaded from and saved to.
        calibration_frames: Frames a calibration takes the median of.
        duration_s: Stop after this long, wall s (None: run until signalled).

    Raises:
        ConfigError: Naming the option, for no camera or an unknown image mode.
    """

    config: Ros2Config
    sources: Mapping[Finger, CameraSource]
    width: int = 320
    height: int = 240
    rate_hz: float = 30.0
    images: str = "raw"
    image_rate_hz: float | None = None
    fourcc: str = "MJPG"
    loop: bool = False
    calibration_dir: Path | None = None
    calibration_frames: int = 30
    duration_s: float | None = None

    def __post_init__(self) -> None:
        if not self.sources:
            raise ConfigError("--left/--right", "at least one camera SOURCE", None, show_got=False)
        if self.images not in IMAGE_MODES:
            raise ConfigError("--images", f"one of {list(IMAGE_MODES)}", self.images)


class ImageThrottle:
    """Lets through at most ``rate_hz`` frames a second, by their capture stamps.

    A frame is due once its stamp reaches the next slot less half a capture
    period (so 30 Hz frames throttled to 10 Hz keep every third despite jitter);
    the slots advance by one image period, and restart from a frame that came
    more than one image period late.

    Args:
        rate_hz: Images per second (None: every frame), Hz.
        capture_hz: The camera's rate, Hz.
    """

    def __init__(self, rate_hz: float | None, capture_hz: float) -> None:
        self._period = 0.0 if rate_hz is None else 1.0 / rate_hz
        self._slack = 0.5 / capture_hz
        self._next = -math.inf

    def due(self, stamp: float) -> bool:
        """Whether the frame captured at ``stamp`` (s) is to be published."""
        if stamp < self._next - self._slack:
            return False
        late = stamp - self._next > self._period
        self._next = stamp + self._period if late else self._next + self._period
        return True


def load_references(
    directory: Path, fingers: Sequence[Finger], width: int, height: int
) -> dict[Finger, CalibrationRecord]:
    """The calibration record ``{finger}.yaml`` of each finger in ``directory`` that has one.

    Raises:
        CalibrationError: Naming the file and field, for a record that is not
            readable, of another schema version (:func:`load_calibration`), of
            another finger or of another size than ``width`` x ``height`` px.
    """
    records: dict[Finger, CalibrationRecord] = {}
    for finger in fingers:
        path = directory / f"{finger.value}.yaml"
        if not path.exists():
            continue
        record = load_calibration(path)
        if record.finger != finger.value:
            raise CalibrationError(
                f"{path}: finger", f"{finger.value!r} (the camera it is loaded for)", record.finger
            )
        if (record.width_px, record.height_px) != (width, height):
            raise CalibrationError(
                f"{path}: image",
                f"{width} x {height} px (--size)",
                f"{record.width_px} x {record.height_px} px",
            )
        records[finger] = record
    return records


class _Collection:
    """The frames one camera hands over for a calibration."""

    def __init__(self, count: int) -> None:
        self.count = count
        self.frames: list[BgrImage] = []
        self.done = threading.Event()

    def add(self, image: BgrImage) -> None:
        if len(self.frames) < self.count:
            self.frames.append(image)
            if len(self.frames) == self.count:
                self.done.set()


class _FingerStream:
    """What one finger's camera publishes, called in the camera's thread for each frame."""

    def __init__(self, node: CameraNode, finger: Finger, record: CalibrationRecord | None) -> None:
        opts, cfg = node.options, node.config
        self.finger = finger
        self.frame_id = f"fingertip_{finger.value}"
        self.sensor = (
            FingertipSensor.from_record(record)
            if record is not None
            else FingertipSensor(finger.value, size_px=(opts.height, opts.width))
        )
        self.record_file: Path | None = (
            opts.calibration_dir / f"{finger.value}.yaml"
            if record and opts.calibration_dir
            else None
        )
        self.collection: _Collection | None = None
        self.images_published = 0
        self._opts = opts
        self._quality = cfg.camera_node.jpeg_quality
        self._throttle = ImageThrottle(opts.image_rate_hz, opts.rate_hz)
        n, topics = node.session.node, cfg.topics
        images = qos_profile(cfg.qos.images, cfg.qos.depth)
        # The camera streams' QoS, as the backend reads it (cameras.measure: camera).
        self._red_pub = n.create_publisher(
            Vector3Stamped, topics.per_finger("red_area", finger), images
        )
        self._image_pub = (
            n.create_publisher(Image, topics.per_finger("image", finger), images)
            if opts.images == "raw"
            else None
        )
        self._jpeg_pub = (
            n.create_publisher(
                CompressedImage, topics.per_finger("compressed_image", finger), images
            )
            if opts.images == "jpeg"
            else None
        )
        self._info_pub = (
            n.create_publisher(CameraInfo, topics.per_finger("camera_info", finger), images)
            if opts.images != "off"
            else None
        )

    def on_frame(self, image: BgrImage, stamp: float) -> None:
        """Publish the frame's red area, hand it to a calibration, and its image when due."""
        sensor = self.sensor  # replaced whole by a calibration (another thread)
        area = sensor.red_area(image)
        reading = RedArea.measured(area, sensor.sc_area_px, stamp, self.frame_id)
        self._red_pub.publish(red_area_to_msg(reading))
        collection = self.collection
        if collection is not None:
            collection.add(image)
        if self._info_pub is None or not self._throttle.due(stamp):
            return
        if self._image_pub is not None:
            self._image_pub.publish(image_to_cdr(image, stamp, self.frame_id))
        elif self._jpeg_pub is not None:
            self._jpeg_pub.publish(jpeg_to_msg(image, stamp, self.frame_id, self._quality))
        height, width = image.shape[:2]
        self._info_pub.publish(camera_info_to_msg(width, height, stamp, self.frame_id))
        self.images_published += 1


def _value(key: str, value: object) -> KeyValue:
    text = f"{value:.6g}" if isinstance(value, float) else str(value)
    return KeyValue(key=key, value=text)


class CameraNode:
    """The fingertip cameras as a ROS 2 node (see the module docstring).

    Args:
        options: What to run.

    Raises:
        CalibrationError: For a refused calibration record (before any ROS 2 work).
    """

    def __init__(self, options: CameraNodeOptions) -> None:
        self.options = options
        self.config = cfg = options.config
        fingers = [f for f in FINGERS if f in options.sources]
        records = (
            load_references(options.calibration_dir, fingers, options.width, options.height)
            if options.calibration_dir is not None
            else {}
        )
        self._stale_after_s = max(STALE_AFTER_S, 3.0 / options.rate_hz)
        self._reported: dict[Finger, tuple[int, int]] = {f: (0, 0) for f in fingers}
        self._calibrating = threading.Lock()
        self.session = RosSession(cfg.camera_node.node_name, cfg.fastdds_profile)
        try:
            self.clock = RosClock(self.session, use_sim_time=False)
            self.streams = {f: _FingerStream(self, f, records.get(f)) for f in fingers}
            settings = CaptureSettings(
                width=options.width,
                height=options.height,
                rate_hz=options.rate_hz,
                fourcc=options.fourcc,
                loop=options.loop,
                reconnect_period_s=cfg.camera_node.reconnect_period_s,
            )
            self.cameras = {
                f: Camera(
                    f.value, options.sources[f], settings, self.clock.now, self.streams[f].on_frame
                )
                for f in fingers
            }
            self._endpoints()
        except BaseException:
            self.session.close()
            raise

    def _endpoints(self) -> None:
        cfg, session = self.config, self.session
        node, names = session.node, cfg.camera_node
        self._diagnostics_pub = node.create_publisher(
            DiagnosticArray, cfg.topics.diagnostics, qos_profile(cfg.qos.states, cfg.qos.depth)
        )
        node.create_service(Trigger, names.start, self._on_start)
        node.create_service(Trigger, names.stop, self._on_stop)
        node.create_service(Trigger, names.calibrate, self._on_calibrate)
        node.create_timer(
            cfg.reporting.diagnostics_period_s,
            session.guard("diagnostics", self.publish_diagnostics),
        )

    def begin(self) -> None:
        """Start every camera's thread."""
        for camera in self.cameras.values():
            camera.begin()
        self.session.logger.info(
            "camera-node running: "
            + ", ".join(f"{f.value} {c.source}" for f, c in self.cameras.items())
            + f", {self.options.width}x{self.options.height} at {self.options.rate_hz:g} Hz, "
            f"images {self.options.images}"
        )

    def close(self) -> None:
        """Release the cameras and shut the node down. Idempotent."""
        for camera in self.cameras.values():
            camera.close()
        self.session.close()

    # -- services (executor thread) ---------------------------------------------------

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        for camera in self.cameras.values():
            camera.start()
        response.success = True
        response.message = "started " + ", ".join(f.value for f in self.cameras)
        return response

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        for camera in self.cameras.values():
            camera.stop()
        response.success = True
        response.message = "stopped " + ", ".join(f.value for f in self.cameras)
        return response

    def _on_calibrate(
        self, request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        if not self._calibrating.acquire(blocking=False):
            response.success, response.message = False, "a calibration is already running"
            return response
        try:
            response.success, response.message = self._calibrate()
        except CavsError as exc:
            response.success, response.message = False, str(exc)
        finally:
            self._calibrating.release()
        return response

    def _calibrate(self) -> tuple[bool, str]:
        """Take the next frames of every camera and store each SC reference; (success, text)."""
        opts = self.options
        count = opts.calibration_frames
        collections = {f: _Collection(count) for f in self.streams}
        for f, stream in self.streams.items():
            stream.collection = collections[f]
        timeout = count / opts.rate_hz + _CALIBRATION_MARGIN_S
        try:
            for collection in collections.values():
                collection.done.wait(timeout)
        finally:
            for stream in self.streams.values():
                stream.collection = None
        short = [
            f"{f.value} camera delivered {len(c.frames)} of {count} frames in {timeout:g} s"
            for f, c in collections.items()
            if not c.done.is_set()
        ]
        if short:
            return False, "calibration failed: " + "; ".join(short)
        d_sc_mm = CavsGeometry().d_sc_mm
        records = {
            f: calibrate(f.value, c.frames, self.streams[f].sensor.detector, d_sc_mm)
            for f, c in collections.items()
        }
        files: dict[str, str | None] = {}
        for f, record in records.items():
            stream = self.streams[f]
            path = None
            if opts.calibration_dir is not None:
                path = save_calibration(record, opts.calibration_dir / f"{f.value}.yaml")
            stream.sensor = FingertipSensor.from_record(record, stream.sensor.contact_r)
            stream.record_file = path
            files[f.value] = None if path is None else str(path)
        self.session.logger.info(
            "calibrated: "
            + ", ".join(f"{f.value} {r.sc_area_px:.1f} px" for f, r in records.items())
        )
        answer = {
            "reference_px": {f.value: r.sc_area_px for f, r in records.items()},
            "d_sc_mm": d_sc_mm,
            "files": files,
        }
        return True, json.dumps(answer)

    # -- diagnostics (executor thread) ------------------------------------------------

    def publish_diagnostics(self) -> None:
        """Publish one DiagnosticArray (timer callback)."""
        now = self.clock.now()
        msg = DiagnosticArray()
        msg.header.stamp = time_to_msg(now)
        msg.status = [self._camera_status(f, now) for f in self.cameras]
        self._diagnostics_pub.publish(msg)

    def _camera_status(self, finger: Finger, now: float) -> DiagnosticStatus:
        status = self.cameras[finger].status()
        stream = self.streams[finger]
        level, message = _level(status, now, self._reported[finger], self._stale_after_s)
        self._reported[finger] = (status.rejected, status.callback_errors)
        age = now - status.newest_stamp if status.accepted else math.inf
        reference = stream.sensor.sc_area_px
        values = [
            _value("source", status.source),
            _value("state", status.state.value),
            _value("problem", status.problem),
            _value("size", f"{self.options.width}x{self.options.height}"),
            _value("encoding", status.encoding or "-"),
            _value("frames_captured", status.captured),
            _value("frames_accepted", status.accepted),
            _value("frames_rejected", status.rejected),
            _value("last_rejection", status.last_rejection),
            _value("callback_errors", status.callback_errors),
            _value("last_callback_error", status.last_callback_error),
            _value("reconnects", status.reconnects),
            _value("rate_hz", status.rate_hz),
            _value("frame_age_s", age),
            _value("images_published", stream.images_published),
            _value("sc_area_px", reference if reference is not None else "uncalibrated"),
            _value("calibration_file", stream.record_file or "-"),
        ]
        return DiagnosticStatus(
            level=level,
            name=f"{self.config.camera_node.node_name}: {finger.value} fingertip camera",
            message=message,
            hardware_id=status.source,
            values=values,
        )


def _level(
    status: CameraStatus, now: float, reported: tuple[int, int], stale_after_s: float
) -> tuple[bytes, str]:
    """The diagnostic level and message of a camera, given the counts last reported."""
    state = status.state
    if state is CameraState.STOPPED:
        return DiagnosticStatus.OK, "stopped (the stop service)"
    if state is CameraState.LOST:
        return DiagnosticStatus.ERROR, status.problem
    if state is CameraState.ENDED:
        return DiagnosticStatus.STALE, status.problem
    age = now - status.newest_stamp if status.accepted else math.inf
    stale = age > stale_after_s
    rejected = status.rejected - reported[0]
    if rejected and stale:
        return DiagnosticStatus.ERROR, f"every frame rejected: {status.last_rejection}"
    if rejected:
        return DiagnosticStatus.WARN, f"{rejected} frames rejected: {status.last_rejection}"
    if status.callback_errors > reported[1]:
        return DiagnosticStatus.ERROR, f"publishing failed: {status.last_callback_error}"
    if state is CameraState.OPENING:
        return DiagnosticStatus.WARN, "opening"
    if stale:
        return DiagnosticStatus.STALE, (
            "no frame yet" if not status.accepted else f"newest frame {age:.2f} s old"
        )
    return DiagnosticStatus.OK, "ok"


def options_from_args(args: argparse.Namespace) -> CameraNodeOptions:
    """The :class:`CameraNodeOptions` of parsed ``camera-node`` arguments.

    The numbers were checked by the parser's types (see ``add_camera_node_arguments``).

    Raises:
        ConfigError: For a bad config file or no camera.
    """
    config = load_config(args.config)
    width, height = args.size
    sources = {f: getattr(args, f.value) for f in FINGERS if getattr(args, f.value) is not None}
    return CameraNodeOptions(
        config=config,
        sources=sources,
        width=width,
        height=height,
        rate_hz=args.rate if args.rate is not None else config.camera_rate_hz,
        images=args.images,
        image_rate_hz=args.image_rate,
        fourcc=args.fourcc,
        loop=args.loop,
        calibration_dir=Path(args.calibration_dir) if args.calibration_dir else None,
        calibration_frames=(
            args.calibration_frames
            if args.calibration_frames is not None
            else config.camera_node.calibration_frames
        ),
        duration_s=args.duration,
    )


def run_camera_node(options: CameraNodeOptions) -> int:
    """Run camera-node until SIGINT or SIGTERM (or the duration); 0 on a clean end.

    Raises:
        CalibrationError: For a refused calibration record.
    """
    with stop_on_signals() as stop:
        node = CameraNode(options)
        try:
            node.begin()
            stop.wait(options.duration_s)
        finally:
            node.close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cavs_tasks.nodes.camera_node [options]``."""
    from cavs_tasks.nodes.commands import add_camera_node_arguments

    return node_main(
        "cavs-tasks camera-node",
        SUMMARY,
        add_camera_node_arguments,
        lambda args: run_camera_node(options_from_args(args)),
        argv,
    )


if __name__ == "__main__":
    sys.exit(main())
