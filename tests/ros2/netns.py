"""Hosts for tests on one machine: Linux network namespaces joined by veth pairs.

A :class:`Cell` makes each namespace it is asked for and each link between two of
them, and deletes them all in :meth:`Cell.close`. Names carry a random tag, so
concurrent runs never meet. Links are veth pairs created straight inside their
namespaces (never in the machine's own) with link-local addresses, 169.254.N.1 and
169.254.N.2 on a /24, and no other route: traffic stays between the two ends.
Needs root and iproute2's ``ip``; :func:`unavailable` says why not.
"""

from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
from dataclasses import dataclass

from ros2_helpers import wait_for

from cavs_tasks.drivers.ros2.profiles import two_hosts_environment

#: Longest wait for one ``ip`` command, and for a link to come up, s.
IP_TIMEOUT_S = 10.0


def ip(*args: str) -> None:
    """Run ``ip ARGS``; raises ``CalledProcessError`` (with its stderr) if it fails."""
    subprocess.run(["ip", *args], check=True, capture_output=True, timeout=IP_TIMEOUT_S)


def unavailable() -> str | None:
    """Why network namespaces cannot be made here, or None if they can."""
    if shutil.which("ip") is None:
        return "no iproute2 'ip' command"
    if os.geteuid() != 0:
        return "network namespaces need root"
    probe = f"cavs-probe-{random.getrandbits(32):08x}"
    try:
        ip("netns", "add", probe)
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as exc:
        return f"'ip netns add' failed: {getattr(exc, 'stderr', b'').decode().strip()}"
    ip("netns", "delete", probe)
    return None


@dataclass(frozen=True)
class Host:
    """One end of a link: a namespace, its interface on the link, and that address."""

    namespace: str
    interface: str
    address: str

    @property
    def prefix(self) -> list[str]:
        """The command prefix that runs a program in this host's namespace."""
        return ["ip", "netns", "exec", self.namespace]

    def is_up(self) -> bool:
        """Whether this end is up (operational: a participant made earlier finds no address)."""
        shown = subprocess.run(
            ["ip", "-n", self.namespace, "-o", "link", "show", "dev", self.interface],
            capture_output=True, text=True, timeout=IP_TIMEOUT_S,
        ).stdout  # fmt: skip
        return "state UP" in shown

    def cell_environment(self, peer: Host, domain: int) -> dict[str, str]:
        """The environment of a cell node on this host, with ``peer`` its other host."""
        return two_hosts_environment(self.interface, self.address, [peer.address], domain)

    def set_link(self, up: bool) -> list[str]:
        """The command that takes this end of the link up or down (run from anywhere)."""
        return [
            "ip",
            "-n",
            self.namespace,
            "link",
            "set",
            "dev",
            self.interface,
            "up" if up else "down",
        ]


class Cell:
    """Namespaces and links of one test, all deleted by :meth:`close`."""

    def __init__(self) -> None:
        self.tag = f"{random.getrandbits(24):06x}"
        self._namespaces: list[str] = []
        self._links = 0
        self._subnets = random.sample(range(1, 255), 8)  # 169.254.0/24 and .255/24 are reserved

    def namespace(self, role: str) -> str:
        """The namespace of ``role`` (made on first use, with its loopback up)."""
        name = f"cavs-{self.tag}-{role}"
        if name not in self._namespaces:
            ip("netns", "add", name)
            self._namespaces.append(name)
            ip("-n", name, "link", "set", "dev", "lo", "up")
        return name

    def link(self, a: str, b: str) -> tuple[Host, Host]:
        """A veth pair between roles ``a`` and ``b``, both ends up; the two ends."""
        subnet = self._subnets[self._links]
        self._links += 1
        ends = []
        for role, host in ((a, 1), (b, 2)):
            ends.append(
                Host(
                    self.namespace(role),
                    f"cv{self.tag}{self._links}{role[0]}",
                    f"169.254.{subnet}.{host}",
                )
            )
        first, second = ends
        ip(
            "link",
            "add",
            first.interface,
            "netns",
            first.namespace,
            "type",
            "veth",
            "peer",
            "name",
            second.interface,
            "netns",
            second.namespace,
        )
        for end in ends:
            ip("-n", end.namespace, "addr", "add", f"{end.address}/24", "dev", end.interface)
            ip("-n", end.namespace, "link", "set", "dev", end.interface, "up")
        for end in ends:
            assert wait_for(end.is_up, IP_TIMEOUT_S, 0.01), f"{end.interface} did not come up"
        return first, second

    def close(self) -> None:
        """End what still runs in the namespaces (all started by this test), delete them."""
        for name in reversed(self._namespaces):
            pids = subprocess.run(
                ["ip", "netns", "pids", name], capture_output=True, text=True, timeout=10
            ).stdout.split()
            for pid in pids:
                os.kill(int(pid), signal.SIGKILL)
            ip("netns", "delete", name)  # its veth ends go with it
        self._namespaces.clear()
