"""The runner: one clock drives the backend, the friction-mode loop and the tree.

The friction loop steps at the camera rate and the tree ticks at its own rate,
both on the backend's clock (sim time on the simulator, ROS time on the
robot), so a simulated run is deterministic.

Safe stop: on a tree FAILURE, a loop fault (stale frames, overload, a refused
finger command), a stop requested through the backend, a time-out or Ctrl-C,
the arm stops at once and the fingers hold their last position. The runner
never opens the fingers on a fault.

On the simulator the outcome is the referee's verdict, not the tree's: a tree
that returns SUCCESS while the referee fails the task is a failure, and the
summary says so.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import py_trees
from py_trees.common import Status

from cavs_tasks.behaviours.operator import (
    OPERATOR_TOLERANCE,
    OperatorStep,
    check_operator_timeout,
    check_operator_tolerance,
)
from cavs_tasks.drivers.base import Arm, Operator, OperatorTargets, Robot
from cavs_tasks.runtime.friction_loop import FrictionModeLoop
from cavs_tasks.runtime.recorder import Recorder, active_step
from cavs_tasks.task.plan import Planner
from cavs_tasks.task.verdict import Verdict

__all__ = ["Backend", "RunResult", "RunSettings", "Runner", "WallPaced"]


class Backend(Protocol):
    """What the runner needs of a backend besides its :class:`Robot`."""

    @property
    def robot(self) -> Robot:
        """The robot bundle."""
        ...

    def advance_to(self, t: float) -> None:
        """Let time pass until the robot's clock reads ``t`` (sim: step; robot: wait).

        A robot backend may return earlier, when a new camera frame arrives;
        the runner then steps the friction loop at once.
        """
        ...

    def verdict(self) -> Verdict | None:
        """The referee's verdict (simulator), or None where there is no referee."""
        ...

    def stop_requested(self) -> str | None:
        """Why the run was asked from outside to stop (e.g. a ROS 2 service), or None.

        The runner asks after every wait; a request stops the arm and holds the
        fingers, as a fault does.
        """
        ...


@runtime_checkable
class WallPaced(Protocol):
    """A backend on its own clock (a simulator) that can let it run at wall pace.

    While an operator step waits for a person, the runner asks for wall pace:
    the robot's time then passes as the person's does, and the friction loop
    holds as it would on the robot. A robot's backend is on wall time already
    and does not implement this.
    """

    def pace_to_wall(self, on: bool) -> None:
        """From now on, let the clock run no faster than the wall (``on``), or freely."""
        ...


@dataclass(frozen=True)
class RunSettings:
    """How a run is paced and bounded.

    Args:
        tree_rate_hz: Tree tick rate, Hz. Not in the paper; 10 Hz is ample for
            motions of tens of mm/s and keeps the tick cost low.
        max_time_s: Give up (safe stop, failure) after this much of the
            robot's time, s: clock time less the time operator steps spent
            waiting for the person's confirmation (Sec. V-C's operator mode).
        settle_s: Clock time to let pass after the tree ends, before the
            referee judges, s.
        loop_oversample: How many times per camera period the friction loop
            looks for a new frame. It acts only on new frames, so looking
            more often costs little and shortens the wait between a frame's
            arrival and its finger command to at most one look's period. On
            the simulator frames come exactly on the loop's beat (1 is
            enough); on the robot they come on their own schedule.
        operator_timeout_s: How long an operator step waits for the
            person's confirmation before it fails with that reason, s on the
            robot's clock (wall seconds: a simulator runs at wall pace while
            a step waits); None waits for ever (Ctrl-C still stops the run).
            Not in the paper; none by default, since a person may take as
            long as they need.
        operator_tolerance: How close the TCP must be to an operator step's
            target, (m, rad), for a person's confirmation to pass on the
            robot (the distance gate; see :data:`OPERATOR_TOLERANCE`).

    Raises:
        ConfigError: For an operator timeout that is not None or a positive
            finite number, or a tolerance that is not two positive numbers.
    """

    tree_rate_hz: float = 10.0
    max_time_s: float = 600.0
    settle_s: float = 0.5
    loop_oversample: int = 1
    operator_timeout_s: float | None = None
    operator_tolerance: tuple[float, float] = OPERATOR_TOLERANCE

    def __post_init__(self) -> None:
        check_operator_timeout(self.operator_timeout_s, "RunSettings.operator_timeout_s")
        check_operator_tolerance(self.operator_tolerance, "RunSettings.operator_tolerance")


@dataclass
class RunResult:
    """The outcome of a run."""

    outcome: str
    reasons: list[str]
    sim_time_s: float
    wall_time_s: float
    frames: int
    ticks: int
    tree_status: str
    stopped: str = ""
    verdict: Verdict | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The JSON summary: outcome, reasons, sim_time_s, wall_time_s, frames and more."""
        out: dict[str, Any] = {
            "outcome": self.outcome,
            "reasons": list(self.reasons),
            "sim_time_s": round(self.sim_time_s, 4),
            "wall_time_s": round(self.wall_time_s, 4),
            "frames": self.frames,
            "ticks": self.ticks,
            "tree_status": self.tree_status,
            "stopped": self.stopped,
        }
        if self.verdict is not None:
            out["referee"] = {
                "success": self.verdict.success,
                "reasons": list(self.verdict.reasons),
                "wrap_deg": round(self.verdict.wrap_deg, 1),
                "refused_commands": self.verdict.refused_commands,
                "events": [
                    {"t": round(e.t, 3), "kind": e.kind, "text": e.text}
                    for e in self.verdict.events
                ],
            }
        out.update(self.extra)
        return out


class Runner:
    """Runs one tree on one backend.

    Args:
        root: The tree's root behaviour (not yet set up).
        backend: The simulator or the robot.
        loop: The friction-mode loop over the backend's robot.
        planner: The scene's planner, handed to the motions.
        operator: Who confirms OperatorSteps (None if the tree has none).
        settings: Rates and bounds.
        hands: The arm as a simulated person moves it, for the motions of
            operator steps (the simulator's operator mode), or None.
        targets: Where operator steps without hands announce their motions
            (over ROS 2: a topic a simulated person may act on), or None.
        recorder: Records the run, if given.
        on_tick: Called after every tick with (time, tick number, root), for
            live progress.
    """

    def __init__(
        self,
        root: py_trees.behaviour.Behaviour,
        backend: Backend,
        loop: FrictionModeLoop,
        planner: Planner,
        operator: Operator | None = None,
        settings: RunSettings | None = None,
        recorder: Recorder | None = None,
        on_tick: Callable[[float, int, py_trees.behaviour.Behaviour], None] | None = None,
        hands: Arm | None = None,
        targets: OperatorTargets | None = None,
    ) -> None:
        self.root = root
        self.backend = backend
        self.loop = loop
        self.planner = planner
        self.operator = operator
        self.settings = settings or RunSettings()
        self.recorder = recorder
        self.on_tick = on_tick
        self.hands = hands
        self.targets = targets
        self.tree = py_trees.trees.BehaviourTree(root)
        self.operator_steps = [n for n in root.iterate() if isinstance(n, OperatorStep)]
        """The tree's operator steps, whose waits the time limit does not count."""

    def setup(self) -> None:
        """Hand the drivers to every behaviour (py_trees' ``setup(**kwargs)``)."""
        kwargs: dict[str, Any] = {
            "robot": self.backend.robot,
            "friction": self.loop,
            "planner": self.planner,
        }
        if self.operator is not None:
            kwargs["operator"] = self.operator
        if self.operator_steps:
            kwargs["operator_timeout_s"] = self.settings.operator_timeout_s
            kwargs["operator_tolerance"] = self.settings.operator_tolerance
            if self.hands is not None:
                kwargs["hands"] = self.hands
            if self.targets is not None:
                kwargs["operator_targets"] = self.targets
        self.tree.setup(**kwargs)

    def run(self) -> RunResult:
        """Run the tree to completion, a fault, the time limit or Ctrl-C."""
        robot = self.backend.robot
        clock = robot.clock
        wall0 = time.perf_counter()
        t0 = clock.now()
        ctrl_period = 1.0 / (robot.cameras.rate_hz * self.settings.loop_oversample)
        tick_period = 1.0 / self.settings.tree_rate_hz
        next_ctrl, next_tick = t0, t0
        ticks, stopped = 0, ""
        wait = _OperatorWait(self.operator_steps, self.backend, t0)
        # Everything built so far (tree, drivers, middleware) lives for the whole run: keep
        # it out of the collector's full passes, which over ROS 2 took up to 0.18 s (issue 9).
        gc.freeze()
        try:
            while True:
                target = min(next_ctrl, next_tick)
                self.backend.advance_to(target)
                request = self.backend.stop_requested()
                if request is not None:
                    stopped = request
                    break
                now = clock.now()
                # A robot backend may end the wait early, on a new frame: step on it now.
                woken = now + 1e-9 < target
                if woken or now + 1e-9 >= next_ctrl:
                    self.loop.step()
                    if self.recorder is not None:
                        self.recorder.after_step(now)
                    if not woken:
                        next_ctrl += ctrl_period
                    if self.loop.fault is not None:
                        stopped = self.loop.fault.reason
                        break
                if now + 1e-9 >= next_tick:
                    self._tick()
                    ticks += 1
                    next_tick += tick_period
                    if self.recorder is not None:
                        self.recorder.after_tick(now, ticks, self.root)
                    if self.on_tick is not None:
                        self.on_tick(now, ticks, self.root)
                    if self.root.status in (Status.SUCCESS, Status.FAILURE):
                        break
                    wait.after_tick(now)
                if now - t0 - wait.waited(now) > self.settings.max_time_s:
                    stopped = f"time limit of {self.settings.max_time_s:g} s reached"
                    if wait.total_s:
                        stopped += (
                            f" (robot time; {wait.total_s:.1f} s of operator waits not counted)"
                        )
                    break
        except KeyboardInterrupt:
            stopped = "interrupted (Ctrl-C)"
        finally:
            gc.unfreeze()
            wait.end(clock.now())
        if stopped or self.root.status is Status.FAILURE:
            self.safe_stop()
        if not stopped:
            end = clock.now() + self.settings.settle_s
            while clock.now() + 1e-9 < end:  # a wait that ends on a frame is resumed
                self.backend.advance_to(end)
        result = self._result(stopped, ticks, time.perf_counter() - wall0, clock.now() - t0)
        if self.operator_steps:
            result.extra["operator_wait_s"] = round(wait.total_s, 4)
        return result

    def _tick(self) -> None:
        """Tick the tree once.

        py_trees' ``BehaviourTree.tick`` walks every node after the tick for
        its visitors and handlers; with none added (the runner adds none) the
        root is ticked alone, which is the same tick without that walk.
        """
        tree = self.tree
        if tree.visitors or tree.pre_tick_handlers or tree.post_tick_handlers:
            tree.tick()
            return
        self.root.tick_once()
        tree.count += 1

    def safe_stop(self) -> None:
        """Stop the arm at once and hold the fingers where they are; never opens them."""
        robot = self.backend.robot
        robot.arm.stop()
        self.loop.hold()
        if self.root.status is Status.RUNNING:
            self.tree.interrupt()

    def _result(self, stopped: str, ticks: int, wall: float, sim: float) -> RunResult:
        status = self.root.status
        reasons: list[str] = []
        if stopped:
            reasons.append(f"stopped: {stopped}")
        if status is Status.FAILURE:
            failed = _failure_message(self.root)
            reasons.append(f"tree failed: {failed}")
        verdict = self.backend.verdict()
        if verdict is not None:
            reasons.extend(f"referee: {r}" for r in verdict.reasons)
            if status is Status.SUCCESS and not verdict.success:
                reasons.append("the tree returned SUCCESS but the referee failed the task")
            ok = verdict.success and status is Status.SUCCESS and not stopped
        else:
            ok = status is Status.SUCCESS and not stopped
        return RunResult(
            outcome="success" if ok else "failure",
            reasons=reasons,
            sim_time_s=sim,
            wall_time_s=wall,
            frames=self.loop.frames_used,
            ticks=ticks,
            tree_status=status.value,
            stopped=stopped,
            verdict=verdict,
            extra={"active_step": active_step(self.root)},
        )


class _OperatorWait:
    """The time operator steps spend waiting for the person, and the clock's pace meanwhile.

    Decided after every tick (a step starts and stops waiting only in a
    tick): while any step waits, the backend's clock runs at wall pace (if it
    can, :class:`WallPaced`) and the time is not the robot's.
    """

    def __init__(self, steps: list[OperatorStep], backend: Backend, t0: float) -> None:
        self._steps = steps
        self._paced = backend if isinstance(backend, WallPaced) else None
        self._since: float | None = None
        self.total_s = 0.0
        """Time spent waiting in finished waits, s."""

    def after_tick(self, now: float) -> None:
        """Start or end a wait at ``now`` as the steps say."""
        if not self._steps:
            return
        waiting = any(step.awaiting_operator for step in self._steps)
        if waiting == (self._since is not None):
            return
        if not waiting:
            self.end(now)
            return
        self._since = now
        if self._paced is not None:
            self._paced.pace_to_wall(True)

    def waited(self, now: float) -> float:
        """Time spent waiting up to ``now``, s."""
        return self.total_s + (0.0 if self._since is None else now - self._since)

    def end(self, now: float) -> None:
        """End a wait under way at ``now`` (and the wall pace)."""
        if self._since is None:
            return
        self.total_s += now - self._since
        self._since = None
        if self._paced is not None:
            self._paced.pace_to_wall(False)


def _failure_message(root: py_trees.behaviour.Behaviour) -> str:
    """The feedback of the deepest failed node, with its name."""
    failed = [n for n in root.iterate() if n.status is Status.FAILURE]
    if not failed:
        return root.name
    leaf = failed[0]
    for node in failed:
        if not getattr(node, "children", None):
            leaf = node
            break
    message = leaf.feedback_message or "no reason given"
    return f"{leaf.name}: {message}"
