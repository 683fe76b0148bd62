"""``cavs-tasks inspect RUN``: a run's summary and plots from its ``run.mcap`` alone.

It reads the file with the ``mcap`` reader and the ``mcap-ros2-support``
decoder only (no CSV, no summary.json): the summary from the
``cavs_tasks.summary`` metadata, and the Fig. 11 plot re-drawn from the
r_img, target and tree-state topics, one row per tree tick as the run's own
``r_img.png``. A file that is truncated, is not MCAP, or is not a cavs_tasks
run gets a :class:`~cavs_tasks.errors.CavsError` saying which.
"""

from __future__ import annotations

import bisect
import json
import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cavs_tasks.drivers.base import FINGERS
from cavs_tasks.errors import CavsError
from cavs_tasks.recording import FOXGLOVE_LAYOUT
from cavs_tasks.recording.stream import MCAP_NAME, TOPICS, topic

__all__ = ["RunFromMcap", "inspect_run", "read_run"]

SUMMARY_METADATA = "cavs_tasks.summary"


@dataclass
class _Series:
    """A topic's values in time order: times (s) and values."""

    t: list[float] = field(default_factory=list)
    v: list[Any] = field(default_factory=list)

    def at(self, t: float, default: Any) -> Any:
        """The newest value at or before ``t``, else ``default``."""
        i = bisect.bisect_right(self.t, t + 1e-9) - 1
        return self.v[i] if i >= 0 else default

    def before(self, t: float, default: Any) -> Any:
        """The newest value strictly before ``t``, else ``default``."""
        i = bisect.bisect_left(self.t, t - 1e-9) - 1
        return self.v[i] if i >= 0 else default


@dataclass
class RunFromMcap:
    """What ``inspect`` reads back: the summary, each topic's message count, the frame rows."""

    summary: dict[str, Any]
    counts: dict[str, int]
    rows: list[Any]


def _mcap_path(run: Path) -> Path:
    path = run / MCAP_NAME if run.is_dir() else run
    if not path.is_file():
        raise CavsError("RUN", f"a run folder holding {MCAP_NAME}, or an MCAP file", str(run))
    return path


def read_run(run: Path) -> RunFromMcap:
    """Read a run back from its ``run.mcap`` (``run`` is the folder or the file).

    Raises:
        CavsError: If the file is missing, truncated, not MCAP, or not a
            cavs_tasks run (no summary metadata, no tree-state topic).
    """
    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from cavs_tasks.model.modes import DEFAULT_THRESHOLDS, FrictionMode
    from cavs_tasks.runtime.friction_loop import FrameRecord
    from cavs_tasks.runtime.recorder import FrameRow

    path = _mcap_path(run)
    wanted = {topic("tree_state"), topic("finger_states")}
    for f in FINGERS:
        wanted |= {topic(k, f) for k in ("r_img", "target_mode", "friction_mode")}
    series: dict[str, _Series] = {}
    counts: Counter[str] = Counter()
    summary: dict[str, Any] | None = None
    try:
        with path.open("rb") as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            if reader.get_summary() is None:
                raise CavsError(
                    str(path),
                    "a complete MCAP file (with its summary section)",
                    None,
                    show_got=False,
                    detail="the file is truncated: was the run cut short?",
                )
            info = reader.get_summary()
            assert info is not None
            stats = info.statistics.channel_message_counts if info.statistics else {}
            for cid, channel in info.channels.items():
                counts[channel.topic] += stats.get(cid, 0)
            for meta in reader.iter_metadata():
                if meta.name == SUMMARY_METADATA:
                    summary = json.loads(meta.metadata["json"])
            ours = reader.get_header().profile == "ros2" and topic("tree_state") in counts
            if summary is None or not ours:
                raise CavsError(
                    str(path),
                    "a cavs_tasks run (its summary metadata and tree-state topic, profile ros2)",
                    sorted(counts) or "no topics",
                )
            decoded_messages = reader.iter_decoded_messages(
                topics=sorted(wanted & set(counts)), log_time_order=True
            )
            for _, channel, message, decoded in decoded_messages:
                s = series.setdefault(channel.topic, _Series())
                s.t.append(message.log_time / 1e9)
                s.v.append(decoded)
    except CavsError:
        raise
    except (McapError, ValueError, KeyError, OSError, EOFError) as exc:
        raise CavsError(
            str(path),
            "an MCAP file written by cavs-tasks run",
            None,
            show_got=False,
            detail=f"{type(exc).__name__}: {exc}",
        ) from None
    assert summary is not None
    empty = _Series()
    ticks = series[topic("tree_state")]
    fingers_js = series.get(topic("finger_states"), empty)
    rows = []
    # One row per frame the loop measured: the r_img topics are logged at the frames'
    # stamps; the step is the one the last tree tick before the frame left running.
    for i, f in enumerate(FINGERS):
        r_img = series.get(topic("r_img", f), empty)
        targets = series.get(topic("target_mode", f), empty)
        for t, msg in zip(r_img.t, r_img.v, strict=True):
            tick = ticks.before(t, None)
            target = targets.before(t, None)
            js = fingers_js.at(t, None)
            record = FrameRecord(
                t=t,
                stamp=t,
                finger=f,
                r_img=float(msg.data),
                target=FrictionMode(target.data) if target is not None and target.data else None,
                converged=False,
                position_m=float(js.position[i]) if js is not None else math.nan,
                command_m=math.nan,
                saturated=False,
                overload_warning=False,
            )
            step = json.loads(tick.data)["step"] if tick is not None else ""
            rows.append(FrameRow(record, step, DEFAULT_THRESHOLDS.classify(record.r_img).value))
    rows.sort(key=lambda row: (row.frame.stamp, FINGERS.index(row.frame.finger)))
    return RunFromMcap(summary, dict(counts), rows)


def inspect_run(run: Path, out: Path | None = None) -> str:
    """Read ``run``'s MCAP, re-draw its ``r_img.png`` into ``out``, and describe it.

    Args:
        run: A run folder or its ``run.mcap``.
        out: Folder for the re-drawn plot (default: beside the MCAP).

    Returns:
        The text to print: outcome, reasons, times, the topics and their counts.

    Raises:
        CavsError: As :func:`read_run`.
    """
    from cavs_tasks.plots.run import plot_r_img

    path = _mcap_path(run)
    data = read_run(path)
    folder = out or path.parent
    folder.mkdir(parents=True, exist_ok=True)
    plot = folder / "r_img.png"
    if data.rows:
        plot_r_img(data.rows, plot)
    s = data.summary
    lines = [
        f"{str(s.get('outcome', '?')).upper()}: {s.get('task', '?')} on {s.get('backend', '?')}, "
        f"{s.get('sim_time_s', math.nan):.1f} s run time, {s.get('wall_time_s', math.nan):.2f} s "
        f"wall, {s.get('frames', 0)} frames, {s.get('ticks', 0)} ticks",
    ]
    lines += [f"  - {reason}" for reason in s.get("reasons", [])]
    referee = s.get("referee")
    if referee is not None:
        lines.append(f"referee: wrap {referee.get('wrap_deg', math.nan)} deg")
        lines += [f"  t = {e['t']:7.3f} s  {e['text']}" for e in referee.get("events", [])]
    known = {v.format(finger=f.value) for v in TOPICS.values() for f in FINGERS}
    lines.append("topics:")
    lines += [
        f"  {name:<44} {n:6d}" + ("" if name in known else "  (not a cavs_tasks topic)")
        for name, n in sorted(data.counts.items())
    ]
    lines.append(f"re-drawn from {path.name}: {plot}" if data.rows else "no frames to plot")
    lines.append(f"Foxglove layout for this file: {FOXGLOVE_LAYOUT}")
    return "\n".join(lines)
