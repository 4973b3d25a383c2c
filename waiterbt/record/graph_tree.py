"""The running tree on the robot's ROS 2 graph: its node transitions, live.

:class:`GraphTreeLog` is a recorder that hands each tick's status changes to a driver that
publishes on a ROS 2 graph (``--driver ros2``, :class:`TreeLogPublisher`), built by the very
code that writes ``/behavior_tree_log`` into a recording (:mod:`waiterbt.record.topics`):
Nav2's ``nav2_msgs/msg/BehaviorTreeLog`` when the driver publishes that type, else the same
fields as JSON in a ``std_msgs/msg/String``. ``waiterbt run`` adds it by itself when the
driver is such a publisher (``docs/ros2.md``); with another driver it does nothing.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from waiterbt.record.topics import behavior_tree_log, behavior_tree_log_json
from waiterbt.runtime.records import TickRecord
from waiterbt.runtime.transitions import tree_nodes
from waiterbt.runtime.view import RunView

NAV2_LOG = "nav2_msgs/msg/BehaviorTreeLog"


@runtime_checkable
class TreeLogPublisher(Protocol):
    """A driver that publishes the tree's transitions on its graph (``drivers/ros2.py``)."""

    #: (topic, ROS 2 type) it publishes them as
    tree_log_topic: tuple[str, str]
    #: the distribution of its nav2_msgs (``humble``: no uid)
    tree_log_distro: str

    def publish_tree_log(self, data: bytes) -> None:
        """One serialized (CDR) message of ``tree_log_topic``'s type."""
        ...

    def graph_time_ns(self) -> int:
        """Now on the graph's clock, ns."""
        ...


def publishes_tree_log(driver_cls: type) -> bool:
    """True if drivers of ``driver_cls`` publish the tree's transitions on their graph."""
    return callable(getattr(driver_cls, "publish_tree_log", None))


class GraphTreeLog:
    """The recorder of the module docstring."""

    wants_transitions = True

    def __init__(self) -> None:
        self.driver: TreeLogPublisher | None = None
        self.names: dict[int, str] = {}
        self.nav2 = False
        self.published = 0

    def open(self, run: RunView) -> None:
        driver = run.driver
        if isinstance(driver, TreeLogPublisher):
            self.driver = driver
            self.nav2 = driver.tree_log_topic[1] == NAV2_LOG
            self.names = {n.uid: n.name for n in tree_nodes(run.tree)}

    def tick(self, run: RunView, record: TickRecord) -> None:
        if self.driver is None or not record.transitions:
            return
        t_ns = self.driver.graph_time_ns()
        if self.nav2:
            distro = self.driver.tree_log_distro
            data = behavior_tree_log(t_ns, record.transitions, self.names, distro)
        else:
            data = behavior_tree_log_json(t_ns, record.transitions, self.names)
        self.driver.publish_tree_log(data)
        self.published += 1

    def close(self, run: RunView) -> None:
        self.driver = None
