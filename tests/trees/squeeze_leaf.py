"""A user's own leaf, written as a user would (README, "Your own leaf"), for the tree tests.

It squeezes both fingers to a position while at a named pose, and declares which
port names the scene (``SCENE_REFS``) and what it would command outside the
limits (``limit_problems``): all the loader and pre-flight read of a leaf.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import (
    CavsBehaviour,
    Limits,
    PortCheck,
    inputs,
    number_check,
    ports,
)
from cavs_tasks.drivers.base import FINGERS, Robot

__all__ = ["SqueezeAt"]


class SqueezeAt(CavsBehaviour):
    """Close both fingers to ``position`` (m) while at the scene pose ``at``."""

    PORTS = inputs(
        position=(
            PortInformation(float, required=False, default_value=0.003, description="m"),
            number_check(-1.0, 1.0, unit="m"),
        ),
        at=(
            PortInformation(str, required=False, default_value="home", description="a pose"),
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
