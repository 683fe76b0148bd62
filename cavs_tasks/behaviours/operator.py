"""A step done by a person: the arm moved by hand, as in the paper (Sec. V-C).

"The other operations were conducted by manually controlling the robotic
arm": only the friction mode was automatic. :class:`OperatorStep` asks the
operator to do something and waits for the confirmation (a key press in the
CLI, or a ROS 2 ``std_srvs/Trigger``). The friction loop keeps running under
automatic control meanwhile, and a :class:`~cavs_tasks.behaviours.guard.FrictionModeGuard`
in parallel still watches it.

In a manual run each arm motion of the tree becomes an OperatorStep that
carries the motion it replaces (``motion=``):

- its target (the motion's last waypoint, planned from where the arm is when
  the step starts) is shown with the prompt as a distance readout;
- pre-flight checks the motion's nominal plan against the workspace, as it
  would the motion's own;
- where a person's hands are simulated (the ``hands`` setup argument, an
  :class:`~cavs_tasks.drivers.base.Arm` moved by a simulated person, as on the
  simulator), the confirmation starts the motion with those hands: the
  motion's own leaf runs, so a sensing motion (``SlideUntil``) still watches
  its condition and stops the person when it is met. Without hands (the real
  robot) the person moved the arm before confirming (freedrive or the teach
  pendant): the step shows the live distance from the TCP to the target in
  its feedback, and a confirmation passes only with the TCP within the
  tolerance (``operator_tolerance`` setup argument,
  ``RunSettings.operator_tolerance_mm`` / ``_deg``); outside it the step
  refuses, says how far off the TCP is, and asks again. Given where to show
  it (the ``operator_targets`` setup argument, an
  :class:`~cavs_tasks.drivers.base.OperatorTargets`: over ROS 2, a topic that a
  viewer or sim-node's simulated person reads), the step announces the
  motion's planned waypoints and speed when it asks, and withdraws them when
  it ends; the arm itself is never commanded.

An optional operator timeout (the ``operator_timeout_s`` setup argument,
``RunSettings.operator_timeout_s``, ``--operator-timeout``) fails a step
whose confirmation has not come within it, on the robot's clock.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from enum import Enum
from typing import Any

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    Limits,
    inputs,
    ports,
    require,
    text_check,
)
from cavs_tasks.behaviours.motions import Motion, MotionPlanner
from cavs_tasks.control.controller import check_config_number
from cavs_tasks.drivers.base import Arm, Operator, OperatorTargets, Pose, Robot
from cavs_tasks.errors import CavsError, ConfigError

__all__ = [
    "OPERATOR_TOLERANCE",
    "OperatorStep",
    "check_operator_timeout",
    "check_operator_tolerance",
    "distance_readout",
]

#: How close the TCP must be to an operator step's target, (m, rad), for a person's
#: confirmation to pass when the person moved the arm (the robot; no simulated hands).
#: Not in the paper. 2 mm: below the 2.5 mm a hook may miss its pin by and still seat in
#: the nominal scene (the world band's hook tolerance goes down to 1.5 mm: tighten it for
#: such a cell); 3 deg: twice the simulated person's 1.5 deg sigma before its correction.
OPERATOR_TOLERANCE = (0.002, math.radians(3.0))


def check_operator_timeout(value: object, field: str) -> float | None:
    """An operator timeout: None (wait for ever) or a positive finite time, s.

    Raises:
        ConfigError: Naming ``field``, for anything else.
    """
    if value is None:
        return None
    return check_config_number(field, value, lambda t: t > 0, "None or a positive time in s")


def check_operator_tolerance(value: object, field: str) -> tuple[float, float]:
    """An operator tolerance: (position m, angle rad), both positive and finite.

    Raises:
        ConfigError: Naming ``field``, for anything else.
    """
    expected = "(position m, angle rad), both positive"
    if not (isinstance(value, tuple) and len(value) == 2):
        raise ConfigError(field, expected, value)
    d, a = (check_config_number(field, v, lambda x: x > 0, expected) for v in value)
    return d, a


class _Phase(Enum):
    IDLE = "idle"
    WAITING = "waiting for the operator"
    MOVING = "the person moves the arm"


def _angle(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    dot = abs(sum(p * q for p, q in zip(a, b, strict=True)))
    return 2.0 * math.acos(min(1.0, dot))


def distance_readout(pose: Pose, target: Pose) -> tuple[float, float]:
    """How far ``pose`` is from ``target``: (position distance m, tool rotation rad)."""
    return math.dist(pose.position, target.position), _angle(pose.orientation, target.orientation)


def _distance_text(pose: Pose, target: Pose, digits: int = 1) -> str:
    """``"X mm and Y deg"``: how far ``pose`` is from ``target``, to ``digits`` decimals."""
    d, a = distance_readout(pose, target)
    return f"{d * 1000:.{digits}f} mm and {math.degrees(a):.{digits}f} deg"


def _readout_text(pose: Pose, target: Pose) -> str:
    where = ", ".join(f"{v:.3f}" for v in target.position)
    return f"target ({where}) m: {_distance_text(pose, target)} away"


class OperatorStep(CavsBehaviour):
    """Ask the operator to do ``prompt``; RUNNING until they confirm (and the hands finish).

    Args:
        prompt: What to do, in words (by default the motion's instruction).
        name: Node name (by default the motion's).
        behaviour_class_name: XML tag (set by the parser).
        motion: The arm motion this step stands for in a manual run, or None.

    Setup kwargs: ``operator``; with a motion also ``robot`` and ``planner``;
    optionally ``hands`` (an Arm moved by a simulated person),
    ``operator_timeout_s`` (s, None for no limit), ``operator_tolerance``
    ((m, rad), the distance gate without hands; default :data:`OPERATOR_TOLERANCE`)
    and ``operator_targets`` (an OperatorTargets the motion is announced on,
    without hands).
    """

    PORTS = inputs(
        prompt=(PortInformation(str, description="what the operator does"), text_check()),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        prompt: str | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
        *,
        motion: Motion | None = None,
    ) -> None:
        if motion is not None:
            prompt = prompt or motion.instruction(motion.given_values())
            name = name or motion.name
        super().__init__(name, behaviour_class_name, prompt=prompt)
        self.motion = motion
        """The motion this step stands for (None for a step written as such)."""
        self._operator: Operator | None = None
        self._robot: Robot | None = None
        self._planner: MotionPlanner | None = None
        self._hands: Arm | None = None
        self._targets: OperatorTargets | None = None
        self._announced = False
        self._timeout_s: float | None = None
        self._tolerance = OPERATOR_TOLERANCE
        self._prompt = ""
        self._plan: tuple[Pose, list[Pose], float] | None = None
        self._phase = _Phase.IDLE
        self._asked_at = 0.0
        self.target: Pose | None = None
        """The motion's target for the current activation (None without a motion)."""

    @property
    def awaiting_operator(self) -> bool:
        """Whether the step is waiting for the person's confirmation now."""
        return self._phase is _Phase.WAITING

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``operator``; ``robot``, ``planner`` and ``hands`` for a motion; the timeout."""
        self._operator = require(self.name, kwargs, "operator", Operator)
        self._timeout_s = check_operator_timeout(
            kwargs.get("operator_timeout_s"), f"{self.name}.setup(operator_timeout_s=...)"
        )
        self._tolerance = check_operator_tolerance(
            kwargs.get("operator_tolerance", OPERATOR_TOLERANCE),
            f"{self.name}.setup(operator_tolerance=...)",
        )
        if kwargs.get("robot") is not None or self.motion is not None:
            self._robot = require(self.name, kwargs, "robot", Robot)
        if self.motion is None:
            return
        self._planner = require(self.name, kwargs, "planner", self.motion.PLANNER)
        hands = kwargs.get("hands")
        if hands is None:
            if kwargs.get("operator_targets") is not None:
                self._targets = require(self.name, kwargs, "operator_targets", OperatorTargets)
            return
        self._hands = require(self.name, kwargs, "hands", Arm)
        assert self._robot is not None
        # The motion's own leaf runs with the person's hands for an arm.
        self.motion.name = self.name
        self.motion.setup(**{**kwargs, "robot": dataclasses.replace(self._robot, arm=self._hands)})

    def limit_problems(self, limits: Limits) -> list[str]:
        """The motion's pre-flight: its nominal plan against the workspace (none without one)."""
        return [] if self.motion is None else self.motion.limit_problems(limits)

    def begin(self) -> None:
        """Ask, with the distance to the motion's target (this clears any earlier confirmation)."""
        assert self._operator is not None
        prompt = self.read_inputs()["prompt"]
        self.target = None
        if self.motion is not None:
            prompt = self.motion.instruction(self.motion.read_inputs())
            prompt += self._readout()
        self._phase = _Phase.WAITING
        self._asked_at = self._now()
        self._prompt = prompt
        self._operator.request(prompt)
        self.feedback_message = f"operator: {prompt}"
        if self._plan is not None and self._targets is not None:
            start, waypoints, speed = self._plan
            self._targets.announce(start, waypoints, speed)
            self._announced = True

    def _readout(self) -> str:
        """The target's readout for the prompt; planning it may fail only without hands.

        Keeps the plan (start pose, waypoints, speed m/s) for the announcement.
        """
        motion, robot, planner = self.motion, self._robot, self._planner
        assert motion is not None and robot is not None and planner is not None
        pose = robot.arm.pose()
        self._plan = None
        try:
            waypoints = motion.plan(planner, pose, motion.read_inputs())
        except CavsError as exc:
            if self._hands is not None:
                raise
            return f" (no target: {exc})"
        if not waypoints:
            return " (already there)"
        self.target = waypoints[-1]
        self._plan = (pose, waypoints, planner.speed(motion.KIND))
        return f" [{_readout_text(pose, self.target)}]"

    def _now(self) -> float:
        return self._robot.clock.now() if self._robot is not None else 0.0

    def poll(self) -> Status:
        """SUCCESS once confirmed (and, with hands, once the motion is done)."""
        assert self._operator is not None
        if self._phase is _Phase.WAITING:
            if not self._operator.confirmed():
                waited = self._now() - self._asked_at
                if self._timeout_s is not None and waited >= self._timeout_s:
                    self._phase = _Phase.IDLE
                    return self.fail(
                        f"operator: no confirmation within the operator timeout of "
                        f"{self._timeout_s:g} s"
                    )
                self._show_distance()
                return Status.RUNNING
            if self._hands is None or self.motion is None:
                refusal = self._refusal()
                if refusal:
                    self._operator.request(f"{self._prompt} -- {refusal}")
                    self.feedback_message = f"operator: {refusal}"
                    return Status.RUNNING
                self._phase = _Phase.IDLE
                self.feedback_message = "operator: confirmed" + self._distance_left()
                return Status.SUCCESS
            self._phase = _Phase.MOVING
        return self._move()

    def _gated(self) -> bool:
        """Whether a confirmation must find the TCP at the target (a person's own motion)."""
        return self._hands is None and self.target is not None and self._robot is not None

    def _show_distance(self) -> None:
        """The live distance to the target in the feedback, while the person moves the arm."""
        if not self._gated():
            return
        assert self._robot is not None and self.target is not None
        now = _distance_text(self._robot.arm.pose(), self.target)
        self.feedback_message = f"operator: {self._prompt} (now {now} from the target)"

    def _distance_left(self) -> str:
        """``", X mm and Y deg from the target"`` (0.01 units) when gated, else ''."""
        if not self._gated():
            return ""
        assert self._robot is not None and self.target is not None
        return f", {_distance_text(self._robot.arm.pose(), self.target, digits=2)} from the target"

    def _refusal(self) -> str:
        """Why a confirmation cannot pass yet (the TCP outside the tolerance), or ''."""
        if not self._gated():
            return ""
        assert self._robot is not None and self.target is not None
        pose = self._robot.arm.pose()
        d, a = distance_readout(pose, self.target)
        max_d, max_a = self._tolerance
        if d <= max_d and a <= max_a:
            return ""
        return (
            f"not confirmed: the TCP is {_distance_text(pose, self.target)} from the target, "
            f"beyond the tolerance of {max_d * 1000:g} mm and {math.degrees(max_a):g} deg; "
            "move closer, then confirm again"
        )

    def _move(self) -> Status:
        """Tick the motion, moved by the person's hands."""
        motion = self.motion
        assert motion is not None and self._robot is not None
        motion.tick_once()
        if motion.status is Status.RUNNING:
            self.feedback_message = f"operator moving the arm: {motion.feedback_message}"
            return Status.RUNNING
        self._phase = _Phase.IDLE
        if motion.status is not Status.SUCCESS:
            return self.fail(f"operator's motion: {motion.feedback_message}")
        if self.target is not None:
            done = _distance_text(self._robot.arm.pose(), self.target, digits=2)
            self.feedback_message = f"operator: done, {done} from the target"
        else:
            self.feedback_message = "operator: done"
        return Status.SUCCESS

    def end(self, new_status: Status) -> None:
        """Stop the person's motion if pre-empted while moving; withdraw the request."""
        if self._phase is _Phase.MOVING and self.motion is not None:
            self.motion.stop(Status.INVALID)
        if self._announced and self._targets is not None:
            self._targets.withdraw()
            self._announced = False
        self._phase = _Phase.IDLE
