"""Fast DDS XML profiles shipped with cavs_tasks, and the environment that selects them.

rmw_fastrtps reads its XML profile file and its switches from the environment when
the first participant of a process is created (the first node after
``rclpy.init``), so apply :func:`fastdds_environment` before that. Importing this
module does not import rclpy.
"""

from __future__ import annotations

from pathlib import Path

from cavs_tasks.errors import ConfigError

__all__ = [
    "DEFAULT_PROFILE",
    "PROFILES_DIR",
    "fastdds_environment",
    "profile_names",
    "profile_path",
]

#: The folder holding the shipped ``*.xml`` profiles.
PROFILES_DIR = Path(__file__).resolve().parent

#: The profile the ROS 2 backend selects unless configured otherwise: shared memory only, for
#: nodes on one host, unfragmented, with a segment large enough for 640x480 bgr8 frames (see
#: the README's figures). ``large_data`` adds TCP for nodes on other hosts; its XML says why it
#: is not the default (a teardown hang of Fast DDS 2.14.5's TCP transport, issue 9).
DEFAULT_PROFILE = "local_shm"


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
