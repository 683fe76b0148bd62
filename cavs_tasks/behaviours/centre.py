"""Feel where the tube lies between the open fingers; centre the tool on it: :class:`CentreOnTube`.

The plan knows where the tube was laid, not where it lies: a tube laid a few
degrees off about pin A is 10 mm or more to one side at the grasp point, so
one finger would reach its travel limit before it touched and the grasp
would never come to SC (Sec. V-C step 1 assumes the tube between the
fingers). This leaf finds it with the fingertips' own cameras: it closes both fingers
slowly with the friction loop held, stops each finger at the first frames
whose red area shows contact (the rule
:class:`~cavs_tasks.behaviours.calibrate.Calibrate` closes by), and from
where the fingers stopped computes the tube's offset along the grip axis. It
then opens the fingers, moves the tool by that offset and feels again, until
the offset is within ``tolerance`` (at most ``tries`` probes). It ends with
the fingers ``clearance`` clear of the tube, ready for SC.

The offset, positive toward the left finger (the tool's +y axis, the
gripper's convention, :mod:`cavs_tasks.drivers.base`):

- both fingers touched: (p_L - p_R) / 2, with p each finger's position from
  the centre plane when it stopped; the CAVS and wall deformations of the
  two light touches nearly cancel;
- one finger touched and the other reached its travel limit: p_L - r or
  r - p_R, with r the tube's nominal radius; biased by that finger's
  deformation (a light touch: well under a millimetre), which the next probe,
  with both fingers in reach, removes.

Only the robot's streams are read: each camera's red area (through the
friction loop, which measures it while held), the finger positions and the
arm pose.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    Limits,
    count_check,
    inputs,
    number_check,
    ports,
    require,
    tool_axis_in_plane,
)
from cavs_tasks.behaviours.calibrate import DEFAULT_CONTACT_PX
from cavs_tasks.drivers.base import FINGERS, Finger, FrictionLoop, MotionState, Pose, Robot
from cavs_tasks.errors import CavsError

__all__ = ["CONTACT_FRAMES", "CentreOnTube"]

#: New frames in a row that must show contact before a finger counts as
#: touching: one frame with contact could be noise (DEFAULT_CONTACT_PX is far
#: above the noise, so two are ample).
CONTACT_FRAMES = 2
#: How close a finger must come to a commanded opening to count as there, m.
ARRIVAL_M = 1e-4


class CentreOnTube(CavsBehaviour):
    """Feel the tube with both fingers, centre the tool on it, and stop ``clearance`` clear of it.

    Run it with the fingers open around the tube, at the grasp height (after
    an :class:`~cavs_tasks.behaviours.open_fingers.OpenFingers` and the move
    down). SUCCESS with the tool centred, the last offset on ``offset_m``;
    FAILURE with a reason if no finger touches the tube, if it lies farther
    than ``max_offset`` m, or if it is still off after ``tries`` probes.

    Args:
        opening: Where each finger opens to between probes, m from the centre plane.
        approach_speed: Closing speed of the fingers while feeling, m/s: slow,
            so a finger presses in only by the speed times the delay from
            capture to command (about 0.2 s at most with the band's latencies).
        tube_diameter: The tube's nominal outer diameter, m.
        tolerance: Offset at which the tool counts as centred, m.
        clearance: How far each finger stops outside the tube at the end, m.
        max_offset: Farthest the tube may lie from the tool's axis, m.
        contact_px: Red area that means contact, px.
        tries: Most probes.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``robot``, ``friction``.
    """

    PORTS = inputs(
        opening=(
            PortInformation(
                float,
                required=False,
                default_value=0.020,
                description="where each finger opens to between probes, m",
            ),
            number_check(0.0, 0.1, lo_open=True, unit="m"),
        ),
        # 6 mm/s: 1.2 mm of press-in over a 0.2 s delay, a light touch in LC.
        approach_speed=(
            PortInformation(
                float,
                required=False,
                default_value=0.006,
                description="closing speed of the fingers while feeling, m/s",
            ),
            number_check(0.0, 0.05, lo_open=True, unit="m/s"),
        ),
        # The scene's Ø8 mm tube (Sec. V-B).
        tube_diameter=(
            PortInformation(
                float,
                required=False,
                default_value=0.008,
                description="the tube's nominal outer diameter, m",
            ),
            number_check(0.0, 0.05, lo_open=True, unit="m"),
        ),
        # 1 mm: an eighth of the tube's diameter, well inside the 10 mm half-width
        # of a fingertip and the fingers' 4 mm of squeeze past the centre plane.
        tolerance=(
            PortInformation(
                float,
                required=False,
                default_value=0.001,
                description="offset at which the tool counts as centred, m",
            ),
            number_check(0.0, 0.01, lo_open=True, unit="m"),
        ),
        clearance=(
            PortInformation(
                float,
                required=False,
                default_value=0.002,
                description="how far each finger stops outside the tube at the end, m",
            ),
            number_check(0.0, 0.02, unit="m"),
        ),
        max_offset=(
            PortInformation(
                float,
                required=False,
                default_value=0.018,
                description="farthest the tube may lie from the tool's axis, m",
            ),
            number_check(0.0, 0.05, lo_open=True, unit="m"),
        ),
        contact_px=(
            PortInformation(
                float,
                required=False,
                default_value=DEFAULT_CONTACT_PX,
                description="red area that means contact, px",
            ),
            number_check(0.0, 1e7, lo_open=True, unit="px"),
        ),
        tries=(
            PortInformation(int, required=False, default_value=3, description="most probes"),
            count_check(1, 10),
        ),
    )
    OUTPUT_PORTS = ports(
        offset_m=PortInformation(float, description="the tube's last measured offset, m (+: left)")
    )

    def __init__(
        self,
        opening: float | None = None,
        approach_speed: float | None = None,
        tube_diameter: float | None = None,
        tolerance: float | None = None,
        clearance: float | None = None,
        max_offset: float | None = None,
        contact_px: float | None = None,
        tries: int | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(
            name,
            behaviour_class_name,
            opening=opening,
            approach_speed=approach_speed,
            tube_diameter=tube_diameter,
            tolerance=tolerance,
            clearance=clearance,
            max_offset=max_offset,
            contact_px=contact_px,
            tries=tries,
        )
        self._robot: Robot | None = None
        self._friction: FrictionLoop | None = None
        self._values: dict[str, Any] = {}
        self._phase = ""
        self._probes = 0
        self._t0 = 0.0
        self._start: dict[Finger, float] = {}
        self._touched: dict[Finger, float] = {}
        self._at_limit: set[Finger] = set()
        self._runs: dict[Finger, int] = {}
        self._stamps: dict[Finger, float] = {}
        self._target: dict[Finger, float] = {}
        self._offsets: list[float] = []
        self._shift = 0.0

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot`` and ``friction``."""
        self._robot = require(self.name, kwargs, "robot", Robot)
        self._friction = require(self.name, kwargs, "friction", FrictionLoop)

    def limit_problems(self, limits: Limits) -> list[str]:
        """Why the opening would leave a finger's travel (for pre-flight); empty if it would not."""
        opening = self.read_inputs()["opening"]
        return [
            f"{f.value} finger opening {opening} m is outside [{limits.fingers[f].min_m}, "
            f"{limits.fingers[f].max_m}] m"
            for f in FINGERS
            if not limits.fingers[f].contains(opening)
        ]

    # -- phases -------------------------------------------------------------------

    def begin(self) -> None:
        """Hold the friction loop and open the fingers for the first probe."""
        assert self._friction is not None
        self._values = self.read_inputs()
        self._probes = 0
        self._offsets = []
        self._friction.hold()
        self._open(self._values["opening"])

    def _open(self, opening: float) -> None:
        assert self._robot is not None
        self._target = {f: opening for f in FINGERS}
        self._robot.gripper.command_positions(self._target)
        self._phase = "open"

    def _opened(self) -> bool:
        assert self._robot is not None
        pos = self._robot.gripper.positions()
        return all(abs(pos[f] - self._target[f]) <= ARRIVAL_M for f in FINGERS)

    def _start_probe(self) -> None:
        assert self._robot is not None and self._friction is not None
        self._probes += 1
        self._t0 = self._robot.clock.now()
        self._start = dict(self._robot.gripper.positions())
        self._touched, self._at_limit, self._runs = {}, set(), dict.fromkeys(FINGERS, 0)
        self._stamps = {f: self._friction.red_area(f)[1] for f in FINGERS}
        self._phase = "feel"

    def poll(self) -> Status:
        """Open, feel, shift; repeat until centred."""
        assert self._robot is not None
        if self._phase == "open":
            if not self._opened():
                return Status.RUNNING
            self._start_probe()
        if self._phase == "feel":
            return self._feel()
        if self._phase == "open_to_shift":
            if self._opened():
                self._move_by(self._shift)
            return Status.RUNNING
        if self._phase == "shift":
            status = self._robot.arm.status()
            if status.state is MotionState.RUNNING:
                return Status.RUNNING
            if status.state is not MotionState.SUCCEEDED:
                return self.fail(f"the centring move failed: {status.reason or status.state.value}")
            self._start_probe()
            return Status.RUNNING
        if self._phase == "clear":
            if not self._opened():
                return Status.RUNNING
            self.feedback_message = (
                f"centred on the tube after {self._probes} probe(s); offsets "
                + ", ".join(f"{o * 1000:+.1f}" for o in self._offsets)
                + " mm"
            )
            return Status.SUCCESS
        return Status.RUNNING

    def _feel(self) -> Status:
        """Close the fingers not yet touching; stop each at contact or at its limit."""
        assert self._robot is not None and self._friction is not None
        gripper = self._robot.gripper
        limits = gripper.limits
        travel = self._values["approach_speed"] * (self._robot.clock.now() - self._t0)
        pos = gripper.positions()
        for f in FINGERS:
            if f in self._touched or f in self._at_limit:
                continue
            area, stamp = self._friction.red_area(f)
            if stamp != self._stamps[f] and not math.isnan(stamp):
                self._stamps[f] = stamp
                self._runs[f] = self._runs[f] + 1 if area > self._values["contact_px"] else 0
            if self._runs[f] >= CONTACT_FRAMES:
                self._touched[f] = pos[f]
                self._target[f] = pos[f]
            elif self._target.get(f) == limits[f].min_m and pos[f] <= limits[f].min_m + ARRIVAL_M:
                self._at_limit.add(f)
            else:
                self._target[f] = max(limits[f].min_m, self._start[f] - travel)
        gripper.command_positions(self._target)
        if len(self._touched) + len(self._at_limit) < len(FINGERS):
            self.feedback_message = f"probe {self._probes}: feeling for the tube"
            return Status.RUNNING
        return self._judge()

    def _judge(self) -> Status:
        """Compute the offset; centre the tool on it, or finish."""
        assert self._robot is not None
        v = self._values
        radius = v["tube_diameter"] / 2
        left, right = self._touched.get(Finger.LEFT), self._touched.get(Finger.RIGHT)
        if left is None and right is None:
            self._robot.gripper.hold()
            return self.fail(
                f"probe {self._probes}: neither finger touched the tube down to its travel limit"
            )
        if left is not None and right is not None:
            offset = (left - right) / 2
        elif left is not None:
            offset = left - radius
        else:
            assert right is not None
            offset = radius - right
        self._offsets.append(offset)
        self.write_output("offset_m", offset)
        if abs(offset) > v["max_offset"]:
            self._robot.gripper.hold()
            return self.fail(
                f"probe {self._probes}: the tube lies {offset * 1000:+.1f} mm off the tool's "
                f"axis, beyond the {v['max_offset'] * 1000:.0f} mm allowed"
            )
        if abs(offset) <= v["tolerance"] and left is not None and right is not None:
            self._open(min(v["opening"], radius + v["clearance"]))
            self._phase = "clear"
            return Status.RUNNING
        if self._probes >= v["tries"]:
            self._robot.gripper.hold()
            return self.fail(
                f"still {offset * 1000:+.1f} mm off the tube after {self._probes} probes "
                f"(tolerance {v['tolerance'] * 1000:.1f} mm)"
            )
        self._open(v["opening"])
        self._phase = "open_to_shift"
        self._shift = offset
        return Status.RUNNING

    def end(self, new_status: Status) -> None:
        """When pre-empted, stop the arm and hold the fingers where they are."""
        if new_status is Status.INVALID and self._robot is not None:
            try:
                self._robot.arm.cancel()
                self._robot.gripper.hold()
            except CavsError as exc:
                self.feedback_message = f"hold failed: {exc}"

    def _move_by(self, offset: float) -> None:
        assert self._robot is not None
        pose = self._robot.arm.pose()
        ux, uy = tool_axis_in_plane(pose.orientation, "y")
        x, y, z = pose.position
        target = Pose((x + offset * ux, y + offset * uy, z), pose.orientation)
        self._robot.arm.move_to(target, max(self._values["approach_speed"], 0.01))
        self._phase = "shift"
