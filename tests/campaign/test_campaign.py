"""Campaigns: statistics, determinism across workers, crashing workers, Ctrl-C, Dask, the CLI."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from campaign_doubles import DYING_SEED, RAISING_SEED, quick_run

from cavs_tasks.campaign import (
    CampaignSpec,
    dask_executor,
    process_pool,
    run_campaign,
    run_draw,
    wilson_interval,
)
from cavs_tasks.campaign.stats import binned_share, reason_kind
from cavs_tasks.cli import main


def test_wilson_interval_matches_the_published_values() -> None:
    # Wilson (1927) / Newcombe (1998) table: 0/10, 10/10, 5/10, 81/263.
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(81, 263) == pytest.approx((0.2553, 0.3662), abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_reasons_count_together_without_their_numbers() -> None:
    a = reason_kind("referee: hook B lowered 7.2 mm from pin B's axis (tolerance 2.0 mm)")
    b = reason_kind("referee: hook B lowered 3.6 mm from pin B's axis (tolerance 1.7 mm)")
    assert a == b == "referee: hook B lowered # mm from pin B's axis (tolerance # mm)"
    assert binned_share([0.1, 0.2, 0.9], [True, False, True], 0.0, 1.0, 2) == [
        (0.0, 0.5, 1, 2),
        (0.5, 1.0, 1, 1),
    ]


def _table(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


@pytest.mark.slow
def test_the_same_seeds_give_the_same_table_on_one_or_two_workers() -> None:
    spec = CampaignSpec()
    one = run_campaign(spec, range(3), 1)
    two = run_campaign(spec, range(3), 2)
    assert not one.partial and [r["seed"] for r in one.rows] == [0, 1, 2]
    assert _table(one.rows) == _table(two.rows)
    # The real runs: each row carries its draw, feasibility and outcome.
    assert all(r["outcome"] in ("success", "failure") for r in one.rows)
    assert one.rows[0]["values"] != one.rows[1]["values"]


def test_a_dying_worker_is_one_errored_run_and_the_campaign_goes_on() -> None:
    result = run_campaign(CampaignSpec(), range(8), 2, run=quick_run)
    rows = {r["seed"]: r for r in result.rows}
    assert sorted(rows) == list(range(8)) and not result.partial
    dead = rows[DYING_SEED]
    assert dead["outcome"] == "error" and "died" in dead["reasons"][0]
    assert "BrokenProcessPool" in dead["traceback"]
    raised = rows[RAISING_SEED]
    assert raised["outcome"] == "error" and "ConfigError" in raised["traceback"]
    others = [s for s in range(8) if s not in (DYING_SEED, RAISING_SEED)]
    assert [rows[s]["outcome"] for s in others] == [
        "success" if s % 2 == 0 else "failure" for s in others
    ]


def test_an_exception_in_a_run_is_an_error_row_never_a_success() -> None:
    row = run_draw(CampaignSpec(tree_file="/nonexistent/tree.xml"), 0)
    assert row["outcome"] == "error"
    assert "Traceback" in row["traceback"]


def test_ctrl_c_keeps_the_finished_rows_and_marks_the_result_partial() -> None:
    seen: list[int] = []

    def interrupt_after_three(row: dict[str, Any]) -> None:
        seen.append(row["seed"])
        if len(seen) == 3:
            raise KeyboardInterrupt

    result = run_campaign(
        CampaignSpec(), [1, 3, 5, 7, 9, 11, 13], 1, run=quick_run, on_row=interrupt_after_three
    )
    assert result.partial
    assert [r["seed"] for r in result.rows] == sorted(seen) and len(seen) == 3


@pytest.mark.slow
def test_a_dask_local_cluster_gives_the_same_rows_as_the_process_pool() -> None:
    distributed = pytest.importorskip("distributed")
    spec = CampaignSpec()
    local = run_campaign(spec, range(2), 1, process_pool)
    # One single-threaded worker in this process: py_trees' blackboard is process-wide.
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        dask_executor(cluster.scheduler_address) as (factory, workers),
    ):
        assert workers == 1
        remote = run_campaign(spec, range(2), workers, factory)
    assert _table(remote.rows) == _table(local.rows)


def test_an_unreachable_scheduler_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed")
    code = main(["campaign", "tube-routine", "--runs", "1", "--scheduler", "tcp://127.0.0.1:9"])
    assert code == 2
    assert "--scheduler" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["campaign", "tube-routine", "--runs", "0"], "--runs"),
        (["campaign", "tube-routine", "--runs", "2", "--workers", "0"], "--workers"),
        (["campaign", "--runs", "2"], "campaign"),
        (["campaign", "no-such-task", "--runs", "2"], "task"),
        (["campaign", "tube-routine", "--runs", "2", "--band", "/nonexistent.yaml"], "band"),
        (["run", "tube-routine", "--band", "default", "--backend", "ros2"], "--band"),
        (["band", "--draws", "0"], "--draws"),
        (["campaign", "tube-routine", "--runs", "2", "--first-seed", "-1"], "--first-seed"),
        (["campaign", "tube-routine", "--runs", "2", "--max-time", "nan"], "--max-time"),
        (["campaign", "tube-routine", "--runs", "two"], "--runs"),
    ],
)
def test_campaign_usage_errors_exit_2_naming_the_field(
    argv: list[str], field: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    try:  # a bad number ends at the parser (SystemExit 2), the others in the command
        code = main([*argv, "--out", str(tmp_path)] if argv[0] == "campaign" else argv)
    except SystemExit as exc:
        code = exc.code  # type: ignore[assignment]
    assert code == 2
    assert field in capsys.readouterr().err


@pytest.mark.slow
def test_the_cli_campaign_writes_its_folder_and_each_failure_reproduces(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "camp"
    code = main(
        ["campaign", "tube-routine", "--runs", "3", "--workers", "2", "--out", str(out), "--json"]
    )
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary == json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert not summary["partial"] and summary["completed_runs"] == 3
    assert summary["all"]["runs"] == 3 and len(summary["all"]["wilson95"]) == 2
    assert (out / "success_by_parameter.png").stat().st_size > 10_000
    with (out / "runs.csv").open(encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["seed"] for r in rows] == ["0", "1", "2"]
    assert float(rows[0]["axial_stiffness_n"]) > 0
    failed = summary["failed_runs"]
    assert len(failed) == sum(r["outcome"] != "success" for r in rows)
    # The reproduce command reruns the same world to the same outcome.
    for entry in failed[:1]:
        argv = entry["reproduce"].split()[1:]
        assert argv[:2] == ["run", "tube-routine"]
        code = main([*argv, "--json", "--out", str(tmp_path / "again")])
        again = json.loads(capsys.readouterr().out)
        assert code == 1 and again["reasons"] == entry["reasons"]
        assert again["world"]["seed"] == entry["seed"]
        assert again["world"]["values"]["axial_stiffness_n"] == pytest.approx(
            float(rows[entry["seed"]]["axial_stiffness_n"]), rel=1e-5
        )


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.slow
def test_ctrl_c_on_the_command_keeps_the_rows_marks_partial_and_exits_1(tmp_path: Path) -> None:
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "cavs_tasks.cli", "campaign", "tube-routine", "--runs", "60"]
    proc = subprocess.Popen(
        [*cmd, "--workers", "1", "--out", str(out)],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        # A shell that started this suite in the background ignores SIGINT, and the
        # child would inherit that: give it the terminal's default, as Ctrl-C meets it.
        preexec_fn=_default_sigint,
    )
    assert proc.stderr is not None
    # Not a tty: a progress line every 3 runs. Interrupt once the first has arrived.
    deadline = time.monotonic() + 300
    line = proc.stderr.readline()
    while "runs," not in line and time.monotonic() < deadline and line:
        line = proc.stderr.readline()
    assert "runs," in line, "no progress before the deadline"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 1, err
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["partial"] is True
    assert 1 <= summary["completed_runs"] < 60
    with (out / "runs.csv").open(encoding="utf-8") as fh:
        assert len(list(csv.DictReader(fh))) == summary["completed_runs"]
    assert os.path.exists(out / "success_by_parameter.png")
