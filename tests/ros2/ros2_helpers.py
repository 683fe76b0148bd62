"""Shared pieces of the ROS 2 integration tests: isolated domains, sim-node, an observer node.

Every test that talks DDS runs in its own domain: a random ROS_DOMAIN_ID in
120..230 (clear of the 1..101 the conversions tests and the DDS benchmark
draw from, so concurrent runs on this machine do not meet) and
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST. sim-node runs as a subprocess of this
interpreter and is always ended by the fixture that started it.
"""

from __future__ import annotations

import math
import os
import random
import signal
import subprocess
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import yaml

DOMAIN_RANGE = (120, 230)

REPO = Path(__file__).resolve().parents[2]


def isolate_domain(monkeypatch: pytest.MonkeyPatch) -> int:
    """Export a random domain and localhost-only discovery for this test; the domain."""
    domain = random.randint(*DOMAIN_RANGE)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    monkeypatch.delenv("ROS_STATIC_PEERS", raising=False)
    # Set the backend's Fast DDS profile here, so the variables are undone after the test.
    from cavs_tasks.drivers.ros2.profiles import DEFAULT_PROFILE, fastdds_environment

    for key, value in fastdds_environment(DEFAULT_PROFILE).items():
        monkeypatch.setenv(key, value)
    return domain


class WithheldTime:
    """Time the machine withheld from this process since :meth:`start`, s.

    A latency measured on the wall clock includes time in which the process
    could not run at all: a thread waiting on the run queue for a core (the
    kernel's ``schedstat``), or the virtual machine's cores taken by the host
    (``steal`` in ``/proc/stat``, here nonzero). Neither is the code's doing.
    :meth:`seconds` is the larger of the longest run-queue wait of any of the
    process's threads (the run's thread may wait on another that holds the
    GIL) and the host's steal per core. A thread blocked in a call (a lock, a
    socket) is asleep, not waiting to run, and is not counted.
    """

    def __init__(self) -> None:
        self._waits: dict[str, int] = {}
        self._steal = 0

    @staticmethod
    def _run_queue_waits() -> dict[str, int]:
        waits = {}
        for task in Path("/proc/self/task").iterdir():
            try:
                fields = (task / "schedstat").read_text(encoding="ascii").split()
            except OSError:
                continue  # the thread ended
            waits[task.name] = int(fields[1])
        return waits

    @staticmethod
    def _steal_ticks() -> int:
        line = Path("/proc/stat").read_text(encoding="ascii").splitlines()[0]
        return int(line.split()[8])

    def start(self) -> None:
        """Take the readings that :meth:`seconds` counts from."""
        self._waits, self._steal = self._run_queue_waits(), self._steal_ticks()

    def seconds(self) -> float:
        """The time withheld since :meth:`start`, s."""
        now = self._run_queue_waits()
        queued = max(
            ((ns - self._waits.get(tid, 0)) * 1e-9 for tid, ns in now.items()), default=0.0
        )
        ticks = self._steal_ticks() - self._steal
        stolen = ticks / os.sysconf("SC_CLK_TCK") / (os.cpu_count() or 1)
        return max(queued, stolen)


class FaultWatch:
    """How long after an event a run's friction loop reports a fault, on a daemon thread.

    :meth:`mark` starts :class:`WithheldTime` and runs the event (a kill, a dropped
    link); from then on the thread polls ``runner.loop.fault`` every millisecond and
    takes the time and the withheld time when it appears. If 0.45 s pass first, it
    keeps where the run's thread ``run_thread`` (an ident) was: a flake's evidence.
    """

    def __init__(self, runner: Any, run_thread: int) -> None:
        self._runner, self._run_thread = runner, run_thread
        self._withheld = WithheldTime()
        self._done = threading.Event()
        self.marked = math.inf
        """When the event's action returned (monotonic), s; inf before :meth:`mark`."""
        self.fault = math.inf
        """When the fault was seen (monotonic), s; inf if not (yet)."""
        self.withheld_s = 0.0
        """The time the machine withheld from this process from mark to fault, s."""
        self.stack = ""
        """The run thread's stack 0.45 s after the mark, if the fault had not come."""
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()

    @property
    def latency_s(self) -> float:
        """From the mark to the fault, s (inf without either)."""
        return self.fault - self.marked

    def mark(self, action: Callable[[], Any]) -> None:
        """Run ``action`` (the event) and time the fault from its return."""
        self._withheld.start()
        action()
        self.marked = time.monotonic()

    def _watch(self) -> None:
        while not self._done.is_set():
            if self._runner.loop.fault is not None and self.marked < math.inf:
                self.fault = time.monotonic()
                self.withheld_s = self._withheld.seconds()
                return
            late = time.monotonic() - self.marked
            if late > 0.45 and not self.stack:
                frame = sys._current_frames().get(self._run_thread)
                self.stack = f"at {late * 1000:.0f} ms:\n" + "".join(
                    traceback.format_stack(frame) if frame is not None else []
                )
            self._done.wait(0.001)

    def stop(self) -> None:
        """End the thread (after the run)."""
        self._done.set()
        self._thread.join()


def write_config(path: Path, overrides: Mapping[str, Any]) -> Path:
    """A ROS 2 config YAML holding only ``overrides`` (the rest stays the defaults)."""
    path.write_text(yaml.safe_dump(dict(overrides)), encoding="utf-8")
    return path


def wait_for(predicate: Callable[[], bool], timeout_s: float, poll_s: float = 0.005) -> bool:
    """Whether ``predicate()`` held within ``timeout_s`` (polled: DDS runs in other threads)."""
    deadline = time.monotonic() + timeout_s
    event = threading.Event()
    while not predicate():
        if time.monotonic() > deadline:
            return False
        event.wait(poll_s)
    return True


def repo_environment(extra: Mapping[str, str] | None = None) -> dict[str, str]:
    """This process's environment with ``extra`` over it, importing the package from REPO."""
    env = {**os.environ, **(extra or {})}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH")) if p)
    return env


class SimNodeProcess:
    """A running ``python -m cavs_tasks.nodes.sim_node``; its stderr goes to a file.

    ``prefix`` goes before the interpreter (``ip netns exec NAME``: it execs, so the
    process is still sim-node's); ``env`` is set over this process's environment.
    """

    def __init__(
        self,
        args: list[str],
        log: Path,
        prefix: Sequence[str] = (),
        env: Mapping[str, str] | None = None,
    ) -> None:
        self.log = log
        self._log_file = log.open("w", encoding="utf-8")
        self.process = subprocess.Popen(
            [*prefix, sys.executable, "-m", "cavs_tasks.nodes.sim_node", *args],
            stdout=self._log_file,
            stderr=subprocess.STDOUT,
            env=repo_environment(env),
            cwd=REPO,
        )

    @property
    def pid(self) -> int:
        return self.process.pid

    def kill(self) -> None:
        """SIGKILL: a crash, with no goodbye on DDS."""
        self.process.kill()

    def terminate(self, sig: int = signal.SIGTERM, timeout_s: float = 10.0) -> int:
        """Send ``sig`` and wait for the exit code (killing it if it does not end)."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._log_file.close()
        return self.process.returncode

    def wait_running(self, timeout_s: float = 120.0) -> None:
        """Wait until sim-node steps and publishes (its log says so); imports come first.

        A loaded machine took over 10 s to import and start it, which a client's start-up
        timeout must not have to cover.
        """
        assert wait_for(
            lambda: "sim-node running" in self.output() or self.process.poll() is not None,
            timeout_s,
            poll_s=0.05,
        ), f"sim-node did not start within {timeout_s:g} s"
        assert self.process.poll() is None, self.output()

    def output(self) -> str:
        if not self._log_file.closed:
            self._log_file.flush()
        return self.log.read_text(encoding="utf-8")


@contextmanager
def sim_node(
    tmp_path: Path,
    *args: str,
    prefix: Sequence[str] = (),
    env: Mapping[str, str] | None = None,
) -> Iterator[SimNodeProcess]:
    """sim-node with ``args``, always ended afterwards (SIGTERM, then SIGKILL).

    ``prefix`` and ``env``: as for :class:`SimNodeProcess`.
    """
    log = tmp_path / f"sim_node_{random.getrandbits(32):08x}.log"
    node = SimNodeProcess(list(args), log, prefix, env)
    try:
        node.wait_running()
        yield node
    finally:
        node.terminate()


def clean_zombie_shared_memory() -> None:
    """Remove the Fast DDS shared-memory files of dead processes (a SIGKILLed sim-node's).

    ``fastdds shm clean`` (shipped with the Fast DDS wheel) leaves segments in use alone.
    """
    tool = Path(sys.executable).parent / "fastdds"
    if tool.exists():
        subprocess.run([str(tool), "shm", "clean"], capture_output=True, timeout=60, check=False)


class Recorder:
    """Messages of one topic with their arrival time (monotonic), from a callback."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.messages: list[tuple[float, Any]] = []
        self.subscription: Any = None

    def __call__(self, msg: Any) -> None:
        with self.lock:
            self.messages.append((time.monotonic(), msg))

    def since(self, t: float) -> list[Any]:
        with self.lock:
            return [m for arrived, m in self.messages if arrived >= t]

    def all(self) -> list[Any]:
        with self.lock:
            return [m for _, m in self.messages]


@contextmanager
def observer(name: str = "cavs_test_observer") -> Iterator[Any]:
    """Another node, in its own context and executor thread (a RosSession), for the test."""
    from cavs_tasks.drivers.ros2.node import RosSession

    session = RosSession(f"{name}_{random.getrandbits(24):06x}")
    try:
        yield session
    finally:
        session.close()


def record(session: Any, msg_type: Any, topic: str, depth: int = 200, qos: Any = None) -> Recorder:
    """Record every message of ``topic`` (reliable, keep-last ``depth``; or ``qos``)."""
    from cavs_tasks.drivers.ros2.qos import qos_profile

    recorder = Recorder()
    recorder.subscription = session.node.create_subscription(
        msg_type, topic, recorder, qos if qos is not None else qos_profile("reliable", depth)
    )
    return recorder


def call_trigger(session: Any, service: str, timeout_s: float = 5.0) -> Any:
    """Call a std_srvs/Trigger service from ``session``'s node; the response."""
    from std_srvs.srv import Trigger

    client = session.node.create_client(Trigger, service)
    assert client.wait_for_service(timeout_sec=timeout_s), f"{service} is not offered"
    future = client.call_async(Trigger.Request())
    assert wait_for(future.done, timeout_s), f"{service} did not answer"
    return future.result()


class FakeRobot:
    """Where a robot would be: publishes arm joints, finger joints and the TCP pose at 50 Hz.

    The joints are published in reverse order among extra joints, so readers must go by
    name. With ``follow``, it plays a trajectory controller that jumps straight to the last
    point of each JointTrajectory it receives (and a Cartesian controller that jumps to each
    target).
    """

    PERIOD_S = 0.02

    def __init__(
        self,
        session: Any,
        config: Any,
        joints: Any,
        fingers: Mapping[Any, float],
        follow: bool = False,
    ) -> None:
        from geometry_msgs.msg import PoseStamped
        from sensor_msgs.msg import JointState
        from trajectory_msgs.msg import JointTrajectory

        from cavs_tasks.drivers.ros2.qos import qos_profile
        from cavs_tasks.kinematics import forward_pose

        self.config = config
        self.lock = threading.Lock()
        self.joints = [float(v) for v in joints]
        self.fingers = dict(fingers)
        self.tcp = forward_pose(self.joints, tool_z_m=config.arm.tool_z_m)
        self.publishing = True
        node = session.node
        qos = qos_profile("reliable")
        t = config.topics
        self._joint_pub = node.create_publisher(JointState, t.joint_states, qos)
        self._finger_pub = node.create_publisher(JointState, t.finger_states, qos)
        self._tcp_pub = node.create_publisher(PoseStamped, t.tcp_pose, qos)
        if follow:
            node.create_subscription(JointTrajectory, t.joint_trajectory, self._follow, qos)
            node.create_subscription(PoseStamped, t.cartesian_target, self._target, qos)
        node.create_timer(self.PERIOD_S, self._publish)

    def _follow(self, msg: Any) -> None:
        names = list(msg.joint_names)
        last = msg.points[-1].positions
        with self.lock:
            self.joints = [float(last[names.index(n)]) for n in self.config.arm.joint_names]

    def _target(self, msg: Any) -> None:
        from cavs_tasks.drivers.ros2.conversions import pose_from_msg

        with self.lock:
            self.tcp = pose_from_msg(msg.pose)

    def _publish(self) -> None:
        from cavs_tasks.drivers.ros2.conversions import joint_state_to_msg, pose_stamped_to_msg

        with self.lock:
            if not self.publishing:
                return
            arm = dict(zip(self.config.arm.joint_names, self.joints, strict=True))
            fingers = {self.config.gripper.joint_names[f]: v for f, v in self.fingers.items()}
            tcp = self.tcp
        stamp = time.time()
        shuffled = {"extra_joint": 0.5, **dict(reversed(list(arm.items())))}
        self._joint_pub.publish(joint_state_to_msg(shuffled, stamp))
        self._finger_pub.publish(joint_state_to_msg({"other": 1.0, **fingers}, stamp))
        self._tcp_pub.publish(pose_stamped_to_msg(tcp, stamp, self.config.base_frame))
