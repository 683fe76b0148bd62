"""The ROS 2 config, the timed Cartesian path, sim-node's JSON answers, and lazy imports.

No DDS here: these run in well under a second.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy")

from cavs_tasks.drivers.base import FINGERS, Finger, Pose
from cavs_tasks.drivers.ros2.arm import TimedPath, quaternion_angle
from cavs_tasks.drivers.ros2.config import QOS_NAMES, load_config
from cavs_tasks.drivers.ros2.qos import QOS_PROFILE_NAMES
from cavs_tasks.drivers.ros2.sim_protocol import (
    calibration_from_json,
    calibration_to_json,
    verdict_from_json,
    verdicts_to_json,
)
from cavs_tasks.drivers.sim import GripperSettings
from cavs_tasks.errors import ConfigError, DriverError
from cavs_tasks.kinematics import UR5_JOINT_NAMES
from cavs_tasks.task.verdict import TubeEvent, Verdict

REPO = Path(__file__).resolve().parents[2]


# -- config -------------------------------------------------------------------------------


def test_defaults_follow_the_design_topic_table_and_ur_conventions() -> None:
    cfg = load_config()
    t = cfg.topics
    assert t.joint_states == "/joint_states"
    assert t.joint_trajectory == "/scaled_joint_trajectory_controller/joint_trajectory"
    assert t.cartesian_target == "/cartesian_motion_controller/target_frame"
    assert t.tcp_pose == "/tcp_pose_broadcaster/pose"
    assert t.finger_commands == "/gripper/finger_position_controller/commands"
    assert t.finger_states == "/gripper/joint_states"
    assert [t.per_finger("image", f) for f in FINGERS] == [
        "/fingertip/left/image_raw",
        "/fingertip/right/image_raw",
    ]
    assert t.per_finger("r_img", Finger.RIGHT) == "/fingertip/right/r_img"
    assert t.per_finger("friction_mode", Finger.LEFT) == "/fingertip/left/friction_mode"
    assert (t.diagnostics, t.tree) == ("/diagnostics", "/cavs_tasks/tree")
    s = cfg.services
    assert (s.start, s.stop, s.continue_) == (
        "/cavs_tasks/start",
        "/cavs_tasks/stop",
        "/cavs_tasks/continue",
    )
    assert cfg.arm.joint_names == UR5_JOINT_NAMES
    assert cfg.arm.command == "joint_trajectory"
    assert cfg.base_frame == "base"
    assert cfg.qos.depth == 1
    assert cfg.qos.images == "reliable"
    assert cfg.wake_on_frames is True
    assert cfg.camera_measure == "frames"  # the backend measures the images itself


def test_qos_names_are_those_of_the_qos_module() -> None:
    assert QOS_NAMES == QOS_PROFILE_NAMES


def test_a_user_file_overrides_only_its_keys(tmp_path: Path) -> None:
    path = tmp_path / "ros.yaml"
    path.write_text(
        "arm: {command: cartesian, tool_z_m: 0.2}\n"
        "topics: {image: '/cam/{finger}/image'}\n"
        "clock: {use_sim_time: true}\n",
        encoding="utf-8",
    )
    cfg = load_config(path)
    assert cfg.arm.command == "cartesian"
    assert cfg.arm.tool_z_m == 0.2
    assert cfg.arm.max_speed_m_s == load_config().arm.max_speed_m_s
    assert cfg.topics.per_finger("image", Finger.LEFT) == "/cam/left/image"
    assert cfg.clock.use_sim_time is True
    assert cfg.topics.joint_states == "/joint_states"


@pytest.mark.parametrize(
    ("overrides", "field", "detail"),
    [
        ({"arm": {"tool_zz": 0.1}}, "ros2.arm.tool_zz", "tool_z_m"),
        ({"arm": {"command": "teleport"}}, "ros2.arm.command", "joint_trajectory"),
        ({"arm": {"max_speed_m_s": -1.0}}, "ros2.arm.max_speed_m_s", "-1.0"),
        ({"arm": {"joint_names": ["a", "b"]}}, "ros2.arm.joint_names", "6 different"),
        ({"qos": {"images": "fast"}}, "ros2.qos.images", "reliable"),
        ({"cameras": {"measure": "gpu"}}, "ros2.cameras.measure", "frames"),
        ({"qos": {"depth": 0}}, "ros2.qos.depth", "[1, 100]"),
        ({"topics": {"image": "/cam/image"}}, "ros2.topics.image", "{finger}"),
        ({"topics": {"tree": "not a name"}}, "ros2.topics.tree", "ROS 2 name"),
        ({"gripper": {"min_m": 0.03}}, "ros2.gripper", "min_m < max_m"),
        ({"gripper": {"joint_names": {"middle": "j"}}}, "ros2.gripper.joint_names.middle", "left"),
        (
            {"gripper": {"joint_names": {"left": "j", "right": "j"}}},
            "ros2.gripper.joint_names",
            "two different",
        ),
        ({"calibration": {"source": "config"}}, "ros2.calibration.reference_px", "source"),
        (
            {"calibration": {"reference_px": {"left": 1.0, "right": -2.0}}},
            "ros2.calibration.reference_px.right",
            "positive",
        ),
        ({"schema_version": 2}, "ros2.schema_version", "1"),
        ({"clock": {"use_sim_time": "yes"}}, "ros2.clock.use_sim_time", "true or false"),
        ({"clock": 3}, "ros2.clock", "a mapping"),
        ({"clock": {"max_pause_s": -0.1}}, "ros2.clock.max_pause_s", "[0"),
        ({"cameras": {"wake_on_frames": 1}}, "ros2.cameras.wake_on_frames", "true or false"),
        # gone: the loop pairs frames with the finger positions at capture instead
        ({"cameras": {"settled_frames": True}}, "ros2.cameras.settled_frames", "one of the keys"),
    ],
)
def test_a_bad_value_names_its_field(overrides: dict[str, object], field: str, detail: str) -> None:
    with pytest.raises(ConfigError) as caught:
        load_config(overrides=overrides)
    assert caught.value.field == field
    assert detail in str(caught.value)


def test_a_missing_or_broken_file_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="readable"):
        load_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("arm: [unclosed\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="valid YAML"):
        load_config(bad)
    listed = tmp_path / "list.yaml"
    listed.write_text("- 1\n- 2\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="mapping"):
        load_config(listed)


def test_the_default_finger_travel_is_the_simulated_gripper_s() -> None:
    cfg, sim = load_config().gripper, GripperSettings()
    assert (cfg.min_m, cfg.max_m) == (sim.min_m, sim.max_m)


def test_calibration_files_are_read_relative_to_the_config_file(tmp_path: Path) -> None:
    path = tmp_path / "ros.yaml"
    path.write_text(
        "calibration: {source: files, files: {left: cal/left.yaml, right: /abs/right.yaml}}\n",
        encoding="utf-8",
    )
    cfg = load_config(path)
    assert cfg.calibration.source == "files"
    assert cfg.calibration.files == {
        Finger.LEFT: tmp_path / "cal" / "left.yaml",
        Finger.RIGHT: Path("/abs/right.yaml"),
    }
    with pytest.raises(ConfigError) as caught:
        load_config(overrides={"calibration": {"source": "files"}})
    assert caught.value.field == "ros2.calibration.files"


def test_camera_node_defaults_and_their_checks() -> None:
    cfg = load_config()
    t = cfg.topics
    assert t.per_finger("compressed_image", Finger.LEFT) == "/fingertip/left/image_raw/compressed"
    assert t.per_finger("camera_info", Finger.RIGHT) == "/fingertip/right/camera_info"
    assert t.per_finger("red_area", Finger.LEFT) == "/fingertip/left/red_area"
    assert t.per_finger("red_area", Finger.LEFT) != t.per_finger("r_img", Finger.LEFT)
    c = cfg.camera_node
    assert (c.node_name, c.start, c.stop, c.calibrate) == (
        "fingertip_camera",
        "/fingertip_camera/start",
        "/fingertip_camera/stop",
        "/fingertip_camera/calibrate",
    )
    assert (c.calibration_frames, c.reconnect_period_s, c.jpeg_quality) == (30, 1.0, 80)
    for overrides, field in [
        ({"topics": {"red_area": "/red_area"}}, "ros2.topics.red_area"),
        ({"camera_node": {"calibration_frames": 0}}, "ros2.camera_node.calibration_frames"),
        ({"camera_node": {"jpeg_quality": 101}}, "ros2.camera_node.jpeg_quality"),
        ({"camera_node": {"jpeg_quality": 8.5}}, "ros2.camera_node.jpeg_quality"),
        ({"camera_node": {"reconnect_period_s": 0}}, "ros2.camera_node.reconnect_period_s"),
        ({"camera_node": {"calibrate": "not a name"}}, "ros2.camera_node.calibrate"),
    ]:
        with pytest.raises(ConfigError) as caught:
            load_config(overrides=overrides)
        assert caught.value.field == field


def test_calibration_from_config_reads_both_fingers() -> None:
    cfg = load_config(
        overrides={"calibration": {"source": "config", "reference_px": {"left": 10, "right": 12.5}}}
    )
    assert cfg.calibration.reference_px == {Finger.LEFT: 10.0, Finger.RIGHT: 12.5}


# -- the timed path -------------------------------------------------------------------------

DOWN = (1.0, 0.0, 0.0, 0.0)


def test_timed_path_takes_length_over_speed_or_turn_over_rate() -> None:
    start = Pose((0.4, 0.0, 0.2), DOWN)
    yawed = (math.cos(0.5), math.sin(0.5), 0.0, 0.0)  # 1 rad about z after pointing down
    path = TimedPath(
        start,
        [Pose((0.5, 0.0, 0.2), DOWN), Pose((0.5, 0.0, 0.2), yawed), Pose((0.5, 0.0, 0.2), yawed)],
        speed=0.05,
        max_angular_speed=0.5,
    )
    # 0.1 m at 0.05 m/s, then 1 rad at 0.5 rad/s; the repeated pose adds nothing.
    assert path.times == pytest.approx([0.0, 2.0, 4.0])
    assert path.duration == pytest.approx(4.0)
    assert path.sample(1.0).position == pytest.approx((0.45, 0.0, 0.2))
    assert path.sample(-1.0) == start
    assert path.sample(10.0) == path.goal
    half = path.sample(3.0)
    assert quaternion_angle(half.orientation, DOWN) == pytest.approx(0.5, abs=1e-9)


def test_timed_path_points_are_spaced_and_timed_along_each_segment() -> None:
    start = Pose((0.4, 0.0, 0.2), DOWN)
    path = TimedPath(start, [Pose((0.4, 0.1, 0.2), DOWN), Pose((0.4, 0.1, 0.15), DOWN)], 0.1, 1.0)
    points = path.points(0.01, 0.1)
    assert len(points) == 10 + 5
    positions = np.array([p.position for p, _ in [(start, 0.0), *points]])
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    assert np.all(steps <= 0.01 + 1e-12)
    times = [t for _, t in points]
    assert np.all(np.diff(times) > 0)
    assert times[-1] == pytest.approx(path.duration) == pytest.approx(1.5)
    assert points[-1][0] == path.goal
    # Every point lies on its straight segment.
    assert np.allclose(positions[:11, 0], 0.4) and np.allclose(positions[:11, 2], 0.2)
    assert np.allclose(positions[10:, 1], 0.1)


# -- sim-node's answers -----------------------------------------------------------------------


def test_verdict_json_round_trips_for_each_goal() -> None:
    verdict = Verdict(
        False, ("hook B missed pin B",), 131.5, 2, (TubeEvent(1.25, "grasp", "grasped at s=0.12"),)
    )
    placed = Verdict(True, (), 0.0, 0)
    text = verdicts_to_json({"tube-routine": verdict, "placed": placed})
    back = verdict_from_json(text, "tube-routine")
    assert back == verdict
    assert back.events == verdict.events
    assert verdict_from_json(text, "placed") == placed
    with pytest.raises(DriverError) as caught:
        verdict_from_json(text, "wrapped", "/cavs_sim/verdict")
    assert caught.value.field == "/cavs_sim/verdict.goals"
    assert "placed" in str(caught.value)


def test_a_bad_verdict_or_calibration_answer_names_the_service() -> None:
    with pytest.raises(DriverError) as caught:
        verdict_from_json('{"goals": {"placed": {"success": true}}}', "placed", "/cavs_sim/v")
    assert caught.value.field == "/cavs_sim/v"
    with pytest.raises(DriverError, match="JSON"):
        verdict_from_json("not json", "placed", "/cavs_sim/verdict")
    with pytest.raises(DriverError) as caught:
        calibration_from_json('{"reference_px": {"left": 10.0, "right": 0}}', "/cavs_sim/c")
    assert caught.value.field == "/cavs_sim/c.reference_px.right"


def test_calibration_json_round_trips() -> None:
    refs = {Finger.LEFT: 38415.4, Finger.RIGHT: 38418.6}
    assert calibration_from_json(calibration_to_json(refs, 3.5)) == refs


# -- imports ----------------------------------------------------------------------------------


def test_the_package_and_the_cli_parser_import_without_rclpy() -> None:
    code = (
        "import sys\n"
        "import cavs_tasks.drivers.ros2, cavs_tasks.nodes, cavs_tasks.nodes.commands\n"
        "import cavs_tasks.runtime.session\n"
        "import cavs_tasks.drivers.ros2.config\n"
        "from cavs_tasks.cli import _parser\n"
        "_parser()\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('rclpy', 'sensor_msgs', 'std_msgs', 'rosgraph_msgs'))\n"
        "print(heavy)\n"
        "assert not heavy, heavy\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr + result.stdout


def test_the_cli_parser_imports_neither_opencv_nor_numba() -> None:
    code = (
        "import sys\n"
        "from cavs_tasks.cli import _parser\n"
        "_parser().parse_args(['camera-node', '--left', '0', '--size', '640x480'])\n"
        "heavy = sorted(m for m in sys.modules if m.split('.')[0] in ('cv2', 'numba', 'rclpy'))\n"
        "assert not heavy, heavy\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr + result.stdout
