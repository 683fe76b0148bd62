"""A user's own leaf gets scene checks and pre-flight with no change to the loader or pre-flight.

The leaf is ``squeeze_leaf.SqueezeAt``, written as a user would (README, "Your own leaf"):
it squeezes both fingers to a position at a named pose, declaring which port names the
scene (``SCENE_REFS``) and what it would command outside the limits (``limit_problems``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import pytest
from py_trees.common import Status
from py_trees.composites import Sequence
from squeeze_leaf import SqueezeAt

from cavs_tasks.behaviours import MoveTo
from cavs_tasks.drivers.base import FINGERS, FingerLimits
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import make_robot, tick_until
from cavs_tasks.trees import check_scene_names, preflight


def test_the_users_leaf_runs(planner: Planner) -> None:
    robot = make_robot()
    leaf = SqueezeAt(position=0.002, at="home")
    leaf.setup(**robot.setup_kwargs(planner))
    tick_until(leaf, Status.SUCCESS, 5, clock=robot.clock, dt=1 / 30)
    assert robot.gripper.positions() == dict.fromkeys(FINGERS, 0.002)


def test_its_scene_names_are_checked(planner: Planner) -> None:
    check_scene_names(SqueezeAt(at="home"), planner)
    with pytest.raises(ConfigError) as info:
        check_scene_names(SqueezeAt(at="hoem", name="Squeeze"), planner)
    assert info.value.field == "Squeeze.at" and "home" in info.value.expected


def test_a_port_not_declared_a_scene_reference_is_not_checked(planner: Planner) -> None:
    class Plain(SqueezeAt):
        SCENE_REFS: ClassVar[Mapping[str, str]] = {}

    check_scene_names(Plain(at="anything at all"), planner)


def test_preflight_asks_the_users_leaf(planner: Planner) -> None:
    robot = make_robot(finger_limits=dict.fromkeys(FINGERS, FingerLimits(0.001, 0.015)))
    tree = Sequence(
        "Mine",
        memory=True,
        children=[MoveTo("home", name="Home"), SqueezeAt(position=0.0005, name="Squeeze")],
    )
    problems = preflight(tree, planner, robot, raise_on_problem=False)
    assert [p.node for p in problems] == ["Squeeze", "Squeeze"]
    assert "left finger to 0.0005 m" in problems[0].reason
    with pytest.raises(SafetyLimitError) as info:
        preflight(tree, planner, robot)
    assert info.value.field == "Squeeze"
    assert preflight(SqueezeAt(position=0.002), planner, robot) == []
