"""A campaign in operator mode (Sec. V-C): the simulated person, each step confirmed at once."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from cavs_tasks.campaign.worker import CampaignSpec, run_draw
from cavs_tasks.cli import main


def test_a_campaign_run_in_operator_mode_reproduces_on_the_command_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = CampaignSpec(task="tube-routine", manual=True)
    row = run_draw(spec, 3)
    nominal = run_draw(CampaignSpec(task="tube-routine"), 3)
    assert row["sim_time_s"] > nominal["sim_time_s"]  # the person's strokes take longer
    words = spec.reproduce(3).split()
    assert words[-3:] == ["--manual", "--operator", "auto"]
    assert main([*words[1:], "--json", "--no-mcap", "--out", str(tmp_path)]) in (0, 1)
    again = json.loads(capsys.readouterr().out)
    assert (again["outcome"], again["reasons"]) == (row["outcome"], row["reasons"])
    assert again["sim_time_s"] == pytest.approx(row["sim_time_s"], abs=1e-3)
