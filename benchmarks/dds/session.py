"""One rclpy node with an executor spinning in its own thread, torn down however it ends.

Fast DDS removes its shared-memory files when the participant is destroyed, so
the teardown runs on normal exit and on SIGINT alike.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


@contextmanager
def spinning_node(name: str) -> Iterator[Node]:
    """Init rclpy, create ``name``, spin it on a SingleThreadedExecutor thread; undo on exit."""
    # SIGINT and SIGTERM raise KeyboardInterrupt, so the teardown below runs, even in a
    # child started with SIGINT ignored (as background jobs are). rclpy's handler is off.
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.default_int_handler)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node(name)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        yield node
    finally:
        executor.shutdown(timeout_sec=1.0)
        spinner.join(timeout=2.0)
        node.destroy_node()  # type: ignore[no-untyped-call]
        rclpy.try_shutdown()  # type: ignore[attr-defined]
