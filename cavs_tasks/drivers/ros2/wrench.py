"""The wrist force/torque sensor over ROS 2: a ``geometry_msgs/WrenchStamped`` subscription.

ur_robot_driver's ``force_torque_sensor_broadcaster`` publishes the TCP wrench
on ``/force_torque_sensor_broadcaster/wrench`` (500 Hz on an e-series UR);
sim-node publishes its simulated sensor there too. The reading is taken as
given, in the frame the message names (the base frame on the robot, as
:class:`~cavs_tasks.drivers.base.Wrench` asks). A reading older than
``stale_after_s`` on the run's clock is refused, naming the topic and its
age: a leaf that pulls or tugs fails safely instead of acting on an old pull.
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
        stale_after_s: A newer reading than this is required, s.
    """

    def __init__(
        self,
        session: RosSession,
        clock: Clock,
        topic: str,
        qos: QoSProfile,
        rate_hz: float,
        stale_after_s: float,
    ) -> None:
        self.topic = topic
        self._clock = clock
        self._rate_hz = rate_hz
        self.stale_after_s = stale_after_s
        self.reading: Latest[Wrench] = Latest()
        """The newest reading."""
        self.bad_messages = 0
        session.node.create_subscription(
            WrenchStamped, topic, session.guard(topic, self._on_wrench), qos
        )

    def _on_wrench(self, msg: WrenchStamped) -> None:
        try:
            self.reading.put(wrench_from_msg(msg))
        except DriverError:
            self.bad_messages += 1

    @property
    def rate_hz(self) -> float:
        """Nominal sample rate, Hz."""
        return self._rate_hz

    def latest(self) -> Wrench | None:
        """The newest reading, or None before the first.

        Raises:
            StaleDataError: If the newest reading is older than ``stale_after_s``
                on the run's clock (the sensor or its driver stopped).
        """
        wrench = self.reading.get()
        if wrench is None:
            return None
        age = self._clock.now() - wrench.stamp
        if age > self.stale_after_s:
            raise StaleDataError(
                self.topic,
                f"a wrench reading newer than {self.stale_after_s:g} s",
                f"{age:.2f} s old",
            )
        return wrench
