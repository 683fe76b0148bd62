"""Round trips of every ROS 2 conversion, the named QoS profiles and the shipped Fast DDS profile.

The last tests send messages through real rclpy publishers and subscriptions.
"""

from __future__ import annotations

import array
import math
import struct
import xml.etree.ElementTree as ET
from collections.abc import Callable
from typing import Any

import pytest

pytest.importorskip("rclpy")

import numpy as np
from builtin_interfaces.msg import Duration, Time
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float64MultiArray, String

from cavs_tasks.drivers.base import Finger, Pose
from cavs_tasks.drivers.ros2.conversions import (
    IMAGE_ENCODINGS,
    CartesianTrajectory,
    TrajectoryPoint,
    cartesian_trajectory_from_msg,
    cartesian_trajectory_to_msg,
    duration_from_msg,
    duration_to_msg,
    finger_command_from_msg,
    finger_command_to_msg,
    frame_from_msg,
    image_from_cdr,
    image_from_msg,
    image_to_cdr,
    image_to_msg,
    joint_positions_from_msg,
    joint_state_to_msg,
    joint_trajectory_from_msg,
    joint_trajectory_to_msg,
    pose_from_msg,
    pose_stamped_from_msg,
    pose_stamped_to_msg,
    pose_to_msg,
    time_from_msg,
    time_to_msg,
)
from cavs_tasks.drivers.ros2.profiles import (
    DEFAULT_PROFILE,
    INTERFACE_VARIABLE,
    TWO_HOSTS_PROFILE,
    check_two_hosts_environment,
    fastdds_environment,
    profile_names,
    profile_path,
    two_hosts_environment,
)
from cavs_tasks.drivers.ros2.qos import QOS_PROFILE_NAMES, qos_profile
from cavs_tasks.errors import ConfigError, DriverError, FrameError, SafetyLimitError

pytestmark = pytest.mark.ros2

UR = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint")

bgr_images = hnp.arrays(
    np.uint8,
    st.tuples(st.integers(1, 12), st.integers(1, 12), st.just(3)),
    elements=st.integers(0, 255),
)
gray_images = hnp.arrays(
    np.uint8, st.tuples(st.integers(1, 12), st.integers(1, 12)), elements=st.integers(0, 255)
)
stamps = st.floats(0.0, 2.0e9, allow_nan=False)
#: ROS strings are UTF-8 C strings: no NUL inside, and no lone surrogates
#: (they have no UTF-8 form).
frame_ids = st.text(
    st.characters(blacklist_characters="\x00", blacklist_categories=("Cs",)), max_size=12
)


def padded(msg: Image, extra: int, fill: int = 0xAB) -> Image:
    """The same image with ``extra`` junk bytes at the end of every row."""
    rows = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)
    wide = np.full((msg.height, msg.step + extra), fill, np.uint8)
    wide[:, : msg.step] = rows
    out = Image(header=msg.header, height=msg.height, width=msg.width, encoding=msg.encoding)
    out.step = msg.step + extra
    out.data = array.array("B", wide.tobytes())
    return out


# --- time ------------------------------------------------------------------------------


@given(stamps)
def test_time_round_trip_keeps_nanoseconds(seconds: float) -> None:
    msg = time_to_msg(seconds)
    assert 0 <= msg.nanosec < 1_000_000_000
    assert time_from_msg(msg) == pytest.approx(seconds, abs=1e-9, rel=1e-15)


# float64 seconds resolve one nanosecond up to about 9e6 s, so the reverse trip is exact there.
@given(st.integers(0, 1_000_000), st.integers(0, 999_999_999))
def test_time_from_msg_then_back_is_exact_for_small_stamps(sec: int, nanosec: int) -> None:
    msg = Time(sec=sec, nanosec=nanosec)
    assert time_to_msg(time_from_msg(msg)) == msg


def test_time_known_values_and_carry() -> None:
    assert time_to_msg(1.5) == Time(sec=1, nanosec=500_000_000)
    assert time_to_msg(2.9999999999) == Time(sec=3, nanosec=0)


@pytest.mark.parametrize("bad", [-0.5, math.nan, math.inf, 2.0**31])
def test_time_refuses_what_ros_time_cannot_hold(bad: float) -> None:
    with pytest.raises(DriverError, match="builtin_interfaces/Time"):
        time_to_msg(bad)


@given(st.floats(0.0, 1e6, allow_nan=False))
def test_duration_round_trip(seconds: float) -> None:
    msg = duration_to_msg(seconds)
    assert isinstance(msg, Duration)
    assert duration_from_msg(msg) == pytest.approx(seconds, abs=1e-9)


# --- images -----------------------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(bgr_images, stamps)
def test_bgr8_round_trip_is_a_read_only_view(image: np.ndarray, stamp: float) -> None:
    msg = image_to_msg(image, stamp, "left_fingertip_camera")
    assert (msg.encoding, msg.height, msg.width, msg.step) == (
        "bgr8",
        image.shape[0],
        image.shape[1],
        image.shape[1] * 3,
    )
    assert msg.header.frame_id == "left_fingertip_camera"
    assert msg.header.stamp == time_to_msg(stamp)
    out = image_from_msg(msg)
    np.testing.assert_array_equal(out, image)
    assert out.dtype == np.uint8
    assert np.shares_memory(out, np.frombuffer(msg.data, np.uint8))
    assert not out.flags.writeable


def test_copy_gives_an_owned_writable_array() -> None:
    image = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
    msg = image_to_msg(image, 0.0, "c")
    out = image_from_msg(msg, copy=True)
    assert out.flags.writeable and out.flags.c_contiguous
    out[0, 0, 0] = 99
    assert msg.data[0] == 0


@settings(max_examples=50, deadline=None)
@given(bgr_images)
def test_rgb8_is_stored_red_first_and_read_back_as_bgr(image: np.ndarray) -> None:
    msg = image_to_msg(image, 1.0, "c", encoding="rgb8")
    first = tuple(msg.data[:3])
    assert first == (image[0, 0, 2], image[0, 0, 1], image[0, 0, 0])
    np.testing.assert_array_equal(image_from_msg(msg), image)


@settings(max_examples=50, deadline=None)
@given(gray_images)
def test_mono8_reads_as_three_equal_channels(gray: np.ndarray) -> None:
    msg = image_to_msg(gray, 1.0, "c", encoding="mono8")
    assert msg.step == gray.shape[1]
    out = image_from_msg(msg)
    assert out.shape == (*gray.shape, 3)
    for channel in range(3):
        np.testing.assert_array_equal(out[:, :, channel], gray)


@settings(max_examples=30, deadline=None)
@given(bgr_images, st.integers(1, 9), st.sampled_from(IMAGE_ENCODINGS))
def test_row_padding_in_step_is_skipped(image: np.ndarray, extra: int, encoding: str) -> None:
    source = image[:, :, 0].copy() if encoding == "mono8" else image
    msg = padded(image_to_msg(source, 1.0, "c", encoding), extra)
    expected = image_from_msg(image_to_msg(source, 1.0, "c", encoding), copy=True)
    np.testing.assert_array_equal(image_from_msg(msg), expected)
    np.testing.assert_array_equal(image_from_msg(msg, copy=True), expected)


def test_a_frame_id_with_nul_is_refused() -> None:
    image = np.zeros((1, 1, 3), np.uint8)
    for build in (image_to_msg, image_to_cdr):
        with pytest.raises(DriverError, match="frame_id"):
            build(image, 0.0, "cam\x00era")


def test_frame_from_msg_carries_stamp_and_seq() -> None:
    image = np.zeros((2, 3, 3), np.uint8)
    frame = frame_from_msg(image_to_msg(image, 12.25, "c"), seq=7)
    assert (frame.stamp, frame.seq, frame.image.shape) == (12.25, 7, (2, 3, 3))


def _msg(**fields: Any) -> Image:
    msg = Image(height=2, width=3, encoding="bgr8", step=9)
    msg.data = array.array("B", bytes(18))
    for name, value in fields.items():
        setattr(msg, name, value)
    return msg


@pytest.mark.parametrize(
    ("fields", "field"),
    [
        ({"encoding": "bgra8"}, "image.encoding"),
        ({"encoding": "16UC1"}, "image.encoding"),
        ({"height": 0, "data": array.array("B")}, "image.height"),
        ({"width": 0}, "image.width"),
        ({"step": 8}, "image.step"),
        ({"data": array.array("B", bytes(17))}, "image.data"),
        ({"data": array.array("B", bytes(27))}, "image.data"),
    ],
)
def test_malformed_images_raise_frame_error_naming_the_field(
    fields: dict[str, Any], field: str
) -> None:
    with pytest.raises(FrameError) as info:
        image_from_msg(_msg(**fields))
    assert info.value.field == field


@pytest.mark.parametrize(
    ("image", "encoding", "field"),
    [
        (np.zeros((2, 2, 3), np.float32), "bgr8", "image.dtype"),
        (np.zeros((2, 2), np.uint8), "bgr8", "image.shape"),
        (np.zeros((2, 2, 4), np.uint8), "rgb8", "image.shape"),
        (np.zeros((2, 2, 3), np.uint8), "mono8", "image.shape"),
        (np.zeros((0, 2, 3), np.uint8), "bgr8", "image.shape"),
        (np.zeros((2, 2, 3), np.uint8), "yuv422", "image.encoding"),
    ],
)
def test_image_to_msg_refuses_what_it_cannot_encode(
    image: np.ndarray, encoding: str, field: str
) -> None:
    for build in (image_to_msg, image_to_cdr):
        with pytest.raises(FrameError) as info:
            build(image, 0.0, "c", encoding)
        assert info.value.field == field


# --- images as CDR bytes ------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(bgr_images, stamps, frame_ids, st.sampled_from(IMAGE_ENCODINGS))
def test_image_to_cdr_is_what_rclpy_would_serialize(
    image: np.ndarray, stamp: float, frame_id: str, encoding: str
) -> None:
    source = image[:, :, 1].copy() if encoding == "mono8" else image
    data = image_to_cdr(source, stamp, frame_id, encoding)
    expected = image_to_msg(source, stamp, frame_id, encoding)
    assert deserialize_message(data, Image) == expected
    assert len(data) == len(serialize_message(expected))


@settings(max_examples=40, deadline=None)
@given(bgr_images, stamps, frame_ids, st.integers(0, 5))
def test_image_from_cdr_reads_rclpy_serialized_images(
    image: np.ndarray, stamp: float, frame_id: str, extra: int
) -> None:
    msg = image_to_msg(image, stamp, frame_id)
    if extra:
        msg = padded(msg, extra)
    frame = image_from_cdr(serialize_message(msg))
    np.testing.assert_array_equal(frame.image, image)
    assert frame.frame_id == frame_id
    assert frame.stamp_ns == msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
    assert frame.stamp == pytest.approx(time_from_msg(msg.header.stamp))
    assert not frame.image.flags.writeable
    assert image_from_cdr(serialize_message(msg), copy=True).image.flags.writeable


def test_image_from_cdr_reads_big_endian_cdr() -> None:
    # A 1 x 2 rgb8 image written by hand in big-endian plain CDR (encapsulation 00 00).
    body = struct.pack(">iI", 5, 250_000_000)
    body += struct.pack(">I", 4) + b"cam\x00"
    body += struct.pack(">II", 1, 2)
    body += struct.pack(">I", 5) + b"rgb8\x00" + b"\x00"  # is_bigendian = 0
    body += b"\x00\x00"  # align step to 4
    body += struct.pack(">II", 6, 6) + bytes([10, 20, 30, 40, 50, 60])
    frame = image_from_cdr(b"\x00\x00\x00\x00" + body)
    np.testing.assert_array_equal(frame.image, [[[30, 20, 10], [60, 50, 40]]])
    assert (frame.stamp, frame.frame_id) == (5.25, "cam")


def test_truncated_or_foreign_cdr_raises_frame_error() -> None:
    data = serialize_message(image_to_msg(np.zeros((4, 4, 3), np.uint8), 1.0, "c"))
    with pytest.raises(FrameError) as info:
        image_from_cdr(data[:-5])
    assert info.value.field == "image.cdr.data"
    with pytest.raises(FrameError) as info:
        image_from_cdr(b"\x00\x07\x00\x00" + data[4:])  # XCDR2 encapsulation
    assert info.value.field == "image.cdr"


# --- poses ------------------------------------------------------------------------------

coords = st.floats(-10.0, 10.0, allow_nan=False)
unit = st.floats(-1.0, 1.0, allow_nan=False)


@given(st.tuples(coords, coords, coords), st.tuples(unit, unit, unit, unit), stamps)
def test_pose_round_trips(
    position: tuple[float, float, float],
    q: tuple[float, float, float, float],
    stamp: float,
) -> None:
    assume(math.sqrt(sum(v * v for v in q)) > 1e-3)
    pose = Pose(position=position, orientation=q)
    back = pose_from_msg(pose_to_msg(pose))
    assert back.position == pose.position
    # Pose normalises the quaternion again on the way back: equal to the last bit or two.
    np.testing.assert_allclose(back.orientation, pose.orientation, rtol=0, atol=1e-15)
    stamped = pose_stamped_from_msg(pose_stamped_to_msg(pose, stamp, "base"))
    assert stamped.pose.position == pose.position
    assert stamped.frame_id == "base"
    assert stamped.stamp == pytest.approx(stamp, abs=1e-6)


# --- joints -----------------------------------------------------------------------------


@given(st.permutations(range(5)), st.lists(st.floats(-6.0, 6.0), min_size=5, max_size=5))
def test_joint_state_round_trip_reads_by_name_and_ignores_extras(
    order: list[int], values: list[float]
) -> None:
    names = [*UR, "gripper_left", "gripper_right"]
    positions = {names[i]: values[i] for i in order}  # any order on the wire
    msg = joint_state_to_msg(positions, 3.0, velocities=dict.fromkeys(positions, 0.5))
    assert list(msg.name) == [names[i] for i in order]
    assert list(msg.velocity) == [0.5] * 5
    read = joint_positions_from_msg(msg, UR)
    assert list(read) == list(UR)
    assert read == {name: positions[name] for name in UR}


def test_missing_joints_raise_naming_them() -> None:
    msg = joint_state_to_msg({"shoulder_pan_joint": 0.1, "other": 0.0}, 0.0)
    with pytest.raises(DriverError) as info:
        joint_positions_from_msg(msg, UR)
    assert info.value.field == "joint_state.name"
    assert "shoulder_lift_joint" in str(info.value) and "elbow_joint" in str(info.value)


def test_short_or_non_finite_positions_raise() -> None:
    short = JointState(name=list(UR), position=[0.0, 0.0])
    with pytest.raises(DriverError, match=r"joint_state\.position"):
        joint_positions_from_msg(short, UR)
    nan = JointState(name=list(UR), position=[0.0, math.nan, 0.0])
    with pytest.raises(DriverError, match="shoulder_lift_joint"):
        joint_positions_from_msg(nan, UR)
    with pytest.raises(DriverError, match=r"joint_state\.velocity"):
        joint_state_to_msg({"a": 0.0}, 0.0, velocities={"b": 0.0})
    with pytest.raises(DriverError, match=r"joint_state\.position"):
        joint_state_to_msg({"a": math.inf}, 0.0)


def test_joint_trajectory_round_trip() -> None:
    points = [TrajectoryPoint((0.0, 0.1, 0.2), 0.5), TrajectoryPoint((0.3, 0.4, 0.5), 1.25)]
    msg = joint_trajectory_to_msg(UR, points)
    assert msg.header.stamp == Time(sec=0, nanosec=0)
    names, back = joint_trajectory_from_msg(msg)
    assert names == UR
    assert back == points


@pytest.mark.parametrize(
    "points",
    [
        [],
        [TrajectoryPoint((0.0, 0.0), 1.0)],
        [TrajectoryPoint((0.0, 0.0, math.nan), 1.0)],
        [TrajectoryPoint((0.0, 0.0, 0.0), 1.0), TrajectoryPoint((0.0, 0.0, 0.0), 1.0)],
    ],
)
def test_joint_trajectory_refuses_bad_points(points: list[TrajectoryPoint]) -> None:
    with pytest.raises(DriverError, match="joint_trajectory"):
        joint_trajectory_to_msg(UR, points)


def _tcp_path(times: tuple[float, ...]) -> CartesianTrajectory:
    poses = tuple(Pose((0.4 + 0.01 * i, -0.1, 0.06), (0.0, 1.0, 0.0, 0.0)) for i in range(2))
    return CartesianTrajectory(poses, times, 12.5, "base")


def test_cartesian_trajectory_round_trip_and_withdrawal() -> None:
    path = _tcp_path((0.5, 1.25))
    msg = cartesian_trajectory_to_msg(path, "tcp")
    assert msg.joint_names == ["tcp"]
    assert msg.header.frame_id == "base"
    assert [len(p.transforms) for p in msg.points] == [1, 1]
    assert cartesian_trajectory_from_msg(msg) == path
    empty = cartesian_trajectory_to_msg(CartesianTrajectory((), (), 13.0, "base"), "tcp")
    assert cartesian_trajectory_from_msg(empty).poses == ()  # an operator step's withdrawal


@pytest.mark.parametrize(
    ("times", "field"),
    [
        ((0.5,), "operator_target.points: expected 2 times"),
        ((0.5, 0.5), r"operator_target.points\[1\].time_from_start: expected a time after 0.5 s"),
        ((0.0, 1.0), r"operator_target.points\[0\].time_from_start: expected a time after 0"),
    ],
)
def test_a_cartesian_trajectory_with_bad_times_is_refused_naming_the_field(
    times: tuple[float, ...], field: str
) -> None:
    with pytest.raises(DriverError, match=field):
        cartesian_trajectory_to_msg(_tcp_path(times), "tcp")


def test_a_received_cartesian_trajectory_is_checked_point_by_point() -> None:
    msg = cartesian_trajectory_to_msg(_tcp_path((0.5, 1.25)), "tcp")
    msg.points[1].transforms = []
    with pytest.raises(DriverError, match=r"operator_target.points\[1\].transforms: expected one"):
        cartesian_trajectory_from_msg(msg)
    msg = cartesian_trajectory_to_msg(_tcp_path((0.5, 1.25)), "tcp")
    msg.points[0].time_from_start = duration_to_msg(2.0)
    with pytest.raises(DriverError, match=r"points\[1\].time_from_start: expected a time after"):
        cartesian_trajectory_from_msg(msg)
    msg = cartesian_trajectory_to_msg(_tcp_path((0.5, 1.25)), "tcp")
    msg.points[0].transforms[0].rotation.w = 0.0
    msg.points[0].transforms[0].rotation.y = 0.0
    with pytest.raises(ConfigError):
        cartesian_trajectory_from_msg(msg)


# --- finger commands --------------------------------------------------------------------


@given(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05))
def test_finger_command_round_trip(left: float, right: float) -> None:
    msg = finger_command_to_msg({Finger.RIGHT: right, Finger.LEFT: left})
    assert list(msg.data) == [left, right]  # [left_m, right_m] whatever the mapping order
    assert finger_command_from_msg(msg) == {Finger.LEFT: left, Finger.RIGHT: right}


def test_finger_command_refusals() -> None:
    with pytest.raises(DriverError, match="missing"):
        finger_command_to_msg({Finger.LEFT: 0.004})
    with pytest.raises(SafetyLimitError):
        finger_command_to_msg({Finger.LEFT: 0.004, Finger.RIGHT: math.nan})
    three = Float64MultiArray(data=[0.0, 0.0, 0.0])
    with pytest.raises(DriverError, match=r"finger_command\.data"):
        finger_command_from_msg(three)


# --- QoS and the Fast DDS profile --------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "reliability", "durability"),
    [
        ("sensor_data", ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE),
        ("reliable", ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
        ("transient_local", ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
    ],
)
def test_named_qos_profiles_keep_the_last_sample(
    name: str, reliability: ReliabilityPolicy, durability: DurabilityPolicy
) -> None:
    profile = qos_profile(name)
    assert (profile.history, profile.depth) == (HistoryPolicy.KEEP_LAST, 1)
    assert (profile.reliability, profile.durability) == (reliability, durability)
    assert qos_profile(name, depth=3).depth == 3


def test_unknown_qos_name_lists_the_valid_ones() -> None:
    with pytest.raises(ConfigError) as info:
        qos_profile("best_effort")
    assert info.value.field == "qos"
    assert all(name in str(info.value) for name in QOS_PROFILE_NAMES)
    with pytest.raises(ConfigError, match=r"qos\.depth"):
        qos_profile("reliable", depth=0)


@pytest.mark.parametrize(
    ("name", "transports"), [("local_shm", "SHM"), ("large_data", "LARGE_DATA")]
)
def test_the_shipped_profiles_send_a_frame_unfragmented(name: str, transports: str) -> None:
    ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    root = ET.parse(profile_path(name)).getroot()
    participant = root.find("f:profiles/f:participant[@is_default_profile='true']", ns)
    assert participant is not None
    builtin = participant.find("f:rtps/f:builtinTransports", ns)
    assert builtin is not None and builtin.text == transports
    assert builtin.get("max_msg_size", "").endswith("MB")
    assert int(builtin.get("max_msg_size", "0MB")[:-2]) * 1_000_000 > 640 * 480 * 3


def test_the_default_profile_is_local_shm_selected_through_the_environment() -> None:
    # Fast DDS 2.14.5's TCP channels can hang a participant's deletion (issue 9); that
    # the default opens no TCP is test_only_the_two_host_profile_reaches_the_network.
    assert DEFAULT_PROFILE == "local_shm"
    assert set(profile_names()) == {"local_shm", "large_data", "two_hosts"}
    path = profile_path()
    env = fastdds_environment()
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(path)
    assert env["RMW_IMPLEMENTATION"] == "rmw_fastrtps_cpp"
    with pytest.raises(ConfigError, match="fastdds_profile"):
        profile_path("no_such_profile")


def test_the_two_host_environment_names_the_interface_both_addresses_and_the_range() -> None:
    env = two_hosts_environment("eth1", "169.254.7.2", ["169.254.7.1"], 42)
    assert env["FASTRTPS_DEFAULT_PROFILES_FILE"] == str(profile_path(TWO_HOSTS_PROFILE))
    assert env[INTERFACE_VARIABLE] == "eth1"
    assert env["ROS_STATIC_PEERS"] == "169.254.7.2;169.254.7.1"  # this host first
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert env["ROS_DOMAIN_ID"] == "42"
    # The range unset is Jazzy's default, SUBNET.
    check_two_hosts_environment({k: v for k, v in env.items() if "RANGE" not in k})
    # The profile reads the interface from the variable, the only host-specific setting.
    assert f"${{{INTERFACE_VARIABLE}}}" in profile_path(TWO_HOSTS_PROFILE).read_text("utf-8")
    with pytest.raises(ConfigError, match="ROS_DOMAIN_ID"):
        two_hosts_environment("eth1", "169.254.7.2", ["169.254.7.1"], 233)
    with pytest.raises(ConfigError, match=r"ROS_STATIC_PEERS.*'robot\.local'"):
        two_hosts_environment("eth1", "169.254.7.2", ["robot.local"], 42)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({INTERFACE_VARIABLE: ""}, INTERFACE_VARIABLE),
        ({INTERFACE_VARIABLE: "eth 1"}, INTERFACE_VARIABLE),
        ({INTERFACE_VARIABLE: "a-name-too-long-x"}, INTERFACE_VARIABLE),
        ({"ROS_STATIC_PEERS": ""}, "ROS_STATIC_PEERS"),
        ({"ROS_STATIC_PEERS": "169.254.7.2;fe80::1"}, "ROS_STATIC_PEERS"),
        ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}, "ROS_AUTOMATIC_DISCOVERY_RANGE"),
        ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}, "ROS_AUTOMATIC_DISCOVERY_RANGE"),
        ({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SYSTEM_DEFAULT"}, "ROS_AUTOMATIC_DISCOVERY_RANGE"),
        ({"ROS_LOCALHOST_ONLY": "1"}, "ROS_LOCALHOST_ONLY"),
    ],
)
def test_an_environment_that_leaves_the_two_host_profile_deaf_is_refused(
    change: dict[str, str], field: str
) -> None:
    env = {**two_hosts_environment("eth1", "169.254.7.2", ["169.254.7.1"], 42), **change}
    with pytest.raises(ConfigError) as info:
        check_two_hosts_environment(env)
    assert info.value.field == field
    # The same settings with another profile are not this check's business.
    check_two_hosts_environment({**env, **fastdds_environment(DEFAULT_PROFILE)})


#: Run in a fresh process (Fast DDS reads its profile once per process): a session with the
#: profile named in argv[1], then, as JSON, its threads' names and how many IP sockets it holds.
_TRANSPORTS_SCRIPT = """
import json, os, sys
from cavs_tasks.drivers.ros2.node import RosSession
session = RosSession("cavs_test_profile", sys.argv[1])
proc = f"/proc/{os.getpid()}"
threads = [open(f"{proc}/task/{t}/comm").read().strip() for t in os.listdir(f"{proc}/task")]
inodes = set()
for table in ("udp", "udp6", "tcp", "tcp6"):
    with open(f"{proc}/net/{table}") as f:
        inodes |= {line.split()[9] for line in f.readlines()[1:]}
mine = set()
for fd in os.listdir(f"{proc}/fd"):
    try:
        mine.add(os.readlink(f"{proc}/fd/{fd}"))
    except OSError:  # the listing's own descriptor, closed since
        pass
ip = sum(f"socket:[{inode}]" in mine for inode in inodes)
print(json.dumps({"threads": threads, "ip_sockets": ip}))
session.close()
os._exit(0)
"""


@pytest.mark.timeout(60)
@pytest.mark.parametrize(("name", "network"), [("local_shm", False), ("large_data", True)])
def test_only_the_two_host_profile_reaches_the_network(
    name: str, network: bool, ros_domain_id: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Fast DDS names its transport threads dds.tcp*, dds.shm*, dds.udp*.

    With the default discovery range, the default profile opens no IP socket at all
    (discovery too runs over shared memory), so no other host can reach it; the
    two-host profile opens UDP and TCP. (A LOCALHOST range makes rmw add UDP sockets.)
    """
    import json
    import subprocess
    import sys

    for var in (
        "FASTRTPS_DEFAULT_PROFILES_FILE",
        "FASTDDS_DEFAULT_PROFILES_FILE",
        "ROS_AUTOMATIC_DISCOVERY_RANGE",
    ):
        monkeypatch.delenv(var, raising=False)
    out = subprocess.run(
        [sys.executable, "-c", _TRANSPORTS_SCRIPT, name],
        capture_output=True,
        text=True,
        timeout=45,
        check=True,
    ).stdout
    seen = json.loads(out.strip().splitlines()[-1])
    threads = seen["threads"]
    assert any(t.startswith("dds.shm") for t in threads), threads
    assert any(t.startswith("dds.tcp") for t in threads) is network, threads
    assert (seen["ip_sockets"] > 0) is network, seen


# --- through real publishers and subscriptions ---------------------------------------------


@pytest.mark.timeout(60)
def test_transient_local_hands_the_last_sample_to_a_late_subscriber(
    ros_node: Any, spin_until: Callable[..., bool]
) -> None:
    topic = "/fingertip/left/friction_mode"
    publisher = ros_node.create_publisher(String, topic, qos_profile("transient_local"))
    publisher.publish(String(data="LC"))
    publisher.publish(String(data="SC"))
    received: list[str] = []
    ros_node.create_subscription(
        String, topic, lambda m: received.append(m.data), qos_profile("transient_local")
    )
    assert spin_until(lambda: bool(received), timeout_s=20.0)
    assert received == ["SC"]  # keep-last-1: only the newest is latched


@pytest.mark.timeout(60)
def test_an_image_sent_over_dds_converts_the_same_typed_and_raw(
    ros_node: Any, spin_until: Callable[..., bool]
) -> None:
    topic = "/fingertip/right/image_raw"
    image = np.random.default_rng(1).integers(0, 256, (48, 64, 3), dtype=np.uint8)
    qos = qos_profile("reliable")
    typed: list[Image] = []
    raw: list[bytes] = []
    ros_node.create_subscription(Image, topic, typed.append, qos)
    ros_node.create_subscription(Image, topic, raw.append, qos, raw=True)
    publisher = ros_node.create_publisher(Image, topic, qos)
    assert spin_until(lambda: publisher.get_subscription_count() >= 2, timeout_s=20.0)
    # One at a time: keep-last-1 keeps only the newest sample for resending.
    publisher.publish(image_to_msg(image, 100.5, "right_fingertip_camera"))
    assert spin_until(lambda: len(typed) >= 1 and len(raw) >= 1, timeout_s=20.0)
    publisher.publish(image_to_cdr(image[::-1].copy(), 101.0, "right_fingertip_camera"))
    assert spin_until(lambda: len(typed) >= 2 and len(raw) >= 2, timeout_s=20.0)
    np.testing.assert_array_equal(image_from_msg(typed[0]), image)
    np.testing.assert_array_equal(image_from_cdr(raw[0]).image, image)
    np.testing.assert_array_equal(image_from_msg(typed[1]), image[::-1])
    assert image_from_cdr(raw[1]).stamp == 101.0


def test_wrench_round_trip_and_a_non_finite_component_is_refused() -> None:
    from cavs_tasks.drivers.base import Wrench
    from cavs_tasks.drivers.ros2.conversions import wrench_from_msg, wrench_to_msg

    reading = Wrench((0.5, -1.25, 2.0), (0.01, 0.02, -0.03), 12.5)
    msg = wrench_to_msg(reading, "base")
    assert msg.header.frame_id == "base"
    assert wrench_from_msg(msg) == reading
    msg.wrench.torque.z = math.inf
    with pytest.raises(DriverError, match="wrench"):
        wrench_from_msg(msg)


def test_red_area_round_trip_maps_x_r_img_y_area_z_reference() -> None:
    from cavs_tasks.drivers.ros2.conversions import RedArea, red_area_from_msg, red_area_to_msg

    reading = RedArea(0.4, 1234.5, 3086.25, 1_700_000_000.25, "fingertip_left")
    msg = red_area_to_msg(reading)
    assert (msg.vector.x, msg.vector.y, msg.vector.z) == (0.4, 1234.5, 3086.25)
    assert msg.header.frame_id == "fingertip_left"
    assert red_area_from_msg(msg) == reading
    uncalibrated = red_area_from_msg(red_area_to_msg(RedArea(math.nan, 10.0, math.nan, 1.0, "")))
    assert math.isnan(uncalibrated.r_img) and math.isnan(uncalibrated.sc_area_px)
    with pytest.raises(DriverError, match=r"red_area\.vector\.y"):
        red_area_to_msg(RedArea(0.1, -1.0, 10.0, 1.0, ""))
    with pytest.raises(DriverError, match=r"red_area\.vector\.z"):
        red_area_to_msg(RedArea(0.1, 1.0, math.inf, 1.0, ""))


def test_a_measured_red_area_gets_its_r_img_over_the_reference_or_nan() -> None:
    from cavs_tasks.drivers.ros2.conversions import RedArea

    assert RedArea.measured(1234.5, 3086.25, 2.0, "f") == RedArea(0.4, 1234.5, 3086.25, 2.0, "f")
    uncalibrated = RedArea.measured(10.0, None, 2.0, "f")
    assert uncalibrated.red_area_px == 10.0
    assert math.isnan(uncalibrated.r_img) and math.isnan(uncalibrated.sc_area_px)


def test_jpeg_round_trip_and_camera_info() -> None:
    from sensor_msgs.msg import CompressedImage

    from cavs_tasks.drivers.ros2.conversions import camera_info_to_msg, jpeg_from_msg, jpeg_to_msg

    image = np.full((24, 32, 3), (50, 40, 185), np.uint8)
    msg = jpeg_to_msg(image, 5.5, "fingertip_right", quality=90)
    assert (msg.format, msg.header.frame_id, time_from_msg(msg.header.stamp)) == (
        "jpeg",
        "fingertip_right",
        5.5,
    )
    decoded = jpeg_from_msg(deserialize_message(serialize_message(msg), CompressedImage))
    assert decoded.shape == image.shape
    assert np.abs(decoded.astype(int) - image).max() <= 3
    with pytest.raises(FrameError, match="format"):
        jpeg_from_msg(CompressedImage(format="png"))
    with pytest.raises(FrameError, match=r"compressed_image\.data"):
        jpeg_from_msg(CompressedImage(format="jpeg", data=b"not a jpeg"))
    with pytest.raises(FrameError, match="shape"):
        jpeg_to_msg(np.zeros((4, 4), np.uint8), 0.0, "")
    info = camera_info_to_msg(320, 240, 2.0, "fingertip_left")
    assert (info.width, info.height, info.header.frame_id) == (320, 240, "fingertip_left")
    assert list(info.k) == [0.0] * 9  # uncalibrated
    with pytest.raises(DriverError, match="camera_info"):
        camera_info_to_msg(0, 240, 0.0, "")
