"""Fast DDS XML profiles shipped with cavs_tasks, and the environment that selects them.

rmw_fastrtps reads its XML profile file and its switches from the environment when
the first participant of a process is created (the first node after
``rclpy.init``), so apply :func:`fastdds_environment` before that. For a cell on two
hosts, :func:`two_hosts_environment` adds the interface, the peers and the discovery
range that ``two_hosts.xml`` needs. Importing this module does not import rclpy.
"""

from __future__ import annotations

import ipaddress
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

from cavs_tasks.errors import ConfigError

__all__ = [
    "DEFAULT_PROFILE",
    "INTERFACE_VARIABLE",
    "PROFILES_DIR",
    "TWO_HOSTS_PROFILE",
    "check_two_hosts_environment",
    "fastdds_environment",
    "profile_names",
    "profile_path",
    "two_hosts_environment",
]

#: The folder holding the shipped ``*.xml`` profiles.
PROFILES_DIR = Path(__file__).resolve().parent

#: The profile the ROS 2 backend selects unless configured otherwise: shared memory only, for
#: nodes on one host, unfragmented, with a segment large enough for 640x480 bgr8 frames (see
#: the README's figures). ``large_data`` adds TCP for nodes on other hosts; its XML says why it
#: is not the default (a teardown hang of Fast DDS 2.14.5's TCP transport, issue 9).
#: ``two_hosts`` (below) is the cell on two hosts over UDP, without that hang.
DEFAULT_PROFILE = "local_shm"

#: The profile for a cell on two hosts: UDPv4 on one named interface, discovery with named
#: peers only (see its XML and the README's "Two hosts").
TWO_HOSTS_PROFILE = "two_hosts"

#: The variable ``two_hosts.xml`` reads the cell's network interface name from.
INTERFACE_VARIABLE = "CAVS_DDS_INTERFACE"

#: A Linux interface name: 1 to 15 characters (IFNAMSIZ - 1), no white space or slash.
_INTERFACE_NAME = re.compile(r"[^\s/]{1,15}")


def profile_names() -> tuple[str, ...]:
    """The names (file stems) of the shipped profiles, sorted."""
    return tuple(sorted(p.stem for p in PROFILES_DIR.glob("*.xml")))


def profile_path(name: str = DEFAULT_PROFILE) -> Path:
    """The absolute path of the shipped profile ``name``.

    Raises:
        ConfigError: If no shipped profile has that name (the message lists them).
    """
    path = PROFILES_DIR / f"{name}.xml"
    if not path.is_file():
        raise ConfigError("fastdds_profile", f"one of {list(profile_names())}", name)
    return path


def fastdds_environment(name: str = DEFAULT_PROFILE) -> dict[str, str]:
    """The environment variables that make rmw_fastrtps (Jazzy) use profile ``name``.

    ``FASTRTPS_DEFAULT_PROFILES_FILE`` loads the file, whose default participant
    profile sets the transports; ``RMW_IMPLEMENTATION`` pins Fast DDS. QoS stays
    as set in code.

    Raises:
        ConfigError: If no shipped profile has that name.
    """
    return {
        "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
        "FASTRTPS_DEFAULT_PROFILES_FILE": str(profile_path(name)),
    }


def two_hosts_environment(
    interface: str, address: str, peers: Sequence[str], domain_id: int
) -> dict[str, str]:
    """The environment of a process on one host of a two-host cell (``two_hosts.xml``).

    Args:
        interface: This host's network interface on the cell's link (e.g. ``eth1``).
        address: This host's IPv4 address on that interface. It leads
            ``ROS_STATIC_PEERS``: the profile announces to no one else, so this is how
            nodes on the same host find each other.
        peers: The other host's IPv4 addresses on that link.
        domain_id: The cell's ROS domain, in [0, 232] (``ROS_DOMAIN_ID``).

    Raises:
        ConfigError: For a malformed interface name, a peer or address that is not an
            IPv4 address, or a domain out of range (the field is named).
    """
    if not 0 <= domain_id <= 232:
        raise ConfigError("ROS_DOMAIN_ID", "an integer in [0, 232]", domain_id)
    env = {
        **fastdds_environment(TWO_HOSTS_PROFILE),
        INTERFACE_VARIABLE: interface,
        "ROS_STATIC_PEERS": ";".join([address, *peers]),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
        "ROS_DOMAIN_ID": str(domain_id),
    }
    check_two_hosts_environment(env)
    return env


def check_two_hosts_environment(environ: Mapping[str, str]) -> None:
    """Refuse an environment that selects ``two_hosts.xml`` but leaves it unable to discover.

    Without these, Fast DDS would start a participant that reaches nobody, silently:
    the interface variable names the cell's interface; ``ROS_STATIC_PEERS`` lists IPv4
    addresses, this host's and the other's (the profile announces to no one else); and the
    discovery range is ``SUBNET`` (or unset, Jazzy's default), the only range in which
    rmw_fastrtps both discovers and adds those peers. An environment selecting another
    profile, or none, passes unchecked.

    Raises:
        ConfigError: Naming the variable at fault.
    """
    selected = environ.get("FASTRTPS_DEFAULT_PROFILES_FILE") or environ.get(
        "FASTDDS_DEFAULT_PROFILES_FILE"
    )
    if selected is None or Path(selected).resolve() != profile_path(TWO_HOSTS_PROFILE):
        return
    interface = environ.get(INTERFACE_VARIABLE, "")
    if not _INTERFACE_NAME.fullmatch(interface):
        raise ConfigError(INTERFACE_VARIABLE, "the cell's network interface name", interface)
    peers = [p for p in environ.get("ROS_STATIC_PEERS", "").split(";") if p]
    if not peers:
        raise ConfigError("ROS_STATIC_PEERS", "the cell's IPv4 addresses, ';'-separated", "")
    for peer in peers:
        try:
            ipaddress.IPv4Address(peer)
        except ValueError:
            raise ConfigError("ROS_STATIC_PEERS", "IPv4 addresses", peer) from None
    discovery = environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")
    if environ.get("ROS_LOCALHOST_ONLY") == "1":  # the deprecated switch wins: LOCALHOST
        raise ConfigError("ROS_LOCALHOST_ONLY", "unset or 0 with two_hosts.xml", "1")
    if discovery not in ("", "SUBNET"):
        raise ConfigError(
            "ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET or unset with two_hosts.xml", discovery
        )
