"""The ROS 2 robot as a runner backend: the drivers over rclpy, time, start-up and the referee.

:class:`Ros2Backend` builds one node (its executor in its own thread) with the
fingertip cameras, the gripper, the arm, the published status and the run's
services, and bundles them as a :class:`~cavs_tasks.drivers.base.Robot`.
It implements :class:`cavs_tasks.runtime.runner.Backend`:

- ``advance_to(t)`` waits until the robot's clock (ROS time, or /clock with
  ``clock.use_sim_time``) reads ``t``, or (``cameras.wake_on_frames``) until
  a new frame arrives, whichever is first;
- ``verdict()`` asks sim-node's referee (``/cavs_sim/verdict``) when that
  service is offered, and takes its verdict against the run's goal
  (:attr:`Ros2Backend.goal`, a name of :data:`cavs_tasks.task.goals.GOALS`), else
  returns None (a real robot has no referee).

Start-up (:meth:`Ros2Backend.wait_ready`) waits, up to
``startup_timeout_s``, for the first frame of each camera, the first arm and
finger states and (sim time) the first clock message; whatever is missing
raises :class:`~cavs_tasks.errors.StaleDataError` naming its topics.

With ``cameras.measure: camera`` the cameras are read from their red-area
topics (measured at the camera) instead of their images; everything else,
start-up, staleness and the loop, is the same.

The friction loop pairs each frame with the finger positions measured at
its capture (the gripper's JointState stamps; see
:mod:`cavs_tasks.runtime.friction_loop`), so frames taken while a finger is
still moving are used as they come.

Operator steps announce their motions on ``topics.operator_target``
(:attr:`Ros2Backend.operator_targets`, :mod:`~cavs_tasks.drivers.ros2.operator_targets`);
with ``operator_auto`` a simulated person's done on ``topics.operator_done``
confirms them.

A stop requested on ``/cavs_tasks/stop`` is what
:meth:`Ros2Backend.stop_requested` returns; the runner asks after every wait,
then stops the arm and holds the fingers.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from types import TracebackType

from rclpy.client import Client
from std_srvs.srv import Trigger

from cavs_tasks.drivers.base import FINGERS, Finger, FrictionLoop, Robot, Workspace
from cavs_tasks.drivers.ros2.arm import Ros2Arm
from cavs_tasks.drivers.ros2.cameras import Ros2Cameras
from cavs_tasks.drivers.ros2.config import Ros2Config
from cavs_tasks.drivers.ros2.gripper import Ros2Gripper
from cavs_tasks.drivers.ros2.node import RosClock, RosSession
from cavs_tasks.drivers.ros2.operator_targets import Ros2OperatorTargets
from cavs_tasks.drivers.ros2.qos import qos_profile
from cavs_tasks.drivers.ros2.reporting import StatusReporter
from cavs_tasks.drivers.ros2.services import RunServices, TriggerOperator
from cavs_tasks.drivers.ros2.sim_protocol import calibration_from_json, verdict_from_json
from cavs_tasks.drivers.ros2.wrench import Ros2Wrench
from cavs_tasks.errors import CalibrationError, DriverError, StaleDataError
from cavs_tasks.perception.calibration import load_calibration
from cavs_tasks.perception.detector import DetectorConfig
from cavs_tasks.task.verdict import Verdict

__all__ = ["CLOCK_MISMATCH_S", "Ros2Backend"]

#: A first frame whose stamp is further than this from the clock means the two
#: use different time bases (sim time on one side only), s.
CLOCK_MISMATCH_S = 60.0

#: Poll period of the start-up wait, s (start-up only; the run never polls DDS).
_READY_POLL_S = 0.01


class Ros2Backend:
    """The ROS 2 robot (or sim-node) as the runner's backend.

    Args:
        config: Names, QoS, limits and timeouts.
        workspace: The box the TCP must stay in (the scene's).
        goal: The goal sim-node's referee judges the run against.
        operator_auto: Operator steps are confirmed when sim-node's simulated
            person reports done (``--operator auto``), as well as on continue.

    Raises:
        ConfigError: For a Fast DDS profile that is not shipped.
    """

    def __init__(
        self,
        config: Ros2Config,
        workspace: Workspace,
        goal: str = "tube-routine",
        *,
        operator_auto: bool = False,
    ) -> None:
        self.config = config
        self.goal = goal
        self.session = RosSession(config.node_name, config.fastdds_profile)
        try:
            self._build(config, workspace, operator_auto)
        except BaseException:
            self.session.close()
            raise
        self._inputs_seen = 0
        self._robot = Robot(
            arm=self.arm,
            gripper=self.gripper,
            cameras=self.cameras,
            clock=self.clock,
            wrench=self.wrench,
        )

    def _build(self, config: Ros2Config, workspace: Workspace, operator_auto: bool) -> None:
        session, qos = self.session, config.qos
        states = qos_profile(qos.states, qos.depth)
        commands = qos_profile(qos.commands, qos.depth)
        #: Notified by every accepted frame, finger state and clock message: what a run's
        #: wait listens to.
        self._wake = threading.Condition()
        self.clock = RosClock(
            session,
            config.clock.use_sim_time,
            config.clock.topic,
            self._wake,
            config.clock.max_pause_s,
        )
        # cameras.measure: camera reads the red area measured at the camera instead of images.
        source = "red_area" if config.camera_measure == "camera" else "image"
        self.cameras = Ros2Cameras(
            session,
            {f: config.topics.per_finger(source, f) for f in FINGERS},
            qos_profile(qos.images, qos.depth),
            config.camera_rate_hz,
            config.image_decode,
            config.reporting.delivery_window_s,
            self._wake,
            config.camera_measure,
        )
        self.gripper = Ros2Gripper(
            session,
            config.gripper,
            config.topics.finger_commands,
            config.topics.finger_states,
            commands,
            states,
            self._wake,
        )
        self.wrench = (
            Ros2Wrench(
                session,
                self.clock,
                config.topics.wrench,
                states,
                config.wrench.rate_hz,
                config.wrench.stale_after_s,
                config.wrench.max_age_s,
            )
            if config.wrench.enabled
            else None
        )
        self.arm = Ros2Arm(
            session,
            self.clock,
            config.arm,
            config.topics,
            config.base_frame,
            workspace,
            states,
            commands,
        )
        self.operator = TriggerOperator()
        self.services = RunServices(
            session, config.services, self.operator, started=not config.services.wait_for_start
        )
        self.operator_targets = Ros2OperatorTargets(
            session,
            self.clock,
            config.topics.operator_target,
            config.topics.operator_done,
            config.base_frame,
            config.arm.max_angular_speed_rad_s,
            commands,
            self.operator,
            auto_confirm=operator_auto,
        )
        self.reporter = StatusReporter(
            session, self.clock, config, self.cameras, self.arm, self.gripper, self._counters
        )
        node = session.node
        self._verdict_client = node.create_client(Trigger, config.services.sim_verdict)
        self._calibration_client = node.create_client(Trigger, config.services.sim_calibration)

    # -- Backend protocol -------------------------------------------------------------

    @property
    def robot(self) -> Robot:
        """The robot bundle: arm, gripper, cameras and clock."""
        return self._robot

    def advance_to(self, t: float) -> None:
        """Wait until the robot's clock reads ``t``, s, or (``wake_on_frames``) a frame arrives.

        Returning early on a frame
        lets the runner step the friction loop on it at once; a frame that
        came since the last return ends the wait at once, so none is missed.
        A finger state ends the wait too: the loop steps a frame only once a
        finger position measured at or after its capture is known, and a
        frame that arrived before that state would otherwise wait for the
        loop's next look.
        In sim time a /clock message also wakes the wait, to read the clock
        again (between messages it runs at the wall rate, so waiting the
        remaining time never oversleeps).
        """
        if not self.config.wake_on_frames:
            self.clock.sleep_until(t)
            return
        cameras, states, clock = self.cameras, self.gripper.state, self.clock

        def inputs() -> int:
            return cameras.accepted() + states.count

        seen = self._inputs_seen
        while inputs() <= seen:
            ticks = clock.ticks  # before reading the clock: a message after this wakes us

            def woken(ticks: int = ticks) -> bool:
                return inputs() > seen or clock.ticks != ticks

            remaining = t - clock.now()
            if remaining <= 0.0:
                break
            with self._wake:
                self._wake.wait_for(woken, timeout=remaining)
        self._inputs_seen = inputs()

    def verdict(self) -> Verdict | None:
        """sim-node's verdict, or None without a referee (or if it does not answer).

        Raises:
            DriverError: If the referee answers with something that is not a verdict.
        """
        service = self.config.services.sim_verdict
        if not self._verdict_client.service_is_ready():
            return None
        answer = self._call(self._verdict_client, service, wait_for_service=False)
        return None if answer is None else verdict_from_json(answer, self.goal, service)

    # -- start-up -----------------------------------------------------------------------

    def wait_ready(self, timeout_s: float | None = None) -> None:
        """Wait for the first message of every input the run needs.

        Args:
            timeout_s: Longest wait, s (wall); ``startup_timeout_s`` by default.

        Raises:
            StaleDataError: Naming each topic that delivered nothing in time (and
                how many publishers it has), or a camera whose first frame is
                stamped on another time base than the clock.
        """
        timeout = self.config.startup_timeout_s if timeout_s is None else timeout_s
        needs: dict[str, object] = {self.cameras.topic(f): f for f in FINGERS}
        needs[self.arm.state_topic] = self.arm
        needs[self.gripper.state_topic] = self.gripper
        if self.clock.use_sim_time:
            needs[self.clock.topic] = self.clock
        deadline = time.monotonic() + timeout
        while True:
            missing = [topic for topic, what in needs.items() if not self._arrived(what)]
            if not missing:
                break
            if time.monotonic() > deadline:
                node = self.session.node
                publishers = ", ".join(f"{t}: {node.count_publishers(t)}" for t in missing)
                raise StaleDataError(
                    " and ".join(missing),
                    f"a first message within {timeout:g} s",
                    "nothing",
                    detail=f"publishers seen: {publishers}",
                )
            time.sleep(_READY_POLL_S)
        self._check_time_base()

    def _arrived(self, what: object) -> bool:
        if isinstance(what, Finger):
            return self.cameras.latest(what) is not None
        if isinstance(what, Ros2Arm):
            return what.has_state()
        if isinstance(what, Ros2Gripper):
            return what.state.get() is not None
        return self.clock.has_time

    def _check_time_base(self) -> None:
        now = self.clock.now()
        for f in FINGERS:
            frame = self.cameras.latest(f)
            if frame is not None and abs(now - frame.stamp) > CLOCK_MISMATCH_S:
                raise StaleDataError(
                    self.cameras.topic(f),
                    f"frames stamped within {CLOCK_MISMATCH_S:g} s of the clock ({now:.3f} s)",
                    frame.stamp,
                    detail="one side uses sim time: set clock.use_sim_time to match "
                    "sim-node's --time-scale",
                )

    def wait_for_start(self, timeout_s: float | None = None) -> bool:
        """Block until ``/cavs_tasks/start`` is called (at once if the run need not wait).

        Returns:
            Whether the run may start (False on time-out or a stop request).
        """
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while not self.services.start_event.wait(timeout=0.1):
            if self.services.stop_reason is not None:
                return False
            if deadline is not None and time.monotonic() > deadline:
                return False
        return self.services.stop_reason is None

    def _record(self, finger: Finger, path: Path, detector: DetectorConfig) -> float:
        record = load_calibration(path)
        if record.finger != finger.value:
            raise CalibrationError(
                f"{path}: finger", f"the {finger.value} finger's record", record.finger
            )
        frame = self.cameras.latest(finger)
        if frame is not None and frame.image is not None:  # a red area has no size to check
            height, width = frame.image.shape[:2]
            if (record.width_px, record.height_px) != (width, height):
                raise CalibrationError(
                    f"{path}: image",
                    f"{width} x {height} px, as {self.cameras.topic(finger)} delivers",
                    f"{record.width_px} x {record.height_px} px",
                )
        if record.detector != detector:
            raise CalibrationError(
                f"{path}: detector", "the friction loop's detector settings", record.detector
            )
        return record.sc_area_px

    def calibration(self, detector: DetectorConfig | None = None) -> dict[Finger, float] | None:
        """The SC reference area of each finger (px), from where ``calibration.source`` says.

        ``sim``: sim-node's calibration service (required); ``auto``: that
        service if it answers within the service timeout, else None; ``files``:
        one :mod:`cavs_tasks.perception.calibration` record per finger;
        ``config``: the config's ``reference_px``; ``none``: None (the tree
        calibrates).

        Args:
            detector: The settings the friction loop measures with; a record
                taken with other settings is refused.

        Raises:
            DriverError: If ``sim`` is chosen and the service does not answer
                correctly; names the service.
            CalibrationError: If a record cannot be read, is another finger's,
                was taken at another image size than the camera's first frame
                (not checked with ``cameras.measure: camera``: a red area has no size),
                or with other detector settings; names the file.
        """
        settings = self.config.calibration
        if settings.source == "config":
            return dict(settings.reference_px or {})
        if settings.source == "files":
            assert settings.files is not None  # checked by CalibrationSettings
            wanted = detector or DetectorConfig()
            return {f: self._record(f, settings.files[f], wanted) for f in FINGERS}
        if settings.source == "none":
            return None
        service = self.config.services.sim_calibration
        answer = self._call(self._calibration_client, service, wait_for_service=True)
        if answer is None:
            if settings.source == "sim":
                raise DriverError(
                    service,
                    f"an answer within {self.config.services.timeout_s:g} s",
                    "none",
                    detail="is sim-node running in this ROS domain?",
                )
            self.session.logger.info(f"no calibration from {service}: the tree must calibrate")
            return None
        return calibration_from_json(answer, service)

    def _call(self, client: Client, service: str, *, wait_for_service: bool) -> str | None:
        """Call a Trigger service; its message, or None if it does not answer in time."""
        timeout = self.config.services.timeout_s
        if wait_for_service and not client.wait_for_service(timeout_sec=timeout):
            return None
        future = client.call_async(Trigger.Request())
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())  # type: ignore[no-untyped-call]
        if not done.wait(timeout):
            client.remove_pending_request(future)
            return None
        response = future.result()  # type: ignore[no-untyped-call]
        if response is None or not response.success:
            raise DriverError(service, "a successful answer", getattr(response, "message", None))
        message: str = response.message
        return message

    # -- run control ----------------------------------------------------------------------

    def stop_requested(self) -> str | None:
        """The reason given on ``/cavs_tasks/stop``, or None if no stop was requested."""
        return self.services.stop_reason

    def attach(self, loop: FrictionLoop, deadband: float, stale_after_s: float) -> None:
        """Report ``loop``'s states; ``stale_after_s`` is its staleness limit, s."""
        self.reporter.attach(loop, deadband, stale_after_s)

    def _counters(self) -> dict[str, object]:
        return {
            "clock_ticks": self.clock.ticks,
            "stop_requested": self.services.stop_reason or "no",
            "operator_pending": self.operator.pending or "none",
        }

    def close(self) -> None:
        """Shut the node and its executor down. Idempotent."""
        self.session.close()

    def __enter__(self) -> Ros2Backend:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
