"""The two-finger gripper over ROS 2: a forward-command controller and a JointState.

Commands go to a ros2_control forward-command-style position controller as
``std_msgs/Float64MultiArray`` ``[left_m, right_m]`` (absolute positions, m,
opening positive, as :mod:`cavs_tasks.drivers.base` defines them). The
measured positions come from a ``sensor_msgs/JointState`` read by joint name;
a state message without those joints is ignored and counted.

A command outside a finger's travel is refused with
:class:`~cavs_tasks.errors.SafetyLimitError` before anything is sent. A
command for one finger keeps the other at its last commanded position.
:meth:`Ros2Gripper.hold` sends the measured positions: the fingers stay where
they are and never open.

It is a :class:`~cavs_tasks.drivers.base.StampedGripper`: the positions come
with their JointState's stamp, so the friction loop pairs each camera frame
with the finger positions measured at its capture and steps from those.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Mapping

from rclpy.qos import QoSProfile
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from cavs_tasks.drivers.base import FINGERS, Finger, FingerLimits
from cavs_tasks.drivers.ros2.config import GripperJoints
from cavs_tasks.drivers.ros2.conversions import (
    finger_command_to_msg,
    joint_positions_from_msg,
    time_from_msg,
)
from cavs_tasks.drivers.ros2.node import Latest, RosSession
from cavs_tasks.errors import DriverError, SafetyLimitError, StaleDataError

__all__ = ["Ros2Gripper"]


class Ros2Gripper:
    """Implements :class:`cavs_tasks.drivers.base.Gripper` over ROS 2 topics.

    Args:
        session: The node that publishes and subscribes.
        joints: Finger joint names and travel.
        command_topic: The position controller's command topic.
        state_topic: The finger JointState topic.
        command_qos: QoS of the command publisher.
        state_qos: QoS of the state subscription.
        arrival: Notified after every finger state (a run's wait listens to it:
            a frame newer than every finger state waits for the next one).
    """

    def __init__(
        self,
        session: RosSession,
        joints: GripperJoints,
        command_topic: str,
        state_topic: str,
        command_qos: QoSProfile,
        state_qos: QoSProfile,
        arrival: threading.Condition | None = None,
    ) -> None:
        self._joints = joints
        self._arrival = arrival or threading.Condition()
        limit = FingerLimits(joints.min_m, joints.max_m)
        self._limits = {f: limit for f in FINGERS}
        self.command_topic = command_topic
        self.state_topic = state_topic
        self.state: Latest[tuple[float, dict[Finger, float]]] = Latest()
        """The newest finger state: its stamp (s) and the positions (m)."""
        self.bad_states = 0
        self._lock = threading.Lock()
        self._commanded: dict[Finger, float] | None = None
        self._logger = session.logger
        self._pub = session.node.create_publisher(Float64MultiArray, command_topic, command_qos)
        session.node.create_subscription(
            JointState, state_topic, session.guard(state_topic, self._on_state), state_qos
        )

    def _on_state(self, msg: JointState) -> None:
        names = [self._joints.joint_names[f] for f in FINGERS]
        try:
            positions = joint_positions_from_msg(msg, names)
        except DriverError:
            self.bad_states += 1
            return
        state = {f: positions[self._joints.joint_names[f]] for f in FINGERS}
        self.state.put((time_from_msg(msg.header.stamp), state))
        with self._arrival:
            self._arrival.notify_all()

    @property
    def limits(self) -> Mapping[Finger, FingerLimits]:
        """Travel of each finger, m."""
        return self._limits

    def positions(self) -> Mapping[Finger, float]:
        """The measured position of each finger, m (opening positive).

        Raises:
            StaleDataError: Before the first finger state, naming the topic.
        """
        return self.stamped_positions()[1]

    def stamped_positions(self) -> tuple[float, Mapping[Finger, float]]:
        """The newest finger state's stamp (s, the robot's clock) and positions (m).

        Raises:
            StaleDataError: Before the first finger state, naming the topic.
        """
        state = self.state.get()
        if state is None:
            raise StaleDataError(self.state_topic, "a finger JointState", "none yet")
        return state[0], dict(state[1])

    @property
    def last_command(self) -> Mapping[Finger, float] | None:
        """The last positions sent, m (None before the first command)."""
        with self._lock:
            return None if self._commanded is None else dict(self._commanded)

    def command_positions(self, targets: Mapping[Finger, float]) -> None:
        """Command absolute finger positions, m.

        Raises:
            SafetyLimitError: If a target is not finite or outside its finger's
                travel; nothing is sent.
            StaleDataError: If a finger is left out before any command or state exists.
        """
        wanted: dict[Finger, float] = {}
        for key, value in targets.items():
            finger = Finger(key)
            lim = self._limits[finger]
            if not (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
                and lim.contains(value)
            ):
                raise SafetyLimitError(
                    f"finger.{finger.value}", f"a position in [{lim.min_m}, {lim.max_m}] m", value
                )
            wanted[finger] = float(value)
        if len(wanted) < len(FINGERS):
            with self._lock:
                base = self._commanded
            others = base if base is not None else self.positions()
            wanted = {f: wanted.get(f, others[f]) for f in FINGERS}
        self._send(wanted)

    def hold(self) -> None:
        """Command the measured positions, so both fingers stay where they are; never opens."""
        state = self.state.get()
        if state is None:
            self._logger.error(f"hold: no finger state on {self.state_topic} yet; nothing sent")
            return
        self._send(dict(state[1]))

    def _send(self, positions: dict[Finger, float]) -> None:
        msg = finger_command_to_msg(positions)
        with self._lock:
            self._commanded = positions
            self._pub.publish(msg)
