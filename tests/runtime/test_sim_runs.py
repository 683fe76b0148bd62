"""The runner on the simulator: the routine end to end, mutations, safe stops, the run folder."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from cavs_tasks.drivers.base import FINGERS, MotionState
from cavs_tasks.drivers.sim import CameraFault, CameraSettings, SimConfig
from cavs_tasks.runtime.runner import RunSettings
from cavs_tasks.runtime.session import sim_runner
from cavs_tasks.trees import task_file


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tube_routine_succeeds_on_the_simulator_across_seeds(seed: int) -> None:
    runner, _world = sim_runner(seed=seed)
    result = runner.run()
    assert result.outcome == "success", result.reasons
    assert result.verdict is not None and result.verdict.success
    assert result.frames > 2000 and result.sim_time_s > 30


@pytest.mark.parametrize("task", ["slide-to-regrasp", "pull-through"])
def test_example_tasks_succeed_against_their_goals(task: str) -> None:
    result = sim_runner(task=task)[0].run()
    assert result.outcome == "success", result.reasons


def _mutations() -> list[tuple[str, int]]:
    text = task_file("tube-routine").read_text(encoding="utf-8")
    return [(m.group(1), m.start()) for m in re.finditer(r'mode="(LC|SC)"', text)]


@pytest.mark.parametrize("index", range(6))
def test_swapping_one_steps_mode_in_the_shipped_xml(index: int, tmp_path: Path) -> None:
    """Each step's mode swapped; every swap but the grasp's fails with a referee reason."""
    text = task_file("tube-routine").read_text(encoding="utf-8")
    found = _mutations()
    assert len(found) == 6
    mode, at = found[index]
    other = "SC" if mode == "LC" else "LC"
    mutated = text[:at] + f'mode="{other}"' + text[at + len(f'mode="{mode}"') :]
    path = tmp_path / f"mutant{index}.xml"
    path.write_text(mutated, encoding="utf-8")
    result = sim_runner(tree_file=path)[0].run()
    if index == 0:
        # Grasping in LC is physically benign here: the LC slide that follows
        # sets the grip point by geometry, whatever the grasp did (README).
        assert result.outcome == "success", result.reasons
        return
    assert result.outcome == "failure"
    assert any(r.startswith("referee:") for r in result.reasons), result.reasons


def test_a_frozen_camera_stops_the_arm_and_holds_the_fingers() -> None:
    faults = (CameraFault("freeze", finger="left", start_s=20.0),)
    config = SimConfig(camera=CameraSettings(faults=faults))
    runner, world = sim_runner(config=config)
    result = runner.run()
    assert result.outcome == "failure"
    assert "left camera stale" in result.stopped
    assert world.arm.status().state is not MotionState.RUNNING
    held = {f.value: world.gripper.positions()[f] for f in FINGERS}
    world.advance(1.0)
    # Held, not opened: nothing moves after the stop.
    assert {f.value: world.gripper.positions()[f] for f in FINGERS} == held
    assert world.tube.held


def test_the_tree_success_is_not_enough_when_the_referee_fails() -> None:
    # The world's pin B sits 6 mm from where the scene (and so the plan) has it:
    # the tree finishes its motions, but hook B is lowered beside the pin.
    runner, world = sim_runner()
    world.tube.pin_b = (world.tube.pin_b[0] + 0.006, world.tube.pin_b[1])
    result = runner.run()
    assert result.tree_status == "SUCCESS"
    assert result.outcome == "failure"
    assert "the tree returned SUCCESS but the referee failed the task" in result.reasons


def test_the_run_folder_has_the_trace_the_transitions_and_the_summary(
    tmp_path: Path,
) -> None:
    runner, _ = sim_runner(record=True, settings=RunSettings(max_time_s=8.0))
    result = runner.run()
    assert runner.recorder is not None
    runner.recorder.write(tmp_path, result.summary())
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {"outcome", "reasons", "sim_time_s", "wall_time_s", "frames"} <= set(summary)
    assert summary["outcome"] == "failure" and "time limit" in summary["stopped"]
    lines = (tmp_path / "trace.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert {"t", "stamp", "finger", "step", "r_img", "target", "finger_m"} <= set(header)
    # One row per camera frame per finger: every frame the loop stepped on.
    assert len(lines) - 1 == runner.loop.frames_used == result.frames
    rows = [dict(zip(header, line.split(","), strict=True)) for line in lines[1:]]
    stamps = [float(r["stamp"]) for r in rows if r["finger"] == "left"]
    assert len(stamps) == len(set(stamps)) and stamps == sorted(stamps)
    assert {r["step"] for r in rows} >= {"Grasp"}
    assert (tmp_path / "transitions.csv").read_text().count("\n") > 5


def test_ctrl_c_stops_the_arm_and_holds_the_fingers() -> None:
    def interrupt(t: float, tick: int, root: object) -> None:
        if t > 15.0:
            raise KeyboardInterrupt

    runner, world = sim_runner(on_tick=interrupt)
    result = runner.run()
    assert result.outcome == "failure"
    assert result.stopped == "interrupted (Ctrl-C)"
    held = world.gripper.positions()
    pose = world.arm.pose()
    world.advance(1.0)
    assert world.gripper.positions() == held
    assert world.arm.pose() == pose


def test_the_plot_draws_every_frame_of_each_finger(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import matplotlib.axes

    from cavs_tasks.plots.run import plot_r_img

    runner, _ = sim_runner(record=True, settings=RunSettings(max_time_s=4.0))
    result = runner.run()
    assert runner.recorder is not None
    drawn: dict[str, int] = {}
    plot = matplotlib.axes.Axes.plot

    def spy(self: matplotlib.axes.Axes, *args: object, **kwargs: object) -> object:
        drawn[str(kwargs.get("label", ""))] = len(args[0])  # type: ignore[arg-type]
        return plot(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "plot", spy)
    plot_r_img(runner.recorder.frames, tmp_path / "r_img.png")
    assert (tmp_path / "r_img.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    per_finger = result.frames // 2
    assert drawn["r_img left (every frame)"] == drawn["r_img right (every frame)"] == per_finger
    assert per_finger > 4.0 * 30 * 0.5  # at the camera rate, not the 10 Hz tick
