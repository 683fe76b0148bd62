"""Record a robot's sensor streams, then replay them to a tree with no simulator behind it.

A closed-loop leaf may sense only what a real robot streams: each finger's
friction-loop state (r_img, mode, convergence), the finger positions, the
wrist wrench and the arm's pose and motion status. :class:`StreamRecorder`
samples exactly those, once a tick; :func:`replay_robot` builds a robot whose
drivers play the samples back, tick by tick, and record what the tree asks
of them (motions, cancels, finger targets). A leaf that behaves the same on
the replay as on the robot it was recorded from read nothing else: no
referee, no simulator state, no plan of where things really are.

.. code-block:: python

    recorder = StreamRecorder(world.robot, loop)
    ...  # each tick: recorder.sample(); tree.tick(); step the world
    replay = replay_robot(recorder)
    ...  # each tick: replay.advance(); tree.tick()
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from cavs_tasks.drivers.base import (
    FINGERS,
    Finger,
    FingerLimits,
    FingerState,
    FrictionLoop,
    MotionStatus,
    Pose,
    Robot,
    Workspace,
    Wrench,
)
from cavs_tasks.errors import ConfigError
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.testing.clock import ManualClock
from cavs_tasks.testing.fakes import FakeCameras

__all__ = ["ReplayRobot", "SensorRecord", "StreamRecorder", "replay_robot"]


class SensorRecord(NamedTuple):
    """What the robot's streams said at one tick."""

    t: float
    """The robot's clock, s."""
    pose: Pose
    """The arm's TCP pose."""
    motion: MotionStatus
    """The arm's motion status."""
    positions: Mapping[Finger, float]
    """Finger positions, m."""
    fingers: Mapping[Finger, FingerState]
    """The friction loop's state of each finger."""
    wrench: Wrench | None
    """The newest wrist wrench reading."""


class StreamRecorder:
    """Samples a robot's sensor streams (and nothing else) into :attr:`records`.

    Args:
        robot: The robot whose streams are recorded.
        friction: Its friction loop.
    """

    def __init__(self, robot: Robot, friction: FrictionLoop) -> None:
        self._robot = robot
        self._friction = friction
        self.records: list[SensorRecord] = []
        self.workspace = robot.arm.workspace
        """The recorded arm's workspace."""
        self.limits = dict(robot.gripper.limits)
        """The recorded gripper's finger limits."""
        self.wrench_rate_hz = 0.0 if robot.wrench is None else robot.wrench.rate_hz
        """The recorded wrist sensor's rate, Hz (0: none)."""

    def sample(self) -> None:
        """Record one tick's readings."""
        robot = self._robot
        self.records.append(
            SensorRecord(
                t=robot.clock.now(),
                pose=robot.arm.pose(),
                motion=robot.arm.status(),
                positions=dict(robot.gripper.positions()),
                fingers={f: self._friction.state(f) for f in FINGERS},
                wrench=None if robot.wrench is None else robot.wrench.latest(),
            )
        )


@dataclass
class _Cursor:
    records: Sequence[SensorRecord]
    index: int = 0

    @property
    def now(self) -> SensorRecord:
        return self.records[self.index]


class _ReplayArm:
    """An Arm whose pose and status are the recording's; it records the goals it is sent."""

    def __init__(self, cursor: _Cursor, workspace: Workspace) -> None:
        self._cursor = cursor
        self._workspace = workspace
        self.calls: list[tuple[int, tuple[Pose, ...], float]] = []
        self.cancels: list[int] = []
        self.stops: list[int] = []

    @property
    def workspace(self) -> Workspace:
        return self._workspace

    def pose(self) -> Pose:
        return self._cursor.now.pose

    def move_to(self, target: Pose, speed: float) -> None:
        self.move_along([target], speed)

    def move_along(self, waypoints: Sequence[Pose], speed: float) -> None:
        self.calls.append((self._cursor.index, tuple(waypoints), speed))

    def status(self) -> MotionStatus:
        return self._cursor.now.motion

    def cancel(self) -> None:
        self.cancels.append(self._cursor.index)

    def stop(self) -> None:
        self.stops.append(self._cursor.index)


class _ReplayGripper:
    def __init__(self, cursor: _Cursor, limits: Mapping[Finger, FingerLimits]) -> None:
        self._cursor = cursor
        self._limits = dict(limits)
        self.commands: list[tuple[int, dict[Finger, float]]] = []

    @property
    def limits(self) -> Mapping[Finger, FingerLimits]:
        return self._limits

    def positions(self) -> Mapping[Finger, float]:
        return self._cursor.now.positions

    def command_positions(self, targets: Mapping[Finger, float]) -> None:
        self.commands.append((self._cursor.index, dict(targets)))

    def hold(self) -> None:
        self.commands.append((self._cursor.index, dict(self._cursor.now.positions)))


class _ReplayWrench:
    def __init__(self, cursor: _Cursor, rate_hz: float) -> None:
        self._cursor = cursor
        self._rate = rate_hz

    @property
    def rate_hz(self) -> float:
        return self._rate

    def latest(self) -> Wrench | None:
        return self._cursor.now.wrench


class _ReplayFriction:
    """A FrictionLoop whose finger states are the recording's; it records the targets set."""

    def __init__(self, cursor: _Cursor) -> None:
        self._cursor = cursor
        self.targets: list[tuple[int, FrictionMode, tuple[Finger, ...]]] = []
        self.holds: list[int] = []
        self.squeezes: list[tuple[int, float]] = []

    def set_target(
        self,
        mode: FrictionMode,
        fingers: Sequence[Finger] = FINGERS,
        r_target: float | None = None,
    ) -> None:
        self.targets.append((self._cursor.index, mode, tuple(fingers)))
        if r_target is not None:
            self.squeezes.append((self._cursor.index, r_target))

    def state(self, finger: Finger) -> FingerState:
        return self._cursor.now.fingers[finger]

    def hold(self) -> None:
        self.holds.append(self._cursor.index)

    def red_area(self, finger: Finger) -> tuple[float, float]:
        return (math.nan, math.nan)

    def set_reference(self, finger: Finger, sc_area_px: float) -> None:
        raise ConfigError("replay.set_reference", "no calibration on a replay", sc_area_px)


@dataclass
class ReplayRobot(Robot):
    """A robot playing recorded streams back; :meth:`advance` moves to the next tick."""

    arm: _ReplayArm
    gripper: _ReplayGripper
    clock: ManualClock
    friction: _ReplayFriction
    cursor: _Cursor = field(repr=False)

    def advance(self) -> None:
        """Move every stream (and the clock) to the next recorded tick.

        Raises:
            ConfigError: Past the end of the recording.
        """
        if self.cursor.index + 1 >= len(self.cursor.records):
            raise ConfigError("replay", "a tick within the recording", self.cursor.index + 1)
        self.cursor.index += 1
        self.clock.advance(self.cursor.now.t - self.clock.now())

    def setup_kwargs(self, planner: Any = None) -> dict[str, Any]:
        """The ``setup`` kwargs of a tree: robot, friction and ``planner``."""
        return {"robot": self, "friction": self.friction, "planner": planner}


def replay_robot(recording: StreamRecorder) -> ReplayRobot:
    """A robot that plays ``recording`` back from its first record.

    Raises:
        ConfigError: If nothing was recorded.
    """
    records = recording.records
    if not records:
        raise ConfigError("replay.records", "at least one record", 0)
    cursor = _Cursor(records)
    has_wrench = records[0].wrench is not None or recording.wrench_rate_hz > 0
    return ReplayRobot(
        arm=_ReplayArm(cursor, recording.workspace),
        gripper=_ReplayGripper(cursor, recording.limits),
        cameras=FakeCameras(),
        clock=ManualClock(records[0].t),
        wrench=_ReplayWrench(cursor, recording.wrench_rate_hz) if has_wrench else None,
        friction=_ReplayFriction(cursor),
        cursor=cursor,
    )
