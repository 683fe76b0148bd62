"""cavs-tasks run --manual on the simulator: a person at a terminal, --operator auto, refusals.

The terminal tests drive the real command through a pseudo-terminal (``os.openpty``),
as a person at a keyboard would, each bounded in time.
"""

from __future__ import annotations

import fcntl
import io
import json
import os
import re
import select
import signal
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest

from cavs_tasks.cli import StdinOperator, main
from cavs_tasks.errors import DriverError

ROOT = Path(__file__).resolve().parents[1]
PROMPT = re.compile(rb"^>>> ", re.M)
BOUND_S = 60.0  # far above the 4-6 s these take, so a hang fails instead of blocking


class Terminal:
    """``cavs-tasks`` run in a pseudo-terminal: its output read, keys sent."""

    def __init__(self, args: list[str]) -> None:
        master, slave = os.openpty()

        def controlling_terminal() -> None:  # so that ^C is the terminal's SIGINT
            os.setsid()
            fcntl.ioctl(0, termios.TIOCSCTTY, 0)
            # Started as from a shell that ran it in the background (as CI may): SIGINT
            # ignored, which survives exec. The CLI must make ^C work at its prompts anyway.
            signal.signal(signal.SIGINT, signal.SIG_IGN)

        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "cavs_tasks.cli", *args],
            stdin=slave,
            stdout=slave,
            stderr=slave,
            preexec_fn=controlling_terminal,
            env=env,
            cwd=ROOT,
        )
        os.close(slave)
        self.master = master
        self.out = b""
        self.t0 = time.monotonic()

    def read(self, timeout: float = 0.1) -> bool:
        """Read what is there; False once the terminal is closed."""
        ready, _, _ = select.select([self.master], [], [], timeout)
        if not ready:
            return True
        try:
            chunk = os.read(self.master, 65536)
        except OSError:  # the child closed the terminal
            return False
        self.out += chunk
        return bool(chunk)

    def wait_for(self, pattern: re.Pattern[bytes], count: int = 1) -> None:
        while len(pattern.findall(self.out)) < count:
            assert time.monotonic() - self.t0 < BOUND_S, self.out.decode(errors="replace")[-3000:]
            assert self.proc.poll() is None or self.read(), self.out.decode(errors="replace")
            self.read()

    def send(self, keys: bytes) -> None:
        os.write(self.master, keys)

    def finish(self) -> int:
        while self.read() and time.monotonic() - self.t0 < BOUND_S:
            if self.proc.poll() is not None and not self.read(0.05):
                break
        try:
            return self.proc.wait(timeout=max(1.0, BOUND_S - (time.monotonic() - self.t0)))
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
            os.close(self.master)


def test_the_manual_routine_succeeds_with_enter_pressed_at_each_prompt(tmp_path: Path) -> None:
    term = Terminal(["run", "tube-routine", "--manual", "--no-mcap", "--out", str(tmp_path)])
    for n in range(1, 10):
        term.wait_for(PROMPT, n)
        term.send(b"\n")
    code = term.finish()
    text = term.out.decode(errors="replace")
    assert code == 0, text[-3000:]
    assert len(PROMPT.findall(term.out)) == 9
    assert "press Enter and the simulated person moves the arm there" in text
    assert "Move the gripper to pregrasp, then confirm [target (0.479, -0.071, 0.060) m:" in text
    summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert summary["outcome"] == "success"
    assert summary["operator_wait_s"] > 0.0  # the person's waits, not the robot's time


def test_ctrl_c_at_a_prompt_stops_safely_writes_the_run_folder_and_exits_1(
    tmp_path: Path,
) -> None:
    term = Terminal(["run", "tube-routine", "--manual", "--no-mcap", "--out", str(tmp_path)])
    term.wait_for(PROMPT)
    asked = time.monotonic()
    time.sleep(0.3)  # at the prompt, waiting at wall pace
    term.send(b"\x03")
    code = term.finish()
    waited_wall = time.monotonic() - asked
    assert code == 1, term.out.decode(errors="replace")[-3000:]
    summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert summary["stopped"] == "interrupted (Ctrl-C)"
    # the simulated clock ran at wall pace while the prompt waited (free, about 100x)
    assert 0.25 <= summary["operator_wait_s"] <= waited_wall
    assert summary["active_step"] == "Grasp"
    assert (tmp_path / "trace.csv").exists() and (tmp_path / "transitions.csv").exists()


def test_manual_without_a_terminal_exits_2_at_once(tmp_path: Path) -> None:
    t0 = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "cavs_tasks.cli", "run", "tube-routine", "--manual"],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        cwd=tmp_path,
        timeout=BOUND_S,
    )
    assert done.returncode == 2
    assert time.monotonic() - t0 < 20.0  # refused before any run: no wait for a time limit
    assert (
        "--manual: expected a terminal on standard input to confirm each operator step with "
        "Enter, or --operator auto, got 'standard input that is not a terminal'" in done.stderr
    )
    assert not list(tmp_path.iterdir())  # no run folder


def test_operator_auto_runs_the_manual_routine_without_a_terminal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    args = ["run", "tube-routine", "--manual", "--operator", "auto", "--json", "--no-mcap"]
    assert main([*args, "--out", str(tmp_path)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "success"
    assert summary["operator_wait_s"] == 0.0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--operator", "auto"], "--operator: expected --manual as well"),
        (["--operator-timeout", "5"], "--operator-timeout: expected --manual as well"),
        (["--manual", "--backend", "mujoco"], "--manual: expected the sim or ros2 backend"),
        (
            ["--operator", "auto", "--backend", "ros2"],
            "--operator: expected --manual as well",
        ),
    ],
)
def test_operator_options_are_refused_where_they_cannot_work(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "tube-routine", *args]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    ("option", "value"), [("--operator", "robot"), ("--operator-timeout", "0")]
)
def test_bad_operator_values_are_refused_by_the_parser(
    option: str, value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exit_:
        main(["run", "tube-routine", "--manual", option, value])
    assert exit_.value.code == 2
    assert option in capsys.readouterr().err


def _pipe() -> tuple[io.TextIOWrapper, int]:
    read, write = os.pipe()
    return os.fdopen(read, "r"), write


def test_the_terminal_operator_confirms_on_enter_alone(
    capsys: pytest.CaptureFixture[str],
) -> None:
    stream, keys = _pipe()
    operator = StdinOperator("press Enter", stream)
    assert not operator.confirmed()  # nothing asked
    operator.request("Move the gripper to grasp")
    assert capsys.readouterr().out == "\n>>> Move the gripper to grasp -- press Enter\n"
    assert not operator.confirmed()  # nothing typed
    os.write(keys, b"\n")
    assert operator.confirmed()
    assert operator.pending == ""
    os.close(keys)
    stream.close()


def test_bad_input_at_a_prompt_is_named_and_the_prompt_waits_on(
    capsys: pytest.CaptureFixture[str],
) -> None:
    stream, keys = _pipe()
    operator = StdinOperator("press Enter", stream)
    operator.request("Move the gripper to grasp")
    capsys.readouterr()
    os.write(keys, b"yes\n")
    assert not operator.confirmed()
    out = capsys.readouterr().out
    assert "operator input: expected Enter alone (an empty line), got 'yes'; still waiting" in out
    assert "... still waiting: Move the gripper to grasp -- press Enter" in out
    os.write(keys, b"\n")
    assert operator.confirmed()
    os.close(keys)
    stream.close()


def test_a_closed_terminal_fails_the_step_instead_of_waiting_in_silence() -> None:
    stream, keys = _pipe()
    operator = StdinOperator("press Enter", stream)
    operator.request("Move the gripper to grasp")
    os.close(keys)  # end of input
    with pytest.raises(DriverError, match=r"stdin: expected a terminal .*, got 'end of input'"):
        operator.confirmed()
    stream.close()
