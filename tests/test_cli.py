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
    assert (tmp_path / "run" / "trace.csv").exists()
    assert not (tmp_path / "run" / "r_img.png").exists()  # drawn only with --plot


def test_run_with_plot_draws_r_img_png(tmp_path: Path) -> None:
    assert main(["run", "slide-to-regrasp", "--quiet", "--plot", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "r_img.png").read_bytes()[:4] == b"\x89PNG"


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


# Every numeric option is checked by the parser: exit 2, the option named, what it expects.
BAD_NUMBERS = [
    (["run", "tube-routine", "--seed", "-1"], "--seed", "an integer >= 0"),
    (["run", "tube-routine", "--seed", "1.5"], "--seed", "an integer >= 0"),
    (["run", "tube-routine", "--max-time", "0"], "--max-time", "> 0"),
    (["run", "tube-routine", "--max-time", "-3"], "--max-time", "> 0"),
    (["run", "tube-routine", "--max-time", "nan"], "--max-time", "a finite number"),
    (["run", "tube-routine", "--max-time", "inf"], "--max-time", "a finite number"),
    (["run", "tube-routine", "--max-time", "soon"], "--max-time", "a finite number"),
    (["model-plot", "--points", "1"], "--points", "an integer >= 2"),
    (["model-plot", "--points", "many"], "--points", "an integer >= 2"),
    (["model-plot", "--noise", "-0.5"], "--noise", ">= 0 DN"),
    (["model-plot", "--noise", "nan"], "--noise", "a finite number"),
    (["model-plot", "--seed", "-2"], "--seed", "an integer >= 0"),
    (["sim-node", "--seed", "-1"], "--seed", "an integer >= 0"),
    (["sim-node", "--time-scale", "0"], "--time-scale", "> 0 and <= 100"),
    (["sim-node", "--time-scale", "101"], "--time-scale", "> 0 and <= 100"),
    (["sim-node", "--state-rate", "-5"], "--state-rate", "> 0 and <= 1000 Hz"),
    (["sim-node", "--state-rate", "2000"], "--state-rate", "> 0 and <= 1000 Hz"),
    (["sim-node", "--duration", "0"], "--duration", "> 0 s"),
    (["sim-node", "--camera-size", "640"], "--camera-size", "WIDTHxHEIGHT"),
    (["sim-node", "--camera-size", "0x480"], "--camera-size", "each >= 1"),
    (["sim-node", "--camera-size", "axb"], "--camera-size", "WIDTHxHEIGHT"),
]


@pytest.mark.parametrize("argv, option, expected", BAD_NUMBERS)
def test_a_bad_number_exits_2_at_the_parser_naming_the_option(
    argv: list[str], option: str, expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}: expected" in err and expected in err
    assert f"got {argv[-1]!r}" in err
    assert "Traceback" not in err


def test_good_numbers_are_parsed_to_their_types() -> None:
    from cavs_tasks.cli import _parser

    run = _parser().parse_args(["run", "tube-routine", "--seed", "7", "--max-time", "2.5"])
    assert (run.seed, run.max_time, run.plot) == (7, 2.5, False)
    plot = _parser().parse_args(["model-plot", "--points", "2", "--noise", "0"])
    assert (plot.points, plot.noise) == (2, 0.0)
    node = _parser().parse_args(["sim-node", "--camera-size", "640X480", "--time-scale", "100"])
    assert (node.camera_size, node.time_scale, node.seed) == ((640, 480), 100.0, 0)
    assert _parser().parse_args(["sim-node"]).camera_size == (320, 240)  # the default, parsed
