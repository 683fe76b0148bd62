"""Ticking the tube routine and each of its subtrees against the testing kit's fakes.

Fakes: motions end 3 clock steps after they are sent; r_img follows the target
by at most 0.25 per frame; the loop's convergence rule runs over a 3-frame
window (:data:`RULE`), so a Wait needs 3 new frames in the mode's region; the
frame present when a node starts does not count. Status legend: S success, F failure,
R running, I invalid.
"""

from __future__ import annotations

from collections.abc import Sequence as Seq

import pytest
from py_trees.behaviour import Behaviour
from py_trees.common import Status
from py_trees.trees import setup

from cavs_tasks.behaviours import OperatorStep
from cavs_tasks.control import ConvergenceRule
from cavs_tasks.drivers.base import FINGERS, Finger, Pose
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import (
    FakeRobot,
    MotionOutcome,
    ScriptedFrictionLoop,
    TickRecord,
    failure_reason,
    make_robot,
    tick_n,
    tick_until,
)
from cavs_tasks.trees import STEPS, TREES_DIR, load_tree, tube_routine

S, F, R, I = Status.SUCCESS, Status.FAILURE, Status.RUNNING, Status.INVALID  # noqa: E741
LC, SC = FrictionMode.LC, FrictionMode.SC
L = Finger.LEFT
DT = 1 / 30
XML = TREES_DIR / "tube_routine.xml"
RULE = ConvergenceRule(frames=3)
"""The rule over a 3-frame window (the default is 6), to keep the tables short."""


def step_of(planner: Planner, name: str) -> Behaviour:
    return next(c for c in tube_routine(planner).children if c.name == name)


def rig(planner: Planner, start: Pose | None = None, r_img: float = 0.0, **kw: object) -> FakeRobot:
    loop = kw.pop("friction", None) or ScriptedFrictionLoop(initial=r_img, convergence=RULE)
    return make_robot(start=start, friction=loop, **kw)  # type: ignore[arg-type]


def table(records: Seq[TickRecord], names: Seq[str]) -> list[tuple[Status, ...]]:
    """Statuses of a step (the first name) and its nodes (the rest, qualified by the step)."""
    step, *inside = names
    keys = [step, *(f"{step}/{n}" for n in inside)]
    return [tuple(r.nodes[k] for k in keys) for r in records]


# -- each subtree, every node's status after every tick --------------------------------------


def test_grasp_subtree(planner: Planner) -> None:
    robot = rig(planner, start=planner.resolve_pose("home"))  # open: r_img 0, no contact
    step = step_of(planner, "Grasp")
    setup(step, **robot.setup_kwargs(planner))
    names = [
        "Grasp",
        "ToPregrasp",
        "ToGrasp",
        "SetMode",
        "WaitMode",
        "GuardedLift",
        "Lift",
        "GuardMode",
    ]
    records = tick_n(step, 16, clock=robot.clock, dt=DT)
    assert table(records, names) == (
        [(R, R, I, I, I, I, I, I)] * 3  # 1-3. to the pre-grasp pose
        + [(R, S, R, I, I, I, I, I)] * 3  # 4-6. down to the tube
        + [(R, S, S, S, R, I, I, I)] * 6  # 7-12. SC set; r_img 0.25, 0.5, 0.75, 1.0, 1.0
        + [(R, S, S, S, S, R, R, R)] * 3  # 13-15. settled (3 frames at 1.0): lift, guarded
        + [(S, S, S, S, S, S, S, I)]  # 16. lifted; the guard is stopped
    )
    assert robot.friction.targets == [(SC, FINGERS)]
    assert robot.arm.pose() == planner.resolve_pose("lift")


MIDDLE = [
    ("SlideToWrap", LC, 1.0, "GuardedSlide", "Slide", "lift"),
    ("Wrap", SC, 0.4, "GuardedWrap", "WrapTube", "wrap_around_cylinder"),
    ("SlideToHook", LC, 1.0, "GuardedSlide", "Slide", "slide_along_tube"),
    ("Hook", SC, 0.4, "GuardedHook", "HookTube", "hook_on_pin"),
]


@pytest.mark.parametrize(("name", "mode", "r0", "guarded", "motion", "start"), MIDDLE)
def test_middle_subtrees(
    planner: Planner,
    name: str,
    mode: FrictionMode,
    r0: float,
    guarded: str,
    motion: str,
    start: str,
) -> None:
    pose = (
        planner.resolve_pose(start)
        if start == "lift"
        else planner.nominal_start(start, "hook" if start == "slide_along_tube" else None)
    )
    robot = rig(planner, start=pose, r_img=r0)  # in the previous step's mode
    step = step_of(planner, name)
    setup(step, **robot.setup_kwargs(planner))
    names = [name, "SetMode", "WaitMode", guarded, motion, "GuardMode"]
    records = tick_n(step, 9, clock=robot.clock, dt=DT)
    # r_img from r0 to the target: two frames of 0.25, then at the target from frame 4
    assert table(records, names) == (
        [(R, S, R, I, I, I)] * 5  # 1-5. mode set; frames 2-3 moving, 4-6 in band
        + [(R, S, S, R, R, R)] * 3  # 6-8. settled on frame 6: the guarded motion
        + [(S, S, S, S, S, I)]  # 9. motion done, guard stopped
    )
    assert robot.friction.targets == [(mode, FINGERS)]
    assert len(robot.arm.calls) == 1 and robot.arm.cancels == 0


def test_release_subtree(planner: Planner) -> None:
    robot = rig(planner, start=planner.nominal_start("release"), r_img=1.0)
    step = step_of(planner, "Release")
    setup(step, **robot.setup_kwargs(planner))
    names = ["Release", "SetMode", "WaitMode", "SlideOff", "Retreat"]
    records = tick_n(step, 12, clock=robot.clock, dt=DT)
    assert table(records, names) == (
        [(R, S, R, I, I)] * 5  # 1-5. LC set, r_img 1.0 -> 0.75 -> 0.5 -> 0.4
        + [(R, S, S, R, I)] * 3  # 6-8. fingertips slide up off the tube
        + [(R, S, S, S, R)] * 3  # 9-11. retreat
        + [(S, S, S, S, S)]  # 12. home
    )
    assert robot.arm.pose() == planner.resolve_pose("home")


# -- the subtrees' failures -----------------------------------------------------------------


def test_wrap_fails_when_the_tube_pulls_the_mode_out_of_sc(planner: Planner) -> None:
    loop = ScriptedFrictionLoop(initial=0.4, convergence=RULE)
    robot = rig(planner, start=planner.nominal_start("wrap_around_cylinder"), friction=loop)
    robot.arm.script(MotionOutcome.never())
    step = step_of(planner, "Wrap")
    setup(step, **robot.setup_kwargs(planner))
    records = tick_n(step, 6, clock=robot.clock, dt=DT)  # settled in SC on tick 6, wrapping
    assert table(records[-1:], ["Wrap", "GuardedWrap", "WrapTube", "GuardMode"]) == [(R, R, R, R)]
    loop.queue(FINGERS, [0.7] * 6)  # the tube slips: r_img falls to 0.7 for 6 frames
    records = tick_n(step, 6, clock=robot.clock, dt=DT)
    assert table(records, ["Wrap", "GuardedWrap", "WrapTube", "GuardMode"]) == (
        [(R, R, R, R)] * 5  # 5 frames out of band are tolerated (the eq. 12 limit cycle)
        + [(F, F, I, F)]  # the 6th trips the guard; the wrap is pre-empted
    )
    assert robot.arm.cancels == 1
    assert failure_reason(step) == (
        "Wrap/GuardMode: left finger left SC for 6 frames: r_img 0.70, SC needs >= 0.926"
    )


def test_slide_to_hook_fails_when_contact_is_lost(planner: Planner) -> None:
    loop = ScriptedFrictionLoop(initial=1.0, convergence=RULE)
    robot = rig(planner, start=planner.nominal_start("slide_along_tube", "hook"), friction=loop)
    robot.arm.script(MotionOutcome.never())
    step = step_of(planner, "SlideToHook")
    setup(step, **robot.setup_kwargs(planner))
    tick_n(step, 6, clock=robot.clock, dt=DT)
    loop.queue(L, [0.0], contact=False)
    records = tick_n(step, 1, clock=robot.clock, dt=DT)
    assert table(records, ["SlideToHook", "GuardedSlide", "Slide", "GuardMode"]) == [(F, F, I, F)]
    assert robot.arm.cancels == 1
    assert "left finger lost contact during LC" in failure_reason(step)


def test_hook_fails_on_overload(planner: Planner) -> None:
    loop = ScriptedFrictionLoop(initial=0.4, convergence=RULE)
    robot = rig(planner, start=planner.nominal_start("hook_on_pin"), friction=loop)
    robot.arm.script(MotionOutcome.never())
    step = step_of(planner, "Hook")
    setup(step, **robot.setup_kwargs(planner))
    tick_n(step, 6, clock=robot.clock, dt=DT)
    loop.queue(FINGERS, [1.12])
    records = tick_n(step, 1, clock=robot.clock, dt=DT)
    assert table(records, ["Hook", "GuardedHook", "HookTube", "GuardMode"]) == [(F, F, I, F)]
    assert "overloaded: r_img 1.12 > 1.11" in failure_reason(step)


def test_grasp_fails_if_the_fingers_never_reach_sc(planner: Planner) -> None:
    loop = ScriptedFrictionLoop(initial=0.6, follow=False)  # stuck in TRANSITION
    robot = rig(planner, start=planner.resolve_pose("home"), friction=loop)
    step = step_of(planner, "Grasp")
    setup(step, **robot.setup_kwargs(planner))
    records = tick_until(step, lambda s: s.status is F, 400, clock=robot.clock, dt=DT)
    # the wait started at tick 7 (t = 7/30 s) and times out 10 s later on the fake clock
    assert records[-1].time == pytest.approx(7 / 30 + 10.0, abs=DT)
    assert table(records[-1:], ["Grasp", "WaitMode", "GuardedLift"]) == [(F, F, I)]
    assert "timed out after 10 s waiting for SC" in failure_reason(step)
    assert len(robot.arm.calls) == 2  # never lifted


def test_release_fails_with_the_arms_reason(planner: Planner) -> None:
    robot = rig(planner, start=planner.nominal_start("release"), r_img=1.0)
    robot.arm.script(MotionOutcome.succeed(), MotionOutcome.fail("path blocked"))
    step = step_of(planner, "Release")
    setup(step, **robot.setup_kwargs(planner))
    records = tick_until(step, lambda s: s.status is F, 20, clock=robot.clock, dt=DT)
    assert table(records[-1:], ["Release", "SlideOff", "Retreat"]) == [(F, S, F)]
    assert failure_reason(step) == "Release/Retreat: retreat failed: path blocked"


# -- the whole routine ---------------------------------------------------------------------


def run_routine(planner: Planner, root: Behaviour, robot: FakeRobot) -> list[TickRecord]:
    setup(root, **robot.setup_kwargs(planner))
    return tick_until(root, S, 400, clock=robot.clock, dt=DT)


def test_whole_routine_succeeds_with_the_papers_modes_and_motions(planner: Planner) -> None:
    robot = rig(planner, start=planner.resolve_pose("home"))
    records = run_routine(planner, tube_routine(planner), robot)
    assert records[-1].status is S
    assert [mode for mode, _ in robot.friction.targets] == [SC, LC, SC, LC, SC, LC]
    assert len(robot.arm.calls) == 9
    assert robot.arm.pose() == planner.resolve_pose("home")
    # each step was the tip in turn
    active = [name for name in STEPS if any(r.nodes[name] is R for r in records)]
    assert active == list(STEPS)


def test_xml_and_python_routines_tick_identically(planner: Planner) -> None:
    traces = []
    for root in (tube_routine(planner), load_tree(XML, planner)):
        robot = rig(planner, start=planner.resolve_pose("home"))
        records = run_routine(planner, root, robot)
        traces.append(([r.nodes for r in records], [c.waypoints for c in robot.arm.calls]))
    assert traces[0] == traces[1]


def test_manual_routine_runs_on_operator_confirmations(planner: Planner) -> None:
    robot = rig(planner, start=planner.resolve_pose("home"), confirm_after=2)
    root = tube_routine(planner, manual=True)

    def freedrive(now: float) -> None:
        # the person moves the arm by hand onto each waiting step's target; a
        # confirmation passes only there (the distance gate)
        for node in root.iterate():
            if isinstance(node, OperatorStep) and node.awaiting_operator and node.target:
                robot.arm.place(node.target)

    robot.clock.on_advance(freedrive)
    records = run_routine(planner, root, robot)
    assert records[-1].status is S
    assert robot.arm.calls == []  # the arm is moved by hand
    assert len(robot.operator.prompts) == 9
    # each prompt gives the distance readout to its motion's target
    assert robot.operator.prompts[3].startswith(
        "Slide the fingertips along the tube to the wrap point, then confirm [target ("
    )
    assert robot.operator.prompts[3].endswith(" mm and 0.0 deg away]")
    assert [mode for mode, _ in robot.friction.targets] == [SC, LC, SC, LC, SC, LC]


def test_editing_one_steps_mode_in_the_xml_changes_the_whole_step(planner: Planner) -> None:
    text = XML.read_text(encoding="utf-8")
    wrap = text.index('<BehaviorTree ID="Wrap">')
    mutated = text[:wrap] + text[wrap:].replace('mode="SC"', 'mode="LC"', 1)
    root = load_tree(mutated, planner)
    robot = rig(planner, start=planner.resolve_pose("home"))
    run_routine(planner, root, robot)
    assert [mode for mode, _ in robot.friction.targets] == [SC, LC, LC, LC, SC, LC]
    wrap_step = root.children[2]
    wait, guard = wrap_step.children[1], wrap_step.children[2].children[1]
    assert wait.feedback_message == "settled: left LC, right LC"
    assert guard.feedback_message == "guarding left LC, right LC"
