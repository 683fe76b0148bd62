"""The ROS 2 backend's configuration: names, QoS, joint names and limits, from YAML.

The defaults ship as ``default.yaml`` next to this module (they follow
ur_robot_driver and ros2_control, see ``DESIGN.md``). A user file overrides any
of its keys, and only those; the merged tree is read into frozen dataclasses
that validate on construction. Every problem raises
:class:`~cavs_tasks.errors.ConfigError` naming the dotted field
(``ros2.arm.tool_z_m``), what was expected and what came. An unknown key is an
error that lists the valid ones.

This module does not import rclpy.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from cavs_tasks.drivers.base import FINGERS, Finger
from cavs_tasks.errors import ConfigError

__all__ = [
    "ARM_COMMANDS",
    "CALIBRATION_SOURCES",
    "CAMERA_MEASURES",
    "DEFAULT_CONFIG_FILE",
    "IMAGE_DECODES",
    "QOS_NAMES",
    "SCHEMA_VERSION",
    "ArmSettings",
    "CalibrationSettings",
    "CameraNodeSettings",
    "ClockSettings",
    "GripperJoints",
    "QosSettings",
    "ReportingSettings",
    "Ros2Config",
    "ServiceNames",
    "SimNodeSettings",
    "TopicNames",
    "load_config",
]

SCHEMA_VERSION = 1
"""The config schema this module reads."""

DEFAULT_CONFIG_FILE = Path(__file__).resolve().parent / "default.yaml"
"""The shipped defaults."""

ARM_COMMANDS = ("joint_trajectory", "cartesian")
"""How the arm is commanded: UR joint trajectories (through the IK) or Cartesian targets."""

CALIBRATION_SOURCES = ("auto", "sim", "files", "config", "none")
"""Where the SC reference of each finger comes from (see :class:`CalibrationSettings`)."""

IMAGE_DECODES = ("cdr", "message")
"""How images are read: from the serialized bytes, or as sensor_msgs/Image objects."""

CAMERA_MEASURES = ("frames", "camera")
"""Where the red area is measured: by the backend on the image frames (``topics.image``),
or at the camera (``topics.red_area``, from camera-node or ``sim-node --camera-side``)."""

QOS_NAMES = ("sensor_data", "reliable", "transient_local")
"""The profile names of :mod:`cavs_tasks.drivers.ros2.qos` (kept equal by a test)."""

# A ROS 2 topic or service name, absolute or relative, with {finger} allowed as a placeholder.
_NAME = re.compile(r"^(/|~/)?([A-Za-z_{][A-Za-z0-9_{}]*)(/[A-Za-z_{][A-Za-z0-9_{}]*)*$")
_PER_FINGER = ("image", "compressed_image", "camera_info", "red_area", "r_img", "friction_mode")


class _Section:
    """Reads one mapping of the merged YAML tree, naming fields by their dotted path."""

    def __init__(self, data: object, path: str) -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(path, "a mapping", data)
        self.data: Mapping[str, Any] = data
        self.path = path

    def field(self, key: str) -> str:
        return f"{self.path}.{key}"

    def raw(self, key: str) -> Any:
        if key not in self.data:
            raise ConfigError(self.field(key), "a value (the key is missing)", None, show_got=False)
        return self.data[key]

    def sub(self, key: str) -> _Section:
        return _Section(self.raw(key), self.field(key))

    def number(self, key: str, lo: float, hi: float, *, lo_open: bool = True) -> float:
        value = self.raw(key)
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok:
            above = value > lo if lo_open else value >= lo
            ok = math.isfinite(value) and above and value <= hi
        if not ok:
            bracket = "(" if lo_open else "["
            raise ConfigError(self.field(key), f"a number in {bracket}{lo:g}, {hi:g}]", value)
        return float(value)

    def integer(self, key: str, lo: int, hi: int) -> int:
        value = self.raw(key)
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise ConfigError(self.field(key), f"an integer in [{lo}, {hi}]", value)
        return value

    def flag(self, key: str) -> bool:
        value = self.raw(key)
        if not isinstance(value, bool):
            raise ConfigError(self.field(key), "true or false", value)
        return value

    def text(self, key: str, choices: tuple[str, ...] | None = None) -> str:
        value = self.raw(key)
        if not isinstance(value, str) or not value:
            raise ConfigError(self.field(key), "a non-empty string", value)
        if choices is not None and value not in choices:
            raise ConfigError(self.field(key), f"one of {list(choices)}", value)
        return value

    def name(self, key: str) -> str:
        value = self.raw(key)
        if not isinstance(value, str) or not _NAME.match(value) or "//" in value:
            raise ConfigError(self.field(key), "a ROS 2 name such as /ns/topic", value)
        return value


def _merge(base: Mapping[str, Any], override: Mapping[str, Any], path: str) -> dict[str, Any]:
    """``base`` with ``override``'s keys replaced, recursively; unknown keys are errors."""
    out = dict(base)
    for key, value in override.items():
        field = f"{path}.{key}"
        if key not in base:
            raise ConfigError(field, f"one of the keys {sorted(base)}", key)
        if isinstance(base[key], Mapping):
            if not isinstance(value, Mapping):
                raise ConfigError(field, "a mapping", value)
            out[key] = _merge(base[key], value, field)
        else:
            out[key] = value
    return out


@dataclass(frozen=True)
class ClockSettings:
    """Which clock the backend reads.

    Args:
        use_sim_time: Read time from ``topic`` (rosgraph_msgs/Clock) instead of the system.
        topic: The clock topic.
        max_pause_s: In sim time, how long (wall s) time stands still when clock
            messages stop, as the simulation it follows does; past it the time
            source is taken as dead and time goes on at the wall rate, so every
            stream goes stale and stops the run (:class:`~.node.RosClock`).
    """

    use_sim_time: bool
    topic: str
    max_pause_s: float = 0.15


@dataclass(frozen=True)
class TopicNames:
    """Topic names (DESIGN.md's table, README's camera-node rows).

    ``image``, ``compressed_image``, ``camera_info``, ``red_area``, ``r_img`` and
    ``friction_mode`` hold a ``{finger}`` placeholder, replaced by ``left`` or ``right``.

    Raises:
        ConfigError: If a per-finger name lacks the placeholder.
    """

    joint_states: str
    joint_trajectory: str
    cartesian_target: str
    tcp_pose: str
    finger_commands: str
    finger_states: str
    image: str
    compressed_image: str
    camera_info: str
    red_area: str
    r_img: str
    friction_mode: str
    diagnostics: str
    tree: str
    wrench: str
    operator_target: str
    operator_done: str

    def __post_init__(self) -> None:
        for key in _PER_FINGER:
            if "{finger}" not in getattr(self, key):
                raise ConfigError(
                    f"ros2.topics.{key}",
                    "a name with a {finger} placeholder (one topic per finger)",
                    getattr(self, key),
                )

    def per_finger(self, key: str, finger: Finger) -> str:
        """The per-finger topic ``key`` (one of the placeholder keys above) of ``finger``."""
        template: str = getattr(self, key)
        return template.replace("{finger}", finger.value)


@dataclass(frozen=True)
class ServiceNames:
    """std_srvs/Trigger service names and the service-call timeout (s)."""

    start: str
    stop: str
    continue_: str
    sim_verdict: str
    sim_calibration: str
    timeout_s: float
    wait_for_start: bool


@dataclass(frozen=True)
class QosSettings:
    """QoS profile names (:mod:`~cavs_tasks.drivers.ros2.qos`) per kind of topic, and depth."""

    images: str
    states: str
    commands: str
    depth: int


@dataclass(frozen=True)
class ArmSettings:
    """How the arm is commanded and when a motion has arrived, failed or timed out.

    See ``default.yaml`` for each value's meaning and provenance.
    """

    command: str
    joint_names: tuple[str, ...]
    tool_z_m: float
    max_speed_m_s: float
    max_angular_speed_rad_s: float
    waypoint_spacing_m: float
    waypoint_spacing_rad: float
    max_joint_step_rad: float
    joint_tolerance_rad: float
    position_tolerance_m: float
    orientation_tolerance_rad: float
    timeout_factor: float
    timeout_margin_s: float
    state_timeout_s: float
    hold_time_s: float
    cartesian_rate_hz: float


@dataclass(frozen=True)
class GripperJoints:
    """The fingers: joint names and travel.

    Joint names are read by name from the finger JointState; the travel is in m.
    """

    joint_names: Mapping[Finger, str]
    min_m: float
    max_m: float

    def __post_init__(self) -> None:
        if not self.min_m < self.max_m:
            raise ConfigError("ros2.gripper", "min_m < max_m", (self.min_m, self.max_m))
        names = [self.joint_names[f] for f in FINGERS]
        if len(set(names)) != len(names):
            raise ConfigError("ros2.gripper.joint_names", "two different joint names", names)


@dataclass(frozen=True)
class WrenchSettings:
    """The wrist force/torque sensor: whether there is one, its rate (Hz) and stale limits (s)."""

    enabled: bool
    rate_hz: float
    stale_after_s: float
    max_age_s: float


@dataclass(frozen=True)
class ReportingSettings:
    """Rates of what the backend publishes for other nodes."""

    status_rate_hz: float
    diagnostics_period_s: float
    delivery_window_s: float


@dataclass(frozen=True)
class CalibrationSettings:
    """Where each finger's SC reference red area (the 100 % of eq. (11)) comes from.

    Args:
        source: ``sim``: sim-node's calibration service (required); ``auto``: that
            service if it answers, else none; ``files``: the records ``files``;
            ``config``: ``reference_px``; ``none``: the tree calibrates (a
            Calibrate node).
        files: One calibration record per finger
            (:mod:`cavs_tasks.perception.calibration` YAML), for ``files``.
        reference_px: SC reference area per finger, px (for ``config``).

    Raises:
        ConfigError: If ``files`` or ``config`` is chosen without what it reads.
    """

    source: str
    files: Mapping[Finger, Path] | None
    reference_px: Mapping[Finger, float] | None

    def __post_init__(self) -> None:
        for source, key in (("files", "files"), ("config", "reference_px")):
            if self.source == source and getattr(self, key) is None:
                raise ConfigError(
                    f"ros2.calibration.{key}",
                    f"{{left: ..., right: ...}} when source is {source}",
                    None,
                )


@dataclass(frozen=True)
class CameraNodeSettings:
    """Settings only ``cavs-tasks camera-node`` reads (see ``default.yaml``).

    Args:
        node_name: The node's name.
        start: Trigger service that opens the cameras and publishes.
        stop: Trigger service that releases the cameras.
        calibrate: Trigger service that takes an SC reference of each camera.
        calibration_frames: Frames a calibration takes the median of.
        reconnect_period_s: A camera that is not delivering is reopened this often, s.
        jpeg_quality: Quality of the JPEG CompressedImage, 1-100.
    """

    node_name: str
    start: str
    stop: str
    calibrate: str
    calibration_frames: int
    reconnect_period_s: float
    jpeg_quality: int


@dataclass(frozen=True)
class SimNodeSettings:
    """Settings only sim-node reads."""

    node_name: str
    state_rate_hz: float
    reference_joints_rad: tuple[float, ...]


@dataclass(frozen=True)
class Ros2Config:
    """The whole ROS 2 configuration. Build it with :func:`load_config`."""

    node_name: str
    base_frame: str
    fastdds_profile: str | None
    startup_timeout_s: float
    clock: ClockSettings
    topics: TopicNames
    services: ServiceNames
    qos: QosSettings
    camera_rate_hz: float
    image_decode: str
    camera_measure: str
    wake_on_frames: bool
    arm: ArmSettings
    gripper: GripperJoints
    wrench: WrenchSettings
    reporting: ReportingSettings
    calibration: CalibrationSettings
    camera_node: CameraNodeSettings
    sim_node: SimNodeSettings


def _joint_names(section: _Section, key: str, count: int) -> tuple[str, ...]:
    value = section.raw(key)
    if (
        not isinstance(value, list)
        or len(value) != count
        or not all(isinstance(v, str) and v for v in value)
        or len(set(value)) != count
    ):
        raise ConfigError(section.field(key), f"a list of {count} different joint names", value)
    return tuple(value)


def _finger_map(value: object, field: str, kind: str) -> dict[Finger, Any]:
    if not isinstance(value, Mapping) or set(value) != {f.value for f in FINGERS}:
        raise ConfigError(field, f"a mapping {{left: {kind}, right: {kind}}}", value)
    return {f: value[f.value] for f in FINGERS}


def _arm(s: _Section) -> ArmSettings:
    joints = _joint_names(s, "joint_names", 6)
    return ArmSettings(
        command=s.text("command", ARM_COMMANDS),
        joint_names=joints,
        tool_z_m=s.number("tool_z_m", -1.0, 1.0, lo_open=False),
        max_speed_m_s=s.number("max_speed_m_s", 0.0, 3.0),
        max_angular_speed_rad_s=s.number("max_angular_speed_rad_s", 0.0, 10.0),
        waypoint_spacing_m=s.number("waypoint_spacing_m", 0.0, 1.0),
        waypoint_spacing_rad=s.number("waypoint_spacing_rad", 0.0, math.pi),
        max_joint_step_rad=s.number("max_joint_step_rad", 0.0, 2 * math.pi),
        joint_tolerance_rad=s.number("joint_tolerance_rad", 0.0, 1.0),
        position_tolerance_m=s.number("position_tolerance_m", 0.0, 0.1),
        orientation_tolerance_rad=s.number("orientation_tolerance_rad", 0.0, 1.0),
        timeout_factor=s.number("timeout_factor", 1.0, 100.0, lo_open=False),
        timeout_margin_s=s.number("timeout_margin_s", 0.0, 600.0, lo_open=False),
        state_timeout_s=s.number("state_timeout_s", 0.0, 60.0),
        hold_time_s=s.number("hold_time_s", 0.0, 10.0),
        cartesian_rate_hz=s.number("cartesian_rate_hz", 0.0, 1000.0),
    )


def _gripper(s: _Section) -> GripperJoints:
    names = _finger_map(s.raw("joint_names"), s.field("joint_names"), "joint name")
    for f, name in names.items():
        if not isinstance(name, str) or not name:
            raise ConfigError(s.field(f"joint_names.{f.value}"), "a joint name", name)
    return GripperJoints(
        joint_names=names,
        min_m=s.number("min_m", -1.0, 1.0, lo_open=False),
        max_m=s.number("max_m", -1.0, 1.0, lo_open=False),
    )


def _calibration(s: _Section, base_dir: Path) -> CalibrationSettings:
    raw_files = s.raw("files")
    files: dict[Finger, Path] | None = None
    if raw_files is not None:
        files = {}
        for f, value in _finger_map(raw_files, s.field("files"), "path").items():
            if not isinstance(value, str) or not value:
                raise ConfigError(s.field(f"files.{f.value}"), "a calibration file path", value)
            files[f] = base_dir / Path(value).expanduser()
    raw = s.raw("reference_px")
    refs: dict[Finger, float] | None = None
    if raw is not None:
        refs = {}
        for f, value in _finger_map(raw, s.field("reference_px"), "px").items():
            if not (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
                and value > 0
            ):
                raise ConfigError(
                    s.field(f"reference_px.{f.value}"), "a positive red area in px", value
                )
            refs[f] = float(value)
    return CalibrationSettings(
        source=s.text("source", CALIBRATION_SOURCES), files=files, reference_px=refs
    )


def _camera_node(s: _Section) -> CameraNodeSettings:
    return CameraNodeSettings(
        node_name=s.name("node_name"),
        start=s.name("start"),
        stop=s.name("stop"),
        calibrate=s.name("calibrate"),
        calibration_frames=s.integer("calibration_frames", 1, 10000),
        reconnect_period_s=s.number("reconnect_period_s", 0.0, 3600.0),
        jpeg_quality=s.integer("jpeg_quality", 1, 100),
    )


def _sim_node(s: _Section) -> SimNodeSettings:
    joints = s.raw("reference_joints_rad")
    if not (
        isinstance(joints, list)
        and len(joints) == 6
        and all(isinstance(v, (int, float)) and math.isfinite(v) for v in joints)
    ):
        raise ConfigError(s.field("reference_joints_rad"), "six finite joint angles in rad", joints)
    return SimNodeSettings(
        node_name=s.name("node_name"),
        state_rate_hz=s.number("state_rate_hz", 0.0, 1000.0),
        reference_joints_rad=tuple(float(v) for v in joints),
    )


def _parse(data: Mapping[str, Any], base_dir: Path) -> Ros2Config:
    root = _Section(data, "ros2")
    version = root.raw("schema_version")
    if version != SCHEMA_VERSION:
        raise ConfigError("ros2.schema_version", f"{SCHEMA_VERSION}", version)
    profile = root.raw("fastdds_profile")
    if profile is not None and not (isinstance(profile, str) and profile):
        raise ConfigError("ros2.fastdds_profile", "a shipped profile name or null", profile)
    clock = root.sub("clock")
    topics = root.sub("topics")
    services = root.sub("services")
    qos = root.sub("qos")
    depth = qos.raw("depth")
    if isinstance(depth, bool) or not isinstance(depth, int) or not 1 <= depth <= 100:
        raise ConfigError("ros2.qos.depth", "an integer number of samples in [1, 100]", depth)
    cameras = root.sub("cameras")
    reporting = root.sub("reporting")
    wrench = root.sub("wrench")
    return Ros2Config(
        node_name=root.name("node_name"),
        base_frame=root.text("base_frame"),
        fastdds_profile=profile,
        startup_timeout_s=root.number("startup_timeout_s", 0.0, 3600.0),
        clock=ClockSettings(
            use_sim_time=clock.flag("use_sim_time"),
            topic=clock.name("topic"),
            max_pause_s=clock.number("max_pause_s", 0.0, 10.0, lo_open=False),
        ),
        topics=TopicNames(**{key: topics.name(key) for key in topics.data}),
        services=ServiceNames(
            start=services.name("start"),
            stop=services.name("stop"),
            continue_=services.name("continue"),
            sim_verdict=services.name("sim_verdict"),
            sim_calibration=services.name("sim_calibration"),
            timeout_s=services.number("timeout_s", 0.0, 600.0),
            wait_for_start=services.flag("wait_for_start"),
        ),
        qos=QosSettings(
            images=qos.text("images", QOS_NAMES),
            states=qos.text("states", QOS_NAMES),
            commands=qos.text("commands", QOS_NAMES),
            depth=depth,
        ),
        camera_rate_hz=cameras.number("rate_hz", 0.0, 1000.0),
        image_decode=cameras.text("decode", IMAGE_DECODES),
        camera_measure=cameras.text("measure", CAMERA_MEASURES),
        wake_on_frames=cameras.flag("wake_on_frames"),
        arm=_arm(root.sub("arm")),
        gripper=_gripper(root.sub("gripper")),
        wrench=WrenchSettings(
            enabled=wrench.flag("enabled"),
            rate_hz=wrench.number("rate_hz", 0.0, 10000.0),
            stale_after_s=wrench.number("stale_after_s", 0.0, 10.0),
            max_age_s=wrench.number("max_age_s", 0.0, 60.0),
        ),
        reporting=ReportingSettings(
            status_rate_hz=reporting.number("status_rate_hz", 0.0, 1000.0),
            diagnostics_period_s=reporting.number("diagnostics_period_s", 0.0, 3600.0),
            delivery_window_s=reporting.number("delivery_window_s", 0.0, 3600.0),
        ),
        calibration=_calibration(root.sub("calibration"), base_dir),
        camera_node=_camera_node(root.sub("camera_node")),
        sim_node=_sim_node(root.sub("sim_node")),
    )


def _read(path: Path) -> Mapping[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(
            "ros2 config file", "a readable YAML file", str(path), detail=exc.strerror or str(exc)
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError("ros2 config file", "valid YAML", str(path), detail=str(exc)) from None
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise ConfigError("ros2", "a YAML mapping at the top of the file", data)
    return data


def load_config(
    path: str | Path | None = None, overrides: Mapping[str, Any] | None = None
) -> Ros2Config:
    """The shipped defaults, overridden by the file ``path`` and then by ``overrides``.

    Args:
        path: A YAML file with any subset of ``default.yaml``'s keys (None: defaults
            only). Relative calibration file paths are taken from its folder.
        overrides: A nested mapping applied last, with the same keys (for tests and
            command-line options).

    Raises:
        ConfigError: For an unreadable file, bad YAML, an unknown key, another schema
            version or a bad value; the message names the dotted field.
    """
    data: dict[str, Any] = dict(_read(DEFAULT_CONFIG_FILE))
    base_dir = Path.cwd()
    if path is not None:
        data = _merge(data, _read(Path(path)), "ros2")
        base_dir = Path(path).resolve().parent
    if overrides:
        data = _merge(data, overrides, "ros2")
    return _parse(data, base_dir)
