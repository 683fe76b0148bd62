"""The common base of cavs_tasks behaviours: typed ports, driver injection, no escaping faults.

Every leaf of the library is a :class:`CavsBehaviour`, a py_trees behaviour
with :class:`TypedPorts` (py_trees' :class:`~py_trees.ports.PortsMixin`):

- Its input ports are declared once, in ``PORTS = inputs(...)``: each port's
  py_trees :class:`~py_trees.ports.PortInformation` with the
  :class:`PortCheck` that parses and validates a value, whether it comes from
  XML text, from Python or, through a ``{key}`` reference, from the
  blackboard. ``INPUT_PORTS`` and ``CHECKS`` are derived from it, bases'
  ports first; a class that assigns them itself is refused.
- A value given to the constructor in Python, or as a constant attribute in
  BT XML, is checked once and kept; a ``{key}`` port is read (once, in
  ``initialise``) from the blackboard through py_trees' ports, which the BT
  XML parser wires with ``setup_ports``; otherwise the port's default applies.
- ``__init__`` does no I/O. Drivers arrive through ``setup(**kwargs)``, the
  py_trees convention: ``robot`` (:class:`~cavs_tasks.drivers.base.Robot`),
  ``friction`` (:class:`~cavs_tasks.drivers.base.FrictionLoop`), ``planner``
  (:class:`~cavs_tasks.behaviours.motions.MotionPlanner`), ``operator``
  (:class:`~cavs_tasks.drivers.base.Operator`) and, optionally,
  ``thresholds`` (:class:`~cavs_tasks.model.modes.ModeThresholds`) and, for
  operator steps, ``hands`` (an :class:`~cavs_tasks.drivers.base.Arm` moved
  by a simulated person) and ``operator_timeout_s``. Each behaviour takes the
  ones it needs and ignores the rest.
- Subclasses implement :meth:`begin` (the start of an activation),
  :meth:`poll` (one non-blocking tick) and :meth:`end` (termination). The
  base wraps them so that no exception escapes a tick: a fault becomes
  FAILURE with the reason in ``feedback_message``.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.ports import (
    CONST_PREFIX,
    NoDataAvailable,
    PortInformation,
    PortsMixin,
    decode_const_value,
)
from py_trees.ports_utils import PortsLogger

from cavs_tasks.drivers.base import FINGERS, Finger, FingerLimits, Robot, Workspace, WristWrench
from cavs_tasks.errors import CavsError, ConfigError
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode, ModeThresholds

__all__ = [
    "CavsBehaviour",
    "Limits",
    "PortCheck",
    "TypedPorts",
    "bool_check",
    "count_check",
    "finger_set_check",
    "friction_mode_check",
    "inputs",
    "measured_strain_ports",
    "number_check",
    "ports",
    "pose_target_check",
    "text_check",
    "tool_axis_in_plane",
    "wrist_of",
]


def ports(**declarations: PortInformation) -> dict[str, PortInformation]:
    """A class's port table (``INPUT_PORTS`` / ``OUTPUT_PORTS``), by port name.

    Shared class-level state, read by py_trees: never mutate it.
    """
    return dict(declarations)


def inputs(
    **declarations: tuple[PortInformation, PortCheck],
) -> dict[str, tuple[PortInformation, PortCheck]]:
    """A class's input ports, each declared once: (py_trees' declaration, its check).

    Assigned to ``PORTS``; :class:`TypedPorts` derives ``INPUT_PORTS`` and
    ``CHECKS`` from it, after the ports its bases declare (a subclass
    inherits them and may redeclare one), in the spirit of nav2's
    ``providedPorts()``.
    """
    return dict(declarations)


def measured_strain_ports() -> dict[str, tuple[PortInformation, PortCheck]]:
    """The optional ports of what :class:`~cavs_tasks.behaviours.prestretch.Prestretch` measured.

    ``anchor_strain`` (the strain the anchor piece was laid at, fraction) and
    ``axial_stiffness_n`` (the tube's EA, N), for a leaf that places the plan
    on the real tube with them.
    """
    return inputs(
        anchor_strain=(
            PortInformation(
                float, required=False, description="the anchor piece's measured strain, fraction"
            ),
            number_check(0.0, 0.5, unit="(fraction)"),
        ),
        axial_stiffness_n=(
            PortInformation(
                float, required=False, description="the tube's EA as measured (Prestretch), N"
            ),
            number_check(0.0, 1000.0, lo_open=True, unit="N"),
        ),
    )


@dataclass(frozen=True)
class PortCheck:
    """How one port's value is parsed and validated.

    Args:
        expected: What a valid value is, in words (used in error messages).
        parse: Turns XML text or a Python value into the value the behaviour
            uses. Raises ValueError, TypeError or a CavsError when invalid.
    """

    expected: str
    parse: Callable[[Any], Any]

    def __call__(self, field: str, value: object) -> Any:
        """Parse ``value``; raise :class:`ConfigError` naming ``field`` if it is invalid."""
        try:
            return self.parse(value)
        except (ValueError, TypeError, CavsError):
            raise ConfigError(field, self.expected, value) from None


def _mode(value: object) -> FrictionMode:
    if isinstance(value, str) and value.strip().upper() in ("LC", "SC"):
        return FrictionMode(value.strip().upper())
    raise ValueError(value)


def friction_mode_check() -> PortCheck:
    """A control target: LC (slide) or SC (hold); text is case-insensitive."""
    return PortCheck('"LC" or "SC"', _mode)


_FINGER_SETS: dict[str, tuple[Finger, ...]] = {
    "both": FINGERS,
    "left": (Finger.LEFT,),
    "right": (Finger.RIGHT,),
}


def _fingers(value: object) -> tuple[Finger, ...]:
    if isinstance(value, str) and value.strip().lower() in _FINGER_SETS:
        return _FINGER_SETS[value.strip().lower()]
    raise ValueError(value)


def finger_set_check() -> PortCheck:
    """Which fingers: "both", "left" or "right"."""
    return PortCheck('"both", "left" or "right"', _fingers)


def number_check(lo: float, hi: float, *, lo_open: bool = False, unit: str = "") -> PortCheck:
    """A finite number in [lo, hi] (or (lo, hi] with ``lo_open``), from text or a number."""
    bracket = "(" if lo_open else "["
    expected = f"a number in {bracket}{lo:g}, {hi:g}]" + (f" {unit}" if unit else "")

    def parse(value: object) -> float:
        if isinstance(value, bool):
            raise TypeError(value)
        if isinstance(value, str):
            number = float(value.strip())
        elif isinstance(value, int | float):
            number = float(value)
        else:
            raise TypeError(value)
        above = number > lo if lo_open else number >= lo
        if not (math.isfinite(number) and above and number <= hi):
            raise ValueError(value)
        return number

    return PortCheck(expected, parse)


def count_check(lo: int, hi: int) -> PortCheck:
    """A whole number in [lo, hi], from text or an int."""

    def parse(value: object) -> int:
        if isinstance(value, bool):
            raise TypeError(value)
        if isinstance(value, str):
            number = int(value.strip())
        elif isinstance(value, int):
            number = value
        else:
            raise TypeError(value)
        if not lo <= number <= hi:
            raise ValueError(value)
        return number

    return PortCheck(f"a whole number in [{lo}, {hi}]", parse)


def _bool(value: object) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.strip().lower() in ("true", "false"):
        return value.strip().lower() == "true"
    raise ValueError(value)


def bool_check() -> PortCheck:
    """A flag: "true" or "false" (any case), or a bool."""
    return PortCheck('"true" or "false"', _bool)


def _text(value: object) -> str:
    if isinstance(value, str) and value.strip():
        return value.strip()
    raise ValueError(value)


def text_check(expected: str = "a non-empty string") -> PortCheck:
    """A non-empty string (surrounding blanks removed)."""
    return PortCheck(expected, _text)


def _pose_target(value: object) -> str:
    text = _text(value)
    if "," in text:
        numbers = [float(part) for part in text.split(",")]
        if len(numbers) not in (3, 7) or not all(math.isfinite(v) for v in numbers):
            raise ValueError(value)
    return text


def pose_target_check() -> PortCheck:
    """A pose name of the scene, or an explicit "x,y,z[,qx,qy,qz,qw]" in m."""
    return PortCheck('a pose name or "x,y,z[,qx,qy,qz,qw]" in m', _pose_target)


def tool_axis_in_plane(q: tuple[float, float, float, float], axis: str) -> tuple[float, float]:
    """The tool's ``axis`` in the horizontal plane, unit, from the quaternion (x, y, z, w).

    "x" is along the tube as the planner holds the tool; "y" is the grip axis,
    toward the left finger (the gripper's convention).

    Raises:
        ConfigError: If that axis is vertical.
    """
    x, y, z, w = q
    if axis == "x":
        ax, ay = 1 - 2 * (y * y + z * z), 2 * (x * y + z * w)
    else:
        ax, ay = 2 * (x * y - z * w), 1 - 2 * (x * x + z * z)
    n = math.hypot(ax, ay)
    if n < 1e-9:
        raise ConfigError("arm.orientation", f"a tool {axis} axis off the vertical", q)
    return ax / n, ay / n


def wrist_of(owner: str, robot: Robot) -> WristWrench:
    """``robot``'s wrist force/torque sensor.

    Raises:
        ConfigError: Naming ``owner``, if the robot has none.
    """
    if robot.wrench is None:
        raise ConfigError(f"{owner}.setup(robot=...)", "a robot with a wrist wrench", None)
    return robot.wrench


def require(owner: str, kwargs: Mapping[str, Any], key: str, kind: type[Any]) -> Any:
    """The driver ``kwargs[key]``, checked against its interface.

    Raises:
        ConfigError: If it is missing or does not implement ``kind``.
    """
    value = kwargs.get(key)
    if value is None or not isinstance(value, kind):
        raise ConfigError(f"{owner}.setup({key}=...)", f"a {kind.__name__}", value)
    return value


def thresholds_from(owner: str, kwargs: Mapping[str, Any]) -> ModeThresholds:
    """The optional ``thresholds`` setup argument, DEFAULT_THRESHOLDS when absent."""
    value = kwargs.get("thresholds")
    if value is None:
        return DEFAULT_THRESHOLDS
    if not isinstance(value, ModeThresholds):
        raise ConfigError(f"{owner}.setup(thresholds=...)", "a ModeThresholds", value)
    return value


def describe(exc: BaseException) -> str:
    """A one-line reason for a fault: the typed message, or the exception's type and text."""
    if isinstance(exc, CavsError):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


class Limits(NamedTuple):
    """What pre-flight checks a leaf's commands against.

    Args:
        planner: The run's planner (a :class:`~cavs_tasks.behaviours.motions.MotionPlanner`).
        workspace: The box the arm's TCP must stay in, m.
        fingers: Each finger's travel, m.
        contact_m: Finger position at which the object is touched, nominally
            the tube's radius, m.
    """

    planner: Any
    workspace: Workspace
    fingers: Mapping[Finger, FingerLimits]
    contact_m: float


class TypedPorts(PortsMixin):
    """Ports checked by a :class:`PortCheck` each, whatever their source (a mixin).

    A node declares its input ports once, in ``PORTS`` (:func:`inputs`); its
    ``INPUT_PORTS`` and their checks, ``CHECKS``, are derived. A value given in
    Python (:meth:`init_ports`) or as a constant XML attribute is checked once
    and kept; a ``{key}`` port is read from the blackboard and checked when
    :meth:`read_inputs` is called; otherwise the port's default applies.
    Shared by the library's leaves and BehaviorTree.CPP's standard nodes
    (:mod:`cavs_tasks.trees.standard`).
    """

    PORTS: ClassVar[Mapping[str, tuple[PortInformation, PortCheck]]] = {}
    """The input ports this class declares (see :func:`inputs`); bases' ports come first."""

    CHECKS: ClassVar[Mapping[str, PortCheck]] = {}
    """Each input port's check, derived from :attr:`PORTS`."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Derive ``INPUT_PORTS`` and ``CHECKS`` from the class's and its bases' ``PORTS``.

        Before py_trees registers the class (a class with ports is registered
        under its name in py_trees' own registry, for its XML parser).
        """
        declared = [name for name in ("INPUT_PORTS", "CHECKS") if name in cls.__dict__]
        if declared:
            raise ConfigError(
                f"{cls.__name__}.{declared[0]}",
                "input ports declared once, as PORTS = inputs(port=(PortInformation, PortCheck))",
                declared[0],
            )
        if "PORTS" in cls.__dict__:
            table: dict[str, tuple[PortInformation, PortCheck]] = {}
            for klass in reversed(cls.__mro__):
                table.update(klass.__dict__.get("PORTS", {}))
            cls.INPUT_PORTS = {port: info for port, (info, _) in table.items()}
            cls.CHECKS = {port: check for port, (_, check) in table.items()}
            if not hasattr(cls, "OUTPUT_PORTS"):
                cls.OUTPUT_PORTS = {}  # a leaf that writes nothing need not say so
        super().__init_subclass__(**kwargs)

    SCENE_REFS: ClassVar[Mapping[str, str]] = {}
    """Ports whose values name things of the scene: port -> kind, "pose" or "grip_point"."""

    @classmethod
    def scene_refs(cls) -> Mapping[str, str]:
        """Ports whose values name things of the scene, and their kinds (:attr:`SCENE_REFS`).

        The loader and :func:`~cavs_tasks.trees.routine.check_scene_names`
        check each against the planner's scene, for any node.
        """
        return cls.SCENE_REFS

    def init_ports(self, values: Mapping[str, object]) -> None:
        """Keep the checked ``values`` given in Python; None means "not given here".

        Raises:
            ConfigError: For an unknown port or an invalid value.
        """
        self._given: dict[str, Any] = {}
        for port, value in values.items():
            if value is not None:
                self._given[port] = self.check(port, value)
        self._ports_ready = False
        self.outputs: dict[str, Any] = {}
        """The last value written to each output port (:meth:`write_output`)."""

    def given_values(self) -> dict[str, Any]:
        """The checked values given in Python or as XML constants (none from the blackboard)."""
        return dict(self._given)

    @classmethod
    def check(cls, port: str, value: object) -> Any:
        """Parse and validate ``value`` for ``port``.

        Raises:
            ConfigError: For an unknown port or an invalid value, naming ``Class.port``.
        """
        if port not in cls.INPUT_PORTS:
            raise ConfigError(cls.__name__, f"one of its ports {sorted(cls.INPUT_PORTS)}", port)
        return cls.CHECKS[port](f"{cls.__name__}.{port}", value)

    def setup_ports(
        self,
        port_remappings: dict[str, str] | None = None,
        subtree_namespace: str = "/",
        logger: PortsLogger | None = None,
    ) -> None:
        """Wire the ports to blackboard keys (called by the py_trees XML parser).

        A port given a constant in the XML keeps it as if given in Python, so
        it is never looked up on the blackboard again (and survives a
        ``Blackboard.clear()``); a ``{key}`` port is read from the blackboard
        when the node starts.

        Raises:
            ConfigError: If a constant is not a valid value for its port.
        """
        super().setup_ports(port_remappings, subtree_namespace, logger)
        for port, key in (port_remappings or {}).items():
            if port in self.INPUT_PORTS and CONST_PREFIX in key:
                self._given.setdefault(port, self.check(port, decode_const_value(key)))
        self._ports_ready = True

    def _has_source(self, port: str) -> bool:
        return port in self._given or self._ports_ready

    def read_inputs(self) -> dict[str, Any]:
        """Every input port's validated value (None for an optional port with no value).

        Raises:
            ConfigError: If a required port has no value, or a value (e.g. one
                read from the blackboard) is invalid.
        """
        values: dict[str, Any] = {}
        for port, info in self.INPUT_PORTS.items():
            if port in self._given:
                values[port] = self._given[port]
                continue
            raw: object = None
            if self._ports_ready:
                try:
                    raw = self.get_input(port)
                except NoDataAvailable:
                    raw = None
            elif info.has_default:
                raw = info.default_value
            if raw is None and info.required:
                raise ConfigError(
                    f"{self.name}.{port}",
                    "a value (the port is required and has none)",
                    None,
                    show_got=False,
                )
            values[port] = None if raw is None else self.check(port, raw)
        return values

    def write_output(self, port: str, value: Any) -> None:
        """Write ``value`` to output ``port``, if the node's ports are wired (an XML tree).

        The value is also kept in :attr:`outputs`, for trees built in Python.
        """
        self.outputs[port] = value
        if self._ports_ready:
            self._set_output(port, value)


class CavsBehaviour(TypedPorts, Behaviour):
    """Base of every cavs_tasks leaf (abstract: declares no ports, so it is not registered).

    Args:
        name: The node's name; the class name when empty.
        behaviour_class_name: The XML tag (set by the py_trees XML parser).
        **values: Port values given in Python; None means "not given here".

    Raises:
        ConfigError: For an unknown port or an invalid value.
    """

    def __init__(
        self, name: str = "", behaviour_class_name: str | None = None, **values: object
    ) -> None:
        super().__init__(
            name=name or type(self).__name__, behaviour_class_name=behaviour_class_name
        )
        self.init_ports(values)
        self._ready = False
        self._fault = ""

    def setup(self, **kwargs: Any) -> None:
        """Take the drivers this behaviour needs from ``kwargs`` and check its ports.

        Raises:
            ConfigError: If a required port has no value, or a driver is missing
                or does not implement its interface.
        """
        for port, info in self.INPUT_PORTS.items():
            if info.required and not info.has_default and not self._has_source(port):
                raise ConfigError(
                    f"{self.name}.{port}", "a value (the port is required)", None, show_got=False
                )
        self.bind(kwargs)
        self._ready = True

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take the drivers from the ``setup`` kwargs (see :func:`require`). Override."""

    def limit_problems(self, limits: Limits) -> list[str]:
        """Why this node would command the arm or a finger outside ``limits`` (pre-flight).

        None by default; a leaf that commands motions or finger positions
        overrides it, and :func:`~cavs_tasks.trees.preflight.preflight` asks
        every leaf of a tree before it moves.
        """
        return []

    # -- lifecycle: the py_trees callbacks, wrapped ------------------------------

    def initialise(self) -> None:
        """Start an activation: :meth:`begin`, with any fault kept for :meth:`update`."""
        self._fault = ""
        if not self._ready:
            self._fault = f"{self.name}: setup() has not been called with the drivers"
            return
        try:
            self.begin()
        except Exception as exc:
            self._fault = describe(exc)

    def update(self) -> Status:
        """One tick: :meth:`poll`; a fault, now or from :meth:`begin`, is FAILURE."""
        if self._fault:
            self.feedback_message = self._fault
            return Status.FAILURE
        try:
            return self.poll()
        except Exception as exc:
            self._fault = describe(exc)
            self.feedback_message = self._fault
            return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        """End an activation: :meth:`end`; a fault there is reported, never raised."""
        try:
            self.end(new_status)
        except Exception as exc:
            self.feedback_message = f"while stopping: {describe(exc)}"

    def begin(self) -> None:
        """Start an activation (read ports, send goals). Override."""

    @abc.abstractmethod
    def poll(self) -> Status:
        """One non-blocking tick."""

    def end(self, new_status: Status) -> None:
        """Clean up; ``new_status`` is INVALID when pre-empted. Override."""

    def fail(self, reason: str) -> Status:
        """Return FAILURE with ``reason`` as the feedback message."""
        self.feedback_message = reason
        return Status.FAILURE
