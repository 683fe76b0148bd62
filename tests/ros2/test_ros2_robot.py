"""The ROS 2 robot over real DDS, against a scripted robot in another node (no simulator).

Each test has its own domain. A :class:`FakeRobot` stands where the UR driver and the
gripper controller would be; the backend under test is the real one.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
import pytest

pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Vector3, Vector3Stamped
from rclpy.exceptions import InvalidHandle
from ros2_helpers import (
    FakeRobot,
    call_trigger,
    isolate_domain,
    observer,
    record,
    wait_for,
    write_config,
)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float64MultiArray, Header
from trajectory_msgs.msg import JointTrajectory

from cavs_tasks.drivers.base import FINGERS, Finger, MotionState, Pose, StampedGripper
from cavs_tasks.drivers.ros2.backend import Ros2Backend
from cavs_tasks.drivers.ros2.config import Ros2Config, load_config
from cavs_tasks.drivers.ros2.conversions import (
    duration_from_msg,
    image_to_msg,
    joint_state_to_msg,
    time_to_msg,
)
from cavs_tasks.drivers.ros2.qos import qos_profile
from cavs_tasks.errors import CalibrationError, SafetyLimitError, StaleDataError
from cavs_tasks.kinematics import forward_pose, inverse, nearest
from cavs_tasks.model.geometry import CavsGeometry
from cavs_tasks.runtime.runner import Runner
from cavs_tasks.runtime.session import friction_loop_for
from cavs_tasks.task.plan import Planner
from cavs_tasks.task.scene import load_scene

pytestmark = [pytest.mark.ros2, pytest.mark.timeout(60)]

SCENE = load_scene()
HOME = SCENE.poses["home"]
FINGER_STATE = {Finger.LEFT: 0.010, Finger.RIGHT: 0.011}


@pytest.fixture(autouse=True)
def _domain(monkeypatch: pytest.MonkeyPatch) -> int:
    return isolate_domain(monkeypatch)


@pytest.fixture
def make_backend(tmp_path: Path) -> Iterator[Any]:
    """``make_backend(overrides) -> (backend, config)``; every backend is closed afterwards."""
    made: list[Ros2Backend] = []

    def make(overrides: dict[str, Any] | None = None) -> tuple[Ros2Backend, Ros2Config]:
        settings: dict[str, Any] = {"reporting": {"diagnostics_period_s": 0.1}}
        for key, value in (overrides or {}).items():
            settings[key] = {**settings.get(key, {}), **value}
        config = load_config(write_config(tmp_path / f"ros{len(made)}.yaml", settings))
        backend = Ros2Backend(config, SCENE.workspace)
        made.append(backend)
        return backend, config

    yield make
    for backend in made:
        backend.close()


@pytest.fixture
def peer() -> Iterator[Any]:
    """The other side of the wire: a node of the test in the same domain."""
    with observer() as session:
        yield session


def connected(backend: Ros2Backend, topic: str, recorder: Any) -> bool:
    """The backend's publisher on ``topic`` and the recorder's subscription see each other."""
    return (
        backend.session.node.count_subscribers(topic) > 0
        and recorder.subscription.get_publisher_count() > 0
    )


def home_joints(config: Ros2Config) -> np.ndarray:
    solutions = inverse(HOME, tool_z_m=config.arm.tool_z_m)
    return nearest(solutions, config.sim_node.reference_joints_rad)


# -- cameras -------------------------------------------------------------------------------


def padded_bgr8(image: np.ndarray, stamp: float, pad: int) -> Image:
    """A bgr8 Image whose rows carry ``pad`` bytes of 0xAB after the pixels."""
    h, w, _ = image.shape
    rows = np.full((h, w * 3 + pad), 0xAB, dtype=np.uint8)
    rows[:, : w * 3] = image.reshape(h, w * 3)
    msg = image_to_msg(image, stamp, "fingertip_left")
    msg.step = w * 3 + pad
    msg.data = rows.tobytes()
    return msg


@pytest.mark.parametrize("decode", ["cdr", "message"])
def test_bgr8_rgb8_and_mono8_frames_become_the_newest_bgr_frame(
    make_backend: Any, peer: Any, decode: str
) -> None:
    backend, config = make_backend({"cameras": {"decode": decode}})
    topic = config.topics.per_finger("image", Finger.LEFT)
    pub = peer.node.create_publisher(Image, topic, qos_profile("reliable"))
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    rng = np.random.default_rng(5)
    bgr = rng.integers(0, 256, (6, 5, 3), dtype=np.uint8)
    gray = rng.integers(0, 256, (6, 5), dtype=np.uint8)
    cases = [
        (padded_bgr8(bgr, 12.25, pad=7), bgr, 12.25),
        (image_to_msg(bgr, 13.5, "fingertip_left", "rgb8"), bgr, 13.5),
        (image_to_msg(gray, 14.75, "fingertip_left", "mono8"), np.dstack([gray] * 3), 14.75),
    ]
    for seq, (msg, expected, stamp) in enumerate(cases, start=1):
        pub.publish(msg)
        assert wait_for(lambda n=seq: backend.cameras.stats(Finger.LEFT).accepted == n, 5.0)
        frame = backend.cameras.latest(Finger.LEFT)
        assert frame is not None
        assert frame.seq == seq
        assert frame.stamp == pytest.approx(stamp, abs=1e-9)
        assert frame.image.shape == (6, 5, 3)
        np.testing.assert_array_equal(frame.image, expected)
    assert backend.cameras.latest(Finger.RIGHT) is None
    assert backend.cameras.stats(Finger.LEFT).rejected == 0


def camera_status(msg: DiagnosticArray, finger: Finger) -> dict[str, str] | None:
    for status in msg.status:
        if status.name.endswith(f"{finger.value} fingertip camera"):
            return {
                "level": status.level,
                "message": status.message,
                **{kv.key: kv.value for kv in status.values},
            }
    return None


def test_malformed_images_are_rejected_counted_in_diagnostics_and_do_not_crash(
    make_backend: Any, peer: Any
) -> None:
    backend, config = make_backend()
    topic = config.topics.per_finger("image", Finger.LEFT)
    diagnostics = record(peer, DiagnosticArray, config.topics.diagnostics)
    pub = peer.node.create_publisher(Image, topic, qos_profile("reliable"))
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    good = np.full((4, 4, 3), 90, dtype=np.uint8)
    stats = lambda: backend.cameras.stats(Finger.LEFT)  # noqa: E731

    pub.publish(image_to_msg(good, 1.0, "fingertip_left"))
    assert wait_for(lambda: stats().accepted == 1, 5.0)

    wrong_encoding = image_to_msg(good, 2.0, "fingertip_left")
    wrong_encoding.encoding = "yuv422"
    pub.publish(wrong_encoding)
    assert wait_for(lambda: stats().rejected == 1, 5.0)
    assert "image.encoding" in stats().last_rejection

    short = image_to_msg(good, 3.0, "fingertip_left")
    short.data = bytes(4 * 4 * 3 - 5)  # not height x step
    pub.publish(short)
    assert wait_for(lambda: stats().rejected == 2, 5.0)
    assert "image.data" in stats().last_rejection
    assert "48" in stats().last_rejection  # the length expected

    frame = backend.cameras.latest(Finger.LEFT)
    assert frame is not None and frame.stamp == 1.0 and frame.seq == 1

    def reported() -> bool:
        for msg in diagnostics.all():
            status = camera_status(msg, Finger.LEFT)
            if status is not None and status["frames_rejected"] == "2":
                return True
        return False

    assert wait_for(reported, 5.0)
    status = next(
        s
        for m in diagnostics.all()
        if (s := camera_status(m, Finger.LEFT)) and s["frames_rejected"] == "2"
    )
    assert "image.data" in status["last_rejection"]
    assert status["frames_accepted"] == "1"
    assert status["topic"] == topic
    assert {"frame_age_s", "delivery_rate_hz"} <= set(status)
    # The right camera has seen nothing: an error, said so.
    right = camera_status(diagnostics.all()[-1], Finger.RIGHT)
    assert right is not None and right["level"] == DiagnosticStatus.ERROR
    assert right["message"] == "no frame yet"

    pub.publish(image_to_msg(good, 4.0, "fingertip_left"))
    assert wait_for(lambda: stats().accepted == 2, 5.0)
    assert backend.session.spinning
    assert backend.session.callback_errors == {}


def test_start_up_names_every_topic_that_delivered_nothing(make_backend: Any) -> None:
    backend, config = make_backend()
    started = time.monotonic()
    with pytest.raises(StaleDataError) as caught:
        backend.wait_ready(timeout_s=0.5)
    assert time.monotonic() - started >= 0.5
    message = str(caught.value)
    for topic in (
        "/fingertip/left/image_raw",
        "/fingertip/right/image_raw",
        config.topics.joint_states,
        config.topics.finger_states,
    ):
        assert topic in caught.value.field
    assert "within 0.5 s" in message
    assert "publishers seen" in message


# -- gripper -------------------------------------------------------------------------------


def test_finger_commands_are_absolute_pairs_and_refused_beyond_travel(
    make_backend: Any, peer: Any
) -> None:
    backend, config = make_backend()
    FakeRobot(peer, config, home_joints(config), FINGER_STATE)
    commands = record(peer, Float64MultiArray, config.topics.finger_commands)
    gripper = backend.gripper
    assert wait_for(lambda: gripper.state.get() is not None, 10.0)
    assert gripper.positions() == FINGER_STATE  # read by name among other joints
    assert wait_for(lambda: connected(backend, config.topics.finger_commands, commands), 5.0)

    gripper.command_positions({Finger.LEFT: 0.008})  # the right stays where it is measured
    gripper.command_positions({Finger.RIGHT: 0.009})  # the left stays where it was commanded
    with pytest.raises(SafetyLimitError) as caught:
        gripper.command_positions({Finger.LEFT: 0.007, Finger.RIGHT: 0.025})
    assert caught.value.field == "finger.right"
    with pytest.raises(SafetyLimitError):
        gripper.command_positions({Finger.LEFT: math.nan})
    gripper.hold()
    assert wait_for(lambda: len(commands.all()) == 3, 5.0)
    sent = [list(m.data) for m in commands.all()]
    assert sent == [[0.008, 0.011], [0.008, 0.009], [0.010, 0.011]]
    assert gripper.last_command == FINGER_STATE


# -- arm: joint trajectories ---------------------------------------------------------------


def offset(pose: Pose, dx: float, dy: float, dz: float) -> Pose:
    x, y, z = pose.position
    return Pose((x + dx, y + dy, z + dz), pose.orientation)


def test_a_move_is_sent_as_an_ik_joint_trajectory_and_succeeds_on_arrival(
    make_backend: Any, peer: Any
) -> None:
    backend, config = make_backend()
    start = home_joints(config)
    FakeRobot(peer, config, start, FINGER_STATE, follow=True)
    trajectories = record(peer, JointTrajectory, config.topics.joint_trajectory)
    arm = backend.arm
    assert wait_for(arm.has_state, 10.0)
    assert wait_for(lambda: connected(backend, config.topics.joint_trajectory, trajectories), 5.0)
    assert arm.pose().position == pytest.approx(HOME.position, abs=1e-9)
    target = offset(HOME, 0.03, 0.02, -0.05)
    t0 = backend.clock.now()
    arm.move_to(target, 0.1)
    assert arm.status().state is MotionState.RUNNING
    assert wait_for(lambda: len(trajectories.all()) == 1, 5.0)
    msg = trajectories.all()[0]
    assert tuple(msg.joint_names) == config.arm.joint_names
    points = [np.array(p.positions) for p in msg.points]
    times = [duration_from_msg(p.time_from_start) for p in msg.points]
    distance = math.dist(HOME.position, target.position)
    assert len(points) == math.ceil(distance / config.arm.waypoint_spacing_m)
    assert times[-1] == pytest.approx(distance / 0.1, rel=1e-6)
    assert np.all(np.diff(times) > 0)
    steps = np.abs(np.diff(np.vstack([start, *points]), axis=0))
    assert steps.max() < 0.05  # nearest solutions: no branch jump
    reached = forward_pose(points[-1], tool_z_m=config.arm.tool_z_m)
    assert reached.position == pytest.approx(target.position, abs=1e-6)
    # Each point is on the straight line from the start to the target.
    for p in points:
        xyz = np.array(forward_pose(p, tool_z_m=config.arm.tool_z_m).position)
        along = np.cross(xyz - HOME.xyz, target.xyz - HOME.xyz)
        assert np.linalg.norm(along) / distance < 1e-6
    assert wait_for(lambda: arm.status().state is not MotionState.RUNNING, 5.0)
    assert arm.status().state is MotionState.SUCCEEDED
    assert backend.clock.now() - t0 >= times[-1]  # not before the planned duration
    assert arm.pose().position == pytest.approx(target.position, abs=1e-6)


def test_a_motion_that_does_not_arrive_fails_with_the_remaining_error(
    make_backend: Any, peer: Any
) -> None:
    backend, config = make_backend({"arm": {"timeout_factor": 1.0, "timeout_margin_s": 0.3}})
    robot = FakeRobot(peer, config, home_joints(config), FINGER_STATE)  # never moves
    arm = backend.arm
    assert wait_for(arm.has_state, 10.0)
    arm.move_to(offset(HOME, 0.02, 0.0, 0.0), 0.1)  # 0.2 s planned, 0.5 s allowed
    started = time.monotonic()
    assert wait_for(lambda: arm.status().state is not MotionState.RUNNING, 5.0)
    status = arm.status()
    assert status.state is MotionState.FAILED
    assert time.monotonic() - started >= 0.4
    assert "did not arrive within 0.5 s" in status.reason
    assert "rad from its goal" in status.reason
    assert any(name in status.reason for name in config.arm.joint_names)

    with robot.lock:
        robot.publishing = False  # the joint states fall silent
    arm.move_to(offset(HOME, -0.02, 0.0, 0.0), 0.01)
    assert wait_for(lambda: arm.status().state is not MotionState.RUNNING, 5.0)
    assert arm.status().state is MotionState.FAILED
    assert f"no {config.topics.joint_states} for" in arm.status().reason


def test_stop_and_cancel_send_a_hold_at_the_measured_joints(make_backend: Any, peer: Any) -> None:
    backend, config = make_backend()
    start = home_joints(config)
    FakeRobot(peer, config, start, FINGER_STATE)
    trajectories = record(peer, JointTrajectory, config.topics.joint_trajectory)
    arm = backend.arm
    assert wait_for(arm.has_state, 10.0)
    assert wait_for(lambda: connected(backend, config.topics.joint_trajectory, trajectories), 5.0)
    arm.move_to(offset(HOME, 0.05, 0.0, 0.0), 0.05)
    arm.cancel()
    assert arm.status() == type(arm.status())(MotionState.CANCELLED, "cancelled")
    arm.move_to(offset(HOME, 0.05, 0.0, 0.0), 0.05)
    arm.stop()
    assert arm.status().state is MotionState.FAILED
    assert arm.status().reason == "protective stop"
    arm.stop()  # safe to call twice: one more hold
    assert wait_for(lambda: len(trajectories.all()) == 5, 5.0)
    holds = [m for i, m in enumerate(trajectories.all()) if i in (1, 3, 4)]
    for hold in holds:
        assert len(hold.points) == 1
        np.testing.assert_allclose(hold.points[0].positions, start, atol=1e-12)
        assert duration_from_msg(hold.points[0].time_from_start) == config.arm.hold_time_s


def test_refused_motions_send_nothing(make_backend: Any, peer: Any) -> None:
    backend, config = make_backend()
    FakeRobot(peer, config, home_joints(config), FINGER_STATE)
    trajectories = record(peer, JointTrajectory, config.topics.joint_trajectory)
    arm = backend.arm
    assert wait_for(arm.has_state, 10.0)
    assert wait_for(lambda: connected(backend, config.topics.joint_trajectory, trajectories), 5.0)
    refusals = [
        ([offset(HOME, 0.01, 0.0, 0.0)], 0.0, "speed"),
        ([offset(HOME, 0.01, 0.0, 0.0)], 1.0, "speed"),
        ([HOME, Pose((0.9, 0.0, 0.2), HOME.orientation)], 0.1, "waypoints[1]"),
        ([Pose((0.74, 0.34, 0.49), HOME.orientation)], 0.1, "ik.target"),  # out of reach
    ]
    for waypoints, speed, field in refusals:
        with pytest.raises(SafetyLimitError) as caught:
            arm.move_along(waypoints, speed)
        assert caught.value.field == field
        assert arm.status().state is MotionState.IDLE
    arm.move_to(offset(HOME, 0.0, 0.01, 0.0), 0.1)
    assert wait_for(lambda: len(trajectories.all()) >= 1, 5.0)
    assert len(trajectories.all()) == 1


# -- arm: Cartesian targets ----------------------------------------------------------------


def test_cartesian_mode_streams_the_path_and_reads_the_tcp_pose(
    make_backend: Any, peer: Any
) -> None:
    from geometry_msgs.msg import PoseStamped

    backend, config = make_backend({"arm": {"command": "cartesian"}})
    FakeRobot(peer, config, home_joints(config), FINGER_STATE, follow=True)
    targets = record(peer, PoseStamped, config.topics.cartesian_target)
    arm = backend.arm
    assert wait_for(arm.has_state, 10.0)
    assert wait_for(lambda: connected(backend, config.topics.cartesian_target, targets), 5.0)
    assert arm.pose().position == pytest.approx(HOME.position, abs=1e-9)
    target = offset(HOME, 0.04, -0.03, 0.0)
    arm.move_to(target, 0.1)  # 0.05 m: 0.5 s, streamed at 50 Hz
    assert wait_for(lambda: arm.status().state is not MotionState.RUNNING, 5.0)
    assert arm.status().state is MotionState.SUCCEEDED

    # The goal itself was the last target sent (it may still be on the wire).
    def goal_received() -> bool:
        sent = targets.all()
        last = sent[-1].pose.position if sent else None
        return last is not None and math.dist((last.x, last.y, last.z), target.position) < 1e-9

    assert wait_for(goal_received, 5.0)
    sent = targets.all()
    assert len(sent) >= 10
    assert {m.header.frame_id for m in sent} == {config.base_frame}
    xyz = np.array([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in sent])
    progress = (xyz - HOME.xyz) @ (target.xyz - HOME.xyz) / 0.05**2
    assert np.all(np.diff(progress) >= -1e-9)  # forward along the line only
    across = np.linalg.norm(np.cross(xyz - HOME.xyz, target.xyz - HOME.xyz), axis=1)
    assert across.max() < 1e-9
    assert wait_for(lambda: math.dist(arm.pose().position, target.position) < 1e-9, 5.0)


# -- services and time ---------------------------------------------------------------------


def test_the_continue_service_confirms_the_pending_operator_step(
    make_backend: Any, peer: Any
) -> None:
    backend, config = make_backend()
    nothing = call_trigger(peer, config.services.continue_)
    assert not nothing.success and "no operator step" in nothing.message
    backend.operator.request("turn the plate by hand")
    assert not backend.operator.confirmed()
    answer = call_trigger(peer, config.services.continue_)
    assert answer.success and "turn the plate by hand" in answer.message
    assert backend.operator.confirmed()
    again = call_trigger(peer, config.services.continue_)
    assert not again.success
    backend.operator.request("next")  # a new request clears the confirmation
    assert not backend.operator.confirmed()


def test_the_stop_service_stops_the_run_and_holds_the_fingers(make_backend: Any, peer: Any) -> None:
    backend, config = make_backend()
    FakeRobot(peer, config, home_joints(config), FINGER_STATE)
    commands = record(peer, Float64MultiArray, config.topics.finger_commands)
    assert wait_for(lambda: backend.gripper.state.get() is not None, 10.0)
    loop = friction_loop_for(backend.robot, "eq12", CavsGeometry())
    backend.attach(loop, 0.005, loop.settings.stale_after_s)
    assert backend.stop_requested() is None
    assert not call_trigger(peer, config.services.start).success  # already started
    answer = call_trigger(peer, config.services.stop)
    assert answer.success
    assert call_trigger(peer, config.services.stop).message == "already stopping"
    reason = backend.stop_requested()
    assert reason is not None and config.services.stop in reason
    forever = py_trees.behaviours.Running(name="Forever")
    runner = Runner(forever, backend, loop, Planner(load_scene()))
    runner.setup()
    result = runner.run()
    assert result.outcome == "failure" and result.stopped == reason
    assert wait_for(lambda: len(commands.all()) >= 1, 5.0)
    assert list(commands.all()[-1].data) == [FINGER_STATE[f] for f in FINGERS]


def test_a_run_can_wait_for_the_start_service(make_backend: Any, peer: Any) -> None:
    backend, config = make_backend({"services": {"wait_for_start": True}})
    assert backend.wait_for_start(timeout_s=0.2) is False
    result: list[bool] = []
    waiter = threading.Thread(target=lambda: result.append(backend.wait_for_start(10.0)))
    waiter.start()
    answer = call_trigger(peer, config.services.start)
    waiter.join(10.0)
    assert answer.success and answer.message == "started"
    assert result == [True]


def test_advance_to_sleeps_until_the_system_clock_reads_t(make_backend: Any) -> None:
    backend, _ = make_backend()
    assert backend.clock.now() == pytest.approx(time.time(), abs=0.05)
    target = backend.clock.now() + 0.15
    started = time.monotonic()
    backend.advance_to(target)
    assert backend.clock.now() >= target
    assert 0.14 <= time.monotonic() - started < 0.5


@pytest.mark.parametrize("wake", [True, False])
def test_a_frame_ends_the_wait_only_with_wake_on_frames(
    make_backend: Any, peer: Any, wake: bool
) -> None:
    backend, config = make_backend({"cameras": {"wake_on_frames": wake}})
    topic = config.topics.per_finger("image", Finger.RIGHT)
    pub = peer.node.create_publisher(Image, topic, qos_profile("reliable"))
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    frame = image_to_msg(np.zeros((4, 4, 3), np.uint8), 1.0, "fingertip_right")
    backend.advance_to(backend.clock.now() + 0.01)  # settle what the backend has seen
    timer = threading.Timer(0.2, pub.publish, [frame])
    timer.start()
    started = time.monotonic()
    backend.advance_to(backend.clock.now() + 1.0)
    waited = time.monotonic() - started
    timer.join()
    assert backend.cameras.stats(Finger.RIGHT).accepted == 1
    if wake:
        assert 0.19 <= waited < 0.6  # ended by the frame, not by the clock
        # A frame that came since the last wait ended ends the next one at once.
        pub.publish(frame)
        assert wait_for(lambda: backend.cameras.stats(Finger.RIGHT).accepted == 2, 5.0)
        started = time.monotonic()
        backend.advance_to(backend.clock.now() + 1.0)
        assert time.monotonic() - started < 0.1
    else:
        assert waited >= 0.99


def test_with_wake_on_frames_a_finger_state_ends_the_wait_too(make_backend: Any, peer: Any) -> None:
    # A frame is stepped on once a finger position at or after its capture is known: the
    # state that brings it ends the wait, so the loop does not wait for its next look.
    backend, config = make_backend()
    pub = peer.node.create_publisher(
        JointState, config.topics.finger_states, qos_profile("reliable")
    )
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    names = config.gripper.joint_names
    msg = joint_state_to_msg({names[f]: FINGER_STATE[f] for f in FINGERS}, time.time())
    backend.advance_to(backend.clock.now() + 0.01)  # settle what the backend has seen
    timer = threading.Timer(0.2, pub.publish, [msg])
    timer.start()
    started = time.monotonic()
    backend.advance_to(backend.clock.now() + 1.0)
    waited = time.monotonic() - started
    timer.join()
    assert backend.gripper.state.count == 1
    assert 0.19 <= waited < 0.6  # ended by the state, not by the clock


def test_sim_time_follows_clock_stands_still_in_a_pause_and_goes_on_past_it(
    make_backend: Any, peer: Any
) -> None:
    pause = 0.5
    backend, config = make_backend({"clock": {"use_sim_time": True, "max_pause_s": pause}})
    clock = backend.clock
    assert not clock.has_time and clock.now() == 0.0
    pub = peer.node.create_publisher(Clock, config.clock.topic, qos_profile("reliable"))
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    pub.publish(Clock(clock=time_to_msg(100.0)))
    assert wait_for(lambda: clock.has_time, 5.0)
    assert 100.0 <= clock.now() < 100.5
    pub.publish(Clock(clock=time_to_msg(105.0)))
    assert wait_for(lambda: clock.now() >= 105.0, 5.0)
    pub.publish(Clock(clock=time_to_msg(104.9)))  # a hair behind: the clock does not go back
    assert wait_for(lambda: clock.ticks == 3, 5.0)
    assert clock.now() >= 105.0
    pub.publish(Clock(clock=time_to_msg(50.0)))  # a restarted time source: followed
    assert wait_for(lambda: clock.ticks == 4, 5.0)
    assert clock.jumps == 1
    # /clock stops: time stands still, as the simulation it follows does ...
    started, t0 = time.monotonic(), clock.now()
    assert t0 == 50.0
    # ... until the pause is over; then it goes on at the wall rate, so waits end (and data
    # goes stale): a wait for 0.3 s ends 0.3 s after the pause. advance_to may return early
    # on a wake (a frame or a clock message); the runner then waits again, as here.
    while clock.now() < t0 + 0.3 and time.monotonic() - started < 5.0:
        backend.advance_to(t0 + 0.3)
    waited = time.monotonic() - started
    assert clock.now() >= t0 + 0.3
    assert 0.3 <= waited < pause + 0.8


def test_in_sim_time_a_clock_message_past_t_ends_the_wait(make_backend: Any, peer: Any) -> None:
    backend, config = make_backend({"clock": {"use_sim_time": True}})
    pub = peer.node.create_publisher(Clock, config.clock.topic, qos_profile("reliable"))
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    pub.publish(Clock(clock=time_to_msg(10.0)))
    assert wait_for(lambda: backend.clock.has_time, 5.0)
    # The wait is for 30 s of sim time; a /clock message 0.1 s in moves time past it.
    timer = threading.Timer(0.1, pub.publish, [Clock(clock=time_to_msg(60.0))])
    timer.start()
    started = time.monotonic()
    backend.advance_to(40.0)
    timer.join()
    assert backend.clock.now() >= 40.0
    assert time.monotonic() - started < 1.0


# -- red areas measured at the camera (cameras.measure: camera) ----------------------------

#: SC reference areas of the loop's own calibration in these tests, px.
LOOP_REFERENCES = {Finger.LEFT: 400.0, Finger.RIGHT: 500.0}


def camera_side(make_backend: Any, peer: Any) -> tuple[Ros2Backend, Any, dict[Finger, Any]]:
    """A backend reading red areas, its loop (eq12, LOOP_REFERENCES), a publisher per finger."""
    backend, config = make_backend({"cameras": {"measure": "camera"}})
    FakeRobot(peer, config, home_joints(config), FINGER_STATE)
    pubs = {
        f: peer.node.create_publisher(
            Vector3Stamped, config.topics.per_finger("red_area", f), qos_profile("reliable")
        )
        for f in FINGERS
    }
    assert wait_for(lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), 10.0)
    assert wait_for(lambda: backend.gripper.state.get() is not None, 10.0)
    loop = friction_loop_for(backend.robot, "eq12", CavsGeometry(), LOOP_REFERENCES)
    return backend, loop, pubs


def stepping_on_red_areas(
    make_backend: Any, peer: Any
) -> tuple[Ros2Backend, Any, dict[Finger, Any], Any]:
    """:func:`camera_side` after one healthy step on both cameras, and its finger commands."""
    backend, loop, pubs = camera_side(make_backend, peer)
    commands = record(peer, Float64MultiArray, backend.config.topics.finger_commands)
    publish_areas(backend, pubs, {Finger.LEFT: 200.0, Finger.RIGHT: 300.0})
    loop.step()
    assert loop.fault is None
    return backend, loop, pubs, commands


def publish_areas(
    backend: Ros2Backend, pubs: dict[Finger, Any], areas: dict[Finger, float]
) -> float:
    """Publish one red area per finger, stamped now, as an uncalibrated camera; the stamp."""
    stamp = time.time()
    before = {f: backend.cameras.stats(f) for f in areas}
    for f, area in areas.items():
        # The camera's own r_img and SC reference (x, z) are not the loop's: ignored.
        msg = Vector3Stamped(header=Header(stamp=time_to_msg(stamp), frame_id=f"fingertip_{f}"))
        msg.vector = Vector3(x=0.99, y=area, z=123.0)
        pubs[f].publish(msg)
    for f in areas:
        seen = before[f].accepted + before[f].rejected

        def arrived(f: Finger = f, seen: int = seen) -> bool:
            stats = backend.cameras.stats(f)
            return stats.accepted + stats.rejected > seen

        assert wait_for(arrived, 5.0)
    return stamp


def test_camera_mode_steps_the_loop_on_red_areas_over_its_own_calibration(
    make_backend: Any, peer: Any
) -> None:
    backend, loop, pubs = camera_side(make_backend, peer)
    assert backend.cameras.topic(Finger.LEFT) == "/fingertip/left/red_area"
    for n, areas in enumerate(
        ({Finger.LEFT: 200.0, Finger.RIGHT: 300.0}, {Finger.LEFT: 420.0, Finger.RIGHT: 0.0}), 1
    ):
        stamp = publish_areas(backend, pubs, areas)
        # A finger state measured after the capture pairs the frame with its position.
        assert wait_for(lambda s=stamp: backend.gripper.stamped_positions()[0] > s, 5.0)
        loop.step()
        assert loop.fault is None
        for f, area in areas.items():
            frame = backend.cameras.latest(f)
            assert frame is not None and frame.image is None and frame.seq == n
            assert frame.red_area_px == area and frame.stamp == pytest.approx(stamp, abs=1e-6)
            state = loop.state(f)
            assert state.r_img == area / LOOP_REFERENCES[f]  # the loop's SC, not the camera's
            assert state.stamp == frame.stamp
            assert loop.red_area(f) == (area, frame.stamp)
    assert loop.frames_used == 4
    assert backend.cameras.stats(Finger.LEFT).rejected == 0


def step_until_fault(loop: Any, timeout_s: float, during: Any = None) -> float:
    """Step ``loop`` every 5 ms (calling ``during()`` first) until it faults; the wall time."""
    started = time.monotonic()
    while loop.fault is None and time.monotonic() - started < timeout_s:
        if during is not None:
            during()
        loop.step()
        time.sleep(0.005)
    return time.monotonic() - started


def test_a_nan_or_negative_red_area_is_rejected_by_name_and_the_fingers_hold(
    make_backend: Any, peer: Any
) -> None:
    backend, loop, pubs, commands = stepping_on_red_areas(make_backend, peer)
    stats = lambda: backend.cameras.stats(Finger.LEFT)  # noqa: E731
    for bad in (math.nan, -5.0):
        publish_areas(backend, pubs, {Finger.LEFT: bad})
        assert "red_area.vector.y" in stats().last_rejection  # the field, named
    assert stats().rejected == 2 and stats().accepted == 1

    # Only bad areas from the left camera (the right one stays healthy): no new frame,
    # so the left stream goes stale and the loop stops and holds; never a crash.
    def bad_left_good_right() -> None:
        msg = Vector3Stamped(header=Header(stamp=time_to_msg(time.time())))
        msg.vector = Vector3(x=math.nan, y=math.nan, z=math.nan)
        pubs[Finger.LEFT].publish(msg)
        good = Vector3Stamped(header=Header(stamp=time_to_msg(time.time())))
        good.vector = Vector3(x=math.nan, y=300.0, z=math.nan)
        pubs[Finger.RIGHT].publish(good)

    step_until_fault(loop, 2.0, bad_left_good_right)
    assert loop.fault is not None and loop.fault.finger is Finger.LEFT
    assert loop.fault.reason.startswith("left camera stale: no new frame for")
    assert stats().rejected > 2 and stats().accepted == 1
    assert wait_for(lambda: len(commands.all()) >= 1, 5.0)
    assert list(commands.all()[-1].data) == [FINGER_STATE[f] for f in FINGERS]  # held, not opened
    assert backend.session.callback_errors == {}


def test_a_silent_red_area_stream_goes_stale_and_stops_the_loop(
    make_backend: Any, peer: Any
) -> None:
    _, loop, _, commands = stepping_on_red_areas(make_backend, peer)
    waited = step_until_fault(loop, 2.0)  # nothing published any more
    limit = loop.settings.stale_after_s
    assert loop.fault is not None and "camera stale: no new frame for" in loop.fault.reason
    # Silence counts from the last arrival, a few ms before the steps began.
    assert limit - 0.05 <= waited < limit + 0.3
    assert wait_for(lambda: len(commands.all()) >= 1, 5.0)
    assert list(commands.all()[-1].data) == [FINGER_STATE[f] for f in FINGERS]  # held, not opened


# -- calibration records -------------------------------------------------------------------


def test_calibration_records_must_fit_the_finger_the_camera_and_the_detector(
    make_backend: Any, peer: Any, tmp_path: Path
) -> None:
    from cavs_tasks.perception.calibration import calibrate, save_calibration
    from cavs_tasks.perception.detector import DetectorConfig, RedAreaDetector
    from cavs_tasks.perception.render import FingertipRenderer, RenderConfig

    def sc_frame(width: int, height: int) -> np.ndarray:
        renderer = FingertipRenderer(
            RenderConfig(width_px=width, height_px=height),
            CavsGeometry(),
            np.random.default_rng(3),
        )
        return renderer.render(3.5)

    frame = sc_frame(64, 48)
    records = {
        "left": calibrate("left", [frame]),
        "right": calibrate("right", [frame]),
        "small": calibrate("right", [sc_frame(32, 24)]),
        "other-detector": calibrate(
            "right", [frame], RedAreaDetector(DetectorConfig(min_contrast_dn=55.0))
        ),
    }
    paths = {k: str(save_calibration(r, tmp_path / f"{k}.yaml")) for k, r in records.items()}
    cases = [
        ({"left": paths["left"], "right": paths["right"]}, None),
        ({"left": paths["right"], "right": paths["right"]}, ": finger"),
        ({"left": paths["left"], "right": paths["small"]}, ": image"),
        ({"left": paths["left"], "right": paths["other-detector"]}, ": detector"),
    ]
    pubs = {
        f: peer.node.create_publisher(
            Image, load_config().topics.per_finger("image", f), qos_profile("reliable")
        )
        for f in FINGERS
    }
    for files, fault in cases:
        backend, _ = make_backend({"calibration": {"source": "files", "files": files}})

        def delivered(b: Ros2Backend = backend) -> bool:
            for f in FINGERS:
                if b.cameras.latest(f) is None:  # until this backend's subscription matches
                    pubs[f].publish(image_to_msg(frame, 1.0, f"fingertip_{f.value}"))
            return all(b.cameras.latest(f) is not None for f in FINGERS)

        assert wait_for(delivered, 10.0, poll_s=0.02)
        if fault is None:
            refs = backend.calibration(DetectorConfig())
            assert refs == {f: records[f.value].sc_area_px for f in FINGERS}
            assert refs[Finger.LEFT] > 0
        else:
            with pytest.raises(CalibrationError) as caught:
                backend.calibration(DetectorConfig())
            assert caught.value.field.endswith(fault)
            assert caught.value.field.startswith(str(tmp_path))
        backend.close()


# -- finger states for the loop ------------------------------------------------------------


def test_finger_positions_come_with_their_joint_states_stamp(make_backend: Any, peer: Any) -> None:
    # The friction loop pairs each frame with the positions at its capture by these stamps.
    backend, config = make_backend()
    gripper = backend.gripper
    assert isinstance(gripper, StampedGripper)
    with pytest.raises(StaleDataError, match=config.topics.finger_states):
        gripper.stamped_positions()  # before the first state
    robot = FakeRobot(peer, config, home_joints(config), FINGER_STATE)
    assert wait_for(lambda: gripper.state.get() is not None, 10.0)
    before = time.time()
    with robot.lock:
        robot.fingers[Finger.LEFT] = 0.009
    assert wait_for(lambda: gripper.positions()[Finger.LEFT] == 0.009, 5.0)
    stamp, positions = gripper.stamped_positions()
    assert before <= stamp <= time.time()  # the message's stamp, set when it was published
    assert positions == {**FINGER_STATE, Finger.LEFT: 0.009}


def test_the_wrist_wrench_is_read_and_a_stale_one_refused(make_backend: Any, peer: Any) -> None:
    from geometry_msgs.msg import WrenchStamped

    from cavs_tasks.drivers.base import Wrench
    from cavs_tasks.drivers.ros2.conversions import wrench_to_msg

    backend, config = make_backend({"wrench": {"stale_after_s": 0.3}})
    wrench = backend.robot.wrench
    assert wrench is not None and wrench.latest() is None  # before the first reading
    pub = peer.node.create_publisher(
        WrenchStamped, config.topics.wrench, qos_profile(config.qos.states, config.qos.depth)
    )
    reading = Wrench((1.25, -0.5, 0.0), (0.0, 0.0, 0.01), time.time())
    assert wait_for(lambda: backend.session.node.count_publishers(config.topics.wrench) > 0, 10.0)

    driver = backend.wrench
    assert driver is not None

    def sent() -> bool:
        pub.publish(wrench_to_msg(reading._replace(stamp=time.time()), config.base_frame))
        return driver.reading.get() is not None

    assert wait_for(sent, 10.0, poll_s=0.05)
    got = wrench.latest()
    assert got is not None and got.force == (1.25, -0.5, 0.0) and got.torque == (0.0, 0.0, 0.01)
    # Late but arriving: a reading stamped 0.5 s ago (over the 0.3 s silence limit,
    # under the 1 s age limit) is a true past reading, and is read.
    late = reading._replace(force=(2.0, 0.0, 0.0))

    def late_sent() -> bool:
        pub.publish(wrench_to_msg(late._replace(stamp=time.time() - 0.5), config.base_frame))
        newest = wrench.latest()
        return newest is not None and newest.force == (2.0, 0.0, 0.0)

    assert wait_for(late_sent, 10.0, poll_s=0.05)
    time.sleep(0.4)  # the sensor falls silent: nothing arrived for over its 0.3 s limit
    with pytest.raises(StaleDataError, match=config.topics.wrench) as info:
        wrench.latest()
    assert "none for" in str(info.value)
    # Arriving, but backed up: the newest reading over the 1 s age limit is refused.
    pub.publish(wrench_to_msg(late._replace(stamp=time.time() - 1.5), config.base_frame))
    assert wait_for(lambda: "s old" in _refusal(wrench), 5.0)
    bad = WrenchStamped()
    bad.wrench.force.x = math.nan
    before = backend.wrench.bad_messages if backend.wrench is not None else 0
    pub.publish(bad)
    assert wait_for(
        lambda: backend.wrench is not None and backend.wrench.bad_messages > before, 5.0
    )


def _refusal(wrench: Any) -> str:
    """Why ``wrench.latest()`` refuses ("" if it does not)."""
    try:
        wrench.latest()
    except StaleDataError as exc:
        return str(exc)
    return ""


def test_a_robot_without_a_wrist_sensor_has_no_wrench(make_backend: Any) -> None:
    backend, _ = make_backend({"wrench": {"enabled": False}})
    assert backend.robot.wrench is None


def test_a_process_that_exits_with_a_session_open_exits_cleanly() -> None:
    # Without the atexit close, the interpreter tore rclpy down under the spinning
    # executor thread and the process died of SIGSEGV or SIGABRT (seen both).
    import subprocess
    import sys

    script = "from cavs_tasks.drivers.ros2.node import RosSession\nRosSession('cavs_test_exit')\n"
    for _ in range(3):
        done = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=45)
        assert done.returncode == 0, done.stderr[-2000:]


def test_close_destroys_the_node_promptly_while_a_peer_is_alive(
    make_backend: Any, peer: Any
) -> None:
    # Issue 9: under the old default profile (TCP) deleting a participant with a live,
    # connected peer could wait for ever. close() destroys the node now, deterministically.
    backend, config = make_backend()
    commands = record(peer, Float64MultiArray, config.topics.finger_commands)
    assert wait_for(lambda: connected(backend, config.topics.finger_commands, commands), 10.0)
    start = time.monotonic()
    backend.close()
    assert time.monotonic() - start < 4.0
    assert not backend.session.context.ok()  # nothing more is sent or received
    assert not backend.session.spinning
    with pytest.raises(InvalidHandle):
        backend.session.node.get_topic_names_and_types()
