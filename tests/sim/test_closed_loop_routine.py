"""The closed-loop tube routine on worlds drawn from the default band (issue 13).

Each test runs a whole routine on the planar simulator with a drawn world the
tree never sees, and checks that one closed-loop leaf decided the outcome:
the open-loop leaf in its place fails on the same draw.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cavs_tasks.band import load_band
from cavs_tasks.band.feasibility import overload_corner
from cavs_tasks.drivers.sim import SimConfig
from cavs_tasks.model import DEFAULT_OVERLOAD
from cavs_tasks.runtime.runner import RunResult, RunSettings
from cavs_tasks.runtime.session import sim_runner
from cavs_tasks.trees.tasks import task_file

#: A draw with the tube laid 0.8 mm and 1.1 deg off: 3.2 mm sideways at the grasp.
OFF_TUBE_SEED = 41
#: A draw whose first lowering of hook B misses pin B, found on the second try.
HOOK_MISS_SEED = 23
#: A draw with a weak grip and a soft tube (EA 16 N): seating hook B needs 1.44 N
#: of the 1.59 N the grip holds at the safe squeeze; hooked only if the anchor
#: is laid at the strain the whole tube needs, not at the plan's.
WEAK_GRIP_SEED = 0


def _run(seed: int, *, task: str | None = None, tree: Path | None = None):  # type: ignore[no-untyped-def]
    draw = load_band(None).draw(seed)
    runner, world = sim_runner(
        task=task or "tube-routine",
        tree_file=tree,
        seed=seed,
        draw=draw,
        settings=RunSettings(max_time_s=300.0),
    )
    result: RunResult = runner.run()
    messages = {
        node.name: node.feedback_message for node in runner.root.iterate() if node.feedback_message
    }
    return result, world, messages


def test_centring_by_touch_grasps_a_tube_the_plan_has_wrong() -> None:
    result, _, messages = _run(OFF_TUBE_SEED, task="tube-routine-closed")
    assert result.outcome == "success", result.reasons
    assert "centred on the tube after 2 probe(s)" in messages["Grasp/Centre"]
    # The same draw with the open-loop grasp: a finger at its travel limit, never SC.
    open_loop, _, _ = _run(OFF_TUBE_SEED, task="tube-routine-sensed")
    assert open_loop.outcome == "failure"
    assert any("Grasp/WaitMode: timed out" in r for r in open_loop.reasons)


def test_a_missed_hook_is_found_by_the_search_and_the_tug_tells_seated_from_missed() -> None:
    result, world, messages = _run(HOOK_MISS_SEED, task="tube-routine-closed")
    assert result.outcome == "success", result.reasons
    kinds = [e.kind for e in world.tube.events]
    assert "hook_b_miss" in kinds and kinds.index("hook_b_miss") < kinds.index("hook_b_on")
    hook = messages["Hook/HookTube"]
    assert "try 1 at +0.0 mm: missed" in hook and ": seated (" in hook


def test_a_hook_that_never_seats_fails_with_the_tube_held_not_dropped(tmp_path: Path) -> None:
    xml = task_file("tube-routine-closed").read_text()
    assert '<HookWithSearch name="HookTube"' in xml
    one_try = tmp_path / "one_try.xml"
    one_try.write_text(
        xml.replace('<HookWithSearch name="HookTube"', '<HookWithSearch name="HookTube" tries="1"')
    )
    result, world, _ = _run(HOOK_MISS_SEED, tree=one_try)
    assert result.outcome == "failure"
    assert any("hook B did not seat: try 1 at +0.0 mm: missed" in r for r in result.reasons)
    assert world.tube.held  # never released on a miss
    assert not [e for e in world.tube.events if e.kind == "drop"]


def test_at_the_band_s_overload_corner_the_closed_routine_presses_below_the_limit() -> None:
    """Both CAVS at the band's corner: SC reference 3 % high and Fig. 3's force x1.1.

    The wrap and the hook hold at the band's safe squeeze, rounded down: a reading
    there presses this CAVS at the 2.0 N overload, so the run stays below it only
    if the loop settles onto the target from below. Seed 7's world otherwise (the
    largest force of the 12 corner worlds of ``benchmarks/bench_overload_corner.py``).
    """
    band = load_band(None)
    runner, world = sim_runner(
        task="tube-routine-closed",
        seed=7,
        draw=overload_corner(band, band.draw(7)),
        settings=RunSettings(max_time_s=300.0),
    )
    world.trace = []
    result = runner.run()
    assert result.outcome == "success", result.reasons
    assert not world.overloads
    peak = max(max(row.force_n) for row in world.trace)
    assert 1.9 < peak < DEFAULT_OVERLOAD.force_n


@pytest.mark.parametrize("seed", [0, 1])
def test_the_closed_loop_routine_succeeds_in_the_nominal_world(seed: int) -> None:
    runner, _ = sim_runner(task="tube-routine-closed", seed=seed)
    result = runner.run()
    assert result.outcome == "success", result.reasons


def test_a_tube_out_of_reach_of_both_fingers_fails_the_grasp_with_the_reason() -> None:
    config = SimConfig(tube_offset_m=0.020)  # 20 mm aside: under a finger opened to 20 mm
    runner, world = sim_runner(task="tube-routine-closed", config=config)
    result = runner.run()
    assert result.outcome == "failure"
    assert any(
        "Grasp/Centre: probe 1: neither finger touched the tube" in r for r in result.reasons
    ), result.reasons
    assert not world.tube.held


_SET_MODE = re.compile(r'<SetFrictionMode\b[^>]*?\bmode="(LC|SC)"[^>]*?/>')


def _swap(index: int, tmp_path: Path) -> Path:
    """The closed routine with step ``index``'s mode swapped (an SC squeeze dropped with it)."""
    text = task_file("tube-routine-closed").read_text(encoding="utf-8")
    found = list(_SET_MODE.finditer(text))
    assert len(found) == 6  # one SetFrictionMode a step
    match = found[index]
    other = "SC" if match.group(1) == "LC" else "LC"
    element = match.group(0).replace(f'mode="{match.group(1)}"', f'mode="{other}"')
    element = re.sub(r'\s+r_target="[^"]*"', "", element)
    path = tmp_path / f"swap{index}.xml"
    path.write_text(text[: match.start()] + element + text[match.end() :], encoding="utf-8")
    return path


@pytest.mark.parametrize("index", [1, 2, 3, 4, 5])
def test_each_steps_mode_still_decides_in_the_nominal_world(index: int, tmp_path: Path) -> None:
    """Slide, wrap, slide, hook, release: each with its mode swapped fails.

    The grasp is exempt (README). An LC wrap fails at its Prestretch: an LC
    grip slips at once, holding no more than the slide before it did.
    """
    runner, world = sim_runner(tree_file=_swap(index, tmp_path))
    result = runner.run()
    assert result.outcome == "failure", f"step {index + 1} swapped still succeeds"
    assert not world.overloads and not (result.verdict and result.verdict.refused_commands)
    if index == 2:
        assert any("Wrap/Stretch: the pull rose" in r for r in result.reasons), result.reasons


def test_a_wrap_laid_at_the_measured_strain_hooks_a_weak_grip_the_plans_strain_cannot(
    tmp_path: Path,
) -> None:
    result, _, messages = _run(WEAK_GRIP_SEED, task="tube-routine-closed")
    assert result.outcome == "success", result.reasons
    assert re.match(
        r"the (strain reached|grip slipped): strain \d+\.\d\d %", messages["Wrap/Stretch"]
    )
    # The same tree wrapping at the plan's strain (no Prestretch, no measured strains).
    xml = task_file("tube-routine-closed").read_text()
    stretch = xml[
        xml.index('      <Guarded name="GuardedStretch">') : xml.index(
            '      <Guarded name="GuardedWrap">'
        )
    ]
    planned = (
        xml.replace(stretch, "")
        .replace(' strain="{anchor_strain}"', "")
        .replace(' anchor_strain="{anchor_strain}" axial_stiffness_n="{tube_ea}"', "")
    )
    assert "<Prestretch" not in planned and "{anchor_strain}" not in planned
    tree = tmp_path / "planned_wrap.xml"
    tree.write_text(planned)
    open_wrap, _, _ = _run(WEAK_GRIP_SEED, tree=tree)
    assert open_wrap.outcome == "failure"
    assert any(r.startswith("tree failed: Hook/") for r in open_wrap.reasons), open_wrap.reasons
