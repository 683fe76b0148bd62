"""A participant for the discovery tests: ``python two_hosts_probe.py NAME``, one per process.

It opens a :class:`~cavs_tasks.drivers.ros2.node.RosSession` named NAME (the domain, the
discovery range and the Fast DDS profile come from the environment, as for any node of
this package), publishes NAME on ``/cavs_probe`` every 0.1 s, and prints, as one JSON
line, ``{"name": NAME, "heard": [...]}`` each time it hears a new name there. It ends when
its standard input closes.
"""

from __future__ import annotations

import json
import sys
import threading

from std_msgs.msg import String

from cavs_tasks.drivers.ros2.node import RosSession
from cavs_tasks.drivers.ros2.qos import qos_profile

TOPIC = "/cavs_probe"
PERIOD_S = 0.1


def main(name: str) -> None:
    session = RosSession(name)
    heard: set[str] = set()
    lock = threading.Lock()

    def report() -> None:
        print(json.dumps({"name": name, "heard": sorted(heard)}), flush=True)

    def on_message(msg: String) -> None:
        with lock:
            if msg.data != name and msg.data not in heard:
                heard.add(msg.data)
                report()

    node = session.node
    qos = qos_profile("reliable")
    node.create_subscription(String, TOPIC, session.guard("probe", on_message), qos)
    publisher = node.create_publisher(String, TOPIC, qos)
    node.create_timer(PERIOD_S, lambda: publisher.publish(String(data=name)))
    with lock:
        report()  # started: heard nobody yet
    sys.stdin.read()
    session.close()


if __name__ == "__main__":
    main(sys.argv[1])
