"""The recording's CDR encoders against mcap-ros2-support's; the recording's options."""

from __future__ import annotations

from typing import Any

import pytest
from mcap_ros2._dynamic import serialize_dynamic

from cavs_tasks.errors import ConfigError
from cavs_tasks.recording import RecordingOptions, cdr
from cavs_tasks.recording.msgdefs import MSGDEFS


def _reference(name: str, message: dict[str, Any]) -> bytes:
    """The bytes mcap-ros2-support's own encoder writes for ``message`` with the schema text."""
    encoded: bytes = serialize_dynamic(name, MSGDEFS[name])[name](message)
    return encoded


def _head(ns: int, frame_id: str) -> dict[str, Any]:
    return {"stamp": {"sec": ns // 10**9, "nanosec": ns % 10**9}, "frame_id": frame_id}


# Frame ids and strings of lengths 0-3 shift every later field's alignment.
@pytest.mark.parametrize("frame_id", ["", "b", "ba", "base"])
def test_each_encoder_writes_the_bytes_of_mcap_ros2_support(frame_id: str) -> None:
    ns = 12 * 10**9 + 345
    h = _head(ns, frame_id)
    cases = [
        ("std_msgs/Float64", {"data": 0.4}, cdr.float64(0.4)),
        ("std_msgs/String", {"data": frame_id + "é"}, cdr.string(frame_id + "é")),
        (
            "sensor_msgs/CompressedImage",
            {"header": h, "format": "jpeg", "data": b"abcde"},
            cdr.compressed_image(ns, frame_id, "jpeg", b"abcde"),
        ),
        (
            "sensor_msgs/Image",
            {"header": h, "height": 2, "width": 3, "encoding": "bgr8", "is_bigendian": 0,
             "step": 9, "data": bytes(range(18))},
            cdr.image(ns, frame_id, 2, 3, "bgr8", 9, bytes(range(18))),
        ),
        (
            "sensor_msgs/JointState",
            {"header": h, "name": ["a", "bb"], "position": [0.1, 0.2]},
            cdr.joint_state(ns, frame_id, ["a", "bb"], [0.1, 0.2]),
        ),
        (
            "geometry_msgs/PoseStamped",
            {"header": h, "pose": {"position": {"x": 1, "y": 2, "z": 3},
                                   "orientation": {"x": 0.1, "y": 0.2, "z": 0.3, "w": 0.9}}},
            cdr.pose_stamped(ns, frame_id, (1, 2, 3), (0.1, 0.2, 0.3, 0.9)),
        ),
        (
            "geometry_msgs/Vector3Stamped",
            {"header": h, "vector": {"x": 0.5, "y": 1234.0, "z": 2468.0}},
            cdr.vector3_stamped(ns, frame_id, (0.5, 1234.0, 2468.0)),
        ),
        (
            "diagnostic_msgs/DiagnosticArray",
            {"header": h, "status": [
                {"level": 1, "name": "n", "message": frame_id, "hardware_id": "X",
                 "values": [{"key": "status", "value": "RUNNING"}]},
                {"level": 3, "name": "node", "message": "", "hardware_id": "",
                 "values": []},
            ]},
            cdr.diagnostic_array(ns, frame_id, [
                {"level": 1, "name": "n", "message": frame_id, "hardware_id": "X",
                 "values": {"status": "RUNNING"}},
                {"level": 3, "name": "node", "message": "", "hardware_id": "", "values": {}},
            ]),
        ),
    ]  # fmt: skip
    marker = {
        "ns": "tube" + frame_id, "id": 3, "type": 4, "action": 0,
        "pose": {"position": {"x": 1, "y": 2, "z": 3},
                 "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
        "scale": {"x": 0.5, "y": 0, "z": 0}, "color": {"r": 0.5, "g": 0.25, "b": 1.0, "a": 1.0},
    }  # fmt: skip
    ours = {
        "stamp_ns": ns, "frame_id": frame_id, "ns": "tube" + frame_id, "id": 3, "type": 4,
        "position": (1, 2, 3), "scale": (0.5, 0, 0), "rgba": (0.5, 0.25, 1.0, 1.0),
    }  # fmt: skip
    points = [{"x": 1, "y": 2, "z": 3}, {"x": 4, "y": 5, "z": 6}]
    cases.append(
        (
            "visualization_msgs/MarkerArray",
            {"markers": [{"header": h, **marker}, {"header": h, **marker, "points": points}]},
            cdr.marker_array([ours, {**ours, "points": [(1, 2, 3), (4, 5, 6)]}]),
        )
    )
    for name, message, encoded in cases:
        assert encoded == _reference(name, message), name


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"images": "png"}, "mcap images"),
        ({"jpeg_quality": 0}, "jpeg_quality"),
        ({"top_view_fps": 0.5}, "top_view_fps"),
        ({"top_view_px": 10}, "top_view_px"),
    ],
)
def test_bad_recording_options_name_the_field(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(ConfigError) as err:
        RecordingOptions(**kwargs)
    assert err.value.field == field
    assert repr(next(iter(kwargs.values()))) in str(err.value)


def test_an_unknown_image_format_on_the_command_line_exits_2() -> None:
    from cavs_tasks.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["run", "tube-routine", "--mcap-images", "png"])
    assert exit_.value.code == 2
