"""Arm motions of a slide-and-hold task, planned on the scene (Sec. V-C).

Each motion asks the planner for waypoints from the arm's current pose and
sends them in ``initialise`` (``arm.move_along(waypoints, planner.speed(kind))``),
polls ``arm.status()`` in ``update`` (never blocking), and cancels the arm in
``terminate`` when it is pre-empted (INVALID while RUNNING). A planner or arm
that refuses the goal (SafetyLimitError, ConfigError) makes the motion fail
before anything moves, with the reason in ``feedback_message``.

The contract with the arm: after ``move_along`` returns, ``status()`` describes
that motion (RUNNING, or already SUCCEEDED/FAILED).
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Mapping
from typing import Any, ClassVar, Protocol, runtime_checkable

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    Limits,
    inputs,
    number_check,
    ports,
    pose_target_check,
    require,
    text_check,
)
from cavs_tasks.drivers.base import MotionState, Pose, Robot
from cavs_tasks.errors import ConfigError

__all__ = [
    "HookOnPin",
    "Motion",
    "MotionPlanner",
    "MoveTo",
    "PortlessMotion",
    "Release",
    "Retreat",
    "SlideAlongTube",
    "TubePlanner",
    "WrapAroundCylinder",
    "send_to_pose",
]


@runtime_checkable
class MotionPlanner(Protocol):
    """What every motion needs of a planner: named poses, moves and speeds.

    A planner for any task implements these; :class:`cavs_tasks.task.plan.Planner`
    and :class:`cavs_tasks.testing.FakePlanner` are two. Every method returns
    waypoints after ``start`` and raises ConfigError for an unknown name or
    SafetyLimitError for a waypoint outside the workspace. Poses are in the
    robot base frame, m.
    """

    def resolve_pose(self, target: str) -> Pose:
        """A named pose, or an explicit "x,y,z[,qx,qy,qz,qw]"."""
        ...

    def move_to(self, start: Pose, target: str) -> list[Pose]:
        """A move to a named or explicit pose."""
        ...

    def retreat(self, start: Pose, target: str = "home") -> list[Pose]:
        """Rise and move to ``target``."""
        ...

    def speed(self, motion: str) -> float:
        """Speed of a motion kind, m/s."""
        ...

    def nominal_start(self, motion: str, grip_point: str | None = None) -> Pose:
        """Where the arm is when ``motion`` starts in the nominal routine (for pre-flight)."""
        ...


@runtime_checkable
class TubePlanner(MotionPlanner, Protocol):
    """What the tube motions need besides: sliding, wrapping, hooking and releasing (Sec. V-C)."""

    def slide_along_tube(
        self,
        start: Pose,
        grip_point: str,
        short_of: float = 0.0,
        anchor_strain: float | None = None,
        held_strain: float | None = None,
    ) -> list[Pose]:
        """Slide the fingertips along the tube to ``grip_point`` (with the strains measured)."""
        ...

    def wrap_around_cylinder(self, start: Pose, strain: float | None = None) -> list[Pose]:
        """Carry the held point round the cylinder (keeping ``strain`` if given)."""
        ...

    def hook_on_pin(
        self, start: Pose, anchor_strain: float | None = None, held_strain: float | None = None
    ) -> list[Pose]:
        """Carry hook B over pin B and lower it on (with the strains measured, if given)."""
        ...

    def release(self, start: Pose) -> list[Pose]:
        """Slide the fingertips up off the tube."""
        ...


def send_to_pose(robot: Robot, planner: MotionPlanner, target: Pose, kind: str = "slide") -> None:
    """Send the arm straight to ``target`` at the ``kind`` speed, planned by ``planner.move_to``.

    For a leaf that moves the arm by measured amounts (a stretch, a step): the
    pose goes to the planner as explicit coordinates, so its workspace checks
    apply as to any named target.

    Raises:
        SafetyLimitError: If the planner refuses the pose (nothing moves).
    """
    text = ",".join(f"{v:.9f}" for v in (*target.position, *target.orientation))
    robot.arm.move_along(planner.move_to(robot.arm.pose(), text), planner.speed(kind))


class Motion(CavsBehaviour):
    """Base of the arm motions (abstract: declares no ports, so it is not registered).

    Subclasses set ``METHOD`` (the planner method, also the key of
    ``nominal_start``), ``KIND`` (the speed kind) and ``INSTRUCTION`` (what an
    operator is asked to do instead, formatted with the port values), declare
    their ports and implement :meth:`plan`.

    Setup kwargs: ``robot``, ``planner``.
    """

    METHOD: ClassVar[str]
    KIND: ClassVar[str]
    INSTRUCTION: ClassVar[str]
    PLANNER: ClassVar[type] = MotionPlanner
    """The planner interface this motion needs at setup."""

    def __init__(
        self, name: str = "", behaviour_class_name: str | None = None, **values: object
    ) -> None:
        super().__init__(name, behaviour_class_name, **values)
        self._robot: Robot | None = None
        self._planner: MotionPlanner | None = None
        self._sent = False

    @abc.abstractmethod
    def plan(self, planner: MotionPlanner, start: Pose, values: Mapping[str, Any]) -> list[Pose]:
        """The waypoints of this motion from ``start``, given the port values."""

    def grip_point(self, values: Mapping[str, Any]) -> str | None:
        """The grip point ``nominal_start`` needs for this motion (None for most)."""
        return None

    def nominal_plan(self, planner: MotionPlanner) -> list[Pose]:
        """The waypoints from where the nominal routine starts this motion (for pre-flight).

        Raises:
            ConfigError: For an unknown name or a port without a value.
            SafetyLimitError: If a waypoint leaves the workspace.
        """
        values = self.read_inputs()
        start = planner.nominal_start(self.METHOD, self.grip_point(values))
        return self.plan(planner, start, values)

    def limit_problems(self, limits: Limits) -> list[str]:
        """Each waypoint of the nominal plan outside the arm's workspace (pre-flight)."""
        box = limits.workspace
        return [
            f"waypoint[{i}] {waypoint.position} m is outside the arm's "
            f"workspace {box.lower}..{box.upper} m"
            for i, waypoint in enumerate(self.nominal_plan(limits.planner))
            if not box.contains(waypoint.position)
        ]

    @classmethod
    def instruction(cls, values: Mapping[str, object]) -> str:
        """What an operator does instead of this motion, with ``values``.

        A port missing from ``values`` takes its default, or reads ``<port>``
        when it has none (a value the blackboard gives at run time).
        """
        filled = {
            port: values.get(port, info.default_value if info.has_default else f"<{port}>")
            for port, info in cls.INPUT_PORTS.items()
        }
        return cls.INSTRUCTION.format(**filled) + ", then confirm"

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot`` and ``planner``."""
        self._robot = require(self.name, kwargs, "robot", Robot)
        self._planner = require(self.name, kwargs, "planner", self.PLANNER)

    def begin(self) -> None:
        """Plan from the current pose and send the goal (nothing moves if planning fails)."""
        assert self._robot is not None and self._planner is not None
        self._sent = False
        values = self.read_inputs()
        arm = self._robot.arm
        waypoints = self.plan(self._planner, arm.pose(), values)
        speed = self._planner.speed(self.KIND)
        if waypoints:
            arm.move_along(waypoints, speed)
            self._sent = True
        self.feedback_message = f"{self.KIND}: {len(waypoints)} waypoints at {speed:g} m/s"

    def poll(self) -> Status:
        """The arm's status as the motion's."""
        assert self._robot is not None
        if not self._sent:
            return Status.SUCCESS
        status = self._robot.arm.status()
        state = status.state
        if state is MotionState.RUNNING:
            return Status.RUNNING
        self._sent = False
        if state is MotionState.SUCCEEDED:
            self.feedback_message = f"{self.KIND}: done"
            return Status.SUCCESS
        if state is MotionState.FAILED:
            return self.fail(f"{self.KIND} failed: {status.reason or 'no reason given'}")
        if state is MotionState.CANCELLED:
            return self.fail(f"{self.KIND} was cancelled outside the tree")
        return self.fail(f"{self.KIND}: the arm reports no motion (IDLE) after the goal was sent")

    def end(self, new_status: Status) -> None:
        """Cancel the arm if pre-empted while moving."""
        if new_status is Status.INVALID and self.status is Status.RUNNING and self._sent:
            assert self._robot is not None
            self._sent = False
            self._robot.arm.cancel()
            self.feedback_message = f"{self.KIND}: cancelled (pre-empted)"


class PortlessMotion(Motion):
    """Base of the motions without ports: ``plan`` is ``planner.METHOD(start)``."""

    def __init__(self, name: str = "", behaviour_class_name: str | None = None) -> None:
        super().__init__(name, behaviour_class_name)

    def plan(self, planner: MotionPlanner, start: Pose, values: Mapping[str, Any]) -> list[Pose]:
        """``planner.<METHOD>(start)``."""
        method: Callable[[Pose], list[Pose]] = getattr(planner, self.METHOD)
        return method(start)


class MoveTo(Motion):
    """Move to a named pose of the scene, or to "x,y,z[,qx,qy,qz,qw]" in m.

    Args:
        target: "home", "pregrasp", "grasp", "lift", any pose of the scene
            file, or explicit coordinates.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).
    """

    METHOD = "move_to"
    KIND = "move"
    INSTRUCTION = "Move the gripper to {target}"
    SCENE_REFS: ClassVar[Mapping[str, str]] = {"target": "pose"}
    PORTS = inputs(
        target=(
            PortInformation(str, description="pose name or x,y,z[,qx,qy,qz,qw]"),
            pose_target_check(),
        ),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        target: str | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(name, behaviour_class_name, target=target)

    def plan(self, planner: MotionPlanner, start: Pose, values: Mapping[str, Any]) -> list[Pose]:
        """``planner.move_to``."""
        return planner.move_to(start, values["target"])


class SlideAlongTube(Motion):
    """Slide the fingertips along the tube until a named grip point is between them.

    Run it in LC (Sec. V-C, steps 2 and 4).

    Args:
        grip_point: A grip point of the scene ("grasp", "wrap", "hook" by default).
        short_of_m: Stop this much tube (m, unstretched) before the grip point.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).
    """

    PLANNER = TubePlanner
    METHOD = "slide_along_tube"
    KIND = "slide"
    INSTRUCTION = "Slide the fingertips along the tube to the {grip_point} point"
    SCENE_REFS: ClassVar[Mapping[str, str]] = {"grip_point": "grip_point"}
    PORTS = inputs(
        grip_point=(
            PortInformation(str, description="a grip point of the scene"),
            text_check("a grip point name of the scene"),
        ),
        short_of_m=(
            PortInformation(
                float,
                required=False,
                default_value=0.0,
                description="stop this much tube (m, unstretched) before the grip point",
            ),
            number_check(0.0, 0.1, unit="m"),
        ),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        grip_point: str | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
        short_of_m: float | None = None,
    ) -> None:
        super().__init__(name, behaviour_class_name, grip_point=grip_point, short_of_m=short_of_m)

    def plan(self, planner: MotionPlanner, start: Pose, values: Mapping[str, Any]) -> list[Pose]:
        """``planner.slide_along_tube``.

        Raises:
            ConfigError: If the planner is not a :class:`TubePlanner`.
        """
        if not isinstance(planner, TubePlanner):
            raise ConfigError(f"{self.name}.planner", "a TubePlanner", type(planner).__name__)
        extra: dict[str, float] = dict(self.measured_strains())
        if values["short_of_m"]:
            extra["short_of"] = values["short_of_m"]
        return planner.slide_along_tube(start, values["grip_point"], **extra)

    def measured_strains(self) -> Mapping[str, float]:
        """The strains measured for the plan (none here; :class:`SlideUntil` measures them)."""
        return {}

    def grip_point(self, values: Mapping[str, Any]) -> str | None:
        """The grip point slid to."""
        return str(values["grip_point"])


class WrapAroundCylinder(Motion):
    """Carry the held tube round the cylinder, keeping it in contact (Sec. V-C, step 3; SC).

    Args:
        strain: The strain the tube is held at now, as measured (for example
            by :class:`~cavs_tasks.behaviours.prestretch.Prestretch`); the
            wrap keeps it. Without it the plan's strains are used.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).
    """

    PLANNER = TubePlanner
    METHOD = "wrap_around_cylinder"
    KIND = "wrap"
    INSTRUCTION = "Wrap the tube around the cylinder, keeping it in contact"
    PORTS = inputs(
        strain=(
            PortInformation(
                float, required=False, description="the tube's measured strain to keep, fraction"
            ),
            number_check(0.0, 0.5, unit="(fraction)"),
        ),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        strain: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(name, behaviour_class_name, strain=strain)

    def plan(self, planner: MotionPlanner, start: Pose, values: Mapping[str, Any]) -> list[Pose]:
        """``planner.wrap_around_cylinder``, with the measured strain when given.

        Raises:
            ConfigError: If the planner is not a :class:`TubePlanner`.
        """
        if not isinstance(planner, TubePlanner):
            raise ConfigError(f"{self.name}.planner", "a TubePlanner", type(planner).__name__)
        if values["strain"] is None:
            return planner.wrap_around_cylinder(start)
        return planner.wrap_around_cylinder(start, strain=values["strain"])


class HookOnPin(PortlessMotion):
    """Carry hook B over pin B, stretching the tube, and lower it on (Sec. V-C, step 5; SC)."""

    PLANNER = TubePlanner
    METHOD = "hook_on_pin"
    KIND = "hook"
    INSTRUCTION = "Carry the hook over the pin, stretching the tube, and lower it onto the pin"
    PORTS = inputs()
    OUTPUT_PORTS = ports()


class Release(PortlessMotion):
    """Slide the fingertips up off the tube along the finger axis (run it in LC)."""

    PLANNER = TubePlanner
    METHOD = "release"
    KIND = "release"
    INSTRUCTION = "Slide the fingertips up off the tube"
    PORTS = inputs()
    OUTPUT_PORTS = ports()


class Retreat(Motion):
    """Rise clear and move to a named pose (default "home").

    Args:
        target: A pose name or explicit coordinates (default "home").
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).
    """

    METHOD = "retreat"
    KIND = "retreat"
    INSTRUCTION = "Move the gripper clear, to {target}"
    SCENE_REFS: ClassVar[Mapping[str, str]] = {"target": "pose"}
    PORTS = inputs(
        target=(PortInformation(str, required=False, default_value="home"), pose_target_check()),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        target: str | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(name, behaviour_class_name, target=target)

    def plan(self, planner: MotionPlanner, start: Pose, values: Mapping[str, Any]) -> list[Pose]:
        """``planner.retreat``."""
        return planner.retreat(start, values["target"])
