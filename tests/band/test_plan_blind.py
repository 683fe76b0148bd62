"""The plan never sees the draw: two worlds, the same planner, leaves and controller.

The planner, every leaf of the tree and the friction loop's controller are
snapshotted after the run is assembled (construction and setup done). Their
plain data (numbers, strings, enums, records, arrays) must be equal for two
different draws; drivers count only by their type, since they are the robot
the leaves talk to. The worlds themselves must differ, and so must what the
sensors report.
"""

from __future__ import annotations

import dataclasses
import enum
from typing import Any

import numpy as np
import py_trees
import pytest

from cavs_tasks.band import load_band
from cavs_tasks.runtime.session import sim_runner
from cavs_tasks.task.plan import Planner

_SKIP = {"parent", "children", "id"}
#: Objects compared by their contents: the planner and what the loop decides with.
_OPENED = ("cavs_tasks.task", "cavs_tasks.control", "cavs_tasks.model")


def _plain(value: Any, depth: int = 0) -> Any:
    """The plain data of ``value``; objects beyond records count by their type only."""
    if value is None or isinstance(value, (bool, int, float, str, enum.Enum)):
        return value
    if isinstance(value, np.ndarray):
        return ("array", value.tolist())
    if depth > 8:
        return ("deep", type(value).__name__)
    if isinstance(value, (tuple, list)):
        return tuple(_plain(v, depth + 1) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((str(k), _plain(v, depth + 1)) for k, v in value.items()))
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (
            type(value).__name__,
            tuple(
                (f.name, _plain(getattr(value, f.name), depth + 1))
                for f in dataclasses.fields(value)
            ),
        )
    if type(value).__module__.startswith(_OPENED):
        return (type(value).__name__, _attributes(value, depth + 1))
    return ("object", type(value).__name__)


def _attributes(obj: object, depth: int = 0) -> Any:
    return tuple(sorted((k, _plain(v, depth)) for k, v in vars(obj).items() if k not in _SKIP))


def _snapshot(runner: Any) -> dict[str, Any]:
    root: py_trees.behaviour.Behaviour = runner.root
    return {
        "planner": _plain(runner.planner),
        "leaves": [(type(n).__name__, n.name, _attributes(n)) for n in root.iterate()],
        # The loop but its SC references: those are the calibration's measurement,
        # a sensor reading like any frame.
        "loop": tuple((k, v) for k, v in _attributes(runner.loop) if k != "_reference"),
    }


@pytest.mark.parametrize("task", ["tube-routine", "tube-routine-closed"])
def test_the_plan_and_every_leaf_are_the_same_for_two_draws(task: str) -> None:
    band = load_band()
    a, b = band.draw(11), band.draw(12)
    run_a, world_a = sim_runner(task=task, seed=a.seed, draw=a)
    run_b, world_b = sim_runner(task=task, seed=b.seed, draw=b)

    # The worlds differ: physics, pin B, the tube's start.
    assert world_a.config != world_b.config
    assert world_a.scene.pin_b != world_b.scene.pin_b
    assert world_a.scene.tube != world_b.scene.tube

    snap_a, snap_b = _snapshot(run_a), _snapshot(run_b)
    assert len(snap_a["leaves"]) > 20
    for key in snap_a:
        assert snap_a[key] == snap_b[key], f"{key} depends on the draw"

    # Only the sensor streams differ.
    result_a, result_b = run_a.run(), run_b.run()
    assert (result_a.frames, result_a.reasons) != (result_b.frames, result_b.reasons)


def test_the_snapshot_sees_a_plan_made_from_the_world() -> None:
    # The check above can fail: a planner handed a drawn world's scene differs.
    band = load_band()
    draw = band.draw(11)
    run, world = sim_runner(seed=draw.seed, draw=draw)
    assert _plain(Planner(world.scene)) != _plain(run.planner)
