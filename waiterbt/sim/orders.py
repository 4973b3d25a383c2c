"""Table service in the simulator: the orders placed, the glasses loaded at the bar, the drinks
handed over at the tables, and the figures (``docs/serving.md#table-service``).

The simulator draws the run's orders from the world and the seed exactly as the robot's
order system does (:class:`~waiterbt.world.orders.OrderBook`), and judges what the tree asks:

- a :class:`~waiterbt.world.events.Load` at the bar (the robot's rim within
  :data:`~waiterbt.sim.serving.BAR_REACH_M` of the object named ``bar``) puts that many
  filled glasses on the tray (as many as there are empty places);
- a :class:`~waiterbt.world.events.HandOver` at a table (the robot's rim within
  :data:`TABLE_REACH_M` of the table's outline) of orders placed and not yet delivered, with
  their drinks on the tray, hands them over: the glasses leave the tray
  (:meth:`~waiterbt.sim.serving.Serving.hand_over`), each with the peak slosh it felt from
  its loading, and the orders are delivered at that time. Anything else is refused.

An order's **order-to-table time** runs from when it was placed to the hand-over of its
drinks. An order not delivered by the end of the run is *censored* there: its time is at
least the run's end minus its placing, and the Kaplan-Meier estimate
(:func:`waiterbt.core.survival.kaplan_meier`) counts it so instead of dropping it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from waiterbt.core.survival import kaplan_meier
from waiterbt.sim.serving import Serving
from waiterbt.world.events import Delivered, HandOver, Loaded, Refused, WorldEvent
from waiterbt.world.orders import Order, OrderBook, OrderSource

#: a hand-over counts when the robot's rim is at most this far from the table's outline (m):
#: navigate's default gap (0.45 m) plus the odometry's drift on the way
TABLE_REACH_M = 0.6
#: the orders placed at least this long before the end of a run are "due": a robot that
#: keeps up delivers each of them (``orders_due``, ``orders_due_delivered``; s)
DUE_S = 120.0


class TableService:
    """The orders of one run and what became of them."""

    def __init__(self, orders: Sequence[OrderSource], tables: Sequence[str], seed: int):
        self.book = OrderBook(orders, tables, seed)
        #: order id -> when its drinks were handed over (s)
        self.handed: dict[str, float] = {}
        self.drinks_delivered = 0
        self.loaded = 0
        #: the peak slosh ratio of each glass handed over, and the margin it was kept within
        self.glass_peaks: list[tuple[float, float]] = []

    def load(self, serving: Serving, glasses: int, at_bar: bool) -> WorldEvent:
        """Put ``glasses`` glasses on the tray if the robot is at the bar."""
        if not at_bar:
            return Refused("load away from the bar")
        added = serving.load(glasses)
        self.loaded += added
        return Loaded(added)

    def hand_over(
        self, serving: Serving, request: HandOver, t_s: float, at_table: bool
    ) -> WorldEvent:
        """Hand ``request.table`` its drinks, if the robot is there and has them."""
        if not at_table:
            return Refused(f"not at {request.table}")
        placed = {o.id: o for o in self.book.placed(t_s)}
        orders: list[Order] = []
        for oid in request.orders:
            order = placed.get(oid)
            if order is None or oid in self.handed or order.table != request.table:
                return Refused(f"no such order {oid} waiting at {request.table}")
            orders.append(order)
        drinks = sum(o.drinks for o in orders)
        if drinks != request.drinks or serving.glasses is not None and serving.glasses < drinks:
            return Refused(f"{drinks} drinks not on the tray")
        for peak in serving.hand_over(drinks):
            self.glass_peaks.append((peak, request.margin))
        for order in orders:
            self.handed[order.id] = t_s
        self.drinks_delivered += drinks
        return Delivered(request.table, len(orders), drinks)

    def metrics(self, t_s: float) -> dict[str, Any]:
        """The table-service fields of the summary at ``t_s`` (``docs/serving.md``)."""
        placed = self.book.placed(t_s)
        hours = t_s / 3600.0
        durations = [self.handed.get(o.id, t_s) - o.at_s for o in placed]
        observed = [o.id in self.handed for o in placed]
        curve = kaplan_meier(durations, observed)
        due = [o for o in placed if o.at_s <= t_s - DUE_S]
        peaks = [p for p, _ in self.glass_peaks]
        delivered = sum(observed)
        return {
            "orders": len(placed),
            "orders_delivered": delivered,
            "drinks_delivered": self.drinks_delivered,
            "orders_due": len(due),
            "orders_due_delivered": sum(o.id in self.handed for o in due),
            "order_to_table_p50_s": _q(curve.quantile(0.5)),
            "order_to_table_p95_s": _q(curve.quantile(0.95)),
            "orders_per_hour": round(delivered / hours, 6) if hours > 0 else None,
            "delivered_glass_slosh_max": round(max(peaks), 6) if peaks else None,
            "delivered_glasses_in_margin": all(p <= m for p, m in self.glass_peaks),
            "order_log": [
                [round(o.at_s, 3), o.table, o.drinks, _q(self.handed.get(o.id))] for o in placed
            ],
        }


def _q(value: float | None) -> float | None:
    return None if value is None else round(value, 3)
