"""``cavs-tasks sim-node``: the simulator as ROS 2 nodes, speaking what a real robot speaks.

One node (``cavs_sim``) wraps a :class:`~cavs_tasks.drivers.sim.SimWorld`:

Published (names and QoS from the same config file as the backend's):

- ``/fingertip/{left,right}/image_raw``: each camera frame, bgr8, stamped with
  its capture time (``--no-camera`` silences one, as if unplugged);
- ``/fingertip/{left,right}/red_area`` (``--camera-side``): each frame's red
  area, measured here with the default
  :class:`~cavs_tasks.perception.detector.RedAreaDetector` (the one the
  calibration below uses), as camera-node publishes it: geometry_msgs/Vector3Stamped,
  x r_img over that calibration, y the area (px), z the SC reference (px),
  stamped with the capture time, on the images' QoS;
- ``/joint_states``: the UR joints, from the UR5 IK of the simulated TCP (with
  the config's ``tool_z_m``), each solution the one nearest the previous (the
  first: nearest ``sim_node.reference_joints_rad``), at ``state_rate_hz``;
- ``/tcp_pose_broadcaster/pose``: the TCP pose in the base frame;
- ``/gripper/joint_states``: the finger positions, by the configured names,
  published before the step's frames (as a gripper's state stream faster than
  the camera would have one by then: the loop steps a frame once the finger
  position at its capture is known);
- ``/clock`` in sim time (see below).

Accepted, as a robot would:

- ``trajectory_msgs/JointTrajectory``: forward kinematics of each point gives
  Cartesian waypoints for ``SimArm.move_along``, at the fastest linear speed
  between neighbouring points (clamped to the arm's limit; the simulated arm
  keeps one speed along a motion). An empty trajectory stops the arm.
- ``geometry_msgs/PoseStamped`` (frame: the base): a Cartesian target,
  approached at the arm's speed limit (``SimArm.move_to``).
- ``std_msgs/Float64MultiArray`` ``[left_m, right_m]``: finger targets for
  ``SimGripper.command_positions``; one outside the travel is refused and
  counted (the referee reports it), and the node carries on.

Operator mode (``--operator-hands``): a simulated person's hands on the arm, as
a person's in freedrive. An operator step of a client (``cavs-tasks run
--backend ros2 --manual``) announces the motion it stands for on
``topics.operator_target`` (``trajectory_msgs/MultiDOFJointTrajectory`` of the
TCP, base frame). The person (:class:`~cavs_tasks.drivers.sim.person.SimulatedPerson`,
seeded by ``--seed``: the planar simulator's person, its placement error and
its one correction) moves the arm through those poses at the motion's
speed (the fastest linear speed between neighbouring points, as for a joint
trajectory), and on letting go publishes the announcement's header on
``topics.operator_done`` (``std_msgs/Header``), with the TCP state of that
step already out. An empty announcement (the step ended) stops the hand where
it is; a command from the client (a trajectory or a target) takes the arm from
the person.

Services (std_srvs/Trigger, JSON in the message): ``/cavs_sim/verdict``, the
referee's verdict of the run so far against every goal of
:data:`cavs_tasks.task.goals.GOALS` (the client takes its task's), and
``/cavs_sim/calibration``, each finger's SC reference red area (the camera held
at d_SC, measured with the default :class:`~cavs_tasks.perception.detector.RedAreaDetector`, as
:func:`~cavs_tasks.drivers.sim.sim_calibration` does in-process).

Time: the world steps in the calling thread, paced to the wall clock. At
``--time-scale 1`` (the default) it runs in real time and stamps everything
with the system clock (start time + sim time), like a real robot; clients use
the system clock. With ``--time-scale S`` (S != 1) or ``--sim-time`` it runs
S times faster than real time, publishes ``/clock`` from sim time 0 at every
physics step, and stamps with sim time; clients must set
``clock.use_sim_time: true``. If the machine cannot keep up, sim time simply
falls behind the scale: once a step is more than one camera period (of sim
time) behind its wall schedule, the schedule restarts from it, so a stall
pauses the simulated world instead of replaying the missed time in a burst
that the friction loop could not follow. In system time a late step is
caught up instead, since its stamps are wall times.

Commands arrive in the executor's thread and are queued; the world applies
them between physics steps, so it is only ever touched by one thread.
SIGINT and SIGTERM end the loop, and the node shuts down cleanly.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from geometry_msgs.msg import PoseStamped, Vector3Stamped, WrenchStamped
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float64MultiArray, Header
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, MultiDOFJointTrajectory

from cavs_tasks.drivers.base import FINGERS, Finger, MotionState, Pose
from cavs_tasks.drivers.ros2.config import Ros2Config, load_config
from cavs_tasks.drivers.ros2.conversions import (
    CartesianTrajectory,
    RedArea,
    cartesian_trajectory_from_msg,
    finger_command_from_msg,
    image_to_cdr,
    joint_state_to_msg,
    joint_trajectory_from_msg,
    pose_stamped_from_msg,
    pose_stamped_to_msg,
    red_area_to_msg,
    time_to_msg,
    wrench_to_msg,
)
from cavs_tasks.drivers.ros2.node import RosSession
from cavs_tasks.drivers.ros2.operator_targets import ANNOUNCEMENT_QOS
from cavs_tasks.drivers.ros2.qos import qos_profile
from cavs_tasks.drivers.ros2.sim_protocol import calibration_to_json, verdicts_to_json
from cavs_tasks.drivers.sim import ArmLimits, CameraSettings, GripperSettings, SimConfig, SimWorld
from cavs_tasks.drivers.sim.calibration import sim_calibration
from cavs_tasks.drivers.sim.hand_motion import PersonSettings
from cavs_tasks.drivers.sim.person import SimulatedPerson
from cavs_tasks.errors import CavsError, ConfigError
from cavs_tasks.kinematics import UR5, forward_pose, inverse, nearest, unwrap_near
from cavs_tasks.nodes.process import node_main, stop_on_signals
from cavs_tasks.perception.detector import RedAreaDetector
from cavs_tasks.task.goals import GOALS
from cavs_tasks.task.scene import load_scene

__all__ = [
    "SUMMARY",
    "SimCounters",
    "SimNode",
    "SimNodeOptions",
    "main",
    "options_from_args",
    "run_sim_node",
]

SUMMARY = "The simulator as ROS 2 nodes, speaking what a real robot speaks."

#: Slowest speed a joint trajectory is replayed at, m/s: a hold point a hair away
#: from the TCP still needs a positive speed (SimArm refuses 0).
MIN_REPLAY_SPEED_M_S = 1e-3

#: How long a service callback waits for the physics thread to answer, s.
_ANSWER_TIMEOUT_S = 2.0


@dataclass(frozen=True)
class SimNodeOptions:
    """What ``cavs-tasks sim-node`` is asked to run.

    Args:
        config: The ROS 2 config (names, QoS, joints, limits).
        scene_file: A scene YAML (None: the packaged Fig. 10 plate).
        seed: The simulator's seed.
        time_scale: Sim seconds per wall second (> 0).
        sim_time: Publish /clock and stamp in sim time (forced when time_scale != 1).
        state_rate_hz: Rate of the joint, TCP and finger states, sim Hz (None: config).
        width: Camera width, px.
        height: Camera height, px.
        duration_s: Stop after this much sim time, s (None: run until signalled).
        cameras_off: Cameras that publish nothing (an unplugged camera, for tests).
        camera_latency_s: Time from a frame's capture to its publication, s of sim
            time, in [0, 1) (the simulator's ``CameraSettings.latency_s``): frames
            keep their capture stamps and go out late, as a real camera's do.
        camera_side: Also publish each frame's red area, measured here
            (``topics.red_area``), as camera-node does.
        person: A simulated person's hands on the arm, moving it to operator
            steps' announced motions (``--operator-hands``), or None.
    """

    config: Ros2Config
    scene_file: str | None = None
    seed: int = 0
    time_scale: float = 1.0
    sim_time: bool = False
    state_rate_hz: float | None = None
    width: int = 320
    height: int = 240
    duration_s: float | None = None
    cameras_off: tuple[Finger, ...] = ()
    camera_latency_s: float = 0.0
    camera_side: bool = False
    person: PersonSettings | None = None

    @property
    def uses_sim_time(self) -> bool:
        """Whether /clock is published and stamps are sim time."""
        return self.sim_time or self.time_scale != 1.0


@dataclass
class _Request:
    """A service call waiting for the physics thread."""

    done: threading.Event = field(default_factory=threading.Event)
    answer: str = ""


@dataclass
class SimCounters:
    """What sim-node received and did with it."""

    trajectories: int = 0
    targets: int = 0
    finger_commands: int = 0
    refused: int = 0
    malformed: int = 0
    ik_failures: int = 0
    last_refusal: str = ""
    person_motions: int = 0  # announced motions the simulated person started
    person_done: int = 0  # ... and let go after (published on topics.operator_done)
    stalls: int = 0  # sim time: steps over a camera period late (the schedule restarted)


class SimNode:
    """The simulator as a ROS 2 node (see the module docstring).

    Args:
        options: What to run.
    """

    def __init__(self, options: SimNodeOptions) -> None:
        cfg = options.config
        self.options = options
        self.config = cfg
        self.world = SimWorld(load_scene(options.scene_file), _sim_config(options))
        self.counters = SimCounters()
        self._queue: deque[Callable[[], None]] = deque()
        self._stamp0 = 0.0
        self._sim_time = options.uses_sim_time
        self._dh = UR5
        self._joints = np.asarray(cfg.sim_node.reference_joints_rad, dtype=np.float64)
        self._joints_pose: Pose | None = None
        self.person = (
            None
            if options.person is None
            else SimulatedPerson(
                self.world.arm, self.world.config.arm, options.person, options.seed
            )
        )
        self._person_for: Header | None = None  # the announcement the person is moving for
        self._running = threading.Event()
        self._publishing = tuple(f for f in FINGERS if f not in options.cameras_off)
        self._detector = RedAreaDetector()
        self._references = sim_calibration(self.world, self._detector)
        self._calibration = calibration_to_json(
            self._references, self.world.config.geometry.d_sc_mm
        )
        self.session = RosSession(cfg.sim_node.node_name, cfg.fastdds_profile)
        try:
            self._endpoints()
        except BaseException:
            self.session.close()
            raise

    def _endpoints(self) -> None:
        cfg, session = self.config, self.session
        node, topics, qos = session.node, cfg.topics, cfg.qos
        images = qos_profile(qos.images, qos.depth)
        states = qos_profile(qos.states, qos.depth)
        commands = qos_profile(qos.commands, qos.depth)
        self._image_pubs = {
            f: node.create_publisher(Image, topics.per_finger("image", f), images)
            for f in self._publishing
        }
        self._red_area_pubs = (
            {
                f: node.create_publisher(Vector3Stamped, topics.per_finger("red_area", f), images)
                for f in self._publishing
            }
            if self.options.camera_side
            else {}
        )
        self._joint_pub = node.create_publisher(JointState, topics.joint_states, states)
        self._tcp_pub = node.create_publisher(PoseStamped, topics.tcp_pose, states)
        self._finger_pub = node.create_publisher(JointState, topics.finger_states, states)
        self._wrench_pub = (
            node.create_publisher(WrenchStamped, topics.wrench, states)
            if cfg.wrench.enabled
            else None
        )
        self._clock_pub = (
            node.create_publisher(ClockMsg, cfg.clock.topic, qos_profile("reliable"))
            if self._sim_time
            else None
        )
        node.create_subscription(
            JointTrajectory,
            topics.joint_trajectory,
            session.guard(topics.joint_trajectory, self._on_trajectory),
            commands,
        )
        node.create_subscription(
            PoseStamped,
            topics.cartesian_target,
            session.guard(topics.cartesian_target, self._on_target),
            commands,
        )
        node.create_subscription(
            Float64MultiArray,
            topics.finger_commands,
            session.guard(topics.finger_commands, self._on_fingers),
            commands,
        )
        self._done_pub = None
        if self.person is not None:
            self._done_pub = node.create_publisher(Header, topics.operator_done, commands)
            node.create_subscription(
                MultiDOFJointTrajectory,
                topics.operator_target,
                session.guard(topics.operator_target, self._on_operator_target),
                ANNOUNCEMENT_QOS,
            )
        node.create_service(Trigger, cfg.services.sim_verdict, self._on_verdict)
        node.create_service(Trigger, cfg.services.sim_calibration, self._on_calibration)

    # -- commands (executor thread: parse, then queue for the physics thread) ---------

    def _malformed(self, what: str, exc: Exception) -> None:
        self.counters.malformed += 1
        self.session.logger.warning(f"ignored a malformed {what}: {exc}")

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        names = self.config.arm.joint_names
        try:
            got, points = joint_trajectory_from_msg(msg)
            order = [got.index(n) for n in names] if points else []
        except (CavsError, ValueError) as exc:
            self._malformed("joint trajectory", exc)
            return
        self.counters.trajectories += 1
        tool = self.config.arm.tool_z_m
        poses = [forward_pose([p.positions[i] for i in order], self._dh, tool) for p in points]
        times = [p.time_from_start for p in points]
        self._queue.append(lambda: self._robot_takes_arm(lambda: self._replay(poses, times)))

    def _in_base_frame(self, what: str, frame_id: str) -> bool:
        """Whether ``frame_id`` is the base frame (or empty); else counted as malformed."""
        if frame_id in ("", self.config.base_frame):
            return True
        self._malformed(what, ValueError(f"frame {frame_id!r}, not {self.config.base_frame!r}"))
        return False

    def _on_target(self, msg: PoseStamped) -> None:
        try:
            stamped = pose_stamped_from_msg(msg)
        except CavsError as exc:
            self._malformed("Cartesian target", exc)
            return
        if not self._in_base_frame("Cartesian target", stamped.frame_id):
            return
        self.counters.targets += 1
        speed = self.world.config.arm.max_speed_m_s
        self._queue.append(
            lambda: self._robot_takes_arm(
                lambda: self._guarded(lambda: self.world.arm.move_to(stamped.pose, speed))
            )
        )

    def _on_operator_target(self, msg: MultiDOFJointTrajectory) -> None:
        try:
            trajectory = cartesian_trajectory_from_msg(msg)
        except CavsError as exc:
            self._malformed("operator target", exc)
            return
        if not self._in_base_frame("operator target", trajectory.frame_id):
            return
        header = Header(stamp=msg.header.stamp, frame_id=self.config.base_frame)
        self._queue.append(lambda: self._hand_over(trajectory, header))

    def _on_fingers(self, msg: Float64MultiArray) -> None:
        try:
            targets = finger_command_from_msg(msg)
        except CavsError as exc:
            self._malformed("finger command", exc)
            return
        self.counters.finger_commands += 1
        self._queue.append(
            lambda: self._guarded(lambda: self.world.gripper.command_positions(targets))
        )

    def _ask(self, answer: Callable[[], str]) -> str | None:
        request = _Request()

        def work() -> None:
            request.answer = answer()
            request.done.set()

        self._queue.append(work)
        return request.answer if request.done.wait(_ANSWER_TIMEOUT_S) else None

    def _on_verdict(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        answer = None
        if self._running.is_set():
            answer = self._ask(self._verdicts)
        response.success = answer is not None
        response.message = answer if answer is not None else "the simulation is not running"
        return response

    def _verdicts(self) -> str:
        """The referee's verdict against every goal (physics thread)."""
        return verdicts_to_json({name: self.world.verdict(goal) for name, goal in GOALS.items()})

    def _on_calibration(
        self, request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        response.success, response.message = True, self._calibration
        return response

    # -- physics thread -----------------------------------------------------------------

    def _guarded(self, command: Callable[[], None]) -> None:
        """Run a command on the world; a refusal is counted and logged, never raised."""
        try:
            command()
        except CavsError as exc:  # SafetyLimitError: the world has counted it for the referee
            self.counters.refused += 1
            self.counters.last_refusal = str(exc)
            self.session.logger.warning(f"refused: {exc}")

    def _replay_speed(self, poses: Sequence[Pose], times: Sequence[float]) -> float:
        """The fastest linear speed between neighbouring timed poses from the TCP, m/s.

        At least :data:`MIN_REPLAY_SPEED_M_S`, at most the arm's limit.
        """
        limit = self.world.config.arm.max_speed_m_s
        speed = MIN_REPLAY_SPEED_M_S
        previous, t_prev = self.world.arm.pose(), 0.0
        for pose, t in zip(poses, times, strict=True):
            dt = t - t_prev
            step = math.dist(previous.position, pose.position)
            speed = max(speed, step / dt if dt > 0 else limit)
            previous, t_prev = pose, t
        return min(speed, limit)

    def _replay(self, poses: list[Pose], times: list[float]) -> None:
        arm = self.world.arm
        if not poses:
            arm.stop()
            return
        speed = self._replay_speed(poses, times)
        self._guarded(lambda: arm.move_along(poses, speed))

    def _robot_takes_arm(self, command: Callable[[], None]) -> None:
        """A client's arm command: the person's motion, if any, is over without a done."""
        self._person_for = None
        command()

    def _hand_over(self, trajectory: CartesianTrajectory, header: Header) -> None:
        """The person moves the arm through an announced motion (none: stops where the hand is)."""
        person = self.person
        assert person is not None
        moving, self._person_for = self._person_for, None
        if not trajectory.poses:
            if moving is not None:
                person.cancel()
            return
        speed = self._replay_speed(trajectory.poses, trajectory.times)

        def start() -> None:
            person.move_along(trajectory.poses, speed)
            self.counters.person_motions += 1
            self._person_for = header

        self._guarded(start)

    def _person_let_go(self) -> None:
        """Publish the announcement's header once the person's motion for it has ended."""
        header = self._person_for
        if header is None or self.world.arm.status().state is MotionState.RUNNING:
            return
        assert self._done_pub is not None
        self._person_for = None
        self.counters.person_done += 1
        self._done_pub.publish(header)

    def _stamp(self, t: float) -> float:
        return self._stamp0 + t

    def _publish(self, t: float, last_seq: dict[Finger, int], states_due: bool) -> None:
        """Publish the step's frames and states, then (sim time) announce its time on /clock.

        The clock goes last, so a client never reads a time before that time's frames and
        states are on their way (a client whose clock ran ahead of its frames saw them late).
        """
        stamp = self._stamp(t)
        self._publish_data(stamp, last_seq, states_due)
        if self._clock_pub is not None:
            self._clock_pub.publish(ClockMsg(clock=time_to_msg(stamp)))

    def _publish_data(self, stamp: float, last_seq: dict[Finger, int], states_due: bool) -> None:
        if states_due:  # the fingers first: a frame is stepped on once their state at it is known
            fingers = self.world.gripper.positions()
            finger_names = self.config.gripper.joint_names
            self._finger_pub.publish(
                joint_state_to_msg({finger_names[f]: fingers[f] for f in FINGERS}, stamp)
            )
        for f in self._publishing:
            frame = self.world.cameras.latest(f)
            if frame is not None and frame.seq != last_seq[f]:
                last_seq[f] = frame.seq
                assert frame.image is not None  # the simulator renders images
                frame_id, captured = f"fingertip_{f.value}", self._stamp(frame.stamp)
                if f in self._red_area_pubs:  # measured before the image goes out, as a camera
                    self._publish_red_area(f, frame.image, captured, frame_id)
                self._image_pubs[f].publish(image_to_cdr(frame.image, captured, frame_id))
        if not states_due:
            return
        pose = self.world.arm.pose()
        self._tcp_pub.publish(pose_stamped_to_msg(pose, stamp, self.config.base_frame))
        names = self.config.arm.joint_names
        joints = self._arm_joints(pose)
        msg = joint_state_to_msg(dict(zip(names, (float(q) for q in joints), strict=True)), stamp)
        self._joint_pub.publish(msg)
        reading = self.world.wrench.latest()
        if self._wrench_pub is not None and reading is not None:
            at = reading._replace(stamp=self._stamp(reading.stamp))
            self._wrench_pub.publish(wrench_to_msg(at, self.config.base_frame))

    def _publish_red_area(
        self, finger: Finger, image: npt.NDArray[np.uint8], stamp: float, frame_id: str
    ) -> None:
        """Publish the red area of ``image`` (captured at ``stamp``, s) and its r_img."""
        area = self._detector.red_area(image)
        reading = RedArea.measured(area, self._references[finger], stamp, frame_id)
        self._red_area_pubs[finger].publish(red_area_to_msg(reading))

    def _arm_joints(self, pose: Pose) -> npt.NDArray[np.float64]:
        """The UR joints of ``pose``: the IK solution nearest the previous one."""
        if pose == self._joints_pose:
            return self._joints
        try:
            solutions = inverse(
                pose, self._dh, self.config.arm.tool_z_m, singular_theta6=float(self._joints[5])
            )
        except CavsError as exc:
            self.counters.ik_failures += 1
            if self.counters.ik_failures == 1:
                self.session.logger.error(f"joint states frozen: {exc}")
            return self._joints
        self._joints = unwrap_near(nearest(solutions, self._joints), self._joints)
        self._joints_pose = pose
        return self._joints

    def run(self, stop: threading.Event) -> None:
        """Step and publish, paced to the wall clock, until ``stop`` is set (or the duration)."""
        world, opts = self.world, self.options
        state_period = 1.0 / (opts.state_rate_hz or self.config.sim_node.state_rate_hz)
        last_seq = {f: -1 for f in FINGERS}
        next_state = 0.0
        # Sim time t is stepped (and stamped) at wall time wall0 + t / scale.
        wall0 = time.monotonic()
        self._stamp0 = 0.0 if self._sim_time else time.time()
        self._running.set()
        self.session.logger.info(
            f"sim-node running: time scale {opts.time_scale:g}, "
            f"{'sim time on ' + self.config.clock.topic if self._sim_time else 'system time'}"
        )
        self._publish(0.0, last_seq, True)
        # Sim time: a step later than this (wall s) restarts the schedule from it.
        max_lag = 1.0 / (world.config.camera.rate_hz * opts.time_scale)
        try:
            while not stop.is_set():
                delay = wall0 + (world.clock.t + world.dt) / opts.time_scale - time.monotonic()
                if delay > 0 and stop.wait(delay):
                    break
                if self._sim_time and delay < -max_lag:
                    wall0 -= delay
                    self.counters.stalls += 1
                while self._queue:
                    self._queue.popleft()()
                world.step()
                t = world.clock.t
                due = t + 1e-9 >= next_state
                if due:
                    next_state += state_period
                self._publish(t, last_seq, due)
                if due:  # after the step's TCP state: the client reads the pose let go at
                    self._person_let_go()
                if opts.duration_s is not None and t >= opts.duration_s:
                    break
        finally:
            self._running.clear()
            if self.counters.stalls:
                self.session.logger.info(
                    f"sim-node: {self.counters.stalls} stalls of over a camera period paused "
                    "sim time"
                )
            if self.person is not None:
                self.session.logger.info(
                    f"sim-node: the simulated person made {self.counters.person_motions} "
                    f"motions and let go after {self.counters.person_done}"
                )
            while self._queue:  # answer waiting service calls rather than leave them hanging
                with contextlib.suppress(Exception):
                    self._queue.popleft()()

    def close(self) -> None:
        """Shut the node down. Idempotent."""
        self.session.close()


def _sim_config(options: SimNodeOptions) -> SimConfig:
    cfg = options.config
    base = SimConfig()
    return SimConfig(
        seed=options.seed,
        arm=ArmLimits(
            max_speed_m_s=cfg.arm.max_speed_m_s,
            max_accel_m_s2=base.arm.max_accel_m_s2,
            max_angular_speed_rad_s=cfg.arm.max_angular_speed_rad_s,
        ),
        gripper=GripperSettings(
            min_m=cfg.gripper.min_m,
            max_m=cfg.gripper.max_m,
            speed_m_s=base.gripper.speed_m_s,
            initial_m=base.gripper.initial_m,
        ),
        camera=CameraSettings(
            width=options.width,
            height=options.height,
            rate_hz=cfg.camera_rate_hz,
            noise_sigma=base.camera.noise_sigma,
            latency_s=options.camera_latency_s,
        ),
    )


def options_from_args(args: argparse.Namespace) -> SimNodeOptions:
    """The :class:`SimNodeOptions` of parsed ``sim-node`` arguments.

    The numbers were checked by the parser's types (see ``add_sim_node_arguments``).

    Raises:
        ConfigError: For a bad config file.
    """
    width, height = args.camera_size
    return SimNodeOptions(
        config=load_config(args.config),
        scene_file=args.scene,
        seed=args.seed,
        time_scale=args.time_scale,
        sim_time=args.sim_time,
        state_rate_hz=args.state_rate,
        width=width,
        height=height,
        duration_s=args.duration,
        cameras_off=tuple(Finger(f) for f in args.no_camera or ()),
        camera_latency_s=args.camera_latency,
        camera_side=args.camera_side,
        person=_person(args),
    )


def _person(args: argparse.Namespace) -> PersonSettings | None:
    """The simulated person of ``--operator-hands`` (None without it).

    Raises:
        ConfigError: For a person option without ``--operator-hands``.
    """
    if not args.operator_hands:
        for flag, value in (
            ("--person-error-scale", args.person_error_scale),
            ("--person-residual", args.person_residual),
        ):
            if value is not None:
                raise ConfigError(
                    flag, "--operator-hands as well (the person it sets)", None, show_got=False
                )
        return None
    person = PersonSettings()
    if args.person_residual is not None:
        person = dataclasses.replace(person, correction_residual=args.person_residual)
    if args.person_error_scale is not None:
        person = person.scaled(args.person_error_scale)
    return person


def run_sim_node(options: SimNodeOptions) -> int:
    """Run sim-node until SIGINT or SIGTERM (or the duration); 0 on a clean end."""
    with stop_on_signals() as stop:
        node = SimNode(options)
        try:
            node.run(stop)
        finally:
            node.close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cavs_tasks.nodes.sim_node [options]``."""
    from cavs_tasks.nodes.commands import add_sim_node_arguments

    return node_main(
        "cavs-tasks sim-node",
        SUMMARY,
        add_sim_node_arguments,
        lambda args: run_sim_node(options_from_args(args)),
        argv,
    )


if __name__ == "__main__":
    sys.exit(main())
