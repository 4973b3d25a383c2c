"""A plain rclpy subscriber for the tests, importing nothing of waiterbt: it writes every
message on one topic of the graph as a JSON line, and the graph's types of that topic.

    python tree_log_listener.py --topic T --type pkg/msg/Type --out FILE [--late]

``FILE`` gets ``{"ready": true}`` once the subscription exists (``--late``: once the node is
on the graph; the subscription is made on SIGUSR1), then one line per message
(a ``std_msgs/msg/String``'s text as it is; a ``nav2_msgs/msg/BehaviorTreeLog`` as its
fields), and on SIGTERM a last line ``{"types": [...]}`` (the publishers' types on the graph).
"""

from __future__ import annotations

import argparse
import importlib
import json
import signal
import sys

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions


def as_line(msg, kind: str) -> str:
    if kind == "std_msgs/msg/String":
        return msg.data
    stamp = {"sec": msg.timestamp.sec, "nanosec": msg.timestamp.nanosec}
    events = [
        {
            "timestamp": {"sec": e.timestamp.sec, "nanosec": e.timestamp.nanosec},
            "node_name": e.node_name,
            "uid": getattr(e, "uid", None),
            "previous_status": e.previous_status,
            "current_status": e.current_status,
        }
        for e in msg.event_log
    ]
    return json.dumps({"timestamp": stamp, "event_log": events})


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--topic", required=True)
    parser.add_argument("--type", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--late", action="store_true", help="subscribe on SIGUSR1")
    args = parser.parse_args()
    package, _, name = args.type.split("/")
    kind = getattr(importlib.import_module(f"{package}.msg"), name)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("tree_log_listener")
    out = open(args.out, "w")  # noqa: SIM115 - closed at the end
    qos = QoSProfile(
        depth=100,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )

    def on_message(msg) -> None:
        out.write(as_line(msg, args.type) + "\n")
        out.flush()

    running = [True]
    subscribe = [not args.late]
    types: set[str] = set()

    def stop(*_: object) -> None:
        running[0] = False

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGUSR1, lambda *_: subscribe.__setitem__(0, True))
    subscribed = False
    if not args.late:
        node.create_subscription(kind, args.topic, on_message, qos)
        subscribed = True
    out.write(json.dumps({"ready": True}) + "\n")
    out.flush()
    while running[0]:
        if subscribe[0] and not subscribed:
            node.create_subscription(kind, args.topic, on_message, qos)
            subscribed = True
        rclpy.spin_once(node, timeout_sec=0.05)
        types |= {i.topic_type for i in node.get_publishers_info_by_topic(args.topic)}
    out.write(json.dumps({"types": sorted(types)}) + "\n")
    out.close()
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(0)


if __name__ == "__main__":
    main()
