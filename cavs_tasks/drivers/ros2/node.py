"""One rclpy node spun in its own thread, the newest-message store, and the ROS clock.

Threading (issue 5): a :class:`RosSession` owns its own rclpy ``Context`` and
node, and a ``SingleThreadedExecutor`` spinning in a daemon thread. Callbacks
only store the newest message (:class:`Latest`, under a lock) or set a flag;
the tree and the friction loop read those stores and publish, and never wait
on DDS. A callback that raises is logged and counted, never allowed to end the
executor thread (:meth:`RosSession.guard`).

Clock: :class:`RosClock` is ROS time, in seconds. Without sim time it is the
node's ROS clock (the system clock). With sim time it is the newest
``rosgraph_msgs/Clock`` value, as ROS time is: when the simulation stalls
(a descheduled or busy sim-node) its time stands still, and so does ours, so
a stall of the simulated world is not mistaken for late frames (issue 9: such
stalls reached 0.16 s of wall time under load, which at wall rate aged the
newest frame past the loop's stale limit). A source silent for longer than
``max_pause_s`` (wall) is taken as dead: from then on time goes on at the wall
rate, so frames and joint states that stop arriving become stale and stop the
run instead of freezing it. It never goes backwards by less than
:data:`BACKWARD_JUMP_S` (a clock message behind that continuation); a larger
step back is a restarted time source, which the clock follows, as ROS time does.
"""

from __future__ import annotations

import atexit
import contextlib
import math
import os
import threading
import time
import weakref
from collections.abc import Callable
from typing import Any, Generic, TypeVar

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock as ClockMsg

from cavs_tasks.drivers.ros2.conversions import time_from_msg
from cavs_tasks.drivers.ros2.profiles import check_two_hosts_environment, fastdds_environment
from cavs_tasks.drivers.ros2.qos import qos_profile

__all__ = [
    "BACKWARD_JUMP_S",
    "Latest",
    "RosClock",
    "RosSession",
    "apply_fastdds_profile",
]

T = TypeVar("T")

#: A clock message this far (s) behind the clock's last reading restarts the clock there.
#: Not from ROS: far above the continuation's overshoot (under one clock period, ms).
BACKWARD_JUMP_S = 1.0

#: Longest single wait of :meth:`RosClock.sleep_until` in sim time, s (wall), so a
#: stop request or a dead time source is noticed promptly.
_SIM_WAIT_SLICE_S = 0.01


def apply_fastdds_profile(name: str | None) -> dict[str, str]:
    """Select the shipped Fast DDS profile ``name`` for this process, unless one is set.

    rmw_fastrtps reads the profile when the process's first participant is
    created, so call this before the first node. If the environment already
    names a profile file (``FASTRTPS_DEFAULT_PROFILES_FILE`` or
    ``FASTDDS_DEFAULT_PROFILES_FILE``), it is left alone.

    Args:
        name: A shipped profile (``profiles.profile_names()``), or None for no change.

    Returns:
        The variables set (empty if none).

    Raises:
        ConfigError: If no shipped profile has that name.
    """
    if name is None:
        return {}
    wanted = fastdds_environment(name)
    if (
        "FASTRTPS_DEFAULT_PROFILES_FILE" in os.environ
        or "FASTDDS_DEFAULT_PROFILES_FILE" in os.environ
    ):
        return {}
    applied = {k: v for k, v in wanted.items() if k not in os.environ}
    os.environ.update(applied)
    return applied


class Latest(Generic[T]):
    """The newest value of a topic, with its arrival time (monotonic wall) and a count."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._value: T | None = None
        self._arrived = -math.inf
        self._count = 0

    def put(self, value: T) -> None:
        """Replace the stored value (called from a callback)."""
        now = time.monotonic()
        with self._lock:
            self._value = value
            self._arrived = now
            self._count += 1

    def get(self) -> T | None:
        """The newest value, or None before the first."""
        with self._lock:
            return self._value

    @property
    def count(self) -> int:
        """How many values have arrived."""
        with self._lock:
            return self._count

    def silence_s(self) -> float:
        """Wall seconds since the newest value arrived (inf before the first)."""
        with self._lock:
            return time.monotonic() - self._arrived


#: Sessions not yet closed. A process that exits with one open would tear rclpy
#: down under its still-spinning executor thread at interpreter finalization, which
#: crashes (SIGSEGV or SIGABRT, seen here); :func:`_close_open_sessions` closes them first.
_OPEN_SESSIONS: weakref.WeakSet[RosSession] = weakref.WeakSet()


@atexit.register
def _close_open_sessions() -> None:
    for session in list(_OPEN_SESSIONS):
        session.close()


class RosSession:
    """An rclpy context, one node and an executor spinning it in a daemon thread.

    Close it with :meth:`close`; a session still open when the process exits is
    closed then (``atexit``), before the interpreter tears rclpy down.

    The domain comes from ``ROS_DOMAIN_ID`` and discovery from
    ``ROS_AUTOMATIC_DISCOVERY_RANGE``, as for any ROS 2 process. rclpy's signal
    handlers are not installed: Ctrl-C stays a KeyboardInterrupt of the main
    thread, which the runner turns into a safe stop.

    Args:
        node_name: The node's name.
        fastdds_profile: A shipped Fast DDS profile to select first (see
            :func:`apply_fastdds_profile`), or None.

    Raises:
        ConfigError: If the environment selects ``two_hosts.xml`` without what it needs
            (:func:`~cavs_tasks.drivers.ros2.profiles.check_two_hosts_environment`).
    """

    def __init__(self, node_name: str, fastdds_profile: str | None = None) -> None:
        apply_fastdds_profile(fastdds_profile)
        check_two_hosts_environment(os.environ)
        self.context = Context()
        rclpy.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node(node_name, context=self.context)
        self.logger: Any = self.node.get_logger()  # type: ignore[no-untyped-call]
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.callback_errors: dict[str, int] = {}
        self._errors_lock = threading.Lock()
        self._thread = threading.Thread(
            target=self._spin, name=f"{node_name}-executor", daemon=True
        )
        self._closed = False
        self._thread.start()
        _OPEN_SESSIONS.add(self)

    def _spin(self) -> None:
        # Every callback is guarded; anything else ending the thread leaves the data to go
        # stale, which stops the run.
        with contextlib.suppress(ExternalShutdownException):
            self.executor.spin()

    @property
    def spinning(self) -> bool:
        """Whether the executor thread is alive."""
        return self._thread.is_alive()

    def guard(self, name: str, callback: Callable[..., None]) -> Callable[..., None]:
        """``callback`` wrapped so an exception is logged and counted under ``name``, not raised."""

        def guarded(*args: Any) -> None:
            try:
                callback(*args)
            except Exception as exc:
                with self._errors_lock:
                    self.callback_errors[name] = self.callback_errors.get(name, 0) + 1
                self.logger.error(f"{name}: {type(exc).__name__}: {exc}")

        return guarded

    def close(self) -> None:
        """Stop the executor, destroy the node and shut the context down.

        Idempotent. Nothing more is sent or received, and the node's DDS
        entities are gone when it returns, not whenever the garbage collector
        reaches them. Destroying a node can delete the process's DDS
        participant; under Fast DDS 2.14.5's TCP transport (the ``large_data``
        profile) that deletion can wait for ever, holding the GIL, while a
        connected peer is alive (issue 9; see ``profiles/local_shm.xml``). The
        default profile has no TCP.
        """
        if self._closed:
            return
        self._closed = True
        _OPEN_SESSIONS.discard(self)
        self.executor.shutdown(timeout_sec=1.0)
        self._thread.join(timeout=2.0)
        self.node.destroy_node()  # type: ignore[no-untyped-call]
        self.context.try_shutdown()


class RosClock:
    """ROS time in seconds: the system clock, or /clock with a wall-rate continuation.

    Implements :class:`cavs_tasks.drivers.base.Clock`.

    Args:
        session: The session whose node subscribes to the clock topic.
        use_sim_time: Follow ``topic`` (rosgraph_msgs/Clock) instead of the system.
        topic: The clock topic.
        wake: Also notified after every clock message (a run's wait listens to it).
        max_pause_s: In sim time, how long (wall s) time stands still after the
            newest clock message before it goes on at the wall rate.
    """

    def __init__(
        self,
        session: RosSession,
        use_sim_time: bool,
        topic: str = "/clock",
        wake: threading.Condition | None = None,
        max_pause_s: float = 0.15,
    ) -> None:
        self._node = session.node
        self._wake = wake
        self.use_sim_time = use_sim_time
        self.topic = topic
        self.max_pause_s = max_pause_s
        self._cond = threading.Condition()
        self._sim: float | None = None
        self._sim_at = 0.0
        self._last = -math.inf
        self.ticks = 0
        self.jumps = 0
        if use_sim_time:
            session.node.create_subscription(
                ClockMsg, topic, session.guard(topic, self._on_clock), qos_profile("reliable")
            )

    def _on_clock(self, msg: ClockMsg) -> None:
        t = time_from_msg(msg.clock)
        with self._cond:
            if t < self._last - BACKWARD_JUMP_S:
                self.jumps += 1
                self._last = -math.inf
            self._sim = t
            self._sim_at = time.monotonic()
            self.ticks += 1
            self._cond.notify_all()
        if self._wake is not None:
            with self._wake:
                self._wake.notify_all()

    @property
    def has_time(self) -> bool:
        """False only in sim time before the first clock message."""
        with self._cond:
            return not self.use_sim_time or self._sim is not None

    def now(self) -> float:
        """Current ROS time, s (sim time: 0 before the first clock message)."""
        if not self.use_sim_time:
            nanoseconds: int = self._node.get_clock().now().nanoseconds
            return nanoseconds * 1e-9
        with self._cond:
            if self._sim is None:
                return 0.0
            silence = time.monotonic() - self._sim_at
            t = max(self._last, self._sim + max(0.0, silence - self.max_pause_s))
            self._last = t
            return t

    def sleep_until(self, t: float, interrupted: Callable[[], bool] = lambda: False) -> None:
        """Block until :meth:`now` reaches ``t`` (s) or ``interrupted()`` holds."""
        while not interrupted():
            remaining = t - self.now()
            if remaining <= 0.0:
                return
            if not self.use_sim_time:
                time.sleep(min(remaining, 0.05))
                continue
            with self._cond:
                # Time moves on a clock message, or at rate 1 once the source is silent.
                self._cond.wait(timeout=min(remaining, _SIM_WAIT_SLICE_S))
