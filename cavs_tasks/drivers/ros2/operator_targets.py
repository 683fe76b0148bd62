"""Operator mode over ROS 2: an operator step's motion announced, and a simulated person's "done".

Over ROS 2 a person moves the arm (freedrive or the teach pendant); the client
never commands it during an operator step. :class:`Ros2OperatorTargets` is where
a step shows the motion it stands for (an
:class:`~cavs_tasks.drivers.base.OperatorTargets`): when the step asks, it
publishes the motion's planned waypoints, timed as the arm would run them
(:class:`~cavs_tasks.drivers.ros2.arm.TimedPath`), as a
``trajectory_msgs/MultiDOFJointTrajectory`` of the TCP in the base frame on
``topics.operator_target``, stamped with the clock's time (the announcement's
identity); when the step ends it publishes an empty one (withdrawn). A viewer
can show it; ``sim-node --operator-hands`` hands it to its simulated person,
who moves sim-node's arm there and, on letting go, publishes the
announcement's header back on ``topics.operator_done`` (``std_msgs/Header``).

With ``--operator auto`` (``auto_confirm``) that "done" confirms the step, as the
person's press of ``/cavs_tasks/continue`` would: through the same
:class:`~cavs_tasks.drivers.ros2.services.TriggerOperator`, so the step's
distance gate decides, exactly as for a person (:class:`PersonOperator`).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence

from rclpy.qos import QoSProfile
from std_msgs.msg import Header
from trajectory_msgs.msg import MultiDOFJointTrajectory

from cavs_tasks.drivers.base import Clock, Pose
from cavs_tasks.drivers.ros2.arm import TimedPath
from cavs_tasks.drivers.ros2.conversions import (
    CartesianTrajectory,
    cartesian_trajectory_to_msg,
    time_to_msg,
)
from cavs_tasks.drivers.ros2.node import RosSession
from cavs_tasks.drivers.ros2.qos import qos_profile
from cavs_tasks.drivers.ros2.services import TriggerOperator
from cavs_tasks.errors import StaleDataError

__all__ = ["ANNOUNCEMENT_QOS", "TCP_JOINT", "PersonOperator", "Ros2OperatorTargets"]

#: The one "joint" name of an announced MultiDOFJointTrajectory: the tool centre point.
TCP_JOINT = "tcp"

#: The announcements' QoS: the motion that stands now is latched state (reliable,
#: transient local, keep-last 1), so a person, viewer or recorder that matches late
#: still gets it; a volatile subscriber is matched too, and gets the later ones.
ANNOUNCEMENT_QOS = qos_profile("transient_local")

#: Poll period of the wait for the simulated person's publisher, s (start-up only).
_POLL_S = 0.01


class Ros2OperatorTargets:
    """Announces operator steps' motions on ROS 2; with ``auto_confirm``, takes the person's done.

    Args:
        session: The backend's node.
        clock: The robot's clock (stamps the announcements).
        target_topic: Where the motions are announced (``topics.operator_target``).
        done_topic: Where the simulated person says it let go (``topics.operator_done``).
        base_frame: The frame of the announced poses.
        max_angular_speed: The arm's rotation rate limit, rad/s, to time the motion.
        qos: The commands' QoS, for the person's done (the announcements are
            :data:`ANNOUNCEMENT_QOS`).
        operator: Confirmed on the person's done (``auto_confirm``).
        auto_confirm: Subscribe to ``done_topic`` and confirm on it.
    """

    def __init__(
        self,
        session: RosSession,
        clock: Clock,
        target_topic: str,
        done_topic: str,
        base_frame: str,
        max_angular_speed: float,
        qos: QoSProfile,
        operator: TriggerOperator,
        auto_confirm: bool,
    ) -> None:
        self._session, self._clock = session, clock
        self._frame, self._max_turn = base_frame, max_angular_speed
        self._operator = operator
        self.done_topic = done_topic
        self._lock = threading.Lock()
        self._current: tuple[int, int] | None = None
        self._last_stamp = -1.0
        self.announced = 0
        """Motions announced so far."""
        self.confirmations = 0
        """Confirmations the person's done gave (``auto_confirm``)."""
        self._pub = session.node.create_publisher(
            MultiDOFJointTrajectory, target_topic, ANNOUNCEMENT_QOS
        )
        if auto_confirm:
            session.node.create_subscription(
                Header, done_topic, session.guard(done_topic, self._on_done), qos
            )

    @property
    def pending(self) -> bool:
        """Whether an announced motion stands (its step has not ended)."""
        with self._lock:
            return self._current is not None

    def announce(self, start: Pose, waypoints: Sequence[Pose], speed: float) -> None:
        """Publish the motion from ``start`` through ``waypoints`` at ``speed`` (m/s), timed.

        A motion that goes nowhere (every waypoint where the arm is) is not
        published: there is nothing for a person to do, and it stands as done.
        """
        path = TimedPath(start, waypoints, speed, self._max_turn)
        stamp = max(self._clock.now(), self._last_stamp + 1e-6)  # strictly increasing
        self._last_stamp = stamp
        if len(path.poses) == 1:
            with self._lock:
                self._current = None
            return
        trajectory = CartesianTrajectory(
            tuple(path.poses[1:]), tuple(path.times[1:]), stamp, self._frame
        )
        msg = cartesian_trajectory_to_msg(trajectory, TCP_JOINT)
        with self._lock:
            self._current = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            self.announced += 1
        self._pub.publish(msg)

    def withdraw(self) -> None:
        """Publish an empty trajectory: the step ended, the person stops where the hand is."""
        with self._lock:
            self._current = None
        stamp = max(self._clock.now(), self._last_stamp + 1e-6)
        self._last_stamp = stamp
        msg = MultiDOFJointTrajectory()
        msg.header.stamp, msg.header.frame_id = time_to_msg(stamp), self._frame
        msg.joint_names = [TCP_JOINT]
        self._pub.publish(msg)

    def _on_done(self, msg: Header) -> None:
        """The person let go after the motion announced at ``msg.stamp``: confirm that one."""
        with self._lock:
            current = self._current is not None and self._current == (
                msg.stamp.sec,
                msg.stamp.nanosec,
            )
            if current:
                self.confirmations += 1
        if current:
            self._operator.confirm()

    def wait_for_person(self, timeout_s: float) -> None:
        """Wait until a simulated person listens to the announcements and publishes its done.

        Both ends matched (``auto_confirm``), so the run starts with a person there.
        A subscription counts whoever it is (a viewer too): a person that matches
        later still gets the standing motion, the announcements being latched
        (:data:`ANNOUNCEMENT_QOS`).

        Raises:
            StaleDataError: Naming the done topic, if that does not happen within
                ``timeout_s`` (wall s).
        """
        deadline = time.monotonic() + timeout_s
        wait = threading.Event()
        node = self._session.node
        while (
            node.count_publishers(self.done_topic) == 0 or self._pub.get_subscription_count() == 0
        ):
            if time.monotonic() > deadline:
                raise StaleDataError(
                    self.done_topic,
                    "a simulated person publishing there and listening to the announced "
                    "motions (sim-node --operator-hands) for --operator auto",
                    f"no publisher within {timeout_s:g} s",
                )
            wait.wait(_POLL_S)


class PersonOperator:
    """``--operator auto`` over ROS 2: the simulated person's done confirms (an ``Operator``).

    A step that announced a motion is confirmed when the simulated person lets
    go (:meth:`Ros2OperatorTargets._on_done` confirms ``trigger``) or when
    ``/cavs_tasks/continue`` is called; the step's distance gate then decides.
    A step with nothing announced (no motion, or one that goes nowhere) is
    confirmed at once, as the simulator's
    :class:`~cavs_tasks.drivers.sim.person.AutoOperator` does.

    Args:
        trigger: The continue service's operator.
        targets: Where the steps announce their motions.
    """

    def __init__(self, trigger: TriggerOperator, targets: Ros2OperatorTargets) -> None:
        self._trigger, self._targets = trigger, targets

    def request(self, prompt: str) -> None:
        """Ask for confirmation of ``prompt``; clears any earlier confirmation."""
        self._trigger.request(prompt)

    def confirmed(self) -> bool:
        """Whether the person let go (or continue was called), or nothing was announced."""
        return not self._targets.pending or self._trigger.confirmed()
