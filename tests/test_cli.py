"""The cavs-tasks command: exit codes, the JSON summary, tree show, bad usage."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cavs_tasks.cli import main


def test_run_json_prints_one_summary_and_exits_0(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["run", "slide-to-regrasp", "--json", "--out", str(tmp_path / "run")])
    out = capsys.readouterr().out.strip().splitlines()
    assert code == 0
    assert len(out) == 1
    summary = json.loads(out[0])
    assert summary["outcome"] == "success"
    assert {"reasons", "sim_time_s", "wall_time_s", "frames"} <= set(summary)
    assert (tmp_path / "run" / "summary.json").exists()


def test_a_failing_task_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "tube-routine", "--json", "--max-time", "5", "--out", str(tmp_path)])
    summary = json.loads(capsys.readouterr().out)
    assert code == 1
    assert summary["outcome"] == "failure"
    assert any("time limit" in r for r in summary["reasons"])


@pytest.mark.parametrize(
    "argv, words",
    [
        (["run", "no-such-task"], "task"),
        (["run", "--tree", "missing.xml"], "missing.xml"),
        (["run", "tube-routine", "--scene", "missing.yaml"], "scene"),
        (["tree", "show", "nope"], "task"),
    ],
)
def test_bad_usage_exits_2_with_a_named_error(
    argv: list[str], words: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("cavs-tasks: error:") and words in err


def test_bad_flag_exits_2() -> None:
    with pytest.raises(SystemExit) as exc:
        main(["run", "--backend", "mars"])
    assert exc.value.code == 2


def test_tree_show_prints_unicode_and_dot(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", "show", "tube-routine"]) == 0
    out = capsys.readouterr().out
    for step in ("Grasp", "SlideToWrap", "Wrap", "SlideToHook", "Hook", "Release"):
        assert step in out
    assert "digraph" in out


def test_model_plot_writes_a_png(tmp_path: Path) -> None:
    out = tmp_path / "fig7.png"
    assert main(["model-plot", "--out", str(out), "--points", "5"]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
