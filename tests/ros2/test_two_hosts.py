"""The cell on two hosts, over real DDS, each host a Linux network namespace of this machine.

The robot host runs sim-node (the simulated robot with its cameras), the operator host
the tree and the friction loop (``ros2_runner`` in a process of its own,
``two_hosts_client.py``), joined by a veth pair on link-local addresses
(:mod:`netns`). Both use the shipped ``two_hosts.xml`` with a random ROS domain:
UDPv4 on the link's interface only, discovery with the named peer only. The
namespaces are made by each test and always deleted; the tests skip where that is not
possible (not root, no ``ip``).
"""

from __future__ import annotations

import json
import random
import subprocess
import sys
import threading
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np
import pytest

pytest.importorskip("rclpy")

import netns
from netns import Cell, Host
from ros2_helpers import DOMAIN_RANGE, REPO, repo_environment, sim_node, wait_for, write_config

from cavs_tasks.drivers.ros2.profiles import two_hosts_environment

pytestmark = [pytest.mark.ros2, pytest.mark.slow]

_WHY_NOT = netns.unavailable()
if _WHY_NOT is not None:
    pytest.skip(f"two hosts as network namespaces: {_WHY_NOT}", allow_module_level=True)

HERE = Path(__file__).resolve().parent

#: Fast DDS's own transports without shared memory: UDPv4 on every interface, multicast
#: discovery. For participants that are not the cell's (a foreign host, a control); shared
#: memory would join namespaces of one machine where two hosts have none.
_OPEN_UDP_PROFILE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <participant profile_name="open_udp" is_default_profile="true">
    <rtps><builtinTransports>UDPv4</builtinTransports></rtps>
  </participant>
</profiles></dds>
"""


@pytest.fixture
def cell() -> Iterator[Cell]:
    """This test's namespaces and links, deleted afterwards whatever happened."""
    made = Cell()
    try:
        yield made
    finally:
        made.close()


def _domain() -> int:
    return random.randint(*DOMAIN_RANGE)


def open_udp_environment(tmp_path: Path, domain: int, peer: str) -> dict[str, str]:
    """A participant on Fast DDS's UDPv4 defaults that also announces itself to ``peer``."""
    profile = tmp_path / "open_udp.xml"
    profile.write_text(_OPEN_UDP_PROFILE, encoding="utf-8")
    return {
        "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
        "FASTRTPS_DEFAULT_PROFILES_FILE": str(profile),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
        "ROS_STATIC_PEERS": peer,
        "ROS_DOMAIN_ID": str(domain),
    }


class Probe:
    """A ``two_hosts_probe.py`` process in a namespace: the names it has heard so far."""

    def __init__(self, name: str, namespace: str, env: Mapping[str, str]) -> None:
        self.name = name
        self.heard: set[str] = set()
        self.started = threading.Event()
        self.process = subprocess.Popen(
            [
                "ip",
                "netns",
                "exec",
                namespace,
                sys.executable,
                str(HERE / "two_hosts_probe.py"),
                name,
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env=repo_environment(env),
            cwd=REPO,
        )
        self.output: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.process.stdout is not None
        for line in self.process.stdout:
            self.output.append(line)
            if line.startswith("{"):
                self.heard = set(json.loads(line)["heard"])
                self.started.set()

    def end(self) -> None:
        """Close its input (it ends), killing it if it does not within 10 s."""
        stdin: IO[str] | None = self.process.stdin
        if stdin is not None and not stdin.closed:
            stdin.close()
        try:
            self.process.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self._reader.join(timeout=5.0)


@pytest.mark.timeout(120)
def test_the_two_host_profile_discovers_the_named_peer_and_no_one_else(
    cell: Cell, tmp_path: Path
) -> None:
    # robot --link-- operator, and robot --second link-- outside: a third host that can
    # reach the robot host and announces itself there, with Fast DDS's UDP defaults.
    robot, operator = cell.link("robot", "operator")
    robot_side, outside = cell.link("robot", "outside")
    domain = _domain()
    probes = {
        "robot": Probe(
            "robot",
            robot.namespace,
            robot.cell_environment(operator, domain),
        ),
        "operator": Probe(
            "operator",
            operator.namespace,
            operator.cell_environment(robot, domain),
        ),
        # On the operator host, in another domain: the domain is the first filter.
        "other_domain": Probe(
            "other_domain",
            operator.namespace,
            operator.cell_environment(robot, domain + 1),
        ),
        # On the operator host, the cell profile on loopback: another address, not the link.
        "loopback": Probe(
            "loopback",
            operator.namespace,
            two_hosts_environment("lo", "127.0.0.1", [robot.address], domain),
        ),
        "outside": Probe(
            "outside", outside.namespace, open_udp_environment(tmp_path, domain, robot_side.address)
        ),
        # The control: on the robot host, without the cell profile (UDP on every interface).
        "control": Probe(
            "control", robot.namespace, open_udp_environment(tmp_path, domain, operator.address)
        ),
    }
    try:
        assert wait_for(lambda: all(p.started.is_set() for p in probes.values()), 60.0, 0.05), {
            n: "".join(p.output) for n, p in probes.items() if not p.started.is_set()
        }

        def discovered() -> bool:
            return (
                "operator" in probes["robot"].heard
                and "robot" in probes["operator"].heard
                and "outside" in probes["control"].heard  # the outside host reaches this one
                and "control" in probes["outside"].heard
            )

        assert wait_for(discovered, 30.0, 0.05), {n: p.heard for n, p in probes.items()}
        # An observation window, not a synchronization: longer than Fast DDS's participant
        # announcement period (3 s), in which the outside host and the loopback participant
        # keep announcing themselves and the cell's participants must still not hear them.
        window = threading.Event()
        window.wait(3.5)
    finally:
        for probe in probes.values():
            probe.end()
    heard = {n: p.heard for n, p in probes.items()}
    print(f"\nheard: {heard}")
    assert heard["robot"] == {"operator", "control"}, heard  # control: same host, same domain
    assert heard["operator"] == {"robot", "control"}, heard
    assert heard["outside"] == {"control"}, heard
    assert heard["other_domain"] == set(), heard
    assert heard["loopback"] == set(), heard


def run_client(operator: Host, env: Mapping[str, str], config: Path, drop: list[str]) -> Any:
    """``two_hosts_client.py`` on the operator host; its JSON report (it must exit 0)."""
    done = subprocess.run(
        [*operator.prefix, sys.executable, str(HERE / "two_hosts_client.py"), str(config), *drop],
        capture_output=True,
        text=True,
        env=repo_environment(env),
        cwd=REPO,
        timeout=100,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.timeout(150)
def test_a_dropped_link_is_seen_within_half_a_second_and_the_run_holds_safely(
    cell: Cell, tmp_path: Path
) -> None:
    robot, operator = cell.link("robot", "operator")
    domain = _domain()
    config = write_config(tmp_path / "ros.yaml", {"clock": {"use_sim_time": False}})
    robot_env = robot.cell_environment(operator, domain)
    operator_env = operator.cell_environment(robot, domain)
    started = time.monotonic()
    with sim_node(tmp_path, "--config", str(config), prefix=robot.prefix, env=robot_env) as sim:
        # The cable pulled at the robot: the operator host's own address stays up.
        report = run_client(operator, operator_env, config, robot.set_link(up=False))
        assert sim.process.poll() is None  # sim-node runs on, unreachable
    wall = time.monotonic() - started
    assert report["cut"], f"the run ended before Lift: {report['reasons']}"
    latency, withheld = report["latency_s"], report["withheld_s"]
    print(
        f"\ntwo hosts: link down at Lift, stale frames seen {latency * 1000:.0f} ms later, of "
        f"which {withheld * 1000:.0f} ms withheld; {report['frames_used']} frames used in "
        f"{report['sim_time_s']:.1f} s, accepted {report['accepted']}; {wall:.1f} s wall"
    )
    # Over the link before the cut: frames flowed and the loop used them.
    assert report["frames_used"] > 0.5 * 2 * 30.0 * report["sim_time_s"], report
    assert latency - withheld < 0.5, report["stack"]
    assert report["outcome"] == "failure"
    assert report["stopped"].split(" camera stale")[0] in ("left", "right"), report["stopped"]
    assert report["reasons"][0] == f"stopped: {report['stopped']}"
    # The arm got a protective stop: one hold at the measured joints.
    assert report["arm_state"] == "FAILED" and report["arm_reason"] == "protective stop"
    assert report["holds"] and report["arm_after"] == len(report["holds"]), report
    np.testing.assert_allclose(report["holds"][-1], report["joints"], atol=1e-12)
    # The fingers were held where they were, never opened: no state came after the cut.
    at_cut = report["fingers_at_cut"]
    assert report["fingers"] == at_cut
    assert report["finger_commands"], report
    for command in report["finger_commands"]:
        assert all(c <= f + 1e-12 for c, f in zip(command, at_cut, strict=True)), command
    assert report["finger_commands"][-1] == at_cut
