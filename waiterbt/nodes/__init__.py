"""The leaf nodes missions are made of, one module per node type.

To add a node type: write its module here (a :class:`~waiterbt.nodes.base.Leaf` subclass
with ``TYPE``, ``PARAMS``, ``SUMMARY`` and a docstring) and list its class in ``LEAVES``.
"""

from waiterbt.nodes.accelerate import Accelerate
from waiterbt.nodes.cruise import Cruise
from waiterbt.nodes.dock import Decelerate, Dock
from waiterbt.nodes.estop_guard import EstopGuard
from waiterbt.nodes.guest_ahead import GuestAhead
from waiterbt.nodes.move import Move
from waiterbt.nodes.navigate import Navigate
from waiterbt.nodes.random_direction import RandomDirection
from waiterbt.nodes.seek_guest import SeekGuest
from waiterbt.nodes.serve import Serve
from waiterbt.nodes.tables import Deliver, Load, NextOrders
from waiterbt.nodes.tray import Restock, TrayEmpty
from waiterbt.nodes.wait import Wait

#: Every leaf node type, in the order ``waiterbt nodes`` lists them.
LEAVES: tuple[type, ...] = (
    RandomDirection,
    Accelerate,
    Cruise,
    Dock,
    Decelerate,
    Serve,
    Move,
    EstopGuard,
    Wait,
    Navigate,
    TrayEmpty,
    Restock,
    SeekGuest,
    GuestAhead,
    NextOrders,
    Load,
    Deliver,
)

__all__ = ["LEAVES"]
