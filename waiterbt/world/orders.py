"""Orders of table service: who orders how many drinks at which table, and when
(``docs/serving.md#table-service``).

A world file may list ``orders:`` -- fixed ones, ``{at: 30 s, table: t4, drinks: 2}``, and
random streams, ``{stream: {rate: 40 /h, tables: [t1, t2, t3], drinks: [1, 3]}}`` (Poisson
arrivals: exponential gaps of mean ``1 / rate``, each order's table drawn uniformly from
``tables`` -- every table of the room when the stream names none -- and its drinks uniformly
from the whole numbers ``drinks: [low, high]``, or exactly ``drinks: N``).

The orders are part of the map, like the tables they name: the robot's order system (here,
:class:`OrderBook`) and the simulator's judge of the deliveries draw the same orders from
the world and the run's seed. Each stream draws from its own generator,
``SeedSequence(seed, spawn_key=(ORDERS_STREAM, i))`` for the i-th entry of ``orders:``,
apart from every other stream of the seed (the simulator's, the sampler's), so adding
orders to a world moves no guest, no IR reading and no drink taken. The draws are made one
order at a time, as far ahead as asked, so the orders up to a time never depend on how far
ahead anyone looked.

Parsing (:func:`parse_orders`) reports every problem at its line and column: an unknown
kind of entry, an unknown table, a rate out of its bounds, drinks out of order;
:func:`check_orders_fit` reports an order of more drinks than the robot's tray holds (the
tray is the robot's, so it is checked where the robot and the world meet: a mission's
check and the simulator's start).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from waiterbt.core.errors import Diagnostics, Mark
from waiterbt.core.params import Param, Reader, did_you_mean
from waiterbt.core.yamlio import MarkedList, MarkedMap
from waiterbt.world.shapes import Shape

#: keeps the orders' draws apart from every other stream of a seed
ORDERS_STREAM = 0x6F72646572
#: the most drinks one order may ask for (the largest tray is checked against the robot)
MAX_DRINKS = 24
#: the highest rate of a stream: one order a second (per hour)
MAX_RATE_PER_H = 3600.0
#: a stream's default tables: every solid named like a table (``table 3``, ``t3``)
TABLE_NAME = re.compile(r"^(table\b|t\d+$)")

_FIXED = [
    Param("at", "float", "s", doc="when the order is placed", min=0.0, max=86400.0),
    Param("table", "str", doc="the table that orders (an object's name)"),
    Param("drinks", "int", doc="how many drinks", min=1, max=MAX_DRINKS),
]
_STREAM = [
    Param(
        "rate",
        "float",
        "/h",
        doc="orders per hour (Poisson arrivals)",
        min=0.0,
        exclusive_min=True,
        max=MAX_RATE_PER_H,
    ),
    Param("tables", "list", None, (), "tables that order (default: every table)"),
    Param("start", "float", "s", 0.0, "first possible order", min=0.0, max=86400.0),
]
_DRINKS = Param("drinks", "int", min=1, max=MAX_DRINKS)
_TABLE = Param("table", "str")


@dataclass(frozen=True)
class FixedOrder:
    """One order placed at ``at_s`` for ``table``."""

    at_s: float
    table: str
    drinks: int
    mark: Mark = Mark("<orders>")  # where its drinks are written


@dataclass(frozen=True)
class OrderStream:
    """Random orders: Poisson arrivals at ``rate_per_s`` from ``start_s``."""

    rate_per_s: float
    tables: tuple[str, ...]  # empty: every table of the room
    drinks: tuple[int, int]
    start_s: float = 0.0
    mark: Mark = Mark("<orders>")  # where its drinks are written


OrderSource = FixedOrder | OrderStream


@dataclass(frozen=True)
class Order:
    """An order: ``id`` (``"2.5"``: the 6th of the 3rd entry), when, which table, drinks."""

    id: str
    at_s: float
    table: str
    drinks: int


def table_names(solids: Sequence[Shape]) -> list[str]:
    """The tables a stream without ``tables`` draws from: every solid named like a table."""
    return [o.name for o in solids if o.solid and TABLE_NAME.match(o.name)]


# --- the file format ----------------------------------------------------------------------------
def parse_orders(
    reader: Reader, raw: Any, mark: Mark, places: Sequence[str] | None
) -> tuple[OrderSource, ...]:
    """The ``orders:`` list; every problem goes to ``reader``.

    ``places`` are the names of the room's solids (a table must be one of them); None: the
    room is generated per seed, and a stream must leave ``tables`` out (every table).
    """
    if raw is None:
        return ()
    if not isinstance(raw, MarkedList):
        reader.error(mark, "'orders' must be a list of orders and streams")
        return ()
    out: list[OrderSource] = []
    for item, item_mark in zip(raw, raw.item_marks):
        if isinstance(item, MarkedMap) and list(item) == ["stream"]:
            stream = _stream(reader, item["stream"], item.value_mark("stream"), places)
            if stream is not None:
                out.append(stream)
            continue
        if not isinstance(item, MarkedMap):
            reader.error(
                item_mark,
                "each order is a mapping like '{at: 30 s, table: t4, drinks: 2}'"
                " or '{stream: {rate: 40 /h}}'",
            )
            continue
        values = reader.params(item, _FIXED, item_mark, "an order")
        if values is None:
            continue
        if places is None:
            reader.error(
                item.value_mark("table"),
                "a generated room names its tables per seed: only streams without"
                " 'tables' go with 'generate'",
                "write the room out with 'waiterbt world generate -o FILE' to name its tables",
            )
            continue
        if _known(reader, values["table"], item.value_mark("table"), places):
            out.append(
                FixedOrder(
                    values["at"], values["table"], values["drinks"], item.value_mark("drinks")
                )
            )
    return tuple(out)


def _stream(
    reader: Reader, raw: Any, mark: Mark, places: Sequence[str] | None
) -> OrderStream | None:
    values = reader.params(raw, _STREAM, mark, "'stream'", extra_keys=("drinks",))
    if values is None or not isinstance(raw, MarkedMap):
        return None
    drinks_mark = raw.value_mark("drinks") if "drinks" in raw else mark
    drinks = _drinks(reader, raw.get("drinks", 1), drinks_mark)
    tables: list[str] = []
    if "tables" in raw:
        given, tables_mark = raw["tables"], raw.value_mark("tables")
        if places is None:
            reader.error(
                tables_mark,
                "a generated room names its tables per seed: leave 'tables' out (every table)",
            )
            return None
        if not given:
            reader.error(tables_mark, "'tables' names no table", "leave it out for every table")
            return None
        marks = given.item_marks if isinstance(given, MarkedList) else [tables_mark] * len(given)
        for i, (name, m) in enumerate(zip(given, marks)):
            checked = reader.value(name, _TABLE, m, f"'tables'[{i}]")
            if checked is not None and _known(reader, checked, m, places):
                tables.append(checked)
        if len(tables) != len(given):
            return None
    elif places is not None and not [p for p in places if TABLE_NAME.match(p)]:
        reader.error(mark, "the room has no table for the stream", "name its tables in 'tables'")
        return None
    if drinks is None:
        return None
    rate_per_s = values["rate"] / 3600.0  # declared in /h
    return OrderStream(rate_per_s, tuple(tables), drinks, values["start"], drinks_mark)


def _drinks(reader: Reader, raw: Any, mark: Mark) -> tuple[int, int] | None:
    """``N`` or ``[low, high]`` (whole numbers, 1..MAX_DRINKS, low <= high)."""
    if not isinstance(raw, list):
        n = reader.value(raw, _DRINKS, mark, "'drinks'")
        return None if n is None else (n, n)
    if len(raw) != 2:
        reader.error(mark, f"'drinks' must be N or [low, high], not a list of {len(raw)}")
        return None
    marks = raw.item_marks if isinstance(raw, MarkedList) else [mark, mark]
    lo = reader.value(raw[0], _DRINKS, marks[0], "'drinks'[0]")
    hi = reader.value(raw[1], _DRINKS, marks[1], "'drinks'[1]")
    if lo is None or hi is None:
        return None
    if hi < lo:
        reader.error(marks[1], f"'drinks' [{lo}, {hi}]: the high end is below the low end")
        return None
    return (lo, hi)


def _known(reader: Reader, name: str, mark: Mark, places: Sequence[str]) -> bool:
    if name in places:
        return True
    hint = did_you_mean(name, places) or (
        "the room's places: " + ", ".join(places) if places else "the room has no named object"
    )
    reader.error(mark, f"unknown table '{name}'", hint)
    return False


def check_orders_fit(
    orders: Sequence[OrderSource], glasses: int | None, diags: Diagnostics
) -> None:
    """Every order must fit on the robot's tray (``glasses`` places; None: no tray, no limit)."""
    if glasses is None:
        return
    for source in orders:
        most = source.drinks if isinstance(source, FixedOrder) else source.drinks[1]
        if most > glasses:
            diags.error(
                source.mark,
                f"an order of {most} drinks does not fit on the robot's tray of {glasses} glasses",
                "split it into smaller orders",
            )


# --- the orders of a run ------------------------------------------------------------------------
class _Draws:
    """One stream's orders, drawn one at a time from its own generator."""

    def __init__(self, stream: OrderStream, tables: Sequence[str], seed: int, index: int):
        key = (ORDERS_STREAM, index)
        self.rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=key))
        self.stream = stream
        self.tables = tuple(stream.tables) or tuple(tables)
        self.index = index
        self.t = stream.start_s
        self.k = 0
        self.next = self._draw()

    def _draw(self) -> Order | None:
        if not self.tables:
            return None
        rng, s = self.rng, self.stream
        self.t += float(rng.exponential(1.0 / s.rate_per_s))
        table = self.tables[int(rng.integers(len(self.tables)))]
        lo, hi = s.drinks
        drinks = int(rng.integers(lo, hi + 1))
        order = Order(f"{self.index}.{self.k}", self.t, table, drinks)
        self.k += 1
        return order

    def until(self, t_s: float) -> list[Order]:
        out = []
        while self.next is not None and self.next.at_s <= t_s:
            out.append(self.next)
            self.next = self._draw()
        return out


class OrderBook:
    """The orders of one run, in the order they are placed: the world's ``orders`` (its
    streams drawing from ``tables`` when they name none) with ``seed``.

    :meth:`placed` gives every order placed up to a time (a fixed order at its ``at``, a
    stream's as drawn); the same orders, tables and seed always give the same orders.
    """

    def __init__(self, orders: Sequence[OrderSource], tables: Sequence[str], seed: int):
        self._orders: list[Order] = []
        self._draws: list[_Draws] = []
        self._horizon = -math.inf
        fixed: list[Order] = []
        for i, source in enumerate(orders):
            if isinstance(source, FixedOrder):
                fixed.append(Order(f"{i}.0", source.at_s, source.table, source.drinks))
            else:
                self._draws.append(_Draws(source, tables, seed, i))
        self._fixed = sorted(fixed, key=lambda o: o.at_s)

    def placed(self, t_s: float) -> list[Order]:
        """Every order placed at or before ``t_s``, oldest first (ties: the file's order)."""
        if t_s > self._horizon:
            new = [o for o in self._fixed if self._horizon < o.at_s <= t_s]
            for draws in self._draws:
                new += draws.until(t_s)
            self._orders += sorted(new, key=_key)
            self._horizon = t_s
            return list(self._orders)
        return [o for o in self._orders if o.at_s <= t_s]


def _key(order: Order) -> tuple[float, int, int]:
    entry, k = order.id.split(".")
    return (order.at_s, int(entry), int(k))
