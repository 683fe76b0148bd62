"""An independent reader of a run's MCAP: only the ``mcap`` reader and the ``mcap_ros2`` decoder.

Nothing here imports cavs_tasks: the topic list is written out as a user of
the README would expect it, and every message is decoded by
mcap-ros2-support from the schema stored in the file.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

FINGER_TOPICS = {
    "/fingertip/{f}/r_img": "std_msgs/Float64",
    "/fingertip/{f}/target_r_img": "std_msgs/Float64",
    "/fingertip/{f}/friction_mode": "std_msgs/String",
    "/fingertip/{f}/target_mode": "std_msgs/String",
}
COMMON_TOPICS = {
    "/gripper/joint_states": "sensor_msgs/JointState",
    "/tcp_pose_broadcaster/pose": "geometry_msgs/PoseStamped",
    "/cavs_tasks/tree_state": "std_msgs/String",
    "/cavs_tasks/tree_status": "diagnostic_msgs/DiagnosticArray",
    "/cavs_tasks/scene/static": "visualization_msgs/MarkerArray",
    "/cavs_tasks/scene/markers": "visualization_msgs/MarkerArray",
    "/cavs_tasks/referee/events": "std_msgs/String",
}
TOP_VIEW = {"/cavs_tasks/top_view/compressed": "sensor_msgs/CompressedImage"}
WRENCH = {"/force_torque_sensor_broadcaster/wrench": "geometry_msgs/WrenchStamped"}


def expected_topics(
    images: str = "jpeg", video: bool = False, wrench: bool = True
) -> dict[str, str]:
    """Topic -> schema name every run's MCAP must hold (the wrench if the robot has one)."""
    image = (
        {"/fingertip/{f}/image_raw/compressed": "sensor_msgs/CompressedImage"}
        if images == "jpeg"
        else {"/fingertip/{f}/image_raw": "sensor_msgs/Image"}
    )
    out = dict(COMMON_TOPICS)
    for f in ("left", "right"):
        out |= {k.format(f=f): v for k, v in (FINGER_TOPICS | image).items()}
    if video:
        out |= TOP_VIEW
    if wrench:
        out |= WRENCH
    return out


def read_all(path: Path) -> tuple[dict[str, str], dict[str, list[tuple[int, Any]]], dict[str, Any]]:
    """Every channel's schema name, every decoded message by topic, and the file's metadata.

    Raises whatever the libraries raise on a bad file or message: the test fails.
    """
    schemas: dict[str, str] = {}
    messages: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with path.open("rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        assert header.profile == "ros2"
        summary = reader.get_summary()
        assert summary is not None, "no summary section: the file was not finished"
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert channel.message_encoding == "cdr"
            assert schema.encoding == "ros2msg"
            schemas[channel.topic] = schema.name
        for _schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            messages[channel.topic].append((message.log_time, decoded))
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return schemas, dict(messages), metadata
