"""TareWrist and PullReaction: the wrist's zero, and an SC hold squeezed as the pull nears capacity.

Also the SC squeeze target itself: FrictionModeControl takes r_img from the SC
target up to the overload warning and refuses anything else.
"""

from __future__ import annotations

import pytest
from py_trees.common import Status

from cavs_tasks.behaviours import PullReaction, TareWrist
from cavs_tasks.behaviours.pull import NOMINAL_SC_CAPACITY_N, REACTION_WINDOW
from cavs_tasks.control import BangBangController, FrictionModeControl
from cavs_tasks.drivers.base import Finger
from cavs_tasks.errors import ConfigError
from cavs_tasks.model.fingers import FINGERS, FingerLimits
from cavs_tasks.model.modes import FrictionMode
from cavs_tasks.testing import FakeWrench, make_robot
from cavs_tasks.testing.rig import FakeRobot

BIAS = (0.3, -0.2, 0.0)
DT = 1 / 30


def _rig(force: tuple[float, float, float]) -> FakeRobot:
    return make_robot(wrench=FakeWrench(force))


def _run(leaf: PullReaction | TareWrist, robot: FakeRobot, ticks: int) -> list[Status]:
    out = []
    for _ in range(ticks):
        robot.clock.advance(DT)
        leaf.tick_once()
        out.append(leaf.status)
    return out


def _reaction(robot: FakeRobot, **ports: float) -> PullReaction:
    leaf = PullReaction(bias_x=BIAS[0], bias_y=BIAS[1], **ports)  # type: ignore[arg-type]
    leaf.setup(**robot.setup_kwargs())
    return leaf


def test_tare_writes_the_mean_force_with_nothing_held() -> None:
    robot = _rig(BIAS)
    leaf = TareWrist(samples=4)
    leaf.setup(**robot.setup_kwargs())
    statuses = _run(leaf, robot, 4)
    assert statuses[-1] is Status.SUCCESS and Status.SUCCESS not in statuses[:-1]
    assert "(+0.30, -0.20) N" in leaf.feedback_message


def test_no_squeeze_while_the_pull_is_below_half_the_capacity() -> None:
    pull = 0.45 * NOMINAL_SC_CAPACITY_N
    robot = _rig((BIAS[0] + pull, BIAS[1], 0.0))
    leaf = _reaction(robot)
    assert set(_run(leaf, robot, 20)) == {Status.RUNNING}
    assert robot.friction.squeezes == []


def test_squeezes_one_step_when_the_pull_nears_capacity() -> None:
    pull = 0.52 * NOMINAL_SC_CAPACITY_N  # above half the capacity at r_img 1.00, below at 1.02
    robot = _rig((BIAS[0] + pull, BIAS[1], 0.0))
    leaf = _reaction(robot)
    _run(leaf, robot, REACTION_WINDOW + 10)
    assert [r for r, _ in robot.friction.squeezes] == [pytest.approx(1.02)]


def test_the_bias_is_taken_off_the_reading() -> None:
    # The same reading, read as pull with no bias: 0.52 of the capacity; less
    # the bias it is under half, so it is the bias port alone that decides.
    pull = 0.52 * NOMINAL_SC_CAPACITY_N
    robot = _rig((pull, 0.0, 0.0))
    leaf = PullReaction(bias_x=0.3, bias_y=0.0)
    leaf.setup(**robot.setup_kwargs())
    _run(leaf, robot, REACTION_WINDOW + 10)
    assert robot.friction.squeezes == []
    unbiased = _rig((pull, 0.0, 0.0))
    leaf = PullReaction()
    leaf.setup(**unbiased.setup_kwargs())
    _run(leaf, unbiased, REACTION_WINDOW + 10)
    assert len(unbiased.friction.squeezes) == 1


def test_a_pull_beyond_any_squeeze_stops_at_the_largest_target() -> None:
    robot = _rig((BIAS[0] + 10.0, BIAS[1], 0.0))
    leaf = _reaction(robot, max_r_img=1.06)
    assert set(_run(leaf, robot, 60)) == {Status.RUNNING}
    targets = [r for r, _ in robot.friction.squeezes]
    assert targets == pytest.approx([1.02, 1.04, 1.06])


def test_the_largest_target_stays_below_the_overload_warning() -> None:
    with pytest.raises(ConfigError, match="max_r_img"):
        PullReaction(max_r_img=1.08)


def test_a_robot_without_a_wrist_fails_the_reaction_with_the_reason() -> None:
    robot = make_robot()
    robot.wrench = None
    leaf = PullReaction()
    leaf.setup(**robot.setup_kwargs())
    robot.clock.advance(DT)
    leaf.tick_once()
    assert leaf.status is Status.FAILURE and "wrist wrench" in leaf.feedback_message


def _control() -> FrictionModeControl:
    return FrictionModeControl(
        BangBangController(), FingerLimits(min_m=-0.010, max_m=0.010), dict.fromkeys(FINGERS, 0.0)
    )


@pytest.mark.parametrize("r_target", [0.99, 1.08, 1.2])
def test_an_sc_squeeze_outside_its_range_is_refused_with_the_field(r_target: float) -> None:
    with pytest.raises(ConfigError, match="r_target"):
        _control().set_target(FrictionMode.SC, r_target=r_target)


def test_an_lc_target_takes_no_squeeze() -> None:
    with pytest.raises(ConfigError, match="r_target"):
        _control().set_target(FrictionMode.LC, r_target=1.02)


def test_an_sc_squeeze_drives_the_finger_toward_it() -> None:
    control = _control()
    control.set_target(FrictionMode.SC, [Finger.LEFT], r_target=1.04)
    # At r_img 1.02 an SC target of 1.00 would open; a squeeze of 1.04 closes.
    assert control.update(Finger.LEFT, 1.02).delta_m < 0.0
    control.set_target(FrictionMode.SC, [Finger.LEFT])
    assert control.update(Finger.LEFT, 1.02).delta_m > 0.0


def test_set_friction_mode_passes_its_squeeze_and_wait_converges_on_it() -> None:
    from cavs_tasks.behaviours import SetFrictionMode, WaitForFrictionMode

    robot = make_robot()
    setter = SetFrictionMode(mode="SC", r_target=1.06)
    wait = WaitForFrictionMode(mode="SC")
    for leaf in (setter, wait):
        leaf.setup(**robot.setup_kwargs())
    setter.tick_once()
    assert setter.status is Status.SUCCESS and "SC at r_img 1.06" in setter.feedback_message
    assert [r for r, _ in robot.friction.squeezes] == [1.06]
    for _ in range(60):
        robot.clock.advance(DT)
        wait.tick_once()
        if wait.status is not Status.RUNNING:
            break
    assert wait.status is Status.SUCCESS
    assert robot.friction.state(Finger.LEFT).r_img == pytest.approx(1.06)


def test_a_squeeze_in_lc_is_refused_by_the_loop_with_the_field() -> None:
    from cavs_tasks.behaviours import SetFrictionMode

    robot = make_robot()
    setter = SetFrictionMode(mode="LC", r_target=1.02)
    setter.setup(**robot.setup_kwargs())
    setter.tick_once()
    assert setter.status is Status.FAILURE and "r_target" in setter.feedback_message


def test_a_convergence_window_judges_the_mean_against_the_squeeze() -> None:
    from cavs_tasks.control import DEFAULT_CONVERGENCE

    squeezed = DEFAULT_CONVERGENCE.window(FrictionMode.SC, 1.06)
    plain = DEFAULT_CONVERGENCE.window(FrictionMode.SC)
    results = [(squeezed.add(1.06), plain.add(1.06)) for _ in range(6)]
    assert results[-1] == (True, False)  # 1.06 is 0.06 from 1.00: beyond the 0.04 margin


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: TareWrist(samples=0), "samples"),
        (lambda: PullReaction(near=1.5), "near"),
        (lambda: PullReaction(step=0.0), "step"),
    ],
)
def test_bad_ports_are_refused_with_the_field(make: object, field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        make()  # type: ignore[operator]
