"""Setting the friction mode and waiting for the loop to bring r_img there (Sec. V-C).

The friction loop (eq. 12) runs outside the tree at the camera rate. The tree
only sets its target (:class:`SetFrictionMode`) and waits for r_img to settle
at it (:class:`WaitForFrictionMode`) before the arm moves.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from py_trees.blackboard import Client
from py_trees.common import Access, Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours import keys
from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    finger_set_check,
    friction_mode_check,
    inputs,
    number_check,
    ports,
    require,
    thresholds_from,
)
from cavs_tasks.control.convergence import DEFAULT_CONVERGENCE, ConvergenceRule
from cavs_tasks.drivers.base import Finger, FingerState, FrictionLoop, Robot
from cavs_tasks.errors import ConfigError
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode

__all__ = [
    "DEFAULT_WAIT_TIMEOUT_S",
    "ModeFollower",
    "SetFrictionMode",
    "WaitForFrictionMode",
]

DEFAULT_WAIT_TIMEOUT_S = 10.0
"""Time allowed to converge, s. Not in the paper: an assumption, ample for
eq. (12)'s 0.5 mm closing steps at a camera rate of tens of Hz to cover the
few millimetres between an open grasp and SC (d_SC = 3.5 mm, Table I)."""


def target_modes(
    owner: CavsBehaviour,
    board: Client,
    mode: FrictionMode | None,
    fingers: Sequence[Finger],
) -> tuple[FrictionMode, ...]:
    """The mode each finger is to be in: ``mode`` if given, else the tree's last target.

    Raises:
        ConfigError: If no mode was given and no SetFrictionMode has set one.
    """
    if mode is not None:
        return tuple(mode for _ in fingers)
    modes = []
    for finger in fingers:
        key = keys.TARGET_MODE[finger]
        if not board.exists(key):
            raise ConfigError(
                f"{owner.name}.mode",
                f"a mode, or a SetFrictionMode before this node to set {key}",
                None,
                show_got=False,
            )
        modes.append(FrictionMode(board.get(key)))
    return tuple(modes)


def attach_mode_reader(owner: CavsBehaviour) -> Client:
    """A blackboard client of ``owner`` that reads the target-mode keys."""
    board = owner.attach_blackboard_client(name=f"{owner.name} (target mode)")
    for key in keys.TARGET_MODE.values():
        board.register_key(key=key, access=Access.READ)
    return board


class ModeFollower(CavsBehaviour):
    """Base of the leaves that follow their step's friction mode frame by frame.

    Such a leaf takes ``friction``, ``robot`` and optional ``thresholds`` at
    setup, and on activation (:meth:`follow`) the selected fingers, the mode
    each is to be in (its ``mode`` port, else the tree's last target) and the
    stamp of each finger's newest frame, so that only later frames are new.
    """

    PORTS = inputs(
        mode=(
            PortInformation(FrictionMode, required=False, description="LC or SC"),
            friction_mode_check(),
        ),
        fingers=(PortInformation(str, required=False, default_value="both"), finger_set_check()),
    )

    def __init__(
        self, name: str = "", behaviour_class_name: str | None = None, **values: object
    ) -> None:
        super().__init__(name, behaviour_class_name, **values)
        self._board = attach_mode_reader(self)
        self._friction: FrictionLoop | None = None
        self._robot: Robot | None = None
        self._thresholds = DEFAULT_THRESHOLDS
        self._fingers: tuple[Finger, ...] = ()
        self._modes: tuple[FrictionMode, ...] = ()
        self._last_stamp: list[float] = []

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``friction``, ``robot`` and ``thresholds``."""
        self._friction = require(self.name, kwargs, "friction", FrictionLoop)
        self._robot = require(self.name, kwargs, "robot", Robot)
        self._thresholds = thresholds_from(self.name, kwargs)

    def follow(self, values: Mapping[str, Any]) -> list[FingerState]:
        """Take the fingers and their modes from the read ``values``; returns their states.

        Raises:
            ConfigError: If no mode was given and no SetFrictionMode has set one.
        """
        assert self._friction is not None
        self._fingers = values["fingers"]
        self._modes = target_modes(self, self._board, values["mode"], self._fingers)
        states = [self._friction.state(f) for f in self._fingers]
        self._last_stamp = [-math.inf if math.isnan(st.stamp) else st.stamp for st in states]
        return states


class SetFrictionMode(CavsBehaviour):
    """Set the friction loop's target mode for both fingers or one (Sec. V-C).

    SUCCESS once the target is set; the loop then drives r_img to 0.40 (LC)
    or 1.00 (SC). It also records the mode on the blackboard
    (:data:`~cavs_tasks.behaviours.keys.TARGET_MODE`) for the Wait and Guard
    of the same step.

    Args:
        mode: "LC" (slide) or "SC" (hold).
        fingers: "both" (default), "left" or "right".
        r_target: An SC hold squeezed past r_img 1.00 (the friction loop
            refuses it for LC and at or above the overload warning).
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``friction``.
    """

    PORTS = inputs(
        mode=(
            PortInformation(FrictionMode, description="LC (slide) or SC (hold)"),
            friction_mode_check(),
        ),
        fingers=(PortInformation(str, required=False, default_value="both"), finger_set_check()),
        r_target=(
            PortInformation(
                float,
                required=False,
                description="an SC hold squeezed harder: r_img from 1.00 up to the overload "
                "warning (1.07 at most); SC only",
            ),
            number_check(1.0, 1.07),
        ),
    )
    OUTPUT_PORTS = ports()

    def __init__(
        self,
        mode: FrictionMode | str | None = None,
        fingers: str | None = None,
        r_target: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(name, behaviour_class_name, mode=mode, fingers=fingers, r_target=r_target)
        self._board = self.attach_blackboard_client(name=f"{self.name} (target mode)")
        for key in keys.TARGET_MODE.values():
            self._board.register_key(key=key, access=Access.WRITE)
        self._friction: FrictionLoop | None = None

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``friction``."""
        self._friction = require(self.name, kwargs, "friction", FrictionLoop)

    def poll(self) -> Status:
        """Set the target; SUCCESS."""
        assert self._friction is not None
        values = self.read_inputs()
        mode: FrictionMode = values["mode"]
        fingers: tuple[Finger, ...] = values["fingers"]
        squeeze = values["r_target"]
        if squeeze is None:  # a loop written before squeezes existed still works
            self._friction.set_target(mode, fingers)
        else:
            self._friction.set_target(mode, fingers, r_target=squeeze)
        for finger in fingers:
            self._board.set(keys.TARGET_MODE[finger], mode)
        at = "" if squeeze is None else f" at r_img {squeeze:.2f}"
        self.feedback_message = f"{mode}{at} on {', '.join(fingers)}"
        return Status.SUCCESS


class WaitForFrictionMode(ModeFollower):
    """RUNNING until the friction loop reports the mode reached and held on the selected fingers.

    SUCCESS when, on each finger, a new frame (its stamp changed) reports the
    loop driving that finger to the mode and converged by the one
    convergence rule (:class:`~cavs_tasks.control.ConvergenceRule`: the last
    6 frames all in the mode's region, their mean within 0.04 of the target),
    and writes the r_img of the frame on which each finger was held to its
    output port ``r_img_left`` / ``r_img_right`` (in an XML tree, e.g.
    ``r_img_left="{grip_r_img}"``). FAILURE on a timeout (measured on the
    injected clock) or when a finger that was in contact loses it. A finger
    not yet in contact (closing onto the tube) is not a failure until the
    timeout.

    Args:
        mode: "LC" or "SC"; omitted, each finger's target set by the last
            SetFrictionMode (blackboard :data:`~cavs_tasks.behaviours.keys.TARGET_MODE`).
        fingers: "both" (default), "left" or "right".
        timeout: Seconds on the run's clock (default :data:`DEFAULT_WAIT_TIMEOUT_S`).
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``friction``, ``robot`` (for its clock), optional
    ``thresholds`` and ``convergence`` (the rule the loop applies, for the
    timeout's message).
    """

    PORTS = inputs(
        timeout=(
            PortInformation(float, required=False, default_value=DEFAULT_WAIT_TIMEOUT_S),
            number_check(0.0, 3600.0, lo_open=True, unit="s"),
        ),
    )
    OUTPUT_PORTS = ports(
        **{
            f"r_img_{finger.value}": PortInformation(
                float,
                required=False,
                description=f"r_img the {finger.value} finger was held at (the frame that met "
                "the convergence rule), fraction; written on SUCCESS when the finger is selected",
            )
            for finger in Finger
        }
    )

    def __init__(
        self,
        mode: FrictionMode | str | None = None,
        fingers: str | None = None,
        timeout: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(name, behaviour_class_name, mode=mode, fingers=fingers, timeout=timeout)
        self._done: list[bool] = []
        self._settled: list[float] = []
        self._in_contact: list[bool] = []
        self._deadline = math.inf
        self._timeout = DEFAULT_WAIT_TIMEOUT_S
        self._rule = DEFAULT_CONVERGENCE

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``friction``, ``robot``, ``thresholds`` and ``convergence``."""
        super().bind(kwargs)
        rule = kwargs.get("convergence", DEFAULT_CONVERGENCE)
        if not isinstance(rule, ConvergenceRule):
            raise ConfigError(f"{self.name}.setup(convergence=...)", "a ConvergenceRule", rule)
        self._rule = rule

    def begin(self) -> None:
        """Fix the modes and the deadline; frames already seen do not count."""
        assert self._robot is not None
        values = self.read_inputs()
        states = self.follow(values)
        self._timeout = values["timeout"]
        self._deadline = self._robot.clock.now() + self._timeout
        self._done = [False] * len(self._fingers)
        self._settled = [math.nan] * len(self._fingers)
        self._in_contact = [s.contact for s in states]
        self.feedback_message = "waiting for " + ", ".join(
            f"{f} {m}" for f, m in zip(self._fingers, self._modes, strict=True)
        )

    def poll(self) -> Status:
        """Read each new frame's convergence; SUCCESS, RUNNING, or FAILURE with a reason."""
        assert self._friction is not None and self._robot is not None
        for i, finger in enumerate(self._fingers):
            state = self._friction.state(finger)
            if not state.stamp > self._last_stamp[i]:
                continue
            self._last_stamp[i] = state.stamp
            if state.contact:
                self._in_contact[i] = True
                self._done[i] = state.converged and state.target is self._modes[i]
                if self._done[i]:
                    self._settled[i] = state.r_img
            elif self._in_contact[i]:
                return self.fail(
                    f"{finger} finger lost contact while waiting for {self._modes[i]} "
                    f"(r_img {state.r_img:.2f})"
                )
            else:
                self._done[i] = False
        if all(self._done):
            for finger, r_img in zip(self._fingers, self._settled, strict=True):
                self.write_output(f"r_img_{finger.value}", float(r_img))
            self.feedback_message = "settled: " + ", ".join(
                f"{f} {m}" for f, m in zip(self._fingers, self._modes, strict=True)
            )
            return Status.SUCCESS
        if self._robot.clock.now() >= self._deadline:
            return self.fail(self._timeout_reason())
        return Status.RUNNING

    def _timeout_reason(self) -> str:
        assert self._friction is not None
        rule = self._rule
        parts = []
        for i, finger in enumerate(self._fingers):
            state = self._friction.state(finger)
            mode = self._modes[i]
            lo, hi = rule.region(mode)
            region = f"< {hi:.2f}" if mode is FrictionMode.LC else f">= {lo:.3f}"
            parts.append(
                f"{finger} r_img {state.r_img:.2f} not held (needs {rule.frames} frames "
                f"{region}, mean {rule.thresholds.target(mode):.2f} +- {rule.margin:.2f}"
                f"{'' if state.contact else '; no contact'}"
                f"{'' if state.target is mode else f'; the loop drives {state.target}'})"
            )
        modes = "/".join(sorted({str(m) for m in self._modes}))
        return f"timed out after {self._timeout:g} s waiting for {modes}: " + "; ".join(parts)
