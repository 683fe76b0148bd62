"""A user's own leaf gets scene checks and pre-flight with no change to the loader or pre-flight.

Written as a user would (README, "Testing your trees"): a leaf that squeezes both fingers to
a position and then moves to a named pose, declaring which port names the scene
(``SCENE_REFS``) and what it would command outside the limits (``limit_problems``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import pytest
from py_trees.common import Status
from py_trees.composites import Sequence
from py_trees.ports import PortInformation

from cavs_tasks.behaviours import MoveTo
from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    Limits,
    PortCheck,
    inputs,
    number_check,
    ports,
)
from cavs_tasks.drivers.base import FINGERS, FingerLimits, Robot
from cavs_tasks.errors import ConfigError, SafetyLimitError
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import make_robot, tick_until
from cavs_tasks.trees import check_scene_names, preflight


class SqueezeAt(CavsBehaviour):
    """Close both fingers to ``position`` (m) while at the scene pose ``at``."""

    PORTS = inputs(
        position=(
            PortInformation(float, required=False, default_value=0.003),
            number_check(-1.0, 1.0, unit="m"),
        ),
        at=(
            PortInformation(str, required=False, default_value="home"),
            PortCheck("a pose name", str),
        ),
    )
    OUTPUT_PORTS = ports()
    SCENE_REFS: ClassVar[Mapping[str, str]] = {"at": "pose"}

    def bind(self, kwargs: Mapping[str, Any]) -> None:
        self._robot: Robot = kwargs["robot"]

    def limit_problems(self, limits: Limits) -> list[str]:
        position = self.read_inputs()["position"]
        return [
            f"{f.value} finger to {position} m, outside its travel"
            for f in FINGERS
            if not limits.fingers[f].contains(position)
        ]

    def begin(self) -> None:
        position = self.read_inputs()["position"]
        self._robot.gripper.command_positions(dict.fromkeys(FINGERS, position))

    def poll(self) -> Status:
        return Status.SUCCESS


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
