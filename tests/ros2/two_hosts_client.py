"""The operator host of the two-host test: a run over ROS 2 whose link is cut at Lift.

``python two_hosts_client.py CONFIG DROP...`` runs the tube routine with
``ros2_runner`` (the domain, the discovery range and the Fast DDS profile come from the
environment). When ``Grasp/Lift`` is running it records the finger positions, runs the
command DROP (which takes the link down) and times the friction loop's fault from
DROP's return (:class:`~ros2_helpers.FaultWatch`). An observer node in this process
records the finger commands and joint trajectories sent; they reach it over this host's
own address, which stays up while the link's far end is down. It prints one JSON line:
the run's result, the times, and what was sent after the drop.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from typing import Any

import py_trees
from ros2_helpers import FaultWatch, observer, record, wait_for
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import JointTrajectory

from cavs_tasks.drivers.base import FINGERS
from cavs_tasks.drivers.ros2.config import load_config
from cavs_tasks.runtime.session import ros2_runner

#: The leaf during which the link is cut: the arm is moving, the fingers grip the tube.
CUT_DURING = "Grasp/Lift"


def _running(root: py_trees.behaviour.Behaviour) -> bool:
    return any(
        n.name == CUT_DURING and n.status is py_trees.common.Status.RUNNING for n in root.iterate()
    )


def main(config_file: str, drop: list[str]) -> None:
    config = load_config(config_file)
    report: dict[str, Any] = {}
    with observer() as peer:
        fingers_sent = record(peer, Float64MultiArray, config.topics.finger_commands, 5000)
        arm_sent = record(peer, JointTrajectory, config.topics.joint_trajectory)

        def cut() -> None:
            subprocess.run(drop, check=True, capture_output=True, timeout=10)

        def on_tick(t: float, tick: int, root: py_trees.behaviour.Behaviour) -> None:
            if "fingers_at_cut" not in report and _running(root):
                report["fingers_at_cut"] = [backend.gripper.positions()[f] for f in FINGERS]
                watch.mark(cut)

        runner, backend = ros2_runner(config_file=config_file, on_tick=on_tick)
        watch = FaultWatch(runner, threading.get_ident())
        try:
            result = runner.run()
            watch.stop()
            report["cut"] = "fingers_at_cut" in report
            if report["cut"]:  # what was sent at the stop may still be on its way here
                wait_for(lambda: bool(fingers_sent.since(watch.marked)), 5.0)
                wait_for(lambda: bool(arm_sent.since(watch.marked)), 5.0)
            status = backend.arm.status()
            report.update(
                outcome=result.outcome,
                stopped=result.stopped,
                reasons=list(result.reasons),
                frames_used=result.frames,
                accepted={f.value: backend.cameras.stats(f).accepted for f in FINGERS},
                sim_time_s=result.sim_time_s,
                latency_s=watch.latency_s,
                withheld_s=watch.withheld_s,
                stack=watch.stack,
                arm_state=status.state.name,
                arm_reason=status.reason,
                joints=[float(v) for v in backend.arm.joint_positions()],
                fingers=[backend.gripper.positions()[f] for f in FINGERS],
                holds=[
                    [float(v) for v in m.points[0].positions]
                    for m in arm_sent.since(watch.marked)
                    if len(m.points) == 1
                ],
                arm_after=len(arm_sent.since(watch.marked)),
                finger_commands=[list(m.data) for m in fingers_sent.since(watch.marked)],
                commands_seen=len(fingers_sent.all()),
            )
        finally:
            backend.close()
    print(json.dumps(report), flush=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
