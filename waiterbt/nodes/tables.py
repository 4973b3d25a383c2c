"""Table service: ``next_orders``, ``load`` and ``deliver`` (``docs/serving.md#table-service``).

The orders come from the world's ``orders:`` (``waiterbt/world/orders.py``): the robot's
order system draws the run's orders from the map and the seed, as the simulator does. Three
blackboard keys of the run carry the service between the nodes:

- ``orders``: the orders of the current trip (a tuple of
  :class:`~waiterbt.world.orders.Order`), written by ``next_orders``, read by ``load``;
  ``deliver`` removes each order it has handed over;
- ``orders_done``: the ids of the orders handed over (a frozenset), written by ``deliver``;
- ``orders_max_tables``: the ``max_tables`` of the ``next_orders`` that took the trip's
  orders, read by ``load`` (orders placed while the glasses are filled join the trip, from at
  most that many tables).

An order is *waiting* when it has been placed and is not done; an order whose hand-over
failed (its table out of reach) is waiting again, and its glasses stay on the tray, so the
next ``load`` puts on only what is missing.

The stop order (:func:`stop_order`) minimises the sum over the trip's orders of the square
of their order-to-table time (``deliver``'s ``weigh_waits``, the default;
:func:`squared_waits`): what each order has waited already plus the time from now to the
hand-over of its drinks, so that an order that has waited long weighs more. Without
``weigh_waits`` it minimises the sum of the times from now to the hand-overs -- the
order-to-table times less what the orders had already waited, which no order of stops
changes: a weighted minimum-latency tour, each table weighted by its number of orders.
Both on travel times estimated from the map's shortest paths (:func:`travel_time_s`) plus
the hand-over time at each stop. Up to
:data:`EXACT_STOPS` stops every permutation is tried; beyond, a greedy tour (the next stop
the one with the least travel time per order) improved by 2-opt (reversing a stretch) and
relocation (moving one stop) until neither improves it, from each stop as the first, the
best of those tours kept.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from py_trees.common import Access, Status

from waiterbt.core.params import Param
from waiterbt.nodes.base import Leaf
from waiterbt.nodes.navigate import Navigate
from waiterbt.nodes.tray import glasses_on_tray
from waiterbt.world.events import HandOver
from waiterbt.world.events import Load as LoadRequest
from waiterbt.world.orders import Order, OrderBook, table_names

#: up to this many stops the stop order is exact (every permutation)
EXACT_STOPS = 4
#: a table's remembered spot (where it last took its drinks) is driven to when its path is
#: at most this much longer than the path to the table's nearest free spot (m)
PREFER_EXTRA_M = 2.0
ORDERS_KEY = "orders"
DONE_KEY = "orders_done"
TABLES_KEY = "orders_max_tables"
LOAD_KEY = "orders_load_s_per_glass"
#: the load's time per glass ``deliver`` assumes when no ``load`` has said (s)
LOAD_S_PER_GLASS = 6.0


# --- the stop order -------------------------------------------------------------------------------
def latency(
    order: Sequence[int],
    times: Sequence[Sequence[float]],
    weights: Sequence[float],
    service_s: Sequence[float],
) -> float:
    """Sum over the stops of ``weight * time of its hand-over``, visiting ``order``.

    ``times[i][j]`` is the travel time from point ``i`` to point ``j`` (0: where the robot
    is, ``k + 1``: stop ``k``); ``service_s[k]`` how long the hand-over at stop ``k`` takes
    (its drinks are handed over at its end)."""
    return sum(weights[k] * t for k, t in _hand_overs(order, times, service_s))


def _hand_overs(
    order: Sequence[int], times: Sequence[Sequence[float]], service_s: Sequence[float]
) -> Iterator[tuple[int, float]]:
    """Each stop of ``order`` with the time from now of its hand-over's end (``times`` and
    ``service_s`` as :func:`latency`)."""
    t, here = 0.0, 0
    for k in order:
        t += times[here][k + 1] + service_s[k]
        yield k, t
        here = k + 1


def squared_waits(
    order: Sequence[int],
    times: Sequence[Sequence[float]],
    ages_s: Sequence[Sequence[float]],
    service_s: Sequence[float],
) -> float:
    """Sum over the orders of the square of their order-to-table time, visiting ``order``:
    ``ages_s[k]`` are how long each order of stop ``k`` has waited already, and its time is
    that plus the time of stop ``k``'s hand-over (``times`` and ``service_s`` as
    :func:`latency`). The square weighs an order by how long it has waited: a minute more
    costs an order that has waited three minutes three times what it costs one that has
    waited one."""
    # per stop, then over the stops: the same sums in the same order as a loop would add
    hand_overs = _hand_overs(order, times, service_s)
    return sum(sum((age + t) ** 2 for age in ages_s[k]) for k, t in hand_overs)


def stop_order(
    times: Sequence[Sequence[float]],
    weights: Sequence[float],
    service_s: Sequence[float],
    exact_up_to: int = EXACT_STOPS,
    ages_s: Sequence[Sequence[float]] | None = None,
) -> tuple[int, ...]:
    """The order of the stops that minimises :func:`latency` -- or, given ``ages_s`` (per
    stop, how long each of its orders has waited), :func:`squared_waits`: exact (every
    permutation) up to ``exact_up_to`` stops; beyond, from each stop as the first a greedy
    tour improved by 2-opt and relocation, the best kept (``tests/nodes/test_tables_stop_order.py``
    states its gap)."""

    def cost_of(p: Sequence[int]) -> float:
        if ages_s is None:
            return latency(p, times, weights, service_s)
        return squared_waits(p, times, ages_s, service_s)

    n = len(weights)
    if n <= exact_up_to:
        return tuple(min(itertools.permutations(range(n)), key=cost_of))
    best: list[int] | None = None
    best_cost = math.inf
    for first in range(n):  # a greedy tour from each first stop, each improved locally
        tour = _improved(_greedy(first, times, weights, service_s), cost_of)
        cost = cost_of(tour)
        if cost < best_cost - 1e-9:
            best, best_cost = tour, cost
    assert best is not None
    return tuple(best)


def _greedy(
    first: int,
    times: Sequence[Sequence[float]],
    weights: Sequence[float],
    service_s: Sequence[float],
) -> list[int]:
    """``first``, then each time the stop with the least (travel + hand-over) per order."""
    left = set(range(len(weights))) - {first}
    tour, here = [first], first + 1
    while left:
        k = min(left, key=lambda s: (times[here][s + 1] + service_s[s]) / max(weights[s], 1e-9))
        tour.append(k)
        left.remove(k)
        here = k + 1
    return tour


def _improved(tour: list[int], cost_of: Callable[[Sequence[int]], float]) -> list[int]:
    """2-opt (reverse a stretch) and relocation (move one stop) until neither improves
    ``cost_of``."""
    n = len(tour)
    best_cost = cost_of(tour)
    improved = True
    while improved:
        improved = False
        candidates = []
        for i in range(n - 1):
            for j in range(i + 1, n):
                candidates.append(tour[:i] + tour[i : j + 1][::-1] + tour[j + 1 :])
        for i in range(n):
            rest = tour[:i] + tour[i + 1 :]
            candidates += [rest[:j] + [tour[i]] + rest[j:] for j in range(n) if j != i]
        for cand in candidates:
            cost = cost_of(cand)
            if cost < best_cost - 1e-9:
                tour, best_cost, improved = cand, cost, True
                break
    return tour


def travel_time_s(length_m: float, speed: float, accel: float, jerk: float) -> float:
    """An estimate of a rest-to-rest drive of ``length_m`` (s): the length at ``speed`` plus
    what starting and stopping cost with ``accel`` and ``jerk`` (each a ramp of
    ``speed / accel + accel / jerk``, half of it lost)."""
    if length_m <= 0:
        return 0.0
    ramp = speed / accel + accel / jerk
    return length_m / speed + ramp


def tour(
    times: Sequence[Sequence[float]],
    start: int,
    stops: Sequence[int],
    weights: Sequence[float],
    service_s: Sequence[float],
) -> tuple[float, float, int]:
    """The best tour (:func:`stop_order`) from point ``start`` over the points ``stops`` of
    ``times``, ``weights[k]`` and ``service_s[k]`` those of ``stops[k]``: (its
    :func:`latency`, the time of its last hand-over, its last point; ``start`` when empty)."""
    if not stops:
        return 0.0, 0.0, start
    points = [start, *stops]
    sub = [[times[a][b] for b in points] for a in points]
    order = stop_order(sub, weights, service_s)
    visits = [k + 1 for k in order]
    end_s = sum(sub[a][b] + service_s[b - 1] for a, b in zip([0, *visits], visits))
    return latency(order, sub, weights, service_s), end_s, points[visits[-1]]


def back_first_gain(
    times: Sequence[Sequence[float]],
    on_tray: Sequence[float],
    waiting: Sequence[float],
    service_tray_s: Sequence[float],
    service_waiting_s: Sequence[float],
    load_s: float,
) -> float:
    """How much sooner, summed over the orders, the drinks reach their tables when the robot
    goes back to the bar now to load the waiting orders, and then takes them with the trip's
    remaining ones (the bar as the next stop), than when it finishes the trip first and takes
    the waiting orders on the next (s; > 0: going back first pays).

    ``times[i][j]``: travel times between point 0 (where the robot is), 1 (the bar) and
    ``k + 2`` (table ``k``); ``on_tray[k]``, ``waiting[k]``: the orders for table ``k`` still
    on the tray, and waiting at the bar; ``service_*_s[k]``: their hand-over times; ``load_s``:
    filling the waiting orders' glasses. Both plans are costed as ``deliver`` orders a trip
    (:func:`stop_order`), what the orders had already waited left out (no plan changes it)."""
    n = len(on_tray)
    tray = [k for k in range(n) if on_tray[k] > 0]
    wait = [k for k in range(n) if waiting[k] > 0]
    # finish the trip, back to the bar, load, then the waiting orders' trip
    cost_tray, end_s, last = tour(
        times,
        0,
        [k + 2 for k in tray],
        [on_tray[k] for k in tray],
        [service_tray_s[k] for k in tray],
    )
    at_bar_s = end_s + times[last][1] + load_s
    cost_wait, _, _ = tour(
        times,
        1,
        [k + 2 for k in wait],
        [waiting[k] for k in wait],
        [service_waiting_s[k] for k in wait],
    )
    finish_first = cost_tray + sum(waiting) * at_bar_s + cost_wait
    # the bar first: load, then every order, one table one stop
    both = [k for k in range(n) if on_tray[k] + waiting[k] > 0]
    cost_both, _, _ = tour(
        times,
        1,
        [k + 2 for k in both],
        [on_tray[k] + waiting[k] for k in both],
        [service_tray_s[k] + service_waiting_s[k] for k in both],
    )
    back_first = (sum(on_tray) + sum(waiting)) * (times[0][1] + load_s) + cost_both
    return finish_first - back_first


# --- the nodes ----------------------------------------------------------------------------------
def order_book(run: Any) -> OrderBook | None:
    """The run's orders (the map's ``orders:`` drawn for its seed); None without any."""
    nav_map = run.nav_map
    if nav_map is None or not nav_map.world.orders:
        return None
    world = nav_map.world
    return OrderBook(world.orders, table_names(world.solids()), run.seed)


class NextOrders(Leaf):
    """Take the waiting orders that fit on the tray, oldest first, for the next trip.

    Reads: the mission clock, the run's orders (the map's ``orders:``, drawn for the run's
    seed), the tray's size (robot profile) and ``orders_done``. Writes ``orders``: the
    waiting orders, oldest first, each taken if its drinks fit in what is left of the tray
    (one that does not is left for the next trip, when it is the oldest), from at most
    ``max_tables`` tables. Commands: a smooth stop while it waits.

    SUCCESS with at least one order; FAILURE when none is waiting -- at once, or after
    waiting ``wait_for`` (RUNNING meanwhile, standing still) -- and when the map has no
    orders.
    """

    TYPE = "next_orders"
    SUMMARY = "take the waiting orders that fit on the tray, oldest first, onto the blackboard"
    PARAMS = (
        Param("max_tables", "int", None, 6, "at most this many tables a trip", min=1, max=24),
        Param("wait_for", "float", "s", 0.0, "wait this long for an order (RUNNING)", min=0.0),
    )

    def __init__(self, name: str, max_tables: int, wait_for: float):
        super().__init__(name)
        self.max_tables = max_tables
        self.wait_for_s = wait_for
        self.book: OrderBook | None = None
        self.since = 0.0

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self.blackboard.register_key(ORDERS_KEY, access=Access.WRITE)
        self.blackboard.register_key(DONE_KEY, access=Access.READ)
        self.blackboard.register_key(TABLES_KEY, access=Access.WRITE)
        self.book = None

    def _book(self) -> OrderBook | None:
        if self.book is None:
            self.book = order_book(self.run)
        return self.book

    def initialise(self) -> None:
        self.since = self.run.clock.now()

    def update(self) -> Status:
        run = self.run
        book = self._book()
        if book is None:
            self.feedback_message = "the map has no orders"
            return Status.FAILURE
        done = self.blackboard.get(DONE_KEY) if self.blackboard.exists(DONE_KEY) else frozenset()
        waiting = [o for o in book.placed(run.clock.now()) if o.id not in done]
        chosen = take_orders(waiting, run.robot.tray.glasses, self.max_tables)
        if chosen:
            self.blackboard.set(ORDERS_KEY, tuple(chosen))
            self.blackboard.set(TABLES_KEY, self.max_tables)
            run.emit(f"orders: {len(chosen)} for {len({o.table for o in chosen})} tables")
            return Status.SUCCESS
        if run.clock.now() - self.since < self.wait_for_s - 1e-9:
            run.engine.stop("smooth")
            return Status.RUNNING
        self.blackboard.set(ORDERS_KEY, ())
        return Status.FAILURE


def take_orders(
    waiting: Sequence[Order],
    glasses: int | None,
    max_tables: int,
    taken: Sequence[Order] = (),
) -> list[Order]:
    """The orders of the next trip: oldest first, each that fits in what is left of
    ``glasses`` (None: no limit), from at most ``max_tables`` tables; after the orders
    ``taken`` already (they count against the glasses and tables and are not returned)."""
    left = math.inf if glasses is None else glasses - sum(o.drinks for o in taken)
    tables: set[str] = {o.table for o in taken}
    out: list[Order] = []
    for order in sorted(waiting, key=lambda o: o.at_s):
        if order.drinks > left:
            continue
        if order.table not in tables and len(tables) >= max_tables:
            continue
        out.append(order)
        tables.add(order.table)
        left -= order.drinks
    return out


def joining_orders(bb: Any, book: OrderBook, run: Any, trip: Sequence[Order]) -> list[Order]:
    """The orders placed by now, not done and not on ``trip``, that fit on the tray with it
    (:func:`take_orders`, oldest first, within the trip's ``max_tables``): what ``load``
    lets join a trip, and what ``deliver`` weighs going back to the bar for."""
    done = bb.get(DONE_KEY) if bb.exists(DONE_KEY) else frozenset()
    ids = {o.id for o in trip}
    waiting = [o for o in book.placed(run.clock.now()) if o.id not in done and o.id not in ids]
    if not waiting:
        return []
    max_tables = bb.get(TABLES_KEY) if bb.exists(TABLES_KEY) else 24
    return take_orders(waiting, run.robot.tray.glasses, max_tables, trip)


class Load(Leaf):
    """At the bar, the bar staff fill the glasses the trip's orders need.

    Reads: the mission clock, ``orders`` (the trip's), ``orders_done``, the run's orders and
    the glasses on the tray. Commands: a smooth stop. Waits ``seconds_per_glass`` for each
    glass missing (the drinks of the orders less the glasses already on the tray), then
    emits ``load N``; the bar staff put them on (in the simulator: when the robot's rim is
    within 0.5 m of the object named ``bar``). With ``take_new`` (the default), the orders
    placed while the glasses are filled join the trip when they fit -- oldest first, in what
    is left of the tray, from at most the ``max_tables`` of the ``next_orders`` that took the
    trip (``orders_max_tables``) -- and their glasses are filled too: the robot is at the bar
    anyway, and an order that joins is not left for the next trip, a round trip later.

    RUNNING while the glasses are filled; SUCCESS when the tray holds the trip's drinks
    (at once when it already does); FAILURE with no orders, no tray, or when the glasses are
    still missing a tick after the request (not at the bar).
    """

    TYPE = "load"
    SUMMARY = "at the bar: wait while the glasses of the trip's orders are filled"
    PARAMS = (
        Param("seconds_per_glass", "float", "s", 6.0, "time to fill one glass", min=0.0),
        Param(
            "take_new", "bool", None, True, "orders placed while filling join the trip if they fit"
        ),
    )

    def __init__(self, name: str, seconds_per_glass: float, take_new: bool):
        super().__init__(name)
        self.seconds_per_glass = seconds_per_glass
        self.take_new = take_new
        self.need = 0
        self.missing = 0
        self.done_s = 0.0
        self.asked = False
        self.book: OrderBook | None = None

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self.blackboard.register_key(ORDERS_KEY, access=Access.WRITE)
        self.blackboard.register_key(DONE_KEY, access=Access.READ)
        self.blackboard.register_key(TABLES_KEY, access=Access.READ)
        self.blackboard.register_key(LOAD_KEY, access=Access.WRITE)
        self.book = None

    def _orders(self) -> tuple[Order, ...]:
        bb = self.blackboard
        return tuple(bb.get(ORDERS_KEY)) if bb.exists(ORDERS_KEY) else ()

    def initialise(self) -> None:
        run = self.run
        run.engine.stop("smooth")
        self.blackboard.set(LOAD_KEY, self.seconds_per_glass)  # for deliver's bar-first cost
        self.need = sum(o.drinks for o in self._orders())
        have = glasses_on_tray(run) or 0
        self.missing = max(self.need - have, 0)
        self.done_s = run.clock.now() + self.missing * self.seconds_per_glass
        self.asked = False

    def _join(self) -> int:
        """Let the orders placed since the trip was taken join it, if they fit: the glasses
        added (0: none joined)."""
        run = self.run
        if self.book is None:
            self.book = order_book(run)
        if self.book is None:
            return 0
        bb = self.blackboard
        trip = self._orders()
        new = joining_orders(bb, self.book, run, trip)
        if not new:
            return 0
        trip += tuple(new)
        bb.set(ORDERS_KEY, trip)
        added = sum(o.drinks for o in new)
        run.emit(
            f"orders: {len(trip)} for {len({o.table for o in trip})} tables "
            f"({len(new)} joined while loading)"
        )
        return added

    def update(self) -> Status:
        run = self.run
        have = glasses_on_tray(run)
        if self.need == 0 or have is None:
            return Status.FAILURE
        if have >= self.need:
            return Status.SUCCESS
        if self.asked:
            return Status.FAILURE
        if run.clock.now() >= self.done_s - 1e-9:
            added = self._join() if self.take_new else 0
            if added:  # fill their glasses too, then look again
                self.need += added
                self.missing = max(self.need - have, 0)
                self.done_s = run.clock.now() + added * self.seconds_per_glass
                return Status.RUNNING
            run.emit(LoadRequest(self.missing))
            self.asked = True
        return Status.RUNNING


_NAV = {p.name: p for p in Navigate.PARAMS}


class Deliver(Leaf):
    """Take the trip's orders to their tables and hand each table its drinks.

    Reads: ``orders``, the map, the odometry, the IR, the mission clock and the glasses on
    the tray. Orders the tables to minimise the sum of the squares of the orders'
    order-to-table times (``weigh_waits``, the default: an order that has waited longer
    weighs more; without it their sum), exact up to 4 stops, greedy + 2-opt + relocation
    beyond (the module docstring), on
    travel times estimated from the map's shortest paths at the mission's limits. Drives to
    each with ``navigate`` (the same planner, follower, clearance, slosh margin and arrival
    by the IR; ``gap`` from the table's outline, the nearest free side; a leg that fails
    puts its table after the other stops still to visit -- people who block one table
    should not hold up the others' drinks -- and it is tried again from where the robot is
    then, round the people it sees, up to ``tries`` legs a table), stands
    ``seconds_per_glass`` for each of the table's glasses, then emits ``hand over N to
    TABLE``: the glasses leave the tray (in the simulator: when the robot's rim is within
    0.6 m of the table). An order whose glasses left the tray joins ``orders_done`` and
    leaves ``orders``. With ``back_for_orders`` (the default), after a hand-over with stops
    still to visit, when orders are waiting that fit on the tray, it compares finishing the
    trip first against the bar as the next stop -- back now, their glasses filled, then
    every order in the best stop order -- by the sum of the orders' order-to-table times on
    the same estimates (:func:`back_first_gain`), and when going back pays it ends the trip
    there (SUCCESS): the trip's other orders keep their glasses on the tray and are waiting
    again, the oldest, for the next trip (``next_orders``; ``docs/serving.md#the-bar-as-a-stop``).

    Commands: what ``navigate`` commands on the way (velocity intents along the path, a final
    stop on the goal), and a smooth stop at each table while the glasses are taken.

    RUNNING on the way and at the tables; SUCCESS when every table has its drinks; FAILURE
    when no order is loaded, or once every stop has been tried and one could not be reached
    (navigate failed) or its glasses stayed on the tray (the hand-over was refused): those
    orders are waiting again.
    """

    TYPE = "deliver"
    SUMMARY = "visit the tables of the trip's orders in the best order and hand over the drinks"
    PARAMS = (
        Param("seconds_per_glass", "float", "s", 3.0, "hand-over time per glass", min=0.0),
        Param(
            "tries", "int", None, 3, "navigate to a table at most this many times", min=1, max=20
        ),
        Param(
            "back_for_orders",
            "bool",
            None,
            True,
            "after a hand-over, back to the bar first when orders wait and that gets drinks"
            " to tables sooner",
        ),
        Param(
            "weigh_waits",
            "bool",
            None,
            True,
            "order the stops by the sum of the squares of the order-to-table times (an order"
            " that has waited longer weighs more); false: by their sum",
        ),
        _NAV["gap"],
        _NAV["clearance"],
        _NAV["corner_cut"],
        _NAV["slosh_margin"],
        _NAV["blocked_timeout"],
        _NAV["short_wait"],
    )
    check = staticmethod(Navigate.check)

    def __init__(
        self,
        name: str,
        seconds_per_glass: float,
        tries: int,
        back_for_orders: bool,
        weigh_waits: bool,
        gap: float,
        clearance: float,
        corner_cut: float,
        slosh_margin: float,
        blocked_timeout: float,
        short_wait: float,
    ):
        super().__init__(name)
        self.seconds_per_glass = seconds_per_glass
        self.tries = tries
        self.back_for_orders = back_for_orders
        self.weigh_waits = weigh_waits
        self.book: OrderBook | None = None
        self.tried: dict[str, int] = {}  # table -> legs to it started on this trip
        self.nav_params: dict[str, Any] = {
            "side": "nearest",
            "gap": gap,
            "clearance": clearance,
            "corner_cut": corner_cut,
            "slosh_margin": slosh_margin,
            "blocked_timeout": blocked_timeout,
            "short_wait": short_wait,
        }
        self.slosh_margin = slosh_margin
        #: table -> where (map frame) it last took its drinks, this run: standing guests keep
        #: their places, so the next leg to that table heads there first
        self.spots: dict[str, tuple[float, float]] = {}
        self.stops: list[tuple[str, tuple[Order, ...]]] = []
        self.at_stop = 0
        self.phase = "go"
        self.until_s = 0.0
        self.expect = 0  # glasses on the tray after the hand-over
        self.failed = False
        self.nav: Navigate | None = None
        self.shared: Navigate | None = None  # keeps the planner between stops
        self.setup_kwargs: dict[str, Any] = {}

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self.blackboard.register_key(ORDERS_KEY, access=Access.WRITE)
        self.blackboard.register_key(DONE_KEY, access=Access.WRITE)
        self.blackboard.register_key(TABLES_KEY, access=Access.READ)
        self.blackboard.register_key(LOAD_KEY, access=Access.READ)
        self.setup_kwargs = kwargs
        self.shared = None
        self.book = None
        self.spots = {}

    def _navigate(self, table: str) -> Navigate:
        nav = Navigate(f"{self.name} to {table}", table, **self.nav_params)
        nav.setup(**self.setup_kwargs)
        old = self.shared
        if old is not None:  # the map's planner is built once per run
            nav.planner, nav.outlines = old.planner, old.outlines
            nav.expected, nav.turns, nav.corridor = old.expected, old.turns, old.corridor
            if old.status != Status.RUNNING:
                old.shutdown()  # its blackboard client
        self.shared = nav
        return nav

    def initialise(self) -> None:
        orders = self.blackboard.get(ORDERS_KEY) if self.blackboard.exists(ORDERS_KEY) else ()
        by_table: dict[str, list[Order]] = {}
        for o in orders:
            by_table.setdefault(o.table, []).append(o)
        tables = list(by_table)
        self.stops = []
        self.at_stop = 0
        self.tried = {}
        self.failed = False
        self.nav = None
        if not tables:
            return
        order = self._plan(tables, by_table) if len(tables) > 1 else (0,)
        self.stops = [(tables[k], tuple(by_table[tables[k]])) for k in order]
        self.run.emit("deliver: " + " then ".join(t for t, _ in self.stops))
        self._go()

    def _times(self, places: Sequence[str]) -> list[list[float]]:
        """Travel times (s) between where the robot is (point 0) and the goals beside
        ``places`` (point ``k + 1``; a table's remembered side first), on the map's shortest
        paths at the mission's limits; none is needed back to where the robot is."""
        from waiterbt.nav.goals import goal_candidates
        from waiterbt.nav.planner import path_length

        run = self.run
        probe = self._navigate(places[0])
        planner = probe.planner_static()
        nav_map = probe.nav_map
        here = nav_map.to_map(run.pose())
        points = [here]
        gap = self.nav_params["gap"]
        for t in places:
            spot = self._spot(t, here, probe)
            goals = goal_candidates(nav_map, planner, t, "nearest", spot or here, gap, run.robot)
            points.append(goals[0] if goals else here)  # no free spot now: navigate will say
        limits = run.engine.limits
        times = [[0.0] * len(points) for _ in points]
        for i, a in enumerate(points):
            for j, b in enumerate(points):
                if i != j and j > 0:
                    path = planner.plan(a, b)
                    length = path_length(path) if path is not None else 2 * math.dist(a, b)
                    times[i][j] = travel_time_s(length, limits.speed, limits.accel, limits.jerk)
        return times

    def _plan(self, tables: list[str], by_table: dict[str, list[Order]]) -> tuple[int, ...]:
        """The stop order, on travel times between the goals beside the tables."""
        times = self._times(tables)
        weights = [float(len(by_table[t])) for t in tables]
        service = [self.seconds_per_glass * sum(o.drinks for o in by_table[t]) for t in tables]
        if not self.weigh_waits:
            return stop_order(times, weights, service)
        now = self.run.clock.now()
        ages = [[max(now - o.at_s, 0.0) for o in by_table[t]] for t in tables]
        return stop_order(times, weights, service, ages_s=ages)

    def _go(self) -> None:
        self.phase = "go"
        table = self.stops[self.at_stop][0]
        self.tried[table] = self.tried.get(table, 0) + 1
        self.nav = self._navigate(table)
        if table in self.spots:
            here = self.nav._to_map(self.run.pose())
            self.nav.prefer = self._spot(table, here, self.nav)

    def _spot(
        self, table: str, here: tuple[float, float], nav: Navigate
    ) -> tuple[float, float] | None:
        """Where the leg to ``table`` should head first: the spot where it last took its
        drinks, unless the map's path there is more than :data:`PREFER_EXTRA_M` longer than
        the path to its nearest free spot (the robot comes from the other side); None: the
        nearest free spot."""
        spot = self.spots.get(table)
        if spot is None:
            return None
        from waiterbt.nav.goals import goal_candidates
        from waiterbt.nav.planner import path_length

        planner = nav.planner_static()
        gap = self.nav_params["gap"]
        lengths = []
        for near in (spot, here):
            goals = goal_candidates(
                nav.nav_map, planner, table, "nearest", near, gap, self.run.robot
            )
            path = planner.plan(here, goals[0]) if goals else None
            lengths.append(path_length(path) if path is not None else math.inf)
        return spot if lengths[0] <= lengths[1] + PREFER_EXTRA_M else None

    def _back_first(self) -> bool:
        """After a hand-over with stops still to visit: do the orders waiting at the bar that
        fit on the tray get their drinks sooner, summed with the trip's remaining orders, if
        the robot goes back to load them now (:func:`back_first_gain`)? Emits the decision
        when it is yes."""
        run = self.run
        if self.book is None:
            self.book = order_book(run)
        bb = self.blackboard
        if self.book is None or run.robot.tray.glasses is None:
            return False
        trip = [o for _, orders in self.stops[self.at_stop + 1 :] for o in orders]
        new = joining_orders(bb, self.book, run, trip)
        if not new:
            return False
        tables = list(dict.fromkeys([o.table for o in trip] + [o.table for o in new]))
        times = self._times(["bar", *tables])
        per_glass = self.seconds_per_glass
        load_s = bb.get(LOAD_KEY) if bb.exists(LOAD_KEY) else LOAD_S_PER_GLASS
        gain = back_first_gain(
            times,
            [float(sum(o.table == t for o in trip)) for t in tables],
            [float(sum(o.table == t for o in new)) for t in tables],
            [per_glass * sum(o.drinks for o in trip if o.table == t) for t in tables],
            [per_glass * sum(o.drinks for o in new if o.table == t) for t in tables],
            load_s * max(sum(o.drinks for o in trip + new) - (glasses_on_tray(run) or 0), 0),
        )
        if gain <= 0.0:
            return False
        run.emit(
            f"deliver: back to the bar for {len(new)} waiting "
            f"({', '.join(dict.fromkeys(o.table for o in new))}) before "
            f"{', '.join(t for t, _ in self.stops[self.at_stop + 1 :])} ({gain:.0f} s sooner)"
        )
        return True

    def _defer(self) -> bool:
        """Put the current stop, whose leg failed, after the other stops still to visit
        (their order kept): True when there is another stop to go to first."""
        if self.at_stop >= len(self.stops) - 1:
            return False
        stop = self.stops.pop(self.at_stop)
        self.stops.append(stop)
        return True

    def _next(self) -> Status:
        self.at_stop += 1
        if self.at_stop < len(self.stops):
            self._go()
            return Status.RUNNING
        return Status.FAILURE if self.failed else Status.SUCCESS

    def update(self) -> Status:
        if not self.stops:
            self.feedback_message = "no orders loaded"
            return Status.FAILURE
        run = self.run
        table, orders = self.stops[self.at_stop]
        drinks = sum(o.drinks for o in orders)
        if self.phase == "go":
            assert self.nav is not None
            self.nav.tick_once()
            status = self.nav.status
            if status == Status.RUNNING:
                return Status.RUNNING
            if status != Status.SUCCESS:
                self.spots.pop(table, None)  # not (or no longer) the way to it
            if status != Status.SUCCESS and self.tried[table] < self.tries:
                if self._defer():  # the other tables first: the people may have moved on
                    run.emit(
                        f"deliver: {table} not reached (to {self.stops[self.at_stop][0]} first)"
                    )
                else:
                    run.emit(f"deliver: {table} not reached; trying again")
                self._go()  # planned afresh, round the people seen now
                return Status.RUNNING
            if status != Status.SUCCESS:
                run.emit(f"deliver: {table} out of reach")
                self.failed = True
                return self._next()
            run.engine.stop("smooth")
            self.phase = "hand"
            self.until_s = run.clock.now() + drinks * self.seconds_per_glass
            return Status.RUNNING
        if self.phase == "hand":
            run.engine.stop("smooth")
            if run.clock.now() < self.until_s - 1e-9:
                return Status.RUNNING
            ids = tuple(o.id for o in orders)
            self.expect = (glasses_on_tray(run) or 0) - drinks
            run.emit(HandOver(table, ids, drinks, self.slosh_margin))
            self.phase = "check"
            return Status.RUNNING
        # check: the glasses have left the tray (the observation's tray sensor)
        have = glasses_on_tray(run)
        if have is not None and have <= self.expect:
            assert self.nav is not None
            self.spots[table] = self.nav._to_map(run.pose())
            done = (
                self.blackboard.get(DONE_KEY) if self.blackboard.exists(DONE_KEY) else frozenset()
            )
            self.blackboard.set(DONE_KEY, frozenset(done) | {o.id for o in orders})
            left = [o for o in self.blackboard.get(ORDERS_KEY) if o not in orders]
            self.blackboard.set(ORDERS_KEY, tuple(left))
            if self.back_for_orders and self.at_stop < len(self.stops) - 1 and self._back_first():
                # the trip's other orders keep their glasses and are waiting again: the
                # oldest, they go on the next trip with the waiting ones (next_orders)
                return Status.FAILURE if self.failed else Status.SUCCESS
        else:
            run.emit(f"deliver: {table} did not take its drinks")
            self.failed = True
        return self._next()

    def terminate(self, new_status: Status) -> None:
        if self.nav is not None and self.nav.status == Status.RUNNING:
            self.nav.stop(Status.INVALID)

    def shutdown(self) -> None:
        for nav in {id(n): n for n in (self.nav, self.shared) if n is not None}.values():
            nav.shutdown()
        super().shutdown()
