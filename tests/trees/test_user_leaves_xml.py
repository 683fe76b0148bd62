"""A user's own leaf named in BT XML: registered in Python, by ``--leaves``, or as a plugin.

The leaf (``squeeze_leaf.SqueezeAt``) is written as a user would (README, "Your own
leaf"), outside the package; once registered, the loader checks its ports and scene names with
the file and line, pre-flight asks it for its limits, and the Groot2 palette
lists it. Nothing of the loader is edited.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from importlib.metadata import EntryPoint
from pathlib import Path

import pytest
from py_trees.common import Status
from py_trees.ports import PortInformation
from py_trees.trees import setup
from squeeze_leaf import SqueezeAt

from cavs_tasks.behaviours import MoveTo
from cavs_tasks.behaviours.base import CavsBehaviour
from cavs_tasks.cli import main
from cavs_tasks.drivers.base import FINGERS, FingerLimits
from cavs_tasks.errors import ConfigError, SafetyLimitError, TreeLoadError
from cavs_tasks.task.plan import Planner
from cavs_tasks.testing import make_robot, tick_until
from cavs_tasks.trees import load_tree, preflight, user_leaves
from cavs_tasks.trees.groot import tree_nodes_model

LEAF_FILE = '''
from py_trees.common import Status
from py_trees.ports import PortInformation

from cavs_tasks.behaviours.base import CavsBehaviour, inputs, number_check


class Hum(CavsBehaviour):
    """Succeed at once (a user's leaf in its own file)."""

    PORTS = inputs(
        pitch=(PortInformation(float, description="Hz"), number_check(1.0, 1000.0, unit="Hz"))
    )

    def poll(self) -> Status:
        return Status.SUCCESS


LEAVES = [Hum]
'''


def _xml(body: str) -> str:
    return (
        '<root BTCPP_format="4" main_tree_to_execute="Main">\n'
        f'  <BehaviorTree ID="Main">\n    <Sequence>\n{body}\n    </Sequence>\n'
        "  </BehaviorTree>\n</root>\n"
    )


@pytest.fixture(autouse=True)
def empty_registry(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """Each test starts with no user leaf and no plugin."""
    monkeypatch.setattr(user_leaves, "_USER", {})
    monkeypatch.setattr(user_leaves, "_PLUGINS_LOADED", True)
    yield


def test_an_unregistered_leaf_is_an_unknown_node() -> None:
    with pytest.raises(TreeLoadError) as info:
        load_tree(_xml('      <SqueezeAt position="0.002"/>'))
    assert info.value.line == 4 and "SqueezeAt" in str(info.value)


def test_a_registered_leaf_loads_runs_and_is_preflighted(planner: Planner) -> None:
    assert user_leaves.register_leaf(SqueezeAt) == "SqueezeAt"
    root = load_tree(
        _xml('      <MoveTo target="home"/>\n      <SqueezeAt position="0.002"/>'), planner
    )
    robot = make_robot()
    setup(root, **robot.setup_kwargs(planner))
    tick_until(root, Status.SUCCESS, 200, clock=robot.clock, dt=1 / 30)
    assert robot.gripper.positions() == dict.fromkeys(FINGERS, 0.002)
    narrow = make_robot(finger_limits=dict.fromkeys(FINGERS, FingerLimits(0.001, 0.015)))
    tight = load_tree(_xml('      <SqueezeAt position="0.0005"/>'), planner)
    with pytest.raises(SafetyLimitError, match="outside its travel"):
        preflight(tight, planner, narrow)


def test_its_ports_and_scene_names_are_checked_at_load_with_the_line(planner: Planner) -> None:
    user_leaves.register_leaf(SqueezeAt, "Press")
    with pytest.raises(TreeLoadError) as bad_value:
        load_tree(_xml('      <Press position="2.5"/>'), planner)
    assert bad_value.value.line == 4 and "position" in str(bad_value.value)
    with pytest.raises(TreeLoadError) as bad_pose:
        load_tree(_xml('      <Press at="hoem"/>'), planner)
    assert bad_pose.value.line == 4 and "hoem" in str(bad_pose.value)
    with pytest.raises(TreeLoadError, match="squeeze"):
        load_tree(_xml('      <Press squeeze="1"/>'), planner)


def test_the_palette_lists_it_under_its_tag() -> None:
    user_leaves.register_leaf(SqueezeAt, "Press")
    palette = tree_nodes_model()
    assert '<Action ID="Press">' in palette
    assert '<input_port name="at" type="std::string" default="home">a pose</input_port>' in palette


@pytest.mark.parametrize(
    ("cls", "tag", "field"),
    [
        (MoveTo, "MoveTo", "MoveTo.tag"),  # the library's own name
        (SqueezeAt, "Sequence", "SqueezeAt.tag"),  # BT.CPP's
        (SqueezeAt, "Sub-Tree", "SqueezeAt.tag"),  # not an XML name
        (dict, None, "leaf"),  # not a leaf
    ],
)
def test_a_tag_that_is_taken_or_not_a_leaf_is_refused(
    cls: type, tag: str | None, field: str
) -> None:
    with pytest.raises(ConfigError) as info:
        user_leaves.register_leaf(cls, tag)  # type: ignore[arg-type]
    assert info.value.field == field


def test_another_class_under_a_taken_tag_is_refused_the_same_again_is_not() -> None:
    user_leaves.register_leaf(SqueezeAt)
    user_leaves.register_leaf(SqueezeAt)

    class SqueezeAt2(SqueezeAt):
        pass

    with pytest.raises(ConfigError, match="SqueezeAt has it"):
        user_leaves.register_leaf(SqueezeAt2, "SqueezeAt")


def test_a_leaf_declaring_its_ports_twice_is_refused() -> None:
    with pytest.raises(ConfigError) as info:

        class Twice(CavsBehaviour):
            INPUT_PORTS = {"x": PortInformation(float)}  # noqa: RUF012

    assert info.value.field == "Twice.INPUT_PORTS" and "PORTS = inputs" in info.value.expected


def test_a_module_file_registers_its_leaves(tmp_path: Path) -> None:
    leaf_file = tmp_path / "lab_leaves.py"
    leaf_file.write_text(LEAF_FILE, encoding="utf-8")
    assert user_leaves.register_leaves_from(str(leaf_file)) == ["Hum"]
    root = load_tree(_xml('      <Hum pitch="440"/>'))
    assert {type(n).__name__ for n in root.iterate()} == {"Sequence", "Hum"}
    with pytest.raises(ConfigError) as missing:
        user_leaves.register_leaves_from("no_such_module_of_leaves")
    assert missing.value.field == "--leaves"
    with pytest.raises(ConfigError, match="LEAVES"):
        user_leaves.register_leaves_from("json")  # importable, but no LEAVES


def test_an_installed_plugin_is_loaded_when_a_tree_is(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "lab_plugin.py").write_text(LEAF_FILE.replace("Hum", "Drone"), encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    points = [
        EntryPoint("lab", "lab_plugin", user_leaves.ENTRY_POINT_GROUP),
        EntryPoint("Press", "squeeze_leaf:SqueezeAt", user_leaves.ENTRY_POINT_GROUP),
    ]
    monkeypatch.setattr(user_leaves, "entry_points", lambda group: points)
    monkeypatch.setattr(user_leaves, "_PLUGINS_LOADED", False)
    root = load_tree(_xml('      <Drone pitch="440"/>\n      <Press/>'))
    assert {type(n).__name__ for n in root.iterate()} == {"Sequence", "Drone", "SqueezeAt"}


def test_a_broken_plugin_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    points = [EntryPoint("lab", "no_such_plugin_module", user_leaves.ENTRY_POINT_GROUP)]
    monkeypatch.setattr(user_leaves, "entry_points", lambda group: points)
    monkeypatch.setattr(user_leaves, "_PLUGINS_LOADED", False)
    with pytest.raises(ConfigError) as info:
        load_tree(_xml("      <AlwaysSuccess/>"))
    assert info.value.field == "entry point cavs_tasks.leaves:lab"


def test_the_command_takes_leaves_from_a_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    leaf_file = tmp_path / "lab_leaves.py"
    leaf_file.write_text(LEAF_FILE.replace("Hum", "Chirp"), encoding="utf-8")
    tree = tmp_path / "hum.xml"
    tree.write_text(_xml('      <MoveTo target="home"/>\n      <Chirp pitch="440"/>'))
    assert main(["tree", "models", "--leaves", str(leaf_file)]) == 0
    assert '<Action ID="Chirp">' in capsys.readouterr().out
    assert main(["tree", "show", str(tree), "--leaves", str(leaf_file)]) == 0
    assert "Chirp" in capsys.readouterr().out
    argv = ["run", "--tree", str(tree), "--leaves", str(leaf_file), "--json", "--no-mcap"]
    code = main([*argv, "--out", str(tmp_path / "run")])
    summary = json.loads(capsys.readouterr().out)
    # The tree ran to its end (the tube routine's goal, its default, is not met).
    assert code == 1 and summary["tree_status"] == "SUCCESS"
    monkeypatch.setattr(user_leaves, "_USER", {})  # a new process: nothing registered
    assert main(["tree", "show", str(tree)]) == 2  # without --leaves: an unknown node
    assert "Chirp" in capsys.readouterr().err


def test_a_campaigns_workers_register_its_leaves(tmp_path: Path) -> None:
    from cavs_tasks.campaign.worker import CampaignSpec, run_draw

    leaf_file = tmp_path / "lab_leaves.py"
    leaf_file.write_text(LEAF_FILE.replace("Hum", "Buzz"), encoding="utf-8")
    tree = tmp_path / "buzz.xml"
    tree.write_text(_xml('      <MoveTo target="home"/>\n      <Buzz pitch="440"/>'))
    spec = CampaignSpec(tree_file=str(tree), leaf_modules=(str(leaf_file),), max_time_s=20.0)
    row = run_draw(spec, 0)  # in this process, as a worker would: nothing registered before
    assert row["outcome"] != "error", row.get("traceback")
    assert f"--leaves {leaf_file}" in spec.reproduce(0)
