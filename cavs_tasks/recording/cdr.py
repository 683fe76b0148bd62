"""CDR encoders (XCDR1, little endian) of the recorded ROS 2 messages, for their fixed layouts.

mcap-ros2-support encodes any ros2msg schema from its text, walking the
definition field by field in Python: 0.7-0.9 ms for a tree's
``DiagnosticArray`` or the scene's ``MarkerArray``, tens of microseconds for
a ``JointState``, which made the recording cost several times a simulated
run. These encoders write the same bytes for the types of :mod:`.msgdefs`
directly (same field order, alignment and encapsulation header as rosidl's
and mcap-ros2-support's), one ``struct`` call per field group. The
recording's test decodes every message of a run with mcap-ros2-support's own
decoder, which checks them against the schemas written in the file.

Alignment follows CDR: a primitive of size n is aligned to n bytes from the
start of the payload (after the 4-byte encapsulation header); strings are a
uint32 length (with the terminating NUL) and the bytes; sequences a uint32
count and the elements.
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = [
    "compressed_image",
    "diagnostic_array",
    "float64",
    "image",
    "joint_state",
    "marker_array",
    "pose_stamped",
    "string",
    "wrench_stamped",
]

#: Encapsulation header: CDR, little endian, no options.
_HEADER = b"\x00\x01\x00\x00"
_F64 = struct.Struct("<d")
_U32 = struct.Struct("<I")
_TIME = struct.Struct("<iI")
_F64X3 = struct.Struct("<3d")
_F64X4 = struct.Struct("<4d")
_F32X4 = struct.Struct("<4f")
_I32X3 = struct.Struct("<3i")


class _Buffer:
    """A CDR payload being written: a bytearray and the alignment offset."""

    __slots__ = ("data",)

    def __init__(self) -> None:
        self.data = bytearray(_HEADER)

    def align(self, n: int) -> None:
        pad = -(len(self.data) - 4) % n
        if pad:
            self.data += b"\x00" * pad

    def u8(self, value: int) -> None:
        self.data.append(value & 0xFF)

    def u32(self, value: int) -> None:
        self.align(4)
        self.data += _U32.pack(value)

    def pack(self, fmt: struct.Struct, align: int, *values: Any) -> None:
        self.align(align)
        self.data += fmt.pack(*values)

    def string(self, text: str) -> None:
        raw = text.encode()
        self.u32(len(raw) + 1)
        self.data += raw
        self.data.append(0)

    def octets(self, raw: bytes | bytearray | memoryview) -> None:
        self.u32(len(raw))
        self.data += raw

    def header(self, stamp_ns: int, frame_id: str) -> None:
        self.pack(_TIME, 4, stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000)
        self.string(frame_id)

    def bytes(self) -> bytes:
        return bytes(self.data)


def float64(value: float) -> bytes:
    """``std_msgs/Float64``."""
    return _HEADER + _F64.pack(value)


def string(text: str) -> bytes:
    """``std_msgs/String``."""
    b = _Buffer()
    b.string(text)
    return b.bytes()


def compressed_image(stamp_ns: int, frame_id: str, fmt: str, data: bytes) -> bytes:
    """``sensor_msgs/CompressedImage``."""
    b = _Buffer()
    b.header(stamp_ns, frame_id)
    b.string(fmt)
    b.octets(data)
    return b.bytes()


def image(
    stamp_ns: int, frame_id: str, height: int, width: int, encoding: str, step: int, data: bytes
) -> bytes:
    """``sensor_msgs/Image`` (little endian pixels)."""
    b = _Buffer()
    b.header(stamp_ns, frame_id)
    b.u32(height)
    b.u32(width)
    b.string(encoding)
    b.u8(0)
    b.u32(step)
    b.octets(data)
    return b.bytes()


def joint_state(
    stamp_ns: int, frame_id: str, names: Sequence[str], positions: Sequence[float]
) -> bytes:
    """``sensor_msgs/JointState`` with positions only (empty velocity and effort)."""
    b = _Buffer()
    b.header(stamp_ns, frame_id)
    b.u32(len(names))
    for name in names:
        b.string(name)
    b.u32(len(positions))
    b.pack(struct.Struct(f"<{len(positions)}d"), 8, *positions)
    b.u32(0)
    b.u32(0)
    return b.bytes()


def pose_stamped(
    stamp_ns: int,
    frame_id: str,
    position: Sequence[float],
    orientation: Sequence[float],
) -> bytes:
    """``geometry_msgs/PoseStamped``; ``orientation`` is (x, y, z, w)."""
    b = _Buffer()
    b.header(stamp_ns, frame_id)
    b.pack(_F64X3, 8, *position)
    b.pack(_F64X4, 8, *orientation)
    return b.bytes()


def vector3_stamped(stamp_ns: int, frame_id: str, vector: Sequence[float]) -> bytes:
    """``geometry_msgs/Vector3Stamped``."""
    b = _Buffer()
    b.header(stamp_ns, frame_id)
    b.pack(_F64X3, 8, *vector)
    return b.bytes()


def wrench_stamped(
    stamp_ns: int,
    frame_id: str,
    force: Sequence[float],
    torque: Sequence[float],
) -> bytes:
    """``geometry_msgs/WrenchStamped``: force (N) and torque (N m)."""
    b = _Buffer()
    b.header(stamp_ns, frame_id)
    b.pack(_F64X3, 8, *force)
    b.pack(_F64X3, 8, *torque)
    return b.bytes()


def diagnostic_array(stamp_ns: int, frame_id: str, statuses: Sequence[Mapping[str, Any]]) -> bytes:
    """``diagnostic_msgs/DiagnosticArray``.

    Args:
        stamp_ns: Header stamp, ns.
        frame_id: Header frame.
        statuses: Each with ``level`` (int), ``name``, ``message``,
            ``hardware_id`` (str) and ``values`` (a mapping of str to str).
    """
    b = _Buffer()
    b.header(stamp_ns, frame_id)
    b.u32(len(statuses))
    for s in statuses:
        b.u8(int(s["level"]))
        b.string(s["name"])
        b.string(s["message"])
        b.string(s["hardware_id"])
        values = s["values"]
        b.u32(len(values))
        for key, value in values.items():
            b.string(key)
            b.string(value)
    return b.bytes()


def marker_array(markers: Sequence[Mapping[str, Any]]) -> bytes:
    """``visualization_msgs/MarkerArray`` of ADD markers without textures, meshes or text.

    Args:
        markers: Each with ``stamp_ns``, ``frame_id``, ``ns``, ``id``,
            ``type``, ``position`` (x, y, z; identity orientation), ``scale``
            (x, y, z), ``rgba`` (floats 0-1) and optionally ``points``
            (a sequence of (x, y, z)).
    """
    b = _Buffer()
    b.u32(len(markers))
    for m in markers:
        b.header(m["stamp_ns"], m["frame_id"])
        b.string(m["ns"])
        b.pack(_I32X3, 4, m["id"], m["type"], 0)  # id, type, action ADD
        b.pack(_F64X3, 8, *m["position"])
        b.pack(_F64X4, 8, 0.0, 0.0, 0.0, 1.0)
        b.pack(_F64X3, 8, *m["scale"])
        b.pack(_F32X4, 4, *m["rgba"])
        b.pack(_TIME, 4, 0, 0)  # lifetime 0: forever
        b.u8(0)  # frame_locked
        points: Sequence[Sequence[float]] = m.get("points", ())
        b.u32(len(points))
        if points:
            flat = [c for p in points for c in p]
            b.pack(struct.Struct(f"<{len(flat)}d"), 8, *flat)
        b.u32(0)  # colors
        b.string("")  # texture_resource
        b.header(0, "")  # texture: header, format, data
        b.string("")
        b.u32(0)
        b.u32(0)  # uv_coordinates
        b.string("")  # text
        b.string("")  # mesh_resource
        b.string("")  # mesh_file.filename
        b.u32(0)  # mesh_file.data
        b.u8(0)  # mesh_use_embedded_materials
    return b.bytes()
