"""``cavs-tasks band`` and ``cavs-tasks run --band FILE --seed S``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from cavs_tasks.band import load_band
from cavs_tasks.band.feasibility import feasibility_table
from cavs_tasks.cli import main


def test_the_band_command_reports_the_infeasible_share_by_parameter(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["band", "--draws", "60", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    table = feasibility_table(load_band(), range(60))
    share = sum(not m.feasible for m in table.values()) / 60
    assert report["infeasible_share"] == pytest.approx(share, abs=1e-4)
    ea = report["quantities"]["axial_stiffness_n"]
    assert ea["nominal"] == 20.0 and ea["distribution"] == "log-uniform"
    assert sum(b["draws"] for b in ea["infeasible_by_bin"]) == 60
    assert report["quantities"]["camera_latency_frames"]["pending"] is False  # simulated
    assert main(["band", "--draws", "20"]) == 0
    assert "infeasible" in capsys.readouterr().out


def test_run_with_a_band_file_lists_the_drawn_world(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    band = tmp_path / "soft.yaml"
    band.write_text(
        yaml.safe_dump(
            {
                "schema_version": 1,
                "name": "soft walls",
                "quantities": {
                    "wall_stiffness_n_per_mm": {
                        "nominal": 1.0,
                        "range": [0.3, 3.0],
                        "distribution": "log-uniform",
                    }
                },
            }
        ),
        encoding="utf-8",
    )
    argv = ["run", "tube-routine", "--band", str(band), "--seed", "4", "--json"]
    code = main([*argv, "--out", str(tmp_path / "a")])
    first = json.loads(capsys.readouterr().out)
    assert code in (0, 1)
    world = first["world"]
    assert world["band"] == "soft walls" and world["seed"] == 4
    expected = load_band(band).draw(4).values["wall_stiffness_n_per_mm"]
    assert world["values"]["wall_stiffness_n_per_mm"] == pytest.approx(expected, rel=1e-5)
    assert world["values"]["axial_stiffness_n"] == 20.0, "left out: fixed at its nominal"
    assert json.loads((tmp_path / "a" / "summary.json").read_text(encoding="utf-8"))["world"]
    # The same seed reproduces the run exactly.
    main([*argv, "--out", str(tmp_path / "b")])
    second = json.loads(capsys.readouterr().out)
    for key in ("outcome", "reasons", "sim_time_s", "frames", "world"):
        assert second[key] == first[key], key


def test_a_bad_band_file_on_run_is_a_usage_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    band = tmp_path / "bad.yaml"
    band.write_text("schema_version: 1\nname: x\nquantities: {tube_colour: {}}\n", encoding="utf-8")
    assert main(["run", "tube-routine", "--band", str(band), "--json"]) == 2
    assert "quantities.tube_colour" in capsys.readouterr().err
