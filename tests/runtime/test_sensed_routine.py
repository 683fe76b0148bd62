"""The shipped sensed routine (tube_routine_sensed.xml) on the simulator: nominal and mode swaps."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cavs_tasks.runtime.session import sim_runner
from cavs_tasks.trees import task_file


@pytest.mark.parametrize("seed", [0, 1])
def test_the_sensed_routine_succeeds_in_the_nominal_world(seed: int) -> None:
    result = sim_runner(task="tube-routine-sensed", seed=seed)[0].run()
    assert result.outcome == "success", result.reasons


def _swapped(index: int, tmp_path: Path) -> Path:
    text = task_file("tube-routine-sensed").read_text(encoding="utf-8")
    found = [(m.group(1), m.start()) for m in re.finditer(r'mode="(LC|SC)"', text)]
    assert len(found) == 6  # one SetFrictionMode a step
    mode, at = found[index]
    other = "SC" if mode == "LC" else "LC"
    path = tmp_path / f"swap{index}.xml"
    path.write_text(text[:at] + f'mode="{other}"' + text[at + len(mode) + 7 :], encoding="utf-8")
    return path


@pytest.mark.parametrize("index", [1, 3])
def test_a_slide_in_sc_is_felt_and_fails_with_the_wrists_reason(index: int, tmp_path: Path) -> None:
    """The SC grip drags the tube: the wrist stops the slide within a few cm; the run fails."""
    result = sim_runner(tree_file=_swapped(index, tmp_path))[0].run()
    assert result.outcome == "failure"
    assert result.verdict is not None and not result.verdict.success
    text = " ".join(result.reasons)
    assert "pull changed by" in text, result.reasons
    travel = re.search(r"after (\d+\.\d) mm", text)
    assert travel is not None and float(travel.group(1)) < 40.0
    kinds = {e.kind for e in result.verdict.events}
    assert "hook_a_off" not in kinds and "drop" not in kinds  # stopped before harm
