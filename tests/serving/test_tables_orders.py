"""Orders in world files: every problem at its line and column; the orders of a seed; table
service in a short mission (glasses leave the tray, the counts); undelivered orders censored."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from waiterbt.core.errors import InvalidFile
from waiterbt.mission.files import check_file
from waiterbt.sim.orders import TableService
from waiterbt.sim.serving import Serving
from waiterbt.world.events import HandOver
from waiterbt.world.model import load_world
from waiterbt.world.orders import OrderBook

ROBOT = Path(__file__).resolve().parents[2] / "robots" / "esther_tray.yaml"

ROOM = """\
room: {{width: 6, height: 5}}
robot: {{start: [1, 1]}}
objects:
  - box: {{name: bar, at: [3, 4.7], size: [2, 0.6]}}
  - table: {{name: t1, at: [1.5, 2.6], radius: 0.4}}
  - table: {{name: t2, at: [4.5, 2.6], radius: 0.4}}
orders:
{orders}
"""


def world_file(tmp_path: Path, orders: str) -> Path:
    path = tmp_path / "room.yaml"
    path.write_text(ROOM.format(orders=orders))
    return path


def errors(path: Path) -> list[str]:
    with pytest.raises(InvalidFile) as info:
        load_world(path)
    return [f"{d.mark.line}:{d.mark.col}: {d.message}" for d in info.value.diagnostics]


@pytest.mark.parametrize(
    ("orders", "expected"),
    [
        ("  - {at: 10 s, table: t9, drinks: 2}", "8:23: unknown table 't9'"),
        ("  - {at: 10 s, table: t1, drinks: 40}", "8:35: 'drinks' must be <= 24, got 40"),
        ("  - {at: -3 s, table: t1, drinks: 1}", "8:10: 'at' must be >= 0 s, got -3 s"),
        ("  - stream: {rate: 40 /h, tables: [t1, t3]}", "8:40: unknown table 't3'"),
        ("  - stream: {rate: 4000 /h}", "8:20: 'rate' must be <= 3600 /h, got 4000 /h"),
        ("  - stream: {rate: 0 /h}", "8:20: 'rate' must be > 0 /h, got 0 /h"),
        ("  - stream: {rate: 40 s}", "8:20: 'rate' is time (s) but must be frequency (/h)"),
        ("  - stream: {rate: 40 /h, drinks: [3, 1]}", "8:39: 'drinks' [3, 1]: the high end"),
        ("  - stream: {rate: 40 /h, tables: []}", "8:35: 'tables' names no table"),
        ("  - {at: 10 s, table: t1}", "8:5: missing parameter 'drinks' for an order"),
    ],
)
def test_every_order_problem_is_located(tmp_path, orders, expected):
    found = errors(world_file(tmp_path, orders))
    assert len(found) == 1 and found[0].startswith(expected), found


def test_an_order_beyond_the_tray_is_an_error_of_the_mission_at_the_drinks(tmp_path):
    world = world_file(tmp_path, "  - {at: 10 s, table: t1, drinks: 7}")
    mission = tmp_path / "m.yaml"
    mission.write_text(
        f"mission: m\nrobot: {ROBOT}\nworld: room.yaml\ntree: {{wait: {{seconds: 1}}}}\n"
    )
    _, _, found = check_file(mission)
    assert [(d.mark.file, d.mark.line, d.mark.col) for d in found] == [(str(world), 8, 35)]
    assert "7 drinks does not fit on the robot's tray of 6 glasses" in found[0].message


def test_a_generated_room_takes_only_streams_over_every_table(tmp_path):
    path = tmp_path / "gen.yaml"
    path.write_text(
        "generate: {kind: restaurant}\n"
        "orders:\n  - {at: 1 s, table: t1, drinks: 1}\n  - stream: {rate: 9 /h, tables: [t1]}\n"
    )
    found = errors(path)
    assert [f[:4] for f in found] == ["3:22", "4:34"]
    path.write_text("generate: {kind: restaurant}\norders: [stream: {rate: 9 /h}]\n")
    assert load_world(path).orders[0].rate_per_s == pytest.approx(9 / 3600)


def test_the_orders_of_a_seed_do_not_depend_on_how_far_ahead_they_were_read(tmp_path):
    world = load_world(
        world_file(
            tmp_path,
            "  - {at: 30 s, table: t2, drinks: 2}\n"
            "  - stream: {rate: 60 /h, drinks: [1, 3]}\n"
            "  - stream: {rate: 30 /h, tables: [t1]}",
        )
    )
    whole = OrderBook(world.orders, ["t1", "t2"], seed=4).placed(3600.0)
    stepwise = OrderBook(world.orders, ["t1", "t2"], seed=4)
    for t in range(0, 3601, 7):
        stepwise.placed(float(t))
    assert stepwise.placed(3600.0) == whole
    assert whole != OrderBook(world.orders, ["t1", "t2"], seed=5).placed(3600.0)
    assert [o.at_s for o in whole] == sorted(o.at_s for o in whole)
    assert ("0.0", 30.0, "t2", 2) in [(o.id, o.at_s, o.table, o.drinks) for o in whole]
    # one hour at 60 + 30 an hour: a Poisson count of mean 90 (plus the fixed order)
    assert 60 < len(whole) - 1 < 120
    assert {o.table for o in whole if o.id.startswith("2.")} == {"t1"}
    assert {o.drinks for o in whole if o.id.startswith("1.")} == {1, 2, 3}


def test_an_order_never_delivered_is_censored_not_dropped():
    world_orders = load_world_orders()
    service = TableService(world_orders, ["t1", "t2"], seed=0)
    serving = Serving([], glasses=6, rng=None, present=None)  # type: ignore[arg-type]
    # both orders placed at 0 s; t1's drinks handed over at 100 s, t2's never
    assert str(service.hand_over(serving, HandOver("t1", ("0.0",), 2, 0.5), 100.0, True)) == (
        "delivered 2 to t1"
    )
    m = service.metrics(300.0)
    assert (m["orders"], m["orders_delivered"], m["drinks_delivered"]) == (2, 1, 2)
    assert m["order_to_table_p50_s"] == 100.0
    # t2 waited at least 300 s: the curve never reaches 95 % ("over 300 s"); dropping it
    # would have made every order delivered in 100 s
    assert m["order_to_table_p95_s"] is None
    assert m["order_log"] == [[0.0, "t1", 2, 100.0], [0.0, "t2", 1, None]]
    assert serving.glasses == 4 and len(serving.delivered_peaks) == 2


def test_a_hand_over_away_from_the_table_or_of_a_wrong_order_is_refused():
    service = TableService(load_world_orders(), ["t1", "t2"], seed=0)
    serving = Serving([], glasses=6, rng=None, present=None)  # type: ignore[arg-type]
    request = HandOver("t1", ("0.0",), 2, 0.5)
    assert str(service.hand_over(serving, request, 10.0, False)) == "refused: not at t1"
    wrong = HandOver("t2", ("0.0",), 2, 0.5)
    assert str(service.hand_over(serving, wrong, 10.0, True)).startswith("refused: no such order")
    assert serving.glasses == 6 and service.metrics(10.0)["orders_delivered"] == 0


def load_world_orders():
    from waiterbt.world.orders import FixedOrder

    return (FixedOrder(0.0, "t1", 2), FixedOrder(0.0, "t2", 1))


def trip(
    next_orders: str = "next_orders",
    load: str = "2 s",
    deliver: str = "{seconds_per_glass: 1 s}",
    indent: int = 4,
) -> str:
    """One trip's four steps of a mission's tree: to the bar, orders, load, deliver."""
    steps = ("navigate: {to: bar}", next_orders, f"load: {{seconds_per_glass: {load}}}")
    return "".join(f"{' ' * indent}- {step}\n" for step in (*steps, f"deliver: {deliver}"))


def mission_file(tmp_path: Path, tree: str, duration: int = 150, emergency: bool = False) -> Path:
    """A table-service mission in ``tmp_path`` on its ``room.yaml``: ``tree`` under ``tree:``."""
    limits = "speed: 0.3, accel: 0.3, jerk: 0.5"
    limits += ", emergency: {accel: 1.0, jerk: 5.0}" if emergency else ""
    path = tmp_path / "m.yaml"
    path.write_text(
        f"mission: t\nduration: {duration}\nlimits: {{{limits}}}\nrobot: {ROBOT}\n"
        f"world: room.yaml\ntree:\n{tree}"
    )
    return path


ONE_TRIP = "  sequence:\n" + trip("next_orders: {wait_for: 10 s}")


def test_a_short_tables_mission_delivers_every_order(run, tmp_path):
    world_file(
        tmp_path,
        "  - {at: 1 s, table: t1, drinks: 2}\n  - {at: 2 s, table: t2, drinks: 1}\n"
        "  - {at: 5 min, table: t2, drinks: 1}",  # after the run: never placed
    )
    ran = run(str(mission_file(tmp_path, ONE_TRIP)), seed=1)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0 and not s["spilled"]
    assert (s["orders"], s["orders_delivered"], s["drinks_delivered"]) == (2, 2, 3)
    # the robot starts with a full tray of 6: no glass was loaded, 3 left it at the tables
    assert s["tray_glasses"] == 3 and len(s["delivered_slosh_peak_ratios"]) == 3
    assert s["delivered_glasses_in_margin"] is True
    assert 0 < s["delivered_glass_slosh_max"] <= 0.5
    handed = [row[3] for row in s["order_log"]]
    assert all(h is not None for h in handed)
    assert s["order_to_table_p95_s"] == pytest.approx(max(h - at for at, _, _, h in s["order_log"]))
    events = list(ran.trace["event"])
    assert any("delivered 2 to t1" in e for e in events)
    assert any("delivered 1 to t2" in e for e in events)


TWO_TRIPS = "  sequence:\n" + trip() + trip()


def test_the_second_trip_loads_only_the_glasses_missing_at_the_bar(run, tmp_path):
    # 5 + 3 drinks do not fit on 6 places: t1's 5 go first, t2's 3 wait for the next trip,
    # when one glass is still on the tray and the bar staff fill 2 (2 s each)
    world_file(tmp_path, "  - {at: 1 s, table: t1, drinks: 5}\n  - {at: 2 s, table: t2, drinks: 3}")
    ran = run(str(mission_file(tmp_path, TWO_TRIPS, duration=300)), seed=2)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0 and not s["spilled"]
    assert (s["orders_delivered"], s["drinks_delivered"], s["tray_glasses"]) == (2, 8, 0)
    events = [e for e in ran.trace["event"] if e]
    assert sum("loaded 2" in e for e in events) == 1
    assert sum("load " in e for e in events) == 1  # the first trip needed no glass
    assert len(s["delivered_slosh_peak_ratios"]) == 8


# t1 fenced in: no spot beside it can be reached (its fence 0.65 m from its outline, so the
# spot navigate drives to, 0.45 m from it, lies inside); t2 is free
FENCED = ROOM.replace(
    "orders:\n",
    """\
  - box: {{at: [0.4, 2.6], size: [0.1, 2.3]}}
  - box: {{at: [2.6, 2.6], size: [0.1, 2.3]}}
  - box: {{at: [1.5, 3.7], size: [2.3, 0.1]}}
  - box: {{at: [1.5, 1.5], size: [2.3, 0.1]}}
orders:
""",
)
assert FENCED != ROOM


def test_a_table_out_of_reach_does_not_hold_up_the_next_tables_drinks(run, tmp_path):
    # t1's order is the older and t1 the nearer: the stop order goes there first; its leg
    # fails, so t2 is served next and t1 tried again after it (before: every try at t1 first)
    (tmp_path / "room.yaml").write_text(
        FENCED.format(
            orders="  - {at: 0 s, table: t1, drinks: 1}\n  - {at: 1 s, table: t2, drinks: 1}"
        )
    )
    tree = "  sequence:\n" + trip("next_orders: {wait_for: 10 s}", deliver="{tries: 2}")
    ran = run(str(mission_file(tmp_path, tree, duration=240)), seed=1)
    s = ran.summary
    assert s["collisions"] == 0 and not s["spilled"]
    every = [x for e in ran.trace["event"] if isinstance(e, str) for x in e.split(";")]
    events = [e for e in every if e.startswith("deliver")]
    assert events == [
        "deliver: t1 then t2",
        "deliver: t1 not reached (to t2 first)",
        "delivered 1 to t2",
        "deliver: t1 out of reach",
    ]
    log = {table: handed for _, table, _, handed in s["order_log"]}
    assert log["t1"] is None and log["t2"] is not None


@pytest.mark.parametrize("name", ["ballroom_tables", "ballroom_tables_20", "ballroom_tables_60"])
def test_the_ballroom_tables_robot_starts_at_its_station_by_the_bar(name):
    # a restaurant's robot starts the evening at its pick-up place: the first orders do not
    # wait for a drive across the crowded room (before: it started at (6.0, 0.7), 8.7 m off)
    from waiterbt.core.shipped import resolve_option
    from waiterbt.robot.profile import load_robot
    from waiterbt.sim.serving import BAR_REACH_M

    world = load_world(resolve_option("world", name, "world"))
    bar = next(o for o in world.solids() if o.name == "bar")
    radius = load_robot(ROBOT).radius_m
    assert bar.contains(world.start, radius + BAR_REACH_M)  # load works where it stands
    assert not bar.contains(world.start, radius + 0.3)  # ... and it stands clear of the bar


@pytest.mark.parametrize("single", [False, True])
def test_an_order_placed_while_the_glasses_are_filled_joins_the_trip(run, tmp_path, single):
    # the first trip empties the tray (6 glasses to t1); back at the bar the robot waits
    # for t2's order (placed at 80 s) and loads its 2 glasses, 5 s each, until 90 s; t1's
    # order of 84 s joins that trip (before: it waited for a trip the mission never made);
    # with max_tables 1 (one table per trip) it does not: t1 is another table
    world_file(
        tmp_path,
        "  - {at: 1 s, table: t1, drinks: 6}\n  - {at: 80 s, table: t2, drinks: 2}\n"
        "  - {at: 84 s, table: t1, drinks: 1}",
    )
    second = "next_orders: {wait_for: 90 s" + (", max_tables: 1}" if single else "}")
    tree = "  sequence:\n" + trip("next_orders: {wait_for: 10 s}") + trip(second, load="5 s")
    ran = run(str(mission_file(tmp_path, tree, duration=240)), seed=1)
    s = ran.summary
    assert s["collisions"] == 0 and not s["spilled"]
    every = [x for e in ran.trace["event"] if isinstance(e, str) for x in e.split(";")]
    handed = [row[3] for row in s["order_log"]]
    assert handed[0] is not None and handed[0] < 80  # the first trip was done before
    if single:
        assert not any("joined while loading" in e for e in every)
        assert handed[1] is not None and handed[2] is None
        return
    assert "orders: 2 for 2 tables (1 joined while loading)" in every
    assert sum(e.startswith("deliver: ") and " then " in e for e in every) == 1
    assert handed[1] is not None and handed[2] is not None
    assert s["drinks_delivered"] == 9 and s["tray_glasses"] == 0


# a guest stands at t1's side facing the bar, which the map does not know: the nearest spot
# from the bar is theirs, and the IR sees them only on the way
GUARDED = """\
room: {width: 6, height: 7}
robot: {start: [3, 5.7]}
objects:
  - box: {name: bar, at: [3, 6.7], size: [2, 0.6]}
  - table: {name: t1, at: [3, 2.0], radius: 0.4}
guests:
  - stand: {at: [3, 2.66]}
orders:
  - {at: 1 s, table: t1, drinks: 1}
  - {at: 60 s, table: t1, drinks: 1}
"""

GUARDED_TREE = """\
  repeat:
    child:
      selector:
        - estop_guard: {range: 0.3, mode: resume, clear_for: 1 s, hold_timeout: 5 s}
        - force_success:
            child:
              sequence:
""" + trip("next_orders: {wait_for: 60 s}", indent=16)


def test_the_next_leg_to_a_table_heads_for_the_side_it_took_its_drinks_at(run, tmp_path):
    # the first trip finds the guest on the way (e-stop, held 5 s, a way round) and hands the
    # drinks over at another side; the second trip to t1 heads there at once: one plan, no
    # stop, 14 s from the order to the table (before: the guest's side again, stopped short
    # of them, 5 s waited, planned round: 22.3 s)
    (tmp_path / "room.yaml").write_text(GUARDED)
    ran = run(str(mission_file(tmp_path, GUARDED_TREE, duration=100, emergency=True)), seed=1)
    s = ran.summary
    assert s["collisions"] == 0 and not s["spilled"]
    (at1, _, _, handed1), (at2, _, _, handed2) = s["order_log"]
    assert handed1 is not None and handed2 is not None
    tr = ran.trace
    rows = list(zip(tr["t"], tr["event"], tr["x"], tr["y"], strict=True))
    events = [x for t, e, _, _ in rows if at2 <= t <= handed2 and e for x in e.split(";")]
    assert sum(e.startswith("navigate: ") and " legs to t1" in e for e in events) == 1
    assert not any(e == "estop" or "stopped short" in e or "held" in e for e in events)
    assert handed2 - at2 < 16.0 < handed1 - at1
    # it took them where the first trip did: within 0.2 m (odometry) of that hand-over
    first, second = (min(rows, key=lambda r, h=h: abs(r[0] - h))[2:] for h in (handed1, handed2))
    assert math.dist(first, second) < 0.2


# the bar between two near tables, a far one in the corner; the robot by the bar
BAR_FIRST = """\
room: {width: 8, height: 5}
robot: {start: [4, 3.9]}
objects:
  - box: {name: bar, at: [4, 4.7], size: [2, 0.6]}
  - table: {name: t1, at: [2.3, 3.2], radius: 0.4}
  - table: {name: t2, at: [7.0, 0.8], radius: 0.4}
  - table: {name: t3, at: [5.7, 3.2], radius: 0.4}
orders:
  - {at: 1 s, table: t1, drinks: 1}
  - {at: 1 s, table: t2, drinks: 1}
  - {at: 5 s, table: t3, drinks: 1}
"""


@pytest.mark.parametrize("back", [True, False])
def test_an_order_placed_during_a_trip_is_fetched_when_going_back_first_pays(run, tmp_path, back):
    # the trip takes t1 (near the bar) then t2 (far); t3's order (by the bar) comes in on
    # the way to t1. Finishing the trip first would make it wait for the drive to t2 and
    # back; after t1's hand-over the robot goes back to the bar, takes t3's order and
    # delivers t3 then t2 (before, and with back_for_orders: false: t2, bar, t3)
    (tmp_path / "room.yaml").write_text(BAR_FIRST)
    extra = "" if back else ", back_for_orders: false"
    deliver = f"{{seconds_per_glass: 1 s{extra}}}"
    steps = trip("next_orders: {wait_for: 30 s}", deliver=deliver, indent=8)
    tree = "  repeat:\n    child:\n      sequence:\n" + steps
    ran = run(str(mission_file(tmp_path, tree)), seed=1)
    s = ran.summary
    assert s["collisions"] == 0 and not s["spilled"] and s["delivered_glasses_in_margin"]
    every = [x for e in ran.trace["event"] if isinstance(e, str) for x in e.split(";")]
    handed = {table: (at, h) for at, table, _, h in s["order_log"]}
    assert all(h is not None for _, h in handed.values())
    delivered = [e.split(" to ")[1] for e in every if e.startswith("delivered ")]
    total = sum(h - at for at, h in handed.values())
    if not back:
        assert delivered == ["t1", "t2", "t3"]
        assert not any("back to the bar" in e for e in every)
        assert total > 55.0
        return
    assert delivered == ["t1", "t3", "t2"]
    assert sum(e.startswith("deliver: back to the bar for 1 waiting (t3) before t2") for e in every)
    # t3's drinks come 21.6 s sooner (11.7 s from the order against 33.25 s), t2's 6.4 s later
    # (26.75 s against 20.4 s): the three orders' order-to-table times sum to 44.7 s, not 59.9
    assert handed["t3"][1] - handed["t3"][0] < 15.0
    assert total < 50.0


@pytest.mark.parametrize("weigh", [True, False])
def test_an_order_that_has_waited_long_is_taken_to_its_table_first(run, tmp_path, weigh):
    # the robot stands at the bar until 73 s: t2's order has waited 72 s then, t1's (the
    # nearer table) 3 s. By the sum of the order-to-table times t1 goes first (what the stop
    # order did before, and does with weigh_waits: false): t2's drinks 84.35 s after its
    # order, t1's 6.5 s; by the sum of their squares the order that has waited goes first:
    # t2's 81.5 s, t1's 18.35 s
    world_file(
        tmp_path, "  - {at: 1 s, table: t2, drinks: 1}\n  - {at: 70 s, table: t1, drinks: 1}"
    )
    deliver = "{seconds_per_glass: 1 s" + ("}" if weigh else ", weigh_waits: false}")  # the default
    steps = trip("next_orders: {wait_for: 10 s}", deliver=deliver)
    tree = "  sequence:\n    - navigate: {to: bar}\n    - wait: {seconds: 60}\n" + steps
    ran = run(str(mission_file(tmp_path, tree, duration=200)), seed=1)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0 and not s["spilled"]
    every = [x for e in ran.trace["event"] if isinstance(e, str) for x in e.split(";")]
    (at2, _, _, handed2), (at1, _, _, handed1) = s["order_log"]
    assert handed1 is not None and handed2 is not None
    if weigh:
        assert "deliver: t2 then t1" in every
        assert handed2 - at2 < 83.0 and handed1 - at1 > 15.0
    else:
        assert "deliver: t1 then t2" in every
        assert handed2 - at2 > 84.0 and handed1 - at1 < 10.0
