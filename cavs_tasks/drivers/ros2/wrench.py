"""The wrist force/torque sensor over ROS 2: a ``geometry_msgs/WrenchStamped`` subscription.

ur_robot_driver's ``force_torque_sensor_broadcaster`` publishes the TCP wrench
on ``/force_torque_sensor_broadcaster/wrench`` (500 Hz on an e-series UR);
sim-node publishes its simulated sensor there too. The reading is taken as
given, in the frame the message names (the base frame on the robot, as
:class:`~cavs_tasks.drivers.base.Wrench` asks). As for the cameras (the
friction loop's rule), late is not silent: the sensor is stale, and a read
is refused naming the topic, only when no reading has *arrived* for
``stale_after_s`` on the run's clock, or when the newest one is older than
``max_age_s``; a leaf that pulls or tugs then fails safely instead of acting
on an old pull. Readings that keep arriving a little late are true past
readings, and the leaves count them by their stamps.
"""

from __future__ import annotations

from geometry_msgs.msg import WrenchStamped
from rclpy.qos import QoSProfile

from cavs_tasks.drivers.base import Clock, Wrench
from cavs_tasks.drivers.ros2.conversions import wrench_from_msg
from cavs_tasks.drivers.ros2.node import Latest, RosSession
from cavs_tasks.errors import DriverError, StaleDataError

__all__ = ["Ros2Wrench"]


class Ros2Wrench:
    """Implements :class:`cavs_tasks.drivers.base.WristWrench` over a WrenchStamped topic.

    Args:
        session: The node that subscribes.
        clock: The run's clock, which a reading's age is measured on.
        topic: The wrench topic.
        qos: QoS of the subscription.
        rate_hz: The sensor's nominal rate, Hz.
        stale_after_s: Longest time without a new reading, s (run clock).
        max_age_s: Oldest a newest reading may be, s.
    """

    def __init__(
        self,
        session: RosSession,
        clock: Clock,
        topic: str,
        qos: QoSProfile,
        rate_hz: float,
        stale_after_s: float,
        max_age_s: float,
    ) -> None:
        self.topic = topic
        self._clock = clock
        self._rate_hz = rate_hz
        self.stale_after_s = stale_after_s
        self.max_age_s = max_age_s
        self.reading: Latest[tuple[Wrench, float]] = Latest()
        """The newest reading, with its arrival time on the run's clock (s)."""
        self.bad_messages = 0
        session.node.create_subscription(
            WrenchStamped, topic, session.guard(topic, self._on_wrench), qos
        )

    def _on_wrench(self, msg: WrenchStamped) -> None:
        try:
            self.reading.put((wrench_from_msg(msg), self._clock.now()))
        except DriverError:
            self.bad_messages += 1

    @property
    def rate_hz(self) -> float:
        """Nominal sample rate, Hz."""
        return self._rate_hz

    def latest(self) -> Wrench | None:
        """The newest reading, or None before the first.

        Raises:
            StaleDataError: If no reading has arrived for ``stale_after_s`` (the
                sensor or its driver stopped), or the newest is older than
                ``max_age_s`` (the stream is backed up), on the run's clock.
        """
        newest = self.reading.get()
        if newest is None:
            return None
        wrench, arrived = newest
        now = self._clock.now()
        if now - arrived > self.stale_after_s:
            raise StaleDataError(
                self.topic,
                f"a wrench reading within {self.stale_after_s:g} s",
                f"none for {now - arrived:.2f} s",
            )
        if now - wrench.stamp > self.max_age_s:
            raise StaleDataError(
                self.topic,
                f"a wrench reading newer than {self.max_age_s:g} s",
                f"{now - wrench.stamp:.2f} s old",
            )
        return wrench
