"""Named QoS profiles, chosen by a config string.

Every topic of the ROS 2 backend keeps only the newest sample (keep-last,
depth 1 by default): the friction loop acts on the latest frame, and an older
one is never worth waiting for. The names:

- ``sensor_data``: best effort, volatile. Fast DDS drops a whole large frame
  when one of its fragments is lost, so measure delivery before using it for
  images (``benchmarks/bench_dds_frames.py``).
- ``reliable``: reliable, volatile. Lost fragments are resent; with keep-last
  a slow reader still only ever gets the newest sample.
- ``transient_local``: reliable and transient local, so a late subscriber gets
  the last sample at once. For latched state, such as the friction-mode topics.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from cavs_tasks.errors import ConfigError

__all__ = ["QOS_PROFILE_NAMES", "qos_profile"]

_POLICIES: dict[str, tuple[ReliabilityPolicy, DurabilityPolicy]] = {
    "sensor_data": (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE),
    "reliable": (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
    "transient_local": (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
}

#: The valid profile names, in the order listed in error messages.
QOS_PROFILE_NAMES: tuple[str, ...] = tuple(_POLICIES)


def qos_profile(name: str, depth: int = 1) -> QoSProfile:
    """The keep-last QoS profile called ``name``.

    Args:
        name: One of :data:`QOS_PROFILE_NAMES`.
        depth: History depth, samples (1 keeps only the newest).

    Returns:
        A new profile; changing it does not change later calls.

    Raises:
        ConfigError: If the name is unknown (the message lists the valid names)
            or the depth is not a positive integer.
    """
    policies = _POLICIES.get(name)
    if policies is None:
        raise ConfigError("qos", f"one of {list(QOS_PROFILE_NAMES)}", name)
    if isinstance(depth, bool) or not isinstance(depth, int) or depth < 1:
        raise ConfigError("qos.depth", "a positive integer number of samples", depth)
    reliability, durability = policies
    # rclpy's QoSProfile.__init__ takes **kwargs and is not annotated.
    return QoSProfile(  # type: ignore[no-untyped-call]
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=reliability,
        durability=durability,
    )
