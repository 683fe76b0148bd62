"""BehaviorTree.CPP's standard decorators and leaves, after BT.CPP 4.10's sources."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

from py_trees import decorators
from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import bool_check, count_check, inputs, ports, require
from cavs_tasks.drivers.base import Clock, Robot
from cavs_tasks.errors import ConfigError
from cavs_tasks.trees.standard.node import (
    FAILURE,
    INT_MAX,
    RUNNING,
    SKIPPED,
    SUCCESS,
    UINT_MAX,
    BtNode,
    BtStatus,
    Ticking,
    halt_child,
)

__all__ = [
    "DECORATORS",
    "LEAVES",
    "AlwaysFailure",
    "AlwaysSuccess",
    "Delay",
    "ForceFailure",
    "ForceSuccess",
    "Inverter",
    "KeepRunningUntilFailure",
    "Repeat",
    "RetryUntilSuccessful",
    "RunOnce",
    "Timeout",
]


class _Decorator(BtNode, decorators.Decorator, register=False):
    """Base of the decorators: one child, ``self.decorated``."""

    MODEL_KIND = "Decorator"
    PORTS = inputs()
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        name: str = "",
        child: Behaviour | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        if child is None:
            raise ConfigError(f"{name or type(self).__name__}.child", "one child", None)
        super().__init__(
            name=name or type(self).__name__,
            child=child,
            behaviour_class_name=behaviour_class_name,
        )
        self.bt_init(values)

    def tick_decorated(self) -> Ticking:
        """Tick the child once."""
        return self.tick_child(self.decorated)

    def tip(self) -> Behaviour | None:
        """The child's tip while it has a status, else this node."""
        return decorators.Decorator.tip(self)


class Inverter(_Decorator, register=False):
    """SUCCESS for a child's FAILURE and FAILURE for its SUCCESS; RUNNING stays RUNNING."""

    def step(self) -> Ticking:
        """BT.CPP ``InverterNode::tick``."""
        child = yield from self.tick_decorated()
        if child is SUCCESS:
            return FAILURE
        if child is FAILURE:
            return SUCCESS
        return child


class ForceSuccess(_Decorator, register=False):
    """SUCCESS whenever the child finishes; RUNNING while it runs."""

    def step(self) -> Ticking:
        """BT.CPP ``ForceSuccessNode::tick``."""
        child = yield from self.tick_decorated()
        return SUCCESS if child in (SUCCESS, FAILURE) else child


class ForceFailure(_Decorator, register=False):
    """FAILURE whenever the child finishes; RUNNING while it runs."""

    def step(self) -> Ticking:
        """BT.CPP ``ForceFailureNode::tick``."""
        child = yield from self.tick_decorated()
        return FAILURE if child in (SUCCESS, FAILURE) else child


class KeepRunningUntilFailure(_Decorator, register=False):
    """RUNNING, restarting the child each time it succeeds, until it fails (FAILURE)."""

    def step(self) -> Ticking:
        """BT.CPP ``KeepRunningUntilFailureNode::tick``."""
        child = yield from self.tick_decorated()
        return FAILURE if child is FAILURE else RUNNING


class Repeat(_Decorator, register=False):
    """Tick a succeeding child ``num_cycles`` times (-1: for ever); FAILURE at its first failure.

    BT.CPP ``RepeatNode``: after a cycle that finished on the tick it started,
    it returns RUNNING and repeats at the next tick (BT.CPP's wake-up).

    Args:
        name: Node name.
        child: The child.
        behaviour_class_name: XML tag (set by the parser).
    """

    PORTS = inputs(
        num_cycles=(
            PortInformation(
                int,
                description="Repeat a successful child up to N times. Use -1 to create an "
                "infinite loop.",
            ),
            count_check(-1, INT_MAX),
        ),
    )

    def __init__(
        self,
        name: str = "",
        child: Behaviour | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(name, child, behaviour_class_name, **values)
        self._count = 0

    def step(self) -> Ticking:
        """BT.CPP ``RepeatNode::tick``."""
        cycles: int = self._values["num_cycles"]
        loop = self._count < cycles or cycles == -1
        while loop:
            was_idle = self.decorated.status is not Status.RUNNING
            child = yield from self.tick_decorated()
            if child is SUCCESS:
                self._count += 1
                loop = self._count < cycles or cycles == -1
                if was_idle and loop:
                    return RUNNING
            elif child is FAILURE:
                self._count = 0
                return FAILURE
            else:
                return child  # RUNNING, or SKIPPED (the count is kept)
        self._count = 0
        return SUCCESS

    def halt(self) -> None:
        """Count the cycles from zero again."""
        self._count = 0


class RetryUntilSuccessful(_Decorator, register=False):
    """Tick a failing child up to ``num_attempts`` times (-1: for ever); SUCCESS at its success.

    BT.CPP ``RetryNode``: after an attempt that finished on the tick it
    started, it returns RUNNING and retries at the next tick (BT.CPP's wake-up).

    Args:
        name: Node name.
        child: The child.
        behaviour_class_name: XML tag (set by the parser).
    """

    PORTS = inputs(
        num_attempts=(
            PortInformation(
                int,
                description="Execute again a failing child up to N times. Use -1 to create "
                "an infinite loop.",
            ),
            count_check(-1, INT_MAX),
        ),
    )

    def __init__(
        self,
        name: str = "",
        child: Behaviour | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(name, child, behaviour_class_name, **values)
        self._tries = 0

    def step(self) -> Ticking:
        """BT.CPP ``RetryNode::tick``."""
        attempts: int = self._values["num_attempts"]
        loop = self._tries < attempts or attempts == -1
        while loop:
            was_idle = self.decorated.status is not Status.RUNNING
            child = yield from self.tick_decorated()
            if child is SUCCESS:
                self._tries = 0
                return SUCCESS
            if child is FAILURE:
                self._tries += 1
                attempts = self.read_inputs()["num_attempts"]  # BT.CPP reads it again
                loop = self._tries < attempts or attempts == -1
                if was_idle and loop:
                    return RUNNING
            else:
                return child  # RUNNING or SKIPPED
        self._tries = 0
        return FAILURE

    def halt(self) -> None:
        """Count the attempts from zero again."""
        self._tries = 0


class RunOnce(_Decorator, register=False):
    """Tick the child until it first finishes; afterwards SKIPPED, or its first status again.

    BT.CPP ``RunOnceNode``: with ``then_skip`` (default) every later tick is
    SKIPPED (:attr:`BtNode.skipped`); without, the child's first status.

    Args:
        name: Node name.
        child: The child.
        behaviour_class_name: XML tag (set by the parser).
    """

    PORTS = inputs(
        then_skip=(
            PortInformation(
                bool,
                required=False,
                default_value=True,
                description="If true, skip after the first execution, otherwise return the "
                "same NodeStatus returned once by the child.",
            ),
            bool_check(),
        ),
    )

    def __init__(
        self,
        name: str = "",
        child: Behaviour | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(name, child, behaviour_class_name, **values)
        self._first: BtStatus | None = None

    def step(self) -> Ticking:
        """BT.CPP ``RunOnceNode::tick``."""
        if self._first is not None:
            return SKIPPED if self._values["then_skip"] else self._first
        child = yield from self.tick_decorated()
        if child in (SUCCESS, FAILURE):
            self._first = child
        return child


class _Timed(_Decorator, register=False):
    """A decorator on the run's clock, taken from ``setup(robot=...)``."""

    def __init__(
        self,
        name: str = "",
        child: Behaviour | None = None,
        behaviour_class_name: str | None = None,
        **values: object,
    ) -> None:
        super().__init__(name, child, behaviour_class_name, **values)
        self._clock: Clock | None = None
        self._due = math.nan

    def setup(self, **kwargs: Any) -> None:
        """Take the run's clock from ``robot``.

        Raises:
            ConfigError: If ``robot`` is missing or not a Robot.
        """
        robot: Robot = require(self.name, kwargs, "robot", Robot)
        self._clock = robot.clock

    def now(self) -> float:
        """The run's time, s.

        Raises:
            ConfigError: If ``setup`` has not handed over the robot.
        """
        if self._clock is None:
            raise ConfigError(f"{self.name}.setup(robot=...)", "a Robot", None)
        return self._clock.now()


class Delay(_Timed, register=False):
    """RUNNING for ``delay_msec`` ms of the run's clock, then tick the child and take its status.

    BT.CPP ``DelayNode``: the delay starts at the first tick (which is
    RUNNING) and again after the child finishes or the node is halted.

    Args:
        name: Node name.
        child: The child.
        behaviour_class_name: XML tag (set by the parser).
    """

    PORTS = inputs(
        delay_msec=(
            PortInformation(int, description="Tick the child after a few milliseconds"),
            count_check(0, UINT_MAX),
        ),
    )
    CPP_TYPES: ClassVar[Mapping[str, str]] = {"delay_msec": "unsigned int"}

    def step(self) -> Ticking:
        """BT.CPP ``DelayNode::tick``, its timer on the run's clock."""
        now = self.now()
        if math.isnan(self._due):
            self._due = now + self._values["delay_msec"] / 1000.0
            return RUNNING  # the timer fires after the tick that starts it
        if now < self._due:
            return RUNNING
        child = yield from self.tick_decorated()
        if child in (SUCCESS, FAILURE):
            self._due = math.nan
        return child

    def halt(self) -> None:
        """Start the delay again next time."""
        self._due = math.nan


class Timeout(_Timed, register=False):
    """Tick the child; halt it and FAIL if it still runs ``msec`` ms (run's clock) after the start.

    BT.CPP ``TimeoutNode``: ``msec="0"`` never times out; the timer starts at
    the first tick and stops when the child finishes.

    Args:
        name: Node name.
        child: The child.
        behaviour_class_name: XML tag (set by the parser).
    """

    PORTS = inputs(
        msec=(
            PortInformation(
                int,
                description="After a certain amount of time, halt() the child if it is still "
                "running.",
            ),
            count_check(0, UINT_MAX),
        ),
    )
    CPP_TYPES: ClassVar[Mapping[str, str]] = {"msec": "unsigned int"}

    def step(self) -> Ticking:
        """BT.CPP ``TimeoutNode::tick``, its timer on the run's clock."""
        now = self.now()
        if math.isnan(self._due):
            msec: int = self._values["msec"]
            self._due = now + msec / 1000.0 if msec > 0 else math.inf
        elif now >= self._due and self.decorated.status is Status.RUNNING:
            halt_child(self.decorated)
            self._due = math.nan
            self.feedback_message = "timed out"
            return FAILURE
        child = yield from self.tick_decorated()
        if child in (SUCCESS, FAILURE):
            self._due = math.nan
        return child

    def halt(self) -> None:
        """Start the timer again next time."""
        self._due = math.nan


DECORATORS: tuple[type[BtNode], ...] = (
    Inverter,
    ForceSuccess,
    ForceFailure,
    Repeat,
    RetryUntilSuccessful,
    KeepRunningUntilFailure,
    RunOnce,
    Delay,
    Timeout,
)
"""BT.CPP's standard decorators."""


class _Always(BtNode, Behaviour, register=False):
    """A leaf that returns one status."""

    PORTS = inputs()
    OUTPUT_PORTS = ports()
    RESULT: ClassVar[BtStatus]

    def __init__(self, name: str = "", behaviour_class_name: str | None = None) -> None:
        super().__init__(
            name=name or type(self).__name__, behaviour_class_name=behaviour_class_name
        )
        self.bt_init({})

    def step(self) -> Ticking:
        """Return the node's status."""
        return self.RESULT
        yield self  # pragma: no cover - marks this a generator


class AlwaysSuccess(_Always, register=False):
    """SUCCESS on every tick."""

    RESULT = SUCCESS


class AlwaysFailure(_Always, register=False):
    """FAILURE on every tick."""

    RESULT = FAILURE


LEAVES: tuple[type[BtNode], ...] = (AlwaysSuccess, AlwaysFailure)
"""BT.CPP's standard leaves."""
