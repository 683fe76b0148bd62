"""CentreOnTube and HookWithSearch on the fakes: each decision made from the robot's streams alone.

The fakes model no tube: a test plays the world's part by changing what the
fake cameras or the fake wrist read once the leaf has moved.
"""

from __future__ import annotations

import math
import re

import pytest
from py_trees.common import Status

from cavs_tasks.behaviours import CentreOnTube, HookWithSearch
from cavs_tasks.behaviours.base import tool_axis_in_plane
from cavs_tasks.behaviours.hook_search import search_offsets, search_pattern
from cavs_tasks.drivers.base import Finger
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import FakeWrench, make_robot
from cavs_tasks.testing.rig import FakeRobot

L, RT = Finger.LEFT, Finger.RIGHT
DT = 1 / 30


def _tick(leaf: CentreOnTube | HookWithSearch, robot: FakeRobot) -> Status:
    robot.clock.advance(DT)
    leaf.tick_once()
    return leaf.status


def _until_done(leaf: CentreOnTube | HookWithSearch, robot: FakeRobot, limit: int = 3000) -> Status:
    """Tick until the leaf ends (a further tick would start it again)."""
    for _ in range(limit):
        status = _tick(leaf, robot)
        if status is not Status.RUNNING:
            return status
    return Status.RUNNING


def _centre_rig(planner: Planner, contact: dict[Finger, float]) -> FakeRobot:
    return make_robot(
        start=planner.resolve_pose("grasp"),
        contact_m=contact,
        finger_positions={L: 0.020, RT: 0.020},
        arm_moves=True,
    )


def test_a_centred_tube_is_felt_once_and_left_clearance_clear(planner: Planner) -> None:
    robot = _centre_rig(planner, {L: 0.004, RT: 0.004})
    leaf = CentreOnTube()
    leaf.setup(**robot.setup_kwargs(planner))
    assert _until_done(leaf, robot) is Status.SUCCESS
    assert "after 1 probe(s)" in leaf.feedback_message
    assert robot.arm.calls == []  # centred: the arm never moved
    for f in (L, RT):
        assert robot.gripper.positions()[f] == pytest.approx(0.006, abs=1e-4)  # 4 mm + 2 mm


def test_an_offset_tube_moves_the_tool_by_the_felt_offset(planner: Planner) -> None:
    contact = {L: 0.009, RT: -0.001}  # the tube 5 mm toward the left finger
    robot = _centre_rig(planner, contact)
    start = robot.arm.pose()
    leaf = CentreOnTube()
    leaf.setup(**robot.setup_kwargs(planner))
    status = Status.RUNNING
    for _ in range(800):
        status = _tick(leaf, robot)
        if robot.arm.calls and contact[L] != 0.004:
            contact.update({L: 0.004, RT: 0.004})  # the tool has moved over the tube
        if status is not Status.RUNNING:
            break
    assert status is Status.SUCCESS, leaf.feedback_message
    assert "after 2 probe(s); offsets +5." in leaf.feedback_message
    (call,) = robot.arm.calls
    ux, uy = tool_axis_in_plane(start.orientation, "y")
    moved = [a - b for a, b in zip(call.waypoints[-1].position, start.position, strict=True)]
    assert moved[0] == pytest.approx(0.005 * ux, abs=6e-4)
    assert moved[1] == pytest.approx(0.005 * uy, abs=6e-4)
    assert moved[2] == pytest.approx(0.0)


def test_a_tube_that_stays_off_fails_after_its_tries(planner: Planner) -> None:
    robot = _centre_rig(planner, {L: 0.009, RT: -0.001})  # the fake tube never moves
    leaf = CentreOnTube(tries=2)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _until_done(leaf, robot) is Status.FAILURE
    assert "still +5." in leaf.feedback_message and "after 2 probes" in leaf.feedback_message


def test_no_tube_between_the_fingers_fails_with_the_reason(planner: Planner) -> None:
    robot = _centre_rig(planner, {L: -0.010, RT: -0.010})  # beyond the -4 mm travel limit
    leaf = CentreOnTube()
    leaf.setup(**robot.setup_kwargs(planner))
    assert _until_done(leaf, robot) is Status.FAILURE
    assert "neither finger touched the tube" in leaf.feedback_message


def test_a_tube_beyond_the_largest_offset_is_refused(planner: Planner) -> None:
    robot = _centre_rig(planner, {L: 0.019, RT: -0.011})  # 15 mm off: the right finger cannot reach
    leaf = CentreOnTube(max_offset=0.010)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _until_done(leaf, robot) is Status.FAILURE
    assert "beyond the 10 mm allowed" in leaf.feedback_message
    assert robot.arm.calls == []


PULL = (-1.0, 0.2, 0.0)  # toward the cylinder, plus a bias, N


def _hook_rig(planner: Planner) -> tuple[FakeRobot, FakeWrench]:
    wrench = FakeWrench(PULL)
    robot = make_robot(start=planner.nominal_start("hook_on_pin"), wrench=wrench, arm_moves=True)
    return robot, wrench


def test_search_offsets_alternate_about_the_plan() -> None:
    assert search_offsets(0.002, 5) == pytest.approx([0.0, -0.002, 0.002, -0.004, 0.004])
    assert search_offsets(0.002, 1) == [0.0] and search_offsets(0.002, 0) == []


def test_the_search_pattern_tries_each_place_straight_on_then_to_either_side() -> None:
    mm = [(round(a * 1000, 6), round(c * 1000, 6)) for a, c in search_pattern(0.002, 0.0012, 5)]
    assert mm == [(0.0, 0.0), (0.0, 1.2), (0.0, -1.2), (-2.0, 0.0), (-2.0, 1.2)]
    along_only = [(round(a * 1000, 6), c) for a, c in search_pattern(0.002, 0.0, 3)]
    assert along_only == [(0.0, 0.0), (-2.0, 0.0), (2.0, 0.0)]


def test_a_hook_aside_the_pin_seats_on_a_try_across_the_tube(planner: Planner) -> None:
    robot, wrench = _hook_rig(planner)
    start = robot.arm.pose()
    leaf = HookWithSearch(tries=3)
    leaf.setup(**robot.setup_kwargs(planner))
    status = Status.RUNNING
    for _ in range(3000):
        status = _tick(leaf, robot)
        if "try 3: tugging, 1.5 mm" in leaf.feedback_message:
            wrench.set((-0.3, 0.2, 0.0))  # only the third try, 1.2 mm to the right, hooks
        if status is not Status.RUNNING:
            break
    assert status is Status.SUCCESS, leaf.feedback_message
    message = leaf.feedback_message
    assert "try 1 at +0.0 mm: missed" in message
    assert "try 2 at +0.0 mm, +1.2 mm across: missed" in message
    assert "try 3 at +0.0 mm, -1.2 mm across: seated" in message
    assert leaf.outputs["across_m"] == pytest.approx(-0.0012)
    # The third lowering stood 1.2 mm to the side of the planned one, square to the tube.
    planned = planner.hook_on_pin(start)[-1]
    ux, uy = tool_axis_in_plane(planned.orientation, "x")
    lowered = [c for c in robot.arm.calls if len(c.waypoints) == 3][-1].waypoints[-1].position
    dx, dy = lowered[0] - planned.position[0], lowered[1] - planned.position[1]
    assert (dx * ux + dy * uy) == pytest.approx(0.0, abs=1e-9)
    assert (-dx * uy + dy * ux) == pytest.approx(-0.0012, abs=1e-9)


def test_a_hook_that_never_seats_fails_after_every_try_with_each_reported(planner: Planner) -> None:
    robot, _ = _hook_rig(planner)
    leaf = HookWithSearch(tries=3, across_step=0.0)
    leaf.setup(**robot.setup_kwargs(planner))
    assert _until_done(leaf, robot) is Status.FAILURE
    message = leaf.feedback_message
    for k, off in enumerate(("+0.0", "-2.0", "+2.0"), start=1):
        assert f"try {k} at {off} mm: missed" in message
    assert robot.friction.holds == 0  # the grip is never let go on a miss


def test_a_sharp_fall_during_a_tug_is_a_seated_hook(planner: Planner) -> None:
    robot, wrench = _hook_rig(planner)
    leaf = HookWithSearch(across_step=0.0)
    leaf.setup(**robot.setup_kwargs(planner))
    status = Status.RUNNING
    for _ in range(3000):
        status = _tick(leaf, robot)
        if "try 2: tugging, 1.5 mm" in leaf.feedback_message:
            wrench.set((-0.3, 0.2, 0.0))  # the tail takes 0.7 N: the eye bears on the pin
        if status is not Status.RUNNING:
            break
    assert status is Status.SUCCESS, leaf.feedback_message
    assert "try 1 at +0.0 mm: missed" in leaf.feedback_message
    assert "try 2 at -2.0 mm: seated (pull fell 0.69 N in one step" in leaf.feedback_message
    # Try 2 was lowered 2 mm back along the tube from the planned pose.
    planned = planner.hook_on_pin(planner.nominal_start("hook_on_pin"))[-1].position
    lowered = [c for c in robot.arm.calls if len(c.waypoints) == 3][-1].waypoints[-1].position
    assert math.dist(planned, lowered) == pytest.approx(0.002, abs=1e-6)


def test_a_slow_fall_is_not_a_seated_hook(planner: Planner) -> None:
    # 0.1 N a step: the piece behind the fingers slackening, not a hooked tail.
    robot, wrench = _hook_rig(planner)
    leaf = HookWithSearch(tries=1)
    leaf.setup(**robot.setup_kwargs(planner))
    last = ""
    force = PULL[0]
    statuses = []
    for _ in range(2000):
        statuses.append(_tick(leaf, robot))
        if leaf.feedback_message != last and "tugging" in leaf.feedback_message:
            last = leaf.feedback_message
            force += 0.1
            wrench.set((force, 0.2, 0.0))
        if statuses[-1] is not Status.RUNNING:
            break
    assert statuses[-1] is Status.FAILURE
    assert "try 1 at +0.0 mm: missed" in leaf.feedback_message


@pytest.mark.parametrize(("try_2_pull", "slipped"), [(0.1, True), (0.74, False)])
def test_a_tube_slipping_through_the_grip_stops_the_search_with_the_tube_held(
    planner: Planner, try_2_pull: float, slipped: bool
) -> None:
    robot, wrench = _hook_rig(planner)
    ux, uy = tool_axis_in_plane(
        planner.hook_on_pin(planner.nominal_start("hook_on_pin"))[-1].orientation, "x"
    )

    def pull(newtons: float) -> None:  # toward the cylinder, against the tool's x axis
        wrench.set((-newtons * ux, -newtons * uy, 0.0))

    pull(1.0)
    leaf = HookWithSearch(tries=2, across_step=0.0)
    leaf.setup(**robot.setup_kwargs(planner))
    status, seen = Status.RUNNING, ""
    for _ in range(4000):
        status = _tick(leaf, robot)
        message = leaf.feedback_message
        if message != seen and message.startswith("try 1: tugging"):
            tugged = float(message.split(", ")[1].split(" ")[0]) / 1000
            pull(1.0 - 133.0 * tugged)  # the piece behind slackens: 133 N/m, a miss
        elif message != seen and message.startswith("try 1 at +0.0 mm: missed"):
            # Try 2, 2 mm back, should read 0.27 N less (133 N/m); 0.1 N is 0.63 N
            # short of that, 4.8 mm of tube slipped; 0.74 N is what no slip gives.
            pull(try_2_pull)
        seen = message
        if status is not Status.RUNNING:
            break
    assert status is Status.FAILURE
    words = "the tube slipped about 4.8 mm through the grip over 2 tries"
    assert (words in leaf.feedback_message) is slipped, leaf.feedback_message
    if not slipped:
        assert "hook B did not seat" in leaf.feedback_message
    assert robot.friction.holds == 0  # held, not let go


BIAS = (0.3, -0.2)  # the wrist's bias, N


def _tug_once(
    planner: Planner, leaf: HookWithSearch, k_tug: float, try_2_pull: float | None = None
) -> tuple[Status, str]:
    """Run ``leaf`` from the hook's nominal start with the wrist reading 2.0 N toward the cylinder.

    During try 1's tug the pull falls by ``k_tug`` N/m of tug (a miss); try 2
    then reads ``try_2_pull`` N if given. Returns the final status and message.
    """
    robot, wrench = _hook_rig(planner)
    start = planner.nominal_start("hook_on_pin")
    ux, uy = tool_axis_in_plane(planner.hook_on_pin(start)[-1].orientation, "x")

    def pull(newtons: float) -> None:  # toward the cylinder, plus the wrist's bias
        wrench.set((BIAS[0] - newtons * ux, BIAS[1] - newtons * uy, 0.0))

    pull(2.0)
    leaf.setup(**robot.setup_kwargs(planner))
    seen, status = "", Status.RUNNING
    for _ in range(4000):
        status = _tick(leaf, robot)
        message = leaf.feedback_message
        if message != seen and message.startswith("try 1: tugging"):
            tugged = float(message.split(", ")[1].split(" ")[0]) / 1000
            pull(2.0 - k_tug * tugged)
        elif try_2_pull is not None and message != seen and message.startswith("try 1 at +0.0"):
            pull(try_2_pull)
        seen = message
        if status is not Status.RUNNING:
            break
    return status, leaf.feedback_message


def test_the_first_miss_recentres_the_search_on_the_measured_stretch(planner: Planner) -> None:
    start = planner.nominal_start("hook_on_pin")
    leaf = HookWithSearch(bias_x=BIAS[0], bias_y=BIAS[1], tries=2)
    # Try 2, 1.9 mm further on, without a slip, reads 133 N/m x 1.9 mm more.
    _, message = _tug_once(planner, leaf, k_tug=133.0, try_2_pull=2.0 + 133.0 * 0.0019)
    # About 2.0 N over the 133 N/m the tug measured: 15 mm stretched, against
    # the plan's 16.9 mm: hook B lies about 1.9 mm short of where the plan put it.
    assert "hook B did not seat" in message
    measured = float(re.search(r"stretch (\d+\.\d) mm measured", message).group(1))  # type: ignore[union-attr]
    assert measured == pytest.approx(15.0, abs=0.3)
    expected = planner.hook_stretch(start) * 1000 - measured
    shown = float(re.search(r"try 2 at ([-+]\d+\.\d) mm", message).group(1))  # type: ignore[union-attr]
    assert shown == pytest.approx(expected, abs=0.15)
    assert shown == pytest.approx(1.9, abs=0.4)


def test_the_measured_anchor_strain_places_the_first_lowering(planner: Planner) -> None:
    robot, _ = _hook_rig(planner)
    start = robot.arm.pose()
    leaf = HookWithSearch(tries=1, anchor_strain=0.10)
    leaf.setup(**robot.setup_kwargs(planner))
    _tick(leaf, robot)
    lowered = robot.arm.calls[0].waypoints[-1].position
    assert lowered == pytest.approx(planner.hook_on_pin(start, anchor_strain=0.10)[-1].position)
    assert math.dist(lowered, planner.hook_on_pin(start)[-1].position) > 1e-3


def test_with_the_measured_ea_the_held_pieces_stiffness_is_ea_over_its_length(
    planner: Planner,
) -> None:
    # The first tug reads a nearly slack piece (0.02 N a step): with EA measured,
    # the re-centring uses EA over the held piece's length, not that reading.
    start = planner.nominal_start("hook_on_pin")
    leaf = HookWithSearch(
        bias_x=BIAS[0],
        bias_y=BIAS[1],
        anchor_strain=0.10,
        axial_stiffness_n=20.0,
        tries=2,
        across_step=0.0,
    )
    status, message = _tug_once(planner, leaf, k_tug=80.0)
    assert status is Status.FAILURE and "try 1 at +0.0 mm: missed" in message
    strains = {"anchor_strain": 0.10, "held_strain": 2.0 / 20.0}
    k = 20.0 / planner.held_material(start, **strains)
    measured = float(re.search(r"stretch (\d+\.\d) mm measured", message).group(1))  # type: ignore[union-attr]
    assert measured == pytest.approx(2.0 / k * 1000, abs=0.1)
    assert abs(measured - 2.0 / 80.0 * 1000) > 5  # not the tug's 80 N/m
