"""A recorder of a run: a per-frame CSV trace, status transitions, a JSON summary, a Fig. 11 plot.

Every camera frame the friction loop steps on is recorded (the loop calls
:meth:`Recorder.record_frame`): its stamp, the finger, the active step (the
running child of the root at the last tick), r_img, the classified mode, the
target mode, whether the convergence rule is met, the finger's position at
the frame's capture and the position commanded on it. After every tree tick
the recorder notes every node whose status changed. At the end it writes the
run folder:

- ``trace.csv``: one row per camera frame per finger, so eq. (12)'s
  frame-by-frame limit cycle is in it (a 10 Hz tick would alias it);
- ``transitions.csv``: one row per status change of a node;
- ``summary.json``: the outcome and its reasons;
- ``r_img.png``: both fingers' r_img at every frame with the desired mode and
  the steps shaded, in the manner of Fig. 11;
- ``run.mcap`` and ``top_view.mp4`` when it carries a
  :class:`~cavs_tasks.recording.stream.RunRecording` (``stream``), which it calls
  after every friction-loop step and tree tick.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import py_trees
from py_trees.common import Status

from cavs_tasks.drivers.base import FrictionLoop
from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, ModeThresholds
from cavs_tasks.runtime.friction_loop import FrameRecord, FrictionModeLoop

if TYPE_CHECKING:
    from cavs_tasks.recording.stream import RunRecording

__all__ = ["FrameRow", "Recorder", "active_step"]

TRACE_FIELDS = (
    "t",
    "stamp",
    "finger",
    "step",
    "r_img",
    "mode",
    "target",
    "converged",
    "finger_m",
    "command_m",
    "saturated",
    "overload_warning",
)


def active_step(root: py_trees.behaviour.Behaviour) -> str:
    """The name of the root's child that is running (or last ran), or the root's own name."""
    for child in getattr(root, "children", ()):
        if child.status is py_trees.common.Status.RUNNING:
            return str(child.name)
    return str(root.name)


@dataclass(frozen=True)
class FrameRow:
    """One camera frame of one finger, with the step that was running."""

    frame: FrameRecord
    step: str
    mode: str
    """The mode classified from the frame's r_img."""

    def as_dict(self) -> dict[str, Any]:
        """The row as CSV fields (see ``TRACE_FIELDS``)."""
        f = self.frame
        return {
            "t": f"{f.t:.4f}",
            "stamp": f"{f.stamp:.4f}",
            "finger": f.finger.value,
            "step": self.step,
            "r_img": f"{f.r_img:.4f}",
            "mode": self.mode,
            "target": f.target.value if f.target else "",
            "converged": int(f.converged),
            "finger_m": f"{f.position_m:.6f}",
            "command_m": "" if math.isnan(f.command_m) else f"{f.command_m:.6f}",
            "saturated": int(f.saturated),
            "overload_warning": int(f.overload_warning),
        }


@dataclass
class Recorder:
    """Records a run frame by frame and tick by tick, and writes its folder.

    Args:
        friction: The friction loop; a :class:`FrictionModeLoop` reports every
            frame it steps on to :meth:`record_frame`.
        thresholds: The mode thresholds that classify each frame's r_img.
        stream: Writes ``run.mcap`` / ``top_view.mp4`` as the run goes, if given.
    """

    friction: FrictionLoop
    thresholds: ModeThresholds = DEFAULT_THRESHOLDS
    stream: RunRecording | None = None
    frames: list[FrameRow] = field(default_factory=list)
    transitions: list[tuple[float, str, str, str]] = field(default_factory=list)
    _nodes: list[py_trees.behaviour.Behaviour] = field(default_factory=list)
    _last: list[Status] = field(default_factory=list)
    _step: str = ""

    def __post_init__(self) -> None:
        if isinstance(self.friction, FrictionModeLoop):
            self.friction.on_frame = self.record_frame

    def record_frame(self, frame: FrameRecord) -> None:
        """Record one frame the loop stepped on."""
        mode = self.thresholds.classify(frame.r_img).value
        self.frames.append(FrameRow(frame, self._step, mode))

    def after_step(self, t: float) -> None:
        """Record what the friction loop's step at time ``t`` (s) brought (``stream`` only)."""
        if self.stream is not None:
            self.stream.on_step(t)

    def after_tick(self, t: float, tick: int, root: py_trees.behaviour.Behaviour) -> None:
        """Record the status changes after tick number ``tick`` at time ``t``, s.

        The tree's nodes are listed once, at the first tick (a tree keeps its
        shape while it runs); each tick compares their statuses with the last.
        """
        if not self._nodes:
            self._nodes = list(root.iterate())
            self._last = [Status.INVALID] * len(self._nodes)
        last = self._last
        for i, node in enumerate(self._nodes):
            status = node.status
            if status is not last[i]:
                self.transitions.append((t, str(node.name), last[i].value, status.value))
                last[i] = status
        self._step = active_step(root)
        if self.stream is not None:
            self.stream.on_tick(t, tick, root, self._step)

    def write(self, run_dir: Path, summary: Mapping[str, Any]) -> None:
        """Write trace.csv, transitions.csv and summary.json; end the MCAP.

        The run's figure is drawn apart, from :attr:`frames`, by
        :func:`cavs_tasks.plots.run.plot_r_img` (``run --plot``).
        """
        run_dir.mkdir(parents=True, exist_ok=True)
        with (run_dir / "trace.csv").open("w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=TRACE_FIELDS)
            writer.writeheader()
            for row in self.frames:
                writer.writerow(row.as_dict())
        with (run_dir / "transitions.csv").open("w", newline="", encoding="utf-8") as fh:
            writer2 = csv.writer(fh)
            writer2.writerow(("t", "node", "from", "to"))
            for t, name, old, new in self.transitions:
                writer2.writerow((f"{t:.4f}", name, old, new))
        (run_dir / "summary.json").write_text(
            json.dumps(summary, indent=2, sort_keys=True) + "\n", encoding="utf-8"
        )
        if self.stream is not None:
            self.stream.finish(summary)
