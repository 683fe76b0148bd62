"""Pure conversions between ROS 2 messages and the types of :mod:`cavs_tasks.drivers.base`.

No node, no executor, no clock: every function maps a message to Python values or
back, and validates what it reads. The message types are the standard ones of the
topic table in ``DESIGN.md`` (sensor_msgs, geometry_msgs, std_msgs,
trajectory_msgs, builtin_interfaces); cv_bridge is not used.

Images: :func:`image_from_msg` returns an H x W x 3 uint8 BGR array, the layout
of :class:`~cavs_tasks.drivers.base.Frame`. For ``bgr8`` it is a read-only *view*
of the message buffer (``np.frombuffer`` plus a reshape, row padding included);
``rgb8`` and ``mono8`` need one conversion pass and return a new array. For
subscriptions created with ``raw=True``, :func:`image_from_cdr` reads the
serialized bytes directly (no Python message is built), and :func:`image_to_cdr`
serializes a frame in one copy of its pixels, to publish as bytes.
:func:`jpeg_to_msg` and :func:`jpeg_from_msg` are the ``sensor_msgs/CompressedImage``
(format ``jpeg``) of a frame and back; :func:`camera_info_to_msg` is the
``sensor_msgs/CameraInfo`` sent with each image.

The red area measured at a camera (``cavs-tasks camera-node``) travels as a
``geometry_msgs/Vector3Stamped`` (:func:`red_area_to_msg`, :func:`red_area_from_msg`):
``vector.x`` = r_img (eq. (11), a fraction), ``vector.y`` = the red area (px),
``vector.z`` = the SC reference area it was divided by (px); x and z are NaN
before the camera is calibrated. ``header.stamp`` is the frame's capture time and
``header.frame_id`` the camera's frame.

Errors: a malformed image raises :class:`~cavs_tasks.errors.FrameError`; any other
message that cannot be read (missing joints, wrong array length, non-finite value)
raises :class:`~cavs_tasks.errors.DriverError`; a finger command that is not a
finite position raises :class:`~cavs_tasks.errors.SafetyLimitError`. Each names
the message field at fault.
"""

from __future__ import annotations

import array
import math
import struct
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple, cast

import cv2
import numpy as np
import numpy.typing as npt
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Pose as PoseMsg
from geometry_msgs.msg import PoseStamped, Transform, Vector3, Vector3Stamped, WrenchStamped
from sensor_msgs.msg import CameraInfo, CompressedImage, Image, JointState
from std_msgs.msg import Float64MultiArray, Header
from trajectory_msgs.msg import (
    JointTrajectory,
    JointTrajectoryPoint,
    MultiDOFJointTrajectory,
    MultiDOFJointTrajectoryPoint,
)

from cavs_tasks.drivers.base import FINGERS, Finger, Frame, Pose, Wrench
from cavs_tasks.errors import DriverError, FrameError, SafetyLimitError

__all__ = [
    "IMAGE_ENCODINGS",
    "CartesianTrajectory",
    "RedArea",
    "StampedImage",
    "StampedPose",
    "TrajectoryPoint",
    "camera_info_to_msg",
    "cartesian_trajectory_from_msg",
    "cartesian_trajectory_to_msg",
    "duration_from_msg",
    "duration_to_msg",
    "finger_command_from_msg",
    "finger_command_to_msg",
    "frame_from_msg",
    "image_from_cdr",
    "image_from_msg",
    "image_to_cdr",
    "image_to_msg",
    "joint_positions_from_msg",
    "joint_state_to_msg",
    "joint_trajectory_from_msg",
    "joint_trajectory_to_msg",
    "jpeg_from_msg",
    "jpeg_to_msg",
    "pose_from_msg",
    "pose_stamped_from_msg",
    "pose_stamped_to_msg",
    "pose_to_msg",
    "red_area_from_msg",
    "red_area_to_msg",
    "time_from_msg",
    "time_to_msg",
    "wrench_from_msg",
    "wrench_to_msg",
]

#: The sensor_msgs/Image encodings read and written here, with their channel count.
_CHANNELS: dict[str, int] = {"bgr8": 3, "rgb8": 3, "mono8": 1}
IMAGE_ENCODINGS: tuple[str, ...] = tuple(_CHANNELS)

_NS_PER_S = 1_000_000_000
#: builtin_interfaces/Time.sec is an int32.
_MAX_SEC = 2**31 - 1

ImageArray = npt.NDArray[np.uint8]


class StampedPose(NamedTuple):
    """A pose with the header of the message it came in."""

    pose: Pose
    """The pose, m and unit quaternion (x, y, z, w)."""
    stamp: float
    """Header stamp, s."""
    frame_id: str
    """The frame the pose is expressed in (the robot base)."""


class TrajectoryPoint(NamedTuple):
    """One point of a joint trajectory."""

    positions: tuple[float, ...]
    """Joint positions, rad, in the order of the trajectory's joint names."""
    time_from_start: float
    """When the point is to be reached, s after the trajectory starts."""


# --- time -----------------------------------------------------------------------------


def _split_seconds(seconds: float, field: str) -> tuple[int, int]:
    """Split non-negative seconds into (sec, nanosec) with nanosec in [0, 1e9)."""
    if not (math.isfinite(seconds) and 0.0 <= seconds <= _MAX_SEC):
        raise DriverError(field, f"a finite time in [0, {_MAX_SEC}] s", seconds)
    sec = math.floor(seconds)
    nanosec = round((seconds - sec) * _NS_PER_S)
    if nanosec >= _NS_PER_S:  # rounding carried into the next second
        sec, nanosec = sec + 1, nanosec - _NS_PER_S
    return sec, nanosec


def time_to_msg(seconds: float) -> Time:
    """A builtin_interfaces/Time from seconds (rounded to the nearest nanosecond).

    Raises:
        DriverError: If ``seconds`` is negative, not finite or beyond int32 seconds.
    """
    sec, nanosec = _split_seconds(seconds, "builtin_interfaces/Time")
    return Time(sec=sec, nanosec=nanosec)


def time_from_msg(msg: Time) -> float:
    """Seconds from a builtin_interfaces/Time (float: sub-microsecond near the epoch)."""
    return float(msg.sec) + float(msg.nanosec) / _NS_PER_S


def duration_to_msg(seconds: float) -> Duration:
    """A builtin_interfaces/Duration from non-negative seconds.

    Raises:
        DriverError: If ``seconds`` is negative, not finite or beyond int32 seconds.
    """
    sec, nanosec = _split_seconds(seconds, "builtin_interfaces/Duration")
    return Duration(sec=sec, nanosec=nanosec)


def duration_from_msg(msg: Duration) -> float:
    """Seconds from a builtin_interfaces/Duration."""
    return float(msg.sec) + float(msg.nanosec) / _NS_PER_S


def _frame_id(frame_id: str) -> str:
    if "\x00" in frame_id:
        raise DriverError("header.frame_id", "a frame name without NUL characters", frame_id)
    return frame_id


def _header(stamp: float, frame_id: str) -> Header:
    return Header(stamp=time_to_msg(stamp), frame_id=_frame_id(frame_id))


# --- images ---------------------------------------------------------------------------


def _bgr_pixels(
    encoding: str, height: int, width: int, step: int, data: Any, *, copy: bool
) -> ImageArray:
    """Validate an image's layout and return its pixels as H x W x 3 BGR (see below)."""
    channels = _CHANNELS.get(encoding)
    if channels is None:
        raise FrameError("image.encoding", f"one of {list(IMAGE_ENCODINGS)}", encoding)
    if height <= 0:
        raise FrameError("image.height", "a positive number of rows", height)
    if width <= 0:
        raise FrameError("image.width", "a positive number of columns", width)
    row_bytes = width * channels
    if step < row_bytes:
        raise FrameError("image.step", f"at least width * {channels} = {row_bytes} bytes", step)
    buffer = np.frombuffer(data, dtype=np.uint8)
    if buffer.size != height * step:
        raise FrameError("image.data", f"height * step = {height * step} bytes", buffer.size)
    rows = buffer.reshape(height, step)[:, :row_bytes]
    if encoding == "bgr8":
        view = rows.reshape(height, width, 3)
        if copy:
            return view.copy()
        view.flags.writeable = False
        return view
    if encoding == "rgb8":
        return cast(ImageArray, cv2.cvtColor(rows.reshape(height, width, 3), cv2.COLOR_RGB2BGR))
    return cast(ImageArray, cv2.cvtColor(rows.reshape(height, width), cv2.COLOR_GRAY2BGR))


def image_from_msg(msg: Image, *, copy: bool = False) -> ImageArray:
    """The pixels of a sensor_msgs/Image as an H x W x 3 uint8 BGR array.

    ``bgr8`` without ``copy`` costs no copy: the result is a read-only view of
    ``msg.data`` (rows may be strided when ``step`` pads them, which OpenCV and
    numpy accept). ``rgb8`` is reordered and ``mono8`` replicated into three
    channels, each in one pass into a new, writable array.

    Args:
        msg: The image. ``step`` (bytes per row) may exceed ``width * channels``.
        copy: Return an owned, writable, C-contiguous array in every case.

    Returns:
        The image, H x W x 3, uint8, BGR.

    Raises:
        FrameError: If the encoding is not one of :data:`IMAGE_ENCODINGS`, the
            height or width is zero, ``step`` is shorter than a row, or the
            length of ``data`` is not ``height * step``.
    """
    return _bgr_pixels(
        str(msg.encoding), int(msg.height), int(msg.width), int(msg.step), msg.data, copy=copy
    )


class StampedImage(NamedTuple):
    """An image read from serialized bytes, with its header."""

    image: ImageArray
    """H x W x 3 uint8 BGR, as :func:`image_from_msg` returns it."""
    stamp: float
    """Header stamp, s."""
    stamp_ns: int
    """The same stamp in integer nanoseconds (exact)."""
    frame_id: str
    """Header frame."""


#: CDR encapsulation identifiers (XCDR1, plain): big- and little-endian.
_CDR_BYTE_ORDER = {b"\x00\x00": ">", b"\x00\x01": "<"}


class _CdrReader:
    """Reads XCDR1 primitives; alignment counts from the end of the 4-byte encapsulation."""

    def __init__(self, data: memoryview) -> None:
        self.data = data
        order = _CDR_BYTE_ORDER.get(bytes(data[:2]))
        if order is None:
            raise FrameError(
                "image.cdr", "plain CDR encapsulation (00 00 or 00 01)", bytes(data[:4])
            )
        self.order: str = order
        self.pos = 4

    def _take(self, size: int, align: int, what: str) -> int:
        self.pos += (-(self.pos - 4)) % align
        start = self.pos
        self.pos += size
        if self.pos > len(self.data):
            raise FrameError(f"image.cdr.{what}", f"{size} more bytes", len(self.data) - start)
        return start

    def uint32(self, what: str) -> int:
        start = self._take(4, 4, what)
        value: int = struct.unpack_from(self.order + "I", self.data, start)[0]
        return value

    def int32(self, what: str) -> int:
        start = self._take(4, 4, what)
        value: int = struct.unpack_from(self.order + "i", self.data, start)[0]
        return value

    def octet(self, what: str) -> int:
        return int(self.data[self._take(1, 1, what)])

    def string(self, what: str) -> str:
        length = self.uint32(what)  # includes the terminating NUL
        start = self._take(length, 1, what)
        return bytes(self.data[start : start + max(length - 1, 0)]).decode("utf-8")

    def octets(self, what: str) -> memoryview:
        length = self.uint32(what)
        start = self._take(length, 1, what)
        return self.data[start : start + length]


def image_from_cdr(data: bytes | memoryview, *, copy: bool = False) -> StampedImage:
    """An image from the serialized (CDR) bytes of a sensor_msgs/Image.

    For a subscription created with ``raw=True``: it skips building the Python
    message (which copies the pixels twice), and ``bgr8`` pixels come back as a
    read-only view of ``data``. Otherwise as :func:`image_from_msg`.

    Args:
        data: The serialized message, with its 4-byte CDR encapsulation header.
        copy: Return an owned, writable, C-contiguous array in every case.

    Raises:
        FrameError: If the bytes are not plain CDR, end early, or describe a
            malformed image (as :func:`image_from_msg`).
    """
    reader = _CdrReader(memoryview(data).cast("B"))
    sec = reader.int32("header.stamp.sec")
    nanosec = reader.uint32("header.stamp.nanosec")
    frame_id = reader.string("header.frame_id")
    height = reader.uint32("height")
    width = reader.uint32("width")
    encoding = reader.string("encoding")
    reader.octet("is_bigendian")  # 8-bit encodings only: byte order does not matter
    step = reader.uint32("step")
    pixels = reader.octets("data")
    image = _bgr_pixels(encoding, height, width, step, pixels, copy=copy)
    stamp_ns = sec * _NS_PER_S + nanosec
    return StampedImage(image, sec + nanosec / _NS_PER_S, stamp_ns, frame_id)


def _outgoing_pixels(image: npt.NDArray[Any], encoding: str) -> ImageArray:
    """Check an image to send and return its pixels, C-contiguous, in ``encoding`` order."""
    if encoding not in _CHANNELS:
        raise FrameError("image.encoding", f"one of {list(IMAGE_ENCODINGS)}", encoding)
    if image.dtype != np.uint8:
        raise FrameError("image.dtype", "uint8", str(image.dtype))
    if encoding == "mono8":
        if image.ndim != 2:
            raise FrameError("image.shape", "H x W for mono8", image.shape)
        pixels = image
    else:
        if image.ndim != 3 or image.shape[2] != 3:
            raise FrameError("image.shape", f"H x W x 3 for {encoding}", image.shape)
        pixels = image[:, :, ::-1] if encoding == "rgb8" else image
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise FrameError("image.shape", "at least one row and one column", image.shape)
    return np.ascontiguousarray(pixels)


def image_to_msg(
    image: npt.NDArray[Any], stamp: float, frame_id: str, encoding: str = "bgr8"
) -> Image:
    """A sensor_msgs/Image (no row padding) from a numpy image.

    Args:
        image: H x W x 3 uint8 BGR for ``bgr8`` and ``rgb8`` (reordered to RGB);
            H x W uint8 for ``mono8``.
        stamp: Header stamp, s.
        frame_id: Header frame (the camera's optical frame).
        encoding: One of :data:`IMAGE_ENCODINGS`.

    Returns:
        The message; its ``data`` is one copy of the pixels.

    Raises:
        FrameError: If the encoding is unknown, or the array's dtype or shape
            does not fit it, or it is empty.
        DriverError: If the stamp cannot be a ROS time or the frame id holds a NUL.
    """
    pixels = _outgoing_pixels(image, encoding)
    data = array.array("B")
    data.frombytes(pixels.data)
    msg = Image()
    msg.header = _header(stamp, frame_id)
    msg.height, msg.width = int(image.shape[0]), int(image.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = msg.width * _CHANNELS[encoding]
    # An array.array('B') is taken as is; a bytes object would be checked per byte.
    msg.data = data
    return msg


class _CdrWriter:
    """Writes little-endian XCDR1; alignment counts from the end of the encapsulation."""

    def __init__(self) -> None:
        self.parts: list[bytes | memoryview] = [b"\x00\x01\x00\x00"]
        self.offset = 0

    def _put(self, chunk: bytes | memoryview, align: int) -> None:
        pad = (-self.offset) % align
        if pad:
            self.parts.append(b"\x00" * pad)
        self.parts.append(chunk)
        self.offset += pad + len(chunk)

    def uint32(self, value: int) -> None:
        self._put(struct.pack("<I", value), 4)

    def int32(self, value: int) -> None:
        self._put(struct.pack("<i", value), 4)

    def octet(self, value: int) -> None:
        self._put(bytes((value,)), 1)

    def string(self, text: str) -> None:
        raw = text.encode("utf-8") + b"\x00"
        self.uint32(len(raw))
        self._put(raw, 1)

    def octets(self, data: memoryview) -> None:
        self.uint32(data.nbytes)
        self._put(data, 1)

    def getvalue(self) -> bytes:
        return b"".join(self.parts)


def image_to_cdr(
    image: npt.NDArray[Any], stamp: float, frame_id: str, encoding: str = "bgr8"
) -> bytes:
    """The serialized (little-endian plain CDR) sensor_msgs/Image of a numpy image.

    The bytes rclpy would serialize :func:`image_to_msg`'s message to (up to
    padding bytes, which are zero here), built with one copy of the pixels
    instead of three: publish them with ``publisher.publish(data)`` on an Image
    topic. Arguments and errors as :func:`image_to_msg`.
    """
    pixels = _outgoing_pixels(image, encoding)
    stamp_msg = time_to_msg(stamp)
    out = _CdrWriter()
    out.int32(stamp_msg.sec)
    out.uint32(stamp_msg.nanosec)
    out.string(_frame_id(frame_id))
    out.uint32(int(image.shape[0]))
    out.uint32(int(image.shape[1]))
    out.string(encoding)
    out.octet(0)  # is_bigendian
    out.uint32(int(image.shape[1]) * _CHANNELS[encoding])
    out.octets(pixels.data.cast("B"))
    return out.getvalue()


def frame_from_msg(msg: Image, seq: int, *, copy: bool = False) -> Frame:
    """A :class:`~cavs_tasks.drivers.base.Frame` from an image message.

    Args:
        msg: The image; its header stamp becomes the frame stamp.
        seq: The frame counter the caller keeps for this camera.
        copy: As in :func:`image_from_msg`.

    Raises:
        FrameError: As :func:`image_from_msg`.
    """
    return Frame(
        image=image_from_msg(msg, copy=copy), stamp=time_from_msg(msg.header.stamp), seq=seq
    )


def jpeg_to_msg(
    image: npt.NDArray[Any], stamp: float, frame_id: str, quality: int = 80
) -> CompressedImage:
    """A sensor_msgs/CompressedImage (format ``jpeg``) of an H x W x 3 uint8 BGR frame.

    Args:
        image: The frame.
        stamp: Header stamp, s.
        frame_id: Header frame.
        quality: JPEG quality, 1-100 (OpenCV's libjpeg).

    Raises:
        FrameError: If the array is not a non-empty H x W x 3 uint8 image or does not encode.
        DriverError: If the stamp cannot be a ROS time or the frame id holds a NUL.
    """
    pixels = _outgoing_pixels(image, "bgr8")
    ok, buffer = cv2.imencode(".jpg", pixels, [int(cv2.IMWRITE_JPEG_QUALITY), int(quality)])
    if not ok:
        raise FrameError("compressed_image.data", "a frame JPEG can encode", image.shape)
    msg = CompressedImage(header=_header(stamp, frame_id), format="jpeg")
    data = array.array("B")
    data.frombytes(buffer.tobytes())
    msg.data = data
    return msg


def jpeg_from_msg(msg: CompressedImage) -> ImageArray:
    """The H x W x 3 uint8 BGR pixels of a JPEG sensor_msgs/CompressedImage.

    Raises:
        FrameError: If the format is not JPEG or the data does not decode.
    """
    fmt = str(msg.format)
    if "jpeg" not in fmt and "jpg" not in fmt:
        raise FrameError("compressed_image.format", "jpeg", fmt)
    decoded = cv2.imdecode(np.frombuffer(msg.data, dtype=np.uint8), cv2.IMREAD_COLOR)
    if decoded is None:
        raise FrameError("compressed_image.data", "JPEG bytes", len(msg.data))
    return cast(ImageArray, decoded)


def camera_info_to_msg(width: int, height: int, stamp: float, frame_id: str) -> CameraInfo:
    """The sensor_msgs/CameraInfo of an uncalibrated camera: its size, stamp and frame.

    The intrinsics are left zero, which ROS reads as "uncalibrated": a
    fingertip camera sees the red area, not geometry (eq. (11) has no focal length).

    Raises:
        DriverError: If a size is not positive, the stamp cannot be a ROS time or the
            frame id holds a NUL.
    """
    if width < 1 or height < 1:
        raise DriverError("camera_info.width/height", "a positive size in px", (width, height))
    return CameraInfo(header=_header(stamp, frame_id), width=int(width), height=int(height))


class RedArea(NamedTuple):
    """The red area of one frame, measured at the camera (see the module docstring)."""

    r_img: float
    """Red area over the SC reference, a fraction (eq. (11)); NaN before calibration."""
    red_area_px: float
    """The red area, px."""
    sc_area_px: float
    """The SC reference area, px; NaN before calibration."""
    stamp: float
    """Capture time of the frame, s."""
    frame_id: str
    """The camera's frame."""

    @classmethod
    def measured(
        cls, red_area_px: float, sc_area_px: float | None, stamp: float, frame_id: str
    ) -> RedArea:
        """A frame's red area (px) and its r_img over ``sc_area_px`` (None: uncalibrated)."""
        if sc_area_px is None:
            return cls(math.nan, red_area_px, math.nan, stamp, frame_id)
        return cls(red_area_px / sc_area_px, red_area_px, sc_area_px, stamp, frame_id)


def red_area_to_msg(reading: RedArea) -> Vector3Stamped:
    """The geometry_msgs/Vector3Stamped of a red-area reading (x r_img, y area, z SC area).

    Raises:
        DriverError: If the area is not finite and >= 0, r_img or the SC area is
            infinite or negative, the stamp cannot be a ROS time or the frame id holds a NUL.
    """
    if not (math.isfinite(reading.red_area_px) and reading.red_area_px >= 0):
        raise DriverError("red_area.vector.y", "a finite red area >= 0 px", reading.red_area_px)
    for field, value in (("x", reading.r_img), ("z", reading.sc_area_px)):
        if math.isinf(value) or value < 0:
            raise DriverError(f"red_area.vector.{field}", "a value >= 0, or NaN", value)
    msg = Vector3Stamped(header=_header(reading.stamp, reading.frame_id))
    msg.vector = Vector3(x=reading.r_img, y=reading.red_area_px, z=reading.sc_area_px)
    return msg


def red_area_from_msg(msg: Vector3Stamped) -> RedArea:
    """The reading of :func:`red_area_to_msg`'s message.

    Raises:
        DriverError: If the red area is not finite and >= 0.
    """
    v = msg.vector
    area = float(v.y)
    if not (math.isfinite(area) and area >= 0):
        raise DriverError("red_area.vector.y", "a finite red area >= 0 px", area)
    return RedArea(
        float(v.x), area, float(v.z), time_from_msg(msg.header.stamp), str(msg.header.frame_id)
    )


# --- poses ----------------------------------------------------------------------------


def pose_to_msg(pose: Pose) -> PoseMsg:
    """A geometry_msgs/Pose from a :class:`~cavs_tasks.drivers.base.Pose`."""
    msg = PoseMsg()
    msg.position.x, msg.position.y, msg.position.z = pose.position
    q = pose.orientation
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = q
    return msg


def pose_from_msg(msg: PoseMsg) -> Pose:
    """A :class:`~cavs_tasks.drivers.base.Pose` from a geometry_msgs/Pose.

    Raises:
        ConfigError: If a coordinate is not finite or the quaternion is zero
            (from :class:`~cavs_tasks.drivers.base.Pose`).
    """
    p, q = msg.position, msg.orientation
    return Pose(position=(p.x, p.y, p.z), orientation=(q.x, q.y, q.z, q.w))


def pose_stamped_to_msg(pose: Pose, stamp: float, frame_id: str) -> PoseStamped:
    """A geometry_msgs/PoseStamped (``frame_id`` is the robot base frame).

    Raises:
        DriverError: If the stamp cannot be a ROS time.
    """
    return PoseStamped(header=_header(stamp, frame_id), pose=pose_to_msg(pose))


def pose_stamped_from_msg(msg: PoseStamped) -> StampedPose:
    """The pose, stamp (s) and frame of a geometry_msgs/PoseStamped.

    Raises:
        ConfigError: As :func:`pose_from_msg`.
    """
    return StampedPose(
        pose_from_msg(msg.pose), time_from_msg(msg.header.stamp), str(msg.header.frame_id)
    )


# --- wrench ---------------------------------------------------------------------------


def wrench_to_msg(wrench: Wrench, frame_id: str) -> WrenchStamped:
    """A geometry_msgs/WrenchStamped of a wrist reading (N, N m; ``frame_id`` the base frame).

    Raises:
        DriverError: If the stamp cannot be a ROS time.
    """
    msg = WrenchStamped(header=_header(wrench.stamp, frame_id))
    msg.wrench.force = Vector3(x=wrench.force[0], y=wrench.force[1], z=wrench.force[2])
    msg.wrench.torque = Vector3(x=wrench.torque[0], y=wrench.torque[1], z=wrench.torque[2])
    return msg


def wrench_from_msg(msg: WrenchStamped) -> Wrench:
    """The reading of a geometry_msgs/WrenchStamped: force (N), torque (N m), stamp (s).

    Raises:
        DriverError: If a component is not finite.
    """
    f, t = msg.wrench.force, msg.wrench.torque
    force = (float(f.x), float(f.y), float(f.z))
    torque = (float(t.x), float(t.y), float(t.z))
    if not all(math.isfinite(v) for v in (*force, *torque)):
        raise DriverError("wrench", "finite force and torque components", (force, torque))
    return Wrench(force, torque, time_from_msg(msg.header.stamp))


# --- joints ---------------------------------------------------------------------------


def joint_positions_from_msg(msg: JointState, names: Sequence[str]) -> dict[str, float]:
    """The positions of the joints ``names`` from a sensor_msgs/JointState.

    The message may list more joints, in any order; those are ignored.

    Args:
        msg: The joint state.
        names: The joints wanted.

    Returns:
        ``{name: position}`` in the order of ``names``; rad (or m for prismatic joints).

    Raises:
        DriverError: If a wanted joint is missing, ``position`` is shorter than
            ``name``, or a wanted position is not finite.
    """
    listed = list(msg.name)
    if len(msg.position) < len(listed):
        raise DriverError(
            "joint_state.position", f"one position per name ({len(listed)})", len(msg.position)
        )
    index = {name: i for i, name in enumerate(listed)}
    missing = [name for name in names if name not in index]
    if missing:
        raise DriverError(
            "joint_state.name", f"joints {list(names)}", listed, detail=f"missing {missing}"
        )
    positions = {name: float(msg.position[index[name]]) for name in names}
    bad = {name: value for name, value in positions.items() if not math.isfinite(value)}
    if bad:
        raise DriverError("joint_state.position", "finite positions", bad)
    return positions


def joint_state_to_msg(
    positions: Mapping[str, float],
    stamp: float,
    velocities: Mapping[str, float] | None = None,
) -> JointState:
    """A sensor_msgs/JointState with the joints in the mapping's order.

    Args:
        positions: ``{name: position}``, rad (or m).
        stamp: Header stamp, s.
        velocities: Optional ``{name: velocity}`` with the same names, rad/s (m/s).

    Raises:
        DriverError: If a value is not finite, the velocity names differ from the
            position names, or the stamp cannot be a ROS time.
    """
    names = list(positions)
    values = [float(positions[name]) for name in names]
    if not all(math.isfinite(v) for v in values):
        raise DriverError("joint_state.position", "finite positions", dict(positions))
    msg = JointState(header=_header(stamp, ""))
    msg.name = names
    msg.position = values
    if velocities is not None:
        if set(velocities) != set(names):
            raise DriverError("joint_state.velocity", f"velocities for {names}", list(velocities))
        speeds = [float(velocities[name]) for name in names]
        if not all(math.isfinite(v) for v in speeds):
            raise DriverError("joint_state.velocity", "finite velocities", dict(velocities))
        msg.velocity = speeds
    return msg


def joint_trajectory_to_msg(
    names: Sequence[str], points: Sequence[TrajectoryPoint], stamp: float = 0.0
) -> JointTrajectory:
    """A trajectory_msgs/JointTrajectory (stamp 0 means "start on receipt").

    Args:
        names: Joint names, in the order of each point's positions.
        points: Points with strictly increasing ``time_from_start``, s.
        stamp: Header stamp, s.

    Raises:
        DriverError: If there are no points, a point's length differs from
            ``names``, a position is not finite, or the times do not increase.
    """
    if not points:
        raise DriverError("joint_trajectory.points", "at least one point", 0)
    msg = JointTrajectory(header=_header(stamp, ""))
    msg.joint_names = list(names)
    last = -math.inf
    for i, point in enumerate(points):
        if len(point.positions) != len(names):
            raise DriverError(
                f"joint_trajectory.points[{i}].positions",
                f"{len(names)} positions",
                len(point.positions),
            )
        if not all(math.isfinite(v) for v in point.positions):
            raise DriverError(
                f"joint_trajectory.points[{i}].positions", "finite positions", point.positions
            )
        if not point.time_from_start > last:
            raise DriverError(
                f"joint_trajectory.points[{i}].time_from_start",
                f"a time after the previous point ({last} s)",
                point.time_from_start,
            )
        last = point.time_from_start
        msg.points.append(
            JointTrajectoryPoint(
                positions=[float(v) for v in point.positions],
                time_from_start=duration_to_msg(point.time_from_start),
            )
        )
    return msg


def joint_trajectory_from_msg(
    msg: JointTrajectory,
) -> tuple[tuple[str, ...], list[TrajectoryPoint]]:
    """The joint names and points of a trajectory_msgs/JointTrajectory.

    Raises:
        DriverError: If a point's length differs from the joint names.
    """
    names = tuple(str(n) for n in msg.joint_names)
    points = []
    for i, point in enumerate(msg.points):
        if len(point.positions) != len(names):
            raise DriverError(
                f"joint_trajectory.points[{i}].positions",
                f"{len(names)} positions",
                len(point.positions),
            )
        points.append(
            TrajectoryPoint(
                tuple(float(v) for v in point.positions), duration_from_msg(point.time_from_start)
            )
        )
    return names, points


# --- Cartesian trajectories (an operator step's announced motion) ----------------------


class CartesianTrajectory(NamedTuple):
    """Timed TCP poses in the base frame: what an operator step announces.

    No poses means "withdrawn" (the step ended).
    """

    poses: tuple[Pose, ...]
    times: tuple[float, ...]
    """Time from the start at which each pose is reached, s."""
    stamp: float
    """When it was announced, s (the announcement's identity)."""
    frame_id: str


def _increasing(field: str, times: Sequence[float]) -> None:
    last = 0.0
    for i, t in enumerate(times):
        if not (math.isfinite(t) and t > last):
            raise DriverError(f"{field}[{i}].time_from_start", f"a time after {last} s", t)
        last = t


def cartesian_trajectory_to_msg(
    trajectory: CartesianTrajectory, joint_name: str
) -> MultiDOFJointTrajectory:
    """A trajectory_msgs/MultiDOFJointTrajectory of one "joint" (the TCP) through the poses.

    Each point holds one transform (the pose in ``frame_id``) and its time from the start.

    Raises:
        DriverError: If the lengths differ or the times are not positive and increasing.
    """
    field = "operator_target.points"
    if len(trajectory.poses) != len(trajectory.times):
        raise DriverError(field, f"{len(trajectory.poses)} times", len(trajectory.times))
    _increasing(field, trajectory.times)
    msg = MultiDOFJointTrajectory(header=_header(trajectory.stamp, trajectory.frame_id))
    msg.joint_names = [joint_name]
    for pose, t in zip(trajectory.poses, trajectory.times, strict=True):
        transform = Transform()
        transform.translation.x, transform.translation.y, transform.translation.z = pose.position
        r = transform.rotation
        r.x, r.y, r.z, r.w = pose.orientation
        msg.points.append(
            MultiDOFJointTrajectoryPoint(transforms=[transform], time_from_start=duration_to_msg(t))
        )
    return msg


def cartesian_trajectory_from_msg(msg: MultiDOFJointTrajectory) -> CartesianTrajectory:
    """The poses, times, stamp and frame of :func:`cartesian_trajectory_to_msg`'s message.

    Raises:
        DriverError: For a point without exactly one transform, or times that are not
            positive and increasing.
        ConfigError: For a non-finite coordinate or a zero quaternion (from ``Pose``).
    """
    poses, times = [], []
    for i, point in enumerate(msg.points):
        if len(point.transforms) != 1:
            raise DriverError(
                f"operator_target.points[{i}].transforms",
                "one transform (the TCP)",
                len(point.transforms),
            )
        tr = point.transforms[0]
        v, q = tr.translation, tr.rotation
        poses.append(Pose(position=(v.x, v.y, v.z), orientation=(q.x, q.y, q.z, q.w)))
        times.append(duration_from_msg(point.time_from_start))
    _increasing("operator_target.points", times)
    return CartesianTrajectory(
        tuple(poses), tuple(times), time_from_msg(msg.header.stamp), str(msg.header.frame_id)
    )


# --- finger commands ------------------------------------------------------------------


def finger_command_to_msg(targets: Mapping[Finger, float]) -> Float64MultiArray:
    """A std_msgs/Float64MultiArray ``[left_m, right_m]`` of finger position targets.

    Args:
        targets: Absolute position of each finger, m (opening positive, eq. (12)).

    Raises:
        DriverError: If a finger is missing.
        SafetyLimitError: If a target is not finite. Limits are the gripper's
            business; this only refuses what no limit check could read.
    """
    missing = [str(f) for f in FINGERS if f not in targets]
    if missing:
        raise DriverError(
            "finger_command",
            "a target for each of left, right",
            dict(targets),
            detail=f"missing {missing}",
        )
    values = [float(targets[f]) for f in FINGERS]
    if not all(math.isfinite(v) for v in values):
        raise SafetyLimitError("finger_command", "finite finger positions in m", values)
    msg = Float64MultiArray()
    msg.data = array.array("d", values)
    return msg


def finger_command_from_msg(msg: Float64MultiArray) -> dict[Finger, float]:
    """The finger targets of a std_msgs/Float64MultiArray ``[left_m, right_m]``.

    Raises:
        DriverError: If ``data`` does not hold exactly two finite values.
    """
    values = [float(v) for v in msg.data]
    if len(values) != len(FINGERS):
        raise DriverError("finger_command.data", "[left_m, right_m]", values)
    if not all(math.isfinite(v) for v in values):
        raise DriverError("finger_command.data", "finite finger positions in m", values)
    return dict(zip(FINGERS, values, strict=True))
