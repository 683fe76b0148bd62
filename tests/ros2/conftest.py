"""Fixtures for tests that use real rclpy over DDS, each in its own domain.

Every context gets a random ROS_DOMAIN_ID in 1..101 and localhost-only discovery
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), so parallel runs on one machine do not
see each other. rclpy is imported inside the fixtures: collecting this folder
without the ros2 extra does not fail (the test modules skip themselves).
"""

from __future__ import annotations

import random
import time
import uuid
from collections.abc import Callable, Iterator
from typing import Any

import pytest


@pytest.fixture
def ros_domain_id(monkeypatch: pytest.MonkeyPatch) -> int:
    """A random domain id, exported with localhost-only discovery for this test."""
    domain = random.randint(1, 101)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return domain


@pytest.fixture
def ros_context(ros_domain_id: int) -> Iterator[Any]:
    """A fresh, initialised rclpy Context in the test's own domain; shut down afterwards."""
    rclpy = pytest.importorskip("rclpy")
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain_id)
    try:
        yield context
    finally:
        context.try_shutdown()


@pytest.fixture
def ros_node(ros_context: Any) -> Iterator[Any]:
    """A node in :func:`ros_context`, destroyed afterwards."""
    from rclpy.node import Node

    node = Node(f"cavs_test_{uuid.uuid4().hex[:8]}", context=ros_context)
    try:
        yield node
    finally:
        node.destroy_node()


@pytest.fixture
def spin_until(ros_context: Any, ros_node: Any) -> Iterator[Callable[..., bool]]:
    """``spin_until(predicate, timeout_s=10.0)``: spin the node until ``predicate()`` holds.

    Returns whether it held before the deadline. Spinning waits on DDS events
    with a short timeout; it never sleeps.
    """
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(ros_node)

    def spin(predicate: Callable[[], bool], timeout_s: float = 10.0) -> bool:
        deadline = time.monotonic() + timeout_s
        while not predicate():
            if time.monotonic() > deadline:
                return False
            executor.spin_once(timeout_sec=0.05)
        return True

    try:
        yield spin
    finally:
        executor.shutdown(timeout_sec=1.0)
