"""Hook the tube's end on its pin, tug to check it seated, search if not: :class:`HookWithSearch`.

The open-loop :class:`~cavs_tasks.behaviours.motions.HookOnPin` lowers hook
B where the plan says the tube's end is (Sec. V-C, step 5). On a tube it does
not know, the end is a few millimetres off: how much of the tube slid
through the fingers in LC, and how far the held pieces stretched, depend on
the friction and EA the plan only guesses. A miss looks like a success to the
arm, and releasing then drops the tube.

This leaf lowers the hook, then *tugs*: it steps the fingers back along the
tube, away from the pin, in SC, reading the wrist after each step. If the
hook is on the pin, once the eye's slack is taken up the short tail between
the fingers and the pin stretches and the pull toward the cylinder falls
sharply. The piece behind the fingers slackens too, so the pull falls a
little on a miss as well; what tells them apart is the stiffness. The tail is
about 8 mm long, the piece back to the cylinder about 150 mm (the packaged
plate), so one :data:`TUG_STEP_M` step changes the pull by 0.44-0.8 N on a
seated hook and by under 0.05 N on a miss (EA 14-26 N): a fall of
``seat_drop`` N within one step is a seated hook, and the leaf undoes that
step so the tail is left slack (on a tail shortened by slips, one step can
stretch it close to the hook's holding force). If the
tug reaches ``max_tug`` without that fall, the hook missed: the leaf raises
the hook clear, moves it by the next offset of a search along the tube
(0, -step, +step, -2 step, ...), each place straight on and ``across_step``
to either side (:func:`search_pattern`), and tries again, at most ``tries``
times. Each try is reported in the feedback message.

With the anchor's strain and the tube's EA as measured before (by
:class:`~cavs_tasks.behaviours.prestretch.Prestretch`), the leaf first reads
the held piece's pull standing still, and plans the first lowering from both
strains rather than the plan's.

Only the robot's streams are read: the wrist wrench and the arm pose. Where
the pin is comes from the plan, never from the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    count_check,
    inputs,
    measured_strain_ports,
    number_check,
    ports,
    require,
    tool_axis_in_plane,
    wrist_of,
)
from cavs_tasks.behaviours.motions import TubePlanner
from cavs_tasks.behaviours.slide_until import PullFilter
from cavs_tasks.drivers.base import MotionState, Pose, Robot, WristWrench
from cavs_tasks.errors import DriverError

__all__ = [
    "SLIP_NOISE_M",
    "TUG_STEP_M",
    "TUG_WINDOW",
    "HookWithSearch",
    "search_offsets",
    "search_pattern",
]

TUG_WINDOW = 6
"""Wrist readings averaged at each stand-still of the tug, samples (one a
tree tick). Six readings of the simulated sensor's 0.1 N noise: 0.041 N sd
per axis, 0.058 N for the change of two means, so the default 0.3 N fall is
over five of those (a false seat about once in 10^7 steps)."""

SETTLE_TOL_M = 0.00005
"""The tool stands on a tug step's goal within this, m: a fifth of a step, above
a UR's 0.03 mm repeatability."""

SETTLE_TIMEOUT_S = 0.5
"""Longest wait for the tool to settle on a goal after its motion ended, s; then
the leaf goes on (a controller that stops a little off is not a fault)."""

SLIP_NOISE_M = 0.0005
"""A slip estimate below this is taken as the wrist's noise, m: 0.058 N (the
sd of a change of two 6-reading means) over the 133 N/m of a 150 mm piece of
EA 20 N is 0.44 mm."""

SURVEY_WINDOW = 20
"""Wrist readings averaged for the held piece's pull before the first lowering:
0.022 N sd, 0.1 % of strain on a tube of EA 20 N (0.15 mm on the 150 mm piece)."""

TUG_STEP_M = 0.00025
"""One step of the tug, m. Once the eye's slack is taken up, a step stretches
an 8 mm tail of EA 14-26 N (the default band) by 0.25 mm: 0.44-0.8 N, so the
fall is seen within one step; a tail shortened to 2.5 mm by slips takes 1.4-2.6
N, still below the 4 N at which a hook slides off its pin. The piece behind
the fingers, about 150 mm, slackens by under 0.05 N a step."""


def search_offsets(step: float, tries: int) -> list[float]:
    """The search along the tube: 0, -step, +step, -2 step, +2 step, ..., ``tries`` of them, m."""
    out = [0.0] if tries > 0 else []
    k = 1
    while len(out) < tries:
        out.append(-k * step)
        if len(out) < tries:
            out.append(k * step)
        k += 1
    return out


def search_pattern(step: float, across: float, tries: int) -> list[tuple[float, float]]:
    """The search: each offset of :func:`search_offsets` along the tube, then ``across`` aside.

    (0, 0), (0, +across), (0, -across), (-step, 0), (-step, +across), ...,
    ``tries`` of them, (along, across) in m; along only when ``across`` is 0.
    """
    sides = (0.0, across, -across) if across > 0.0 else (0.0,)
    out: list[tuple[float, float]] = []
    for along in search_offsets(step, tries):
        out.extend((along, side) for side in sides)
    return out[:tries]


class HookWithSearch(CavsBehaviour):
    """Lower hook B on pin B, tug to check it seated, and search about the plan on a miss (SC).

    SUCCESS when a tug shows the hook seated (``tries_used`` and
    ``offset_m`` on the output ports); FAILURE with every try's result when
    none did, with the tube still held (never released on a miss).

    Args:
        bias_x: The wrist's x bias, N (from
            :class:`~cavs_tasks.behaviours.pull.TareWrist`); with ``bias_y`` and
            a planner that has ``hook_stretch``
            (:meth:`~cavs_tasks.task.plan.Planner.hook_stretch`), the first miss
            re-centres the search where the measured stretch puts hook B.
        bias_y: The wrist's y bias, N.
        anchor_strain: The strain the anchor piece was laid at, as measured
            when wrapping (:class:`~cavs_tasks.behaviours.prestretch.Prestretch`);
            the plan places hook B with it. Without it, the plan's wrap strain.
        axial_stiffness_n: The tube's EA as measured (``Prestretch``), N. With
            it and the bias, the leaf first reads the held piece's pull
            standing still: the pull over EA is that piece's strain, which
            tells where on the tube the fingers hold, and so where hook B is.
            Without it, the plan's slide strain.
        tries: Most lowerings.
        search_step: Offset between tries along the tube, m.
        across_step: Offset of the tries to each side of the tube, m (0: along only).
        max_tug: Farthest the tug steps back, m: the eye's slack both ways.
        seat_drop: Fall of the pull within one tug step that shows the hook seated, N.
        max_slip: Most tube the grip may have let slip through over the tries, m.
        tug_speed: Speed of the tug's steps, m/s.
        name: Node name.
        behaviour_class_name: XML tag (set by the parser).

    Setup kwargs: ``robot`` (with ``wrench``), ``planner``.
    """

    PORTS = inputs(
        bias_x=(
            PortInformation(float, required=False, description="the wrist's x bias, N (TareWrist)"),
            number_check(-50, 50, unit="N"),
        ),
        bias_y=(
            PortInformation(float, required=False, description="the wrist's y bias, N (TareWrist)"),
            number_check(-50, 50, unit="N"),
        ),
        **measured_strain_ports(),
        # 15 tries: 5 places along the tube 2 mm apart (+-4 mm about the re-centred
        # plan), each straight on and 1.2 mm to either side.
        tries=(
            PortInformation(
                int, required=False, default_value=15, description="most lowerings of hook B"
            ),
            count_check(1, 20),
        ),
        # 2 mm: a hook that hooks within 1.5 mm of the pin's axis (the band's
        # tightest) and lands 1 mm to one side catches over 2.2 mm along it, if
        # hook B moves as the tool does. On soft tubes it moved up to twice the
        # offset outward (seeds 35 and 76 of the default band), so the closed
        # tube routine steps 1.5 mm.
        search_step=(
            PortInformation(
                float,
                required=False,
                default_value=0.002,
                description="offset between tries along the tube, m",
            ),
            number_check(0.0, 0.01, lo_open=True, unit="m"),
        ),
        # 1.2 mm: pin B up to 1 mm off in x and y lies up to 1.4 mm across the tube;
        # with the band's tightest 1.5 mm tolerance a hook 1.4 mm aside catches only
        # within 0.5 mm along, one moved 1.2 mm toward it within 1.5 mm.
        across_step=(
            PortInformation(
                float,
                required=False,
                default_value=0.0012,
                description="offset of the tries to each side of the tube, m (0: along only)",
            ),
            number_check(0.0, 0.005, unit="m"),
        ),
        # 6 mm: a 9 mm eye on a 4 mm pin has 5 mm of slack, plus a step.
        max_tug=(
            PortInformation(
                float,
                required=False,
                default_value=0.006,
                description="farthest the tug steps back, m",
            ),
            number_check(0.0, 0.02, lo_open=True, unit="m"),
        ),
        seat_drop=(
            PortInformation(
                float,
                required=False,
                default_value=0.3,
                description="fall of the pull within one tug step that shows the hook seated, N",
            ),
            number_check(0.0, 4.0, lo_open=True, unit="N"),
        ),
        # 4 mm: half the 8 mm tail the plan leaves beyond the fingers.
        max_slip=(
            PortInformation(
                float,
                required=False,
                default_value=0.004,
                description="most tube slipped through the grip before giving up, m",
            ),
            number_check(0.0, 0.05, lo_open=True, unit="m"),
        ),
        tug_speed=(
            PortInformation(
                float,
                required=False,
                default_value=0.005,
                description="speed of the tug's steps, m/s",
            ),
            number_check(0.0, 0.05, lo_open=True, unit="m/s"),
        ),
    )
    OUTPUT_PORTS = ports(
        tries_used=PortInformation(int, description="lowerings until the hook seated"),
        offset_m=PortInformation(float, description="the search offset it seated at, m"),
        across_m=PortInformation(float, description="the offset across the tube it seated at, m"),
    )

    def __init__(
        self,
        bias_x: float | None = None,
        bias_y: float | None = None,
        anchor_strain: float | None = None,
        axial_stiffness_n: float | None = None,
        tries: int | None = None,
        search_step: float | None = None,
        across_step: float | None = None,
        max_tug: float | None = None,
        seat_drop: float | None = None,
        max_slip: float | None = None,
        tug_speed: float | None = None,
        name: str = "",
        behaviour_class_name: str | None = None,
    ) -> None:
        super().__init__(
            name,
            behaviour_class_name,
            bias_x=bias_x,
            bias_y=bias_y,
            anchor_strain=anchor_strain,
            axial_stiffness_n=axial_stiffness_n,
            tries=tries,
            search_step=search_step,
            across_step=across_step,
            max_tug=max_tug,
            seat_drop=seat_drop,
            max_slip=max_slip,
            tug_speed=tug_speed,
        )
        self._robot: Robot | None = None
        self._planner: TubePlanner | None = None
        self._values: dict[str, Any] = {}
        self._phase = ""
        self._offsets: list[float] = []
        self._across: list[float] = []
        self._try = 0
        self._over_clear: Pose | None = None
        self._over_down: Pose | None = None
        self._u = (1.0, 0.0)
        self._filter = PullFilter(TUG_WINDOW)
        self._goal: Pose | None = None
        self._ended_at = math.nan
        self._ref = (0.0, 0.0)
        self._last = (0.0, 0.0)
        self._tugged = 0.0
        self._results: list[str] = []
        self._moving = False
        self._slipped = 0.0
        self._stiffness = 0.0
        self._previous: tuple[float, float] | None = None
        self._start: Pose | None = None
        self._strains: dict[str, float] = {}

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        """Take ``robot`` and ``planner``."""
        self._robot = require(self.name, kwargs, "robot", Robot)
        self._planner = require(self.name, kwargs, "planner", TubePlanner)

    def _wrench(self) -> WristWrench:
        assert self._robot is not None
        return wrist_of(self.name, self._robot)

    def begin(self) -> None:
        """Plan the nominal hooking and send the first lowering."""
        assert self._robot is not None and self._planner is not None
        self._values = v = self.read_inputs()
        self._wrench()
        self._start = self._robot.arm.pose()
        pattern = search_pattern(v["search_step"], v["across_step"], v["tries"])
        self._offsets = [along for along, _ in pattern]
        self._across = [side for _, side in pattern]
        self._try = 0
        self._results = []
        self._slipped, self._stiffness, self._previous = 0.0, 0.0, None
        self._strains = {} if v["anchor_strain"] is None else {"anchor_strain": v["anchor_strain"]}
        if (
            v["axial_stiffness_n"] is not None
            and v["bias_x"] is not None
            and v["bias_y"] is not None
        ):
            # Read the held piece's pull first: its strain places the fingers on the tube.
            self._u = tool_axis_in_plane(self._start.orientation, "x")
            self._filter = PullFilter(SURVEY_WINDOW)
            self._phase = "survey"
            self.feedback_message = "reading the held piece's pull"
            return
        self._plan_and_lower()

    def _survey(self) -> Status:
        """Read the held piece's pull standing still; its strain over EA places the plan."""
        v = self._values
        self._filter.add(self._wrench(), self.name)
        if not self._filter.full:
            return Status.RUNNING
        pull = self._along(self._filter.mean()) - self._along((v["bias_x"], v["bias_y"]))
        self._strains["held_strain"] = max(pull, 0.0) / v["axial_stiffness_n"]
        self._plan_and_lower()
        return Status.RUNNING

    def _plan_and_lower(self) -> None:
        """Plan the hooking from the start, with the strains measured; send the first lowering."""
        assert self._planner is not None and self._start is not None
        planned = self._planner.hook_on_pin(self._start, **self._strains)
        clear_start, over_clear, over_down = planned
        self._over_clear, self._over_down = over_clear, over_down
        self._u = tool_axis_in_plane(over_clear.orientation, "x")
        self._send([clear_start, *self._at(0)], self._planner.speed("hook"))

    def _offset(self, k: int) -> float:
        """Try ``k``'s offset along the tube from the plan, m: the search's plus the slip so far."""
        return self._offsets[k] + self._slipped

    def _at(self, k: int) -> list[Pose]:
        """The try-``k`` poses over the pin and down on it."""
        assert self._over_clear is not None and self._over_down is not None
        off, side = self._offset(k), self._across[k]
        dx = off * self._u[0] - side * self._u[1]
        dy = off * self._u[1] + side * self._u[0]
        out = []
        for pose in (self._over_clear, self._over_down):
            x, y, z = pose.position
            out.append(Pose((x + dx, y + dy, z), pose.orientation))
        return out

    def _where(self, k: int) -> str:
        """Try ``k``'s place in words: its offset along the tube, and across if any."""
        side = self._across[k]
        words = f"try {k + 1} at {self._offset(k) * 1000:+.1f} mm"
        return words + (f", {side * 1000:+.1f} mm across" if side else "")

    def _send(self, waypoints: list[Pose], speed: float) -> None:
        assert self._robot is not None
        self._robot.arm.move_along(waypoints, speed)
        self._goal = waypoints[-1]
        self._moving = True
        self._phase = "lower"

    def _arrived(self) -> bool:
        assert self._robot is not None
        status = self._robot.arm.status()
        if status.state is MotionState.RUNNING:
            return False
        if status.state is MotionState.SUCCEEDED and not self._settled():
            return False
        self._moving = False
        if status.state is not MotionState.SUCCEEDED:
            raise DriverError(
                "arm.motion", "a completed hooking motion", status.reason or status.state.value
            )
        return True

    def poll(self) -> Status:
        """Lower, read, tug step by step; search on a miss."""
        assert self._robot is not None and self._planner is not None
        if self._phase == "relieve":
            return Status.SUCCESS if self._arrived() else Status.RUNNING
        if self._phase == "survey":
            return self._survey()
        if self._phase in ("lower", "step"):
            if not self._arrived():
                return Status.RUNNING
            if self._phase == "lower":
                self._tugged = 0.0
                self._phase = "tare"
            else:
                self._phase = "read"
            self._filter = PullFilter(TUG_WINDOW)
        self._filter.add(self._wrench(), self.name)
        if not self._filter.full:
            self.feedback_message = f"try {self._try + 1}: reading the wrist"
            return Status.RUNNING
        if self._phase == "tare":
            self._ref = self._last = self._filter.mean()
            status = self._judge_slip()
            return status if status is not None else self._step_back()
        fall, self._last = self._fall(self._last), self._filter.mean()
        v = self._values
        if fall >= v["seat_drop"]:
            self._results.append(
                f"{self._where(self._try)}: seated "
                f"(pull fell {fall:.2f} N in one step, after a {self._tugged * 1000:.1f} mm tug)"
            )
            self.write_output("tries_used", self._try + 1)
            self.write_output("offset_m", self._offset(self._try))
            self.write_output("across_m", self._across[self._try])
            self.feedback_message = "hook B seated: " + "; ".join(self._results)
            return self._relieve()
        if self._tugged + 1e-9 < v["max_tug"]:
            return self._step_back()
        self._results.append(
            f"{self._where(self._try)}: missed "
            f"(pull fell {self._fall(self._ref):.2f} N over a {self._tugged * 1000:.1f} mm tug)"
        )
        if self._tugged > 0.0:
            self._stiffness = self._piece_stiffness() or max(
                self._fall(self._ref) / self._tugged, 0.0
            )
        self._previous = (self._offset(self._try), self._along(self._ref))
        if self._try == 0:
            self._recentre()
        self._try += 1
        if self._try >= len(self._offsets):
            return self.fail("hook B did not seat: " + "; ".join(self._results))
        x, y, _ = self._robot.arm.pose().position
        assert self._over_clear is not None
        up = Pose((x, y, self._over_clear.position[2]), self._over_clear.orientation)
        self._send([up, *self._at(self._try)], self._planner.speed("hook"))
        self.feedback_message = self._results[-1]
        return Status.RUNNING

    def _piece_stiffness(self) -> float:
        """The held piece's stiffness from the measured EA over its length, N/m (0 if unknown).

        A tug on a nearly slack piece reads less than its stiffness (the pull
        can fall no further than to zero), so with EA measured the piece's own
        EA / length is used: its length is the held point's material less the
        anchor's, from the same measured strains as the plan.
        """
        v = self._values
        material = getattr(self._planner, "held_material", None)
        if material is None or v["axial_stiffness_n"] is None or "held_strain" not in self._strains:
            return 0.0
        assert self._start is not None
        length = float(material(self._start, **self._strains))
        return float(v["axial_stiffness_n"]) / length if length > 0.0 else 0.0

    def _recentre(self) -> None:
        """After the first miss, centre the search where the measured stretch puts hook B.

        The first tug measured the held piece's stiffness k (its fall over the
        tug); the pull P at the first lowering (less the wrist's bias) over k
        is how far that piece is really stretched. The plan stretched it by
        :meth:`~cavs_tasks.task.plan.Planner.hook_stretch`; each millimetre
        more is a millimetre less tube behind the fingers, and so hook B a
        millimetre short of the pin. The search goes on about the offset that
        makes up the difference.
        """
        v = self._values
        stretch = getattr(self._planner, "hook_stretch", None)
        if stretch is None or v["bias_x"] is None or v["bias_y"] is None or self._stiffness <= 0:
            return
        assert self._start is not None
        pull = self._along(self._ref) - self._along((v["bias_x"], v["bias_y"]))
        planned = stretch(self._start, **self._strains)
        centre = float(planned) + self._offset(0) - pull / self._stiffness
        rest = search_pattern(v["search_step"], v["across_step"], len(self._offsets) - 1)
        self._offsets = [self._offsets[0], *(centre + along for along, _ in rest)]
        self._across = [self._across[0], *(side for _, side in rest)]
        self._slipped = 0.0  # the measured stretch already counts the slips so far
        self._previous = (self._offset(0), self._along(self._ref))
        self._results[-1] += f"; stretch {pull / self._stiffness * 1000:.1f} mm measured"

    def _along(self, force: tuple[float, float]) -> float:
        """The pull toward the cylinder (against the tool's x axis), N."""
        return -(force[0] * self._u[0] + force[1] * self._u[1])

    def _judge_slip(self) -> Status | None:
        """Estimate how far the tube slipped through the grip since the last try; stop past a limit.

        Without a slip, lowering at an offset ``delta`` further along than the
        last try stretches the piece behind the fingers by ``delta``: the pull
        toward the cylinder rises by k delta, with k that piece's stiffness as
        the last tug measured it. A pull short of that is tube that slid
        through the grip, which shortens the tail beyond the fingers by as
        much: later tries move on by it, and past ``max_slip`` the leaf fails,
        with the tube held, rather than hook a tail too short to tug.
        """
        if self._previous is None or self._stiffness <= 0.0:
            return None
        offset, pull = self._previous
        expected = pull + self._stiffness * (self._offset(self._try) - offset)
        slip = (expected - self._along(self._ref)) / self._stiffness
        if slip > SLIP_NOISE_M:
            self._slipped += slip
        if self._slipped > self._values["max_slip"]:
            return self.fail(
                f"the tube slipped about {self._slipped * 1000:.1f} mm through the grip over "
                f"{self._try + 1} tries (more than {self._values['max_slip'] * 1000:.0f} mm): its "
                "tail is too short to hook safely; " + "; ".join(self._results)
            )
        return None

    def _fall(self, ref: tuple[float, float]) -> float:
        """How far the pull has fallen from ``ref`` along the pull's direction before the tug, N."""
        fx, fy = self._filter.mean()
        rx, ry = self._ref
        dx, dy = fx - ref[0], fy - ref[1]
        norm = math.hypot(rx, ry)
        if norm <= 0.0:
            return 0.0
        return -(dx * rx + dy * ry) / norm

    def _settled(self) -> bool:
        """Whether the measured TCP stands on the motion's goal (or has had time to).

        A controller reports a motion done within its tolerance (a UR's joint
        tolerance is about 1.6 mm at the tool, six tug steps): the wrist is read,
        and the next step planned, only once the tool is within
        :data:`SETTLE_TOL_M` of the goal, or :data:`SETTLE_TIMEOUT_S` after the
        motion ended.
        """
        assert self._robot is not None and self._goal is not None
        now = self._robot.clock.now()
        if math.isnan(self._ended_at):
            self._ended_at = now
        gap = math.dist(self._robot.arm.pose().position, self._goal.position)
        if gap <= SETTLE_TOL_M or now - self._ended_at >= SETTLE_TIMEOUT_S:
            self._ended_at = math.nan
            return True
        return False

    def _relieve(self) -> Status:
        """Undo the last tug step, so the seated tail is left slack, not stretched."""
        assert self._robot is not None and self._goal is not None
        pose = self._goal
        x, y, z = pose.position
        step = min(TUG_STEP_M, self._tugged)
        target = Pose((x + step * self._u[0], y + step * self._u[1], z), pose.orientation)
        self._robot.arm.move_to(target, self._values["tug_speed"])
        self._goal = target
        self._moving = True
        self._phase = "relieve"
        return Status.RUNNING

    def _step_back(self) -> Status:
        """One tug step back along the tube, away from the pin, from the last goal.

        From the goal, not the measured pose: a controller's tolerance (or a
        pose that lags the arm) then never adds up over the steps, nor lifts a
        seated hook.
        """
        assert self._robot is not None and self._goal is not None
        step = min(TUG_STEP_M, self._values["max_tug"] - self._tugged)
        pose = self._goal
        x, y, z = pose.position
        target = Pose((x - step * self._u[0], y - step * self._u[1], z), pose.orientation)
        self._robot.arm.move_to(target, self._values["tug_speed"])
        self._goal = target
        self._tugged += step
        self._moving = True
        self._phase = "step"
        self.feedback_message = f"try {self._try + 1}: tugging, {self._tugged * 1000:.1f} mm"
        return Status.RUNNING

    def end(self, new_status: Status) -> None:
        """Cancel the arm if pre-empted while it moves."""
        if new_status is Status.INVALID and self._moving and self._robot is not None:
            self._moving = False
            self._robot.arm.cancel()
