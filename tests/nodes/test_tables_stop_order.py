"""deliver's stop order against brute force over every permutation, and next_orders' choice."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from waiterbt.nodes.tables import (
    back_first_gain,
    latency,
    squared_waits,
    stop_order,
    take_orders,
)
from waiterbt.world.orders import Order


def brute_force(times, weights, service):
    return min(
        latency(p, times, weights, service) for p in itertools.permutations(range(len(weights)))
    )


def random_case(rng, stops):
    """Stops at random points of a 10 x 8 m room; travel times at 0.3 m/s plus 2 s a start."""
    points = rng.uniform([0, 0], [10, 8], size=(stops + 1, 2))
    times = [
        [0.0 if i == j else math.dist(a, b) / 0.3 + 2.0 for j, b in enumerate(points)]
        for i, a in enumerate(points)
    ]
    weights = [float(w) for w in rng.integers(1, 4, size=stops)]
    service = [3.0 * float(d) for d in rng.integers(1, 4, size=stops)]
    return times, weights, service


def test_a_three_table_load_is_ordered_as_brute_force_orders_it():
    # the robot at the bar (0, 0); tables at 2 m, 6 m and 3 m along a line the other way
    xs = [0.0, 2.0, 6.0, -3.0]
    times = [[abs(a - b) / 0.3 for b in xs] for a in xs]
    weights, service = [1.0, 3.0, 1.0], [3.0, 9.0, 3.0]
    order = stop_order(times, weights, service)
    assert latency(order, times, weights, service) == brute_force(times, weights, service)
    # the nearest table first is not best here: the table of three orders at 6 m goes first
    # only after the one on the way to it
    assert order == (0, 1, 2)


def test_the_heuristic_beyond_four_stops_is_within_half_a_percent_of_brute_force():
    rng = np.random.default_rng(1)
    gaps = []
    for _ in range(300):
        times, weights, service = random_case(rng, 6)
        best = brute_force(times, weights, service)
        got = latency(stop_order(times, weights, service), times, weights, service)
        assert got >= best - 1e-9
        gaps.append(got / best - 1.0)
    # measured on these 300 random 6-stop cases: optimal in 298 (99.3 %), mean gap 0.0016 %,
    # worst 0.38 % (a single greedy start with the same local search: optimal in 94.7 %, worst
    # 6.3 %)
    assert max(gaps) < 0.004
    assert np.mean(gaps) < 2e-5
    assert np.mean(np.array(gaps) < 1e-9) >= 0.99


@pytest.mark.parametrize(("stops", "cases", "seed"), [(3, 200, 0), (4, 100, 2)])
def test_up_to_four_stops_the_order_is_exact(stops, cases, seed):
    rng = np.random.default_rng(seed)
    for _ in range(cases):
        times, weights, service = random_case(rng, stops)
        got = latency(stop_order(times, weights, service), times, weights, service)
        assert got == pytest.approx(brute_force(times, weights, service))


def test_two_stops_by_the_squares_of_the_waits_worked_by_hand():
    # the bar at 0; table A 5 s away, an order that has waited 2 s; table B 8 s away, 4 s from
    # A, an order that has waited 90 s; 1 s a hand-over. A first: A at 6 s, B at 11 s, so
    # 8 + 101 s of waits, (8^2 + 101^2 = 10265); B first: B at 9 s, A at 14 s, 99 + 16 s
    # (99^2 + 16^2 = 10057): B first, where the sum of the waits (109 against 115 s) and the
    # plain stop order (6 + 11 = 17 s against 9 + 14 = 23 s from now) take A first
    times = [[0, 5, 8], [0, 0, 4], [0, 4, 0]]
    weights, service, ages = [1.0, 1.0], [1.0, 1.0], [[2.0], [90.0]]
    assert squared_waits((0, 1), times, ages, service) == 8**2 + 101**2
    assert squared_waits((1, 0), times, ages, service) == 99**2 + 16**2
    assert stop_order(times, weights, service, ages_s=ages) == (1, 0)
    assert stop_order(times, weights, service) == (0, 1)
    # two orders at one stop count one square each
    assert squared_waits((0,), [[0, 5]], [[2.0, 10.0]], [1.0]) == 8**2 + 16**2


@pytest.mark.parametrize("stops", [3, 4, 6])
def test_the_stop_order_by_the_squares_of_the_waits_against_brute_force(stops):
    rng = np.random.default_rng(stops)
    gaps = []
    for _ in range(100 if stops < 6 else 60):
        times, weights, service = random_case(rng, stops)
        ages = [list(rng.uniform(0, 200, size=int(w))) for w in weights]
        best = min(
            squared_waits(p, times, ages, service) for p in itertools.permutations(range(stops))
        )
        got = squared_waits(stop_order(times, weights, service, ages_s=ages), times, ages, service)
        assert got >= best - 1e-6
        gaps.append(got / best - 1.0)
    if stops <= 4:  # exact: every permutation
        assert max(gaps) == pytest.approx(0.0, abs=1e-12)
    else:  # the heuristic beyond 4 stops: measured optimal in all 60 of these cases
        assert max(gaps) < 1e-9


def test_next_orders_takes_the_oldest_that_fit_on_the_tray():
    orders = [
        Order("0.0", 5.0, "t1", 3),
        Order("0.1", 1.0, "t2", 2),
        Order("0.2", 9.0, "t3", 2),  # does not fit after t2's and t1's 5 of 6
        Order("0.3", 12.0, "t4", 1),
    ]
    assert [o.id for o in take_orders(orders, 6, 6)] == ["0.1", "0.0", "0.3"]
    assert [o.id for o in take_orders(orders, 6, 1)] == ["0.1"]
    assert [o.id for o in take_orders(orders, None, 6)] == ["0.1", "0.0", "0.2", "0.3"]
    assert take_orders([], 6, 6) == []


# points: 0 where the robot is, 1 the bar, 2 table A (an order still on the tray), 3 table B
# (an order waiting at the bar); 3 s a hand-over, 6 s to fill B's glass
FAR_A = [  # A far from here and the bar, B by the bar
    [0, 5, 20, 25],
    [0, 0, 25, 5],
    [0, 25, 0, 28],
    [0, 5, 28, 0],
]
NEAR_A = [  # A next to the robot
    [0, 5, 2, 9],
    [0, 0, 5, 5],
    [0, 5, 0, 8],
    [0, 5, 8, 0],
]


@pytest.mark.parametrize(("times", "gain"), [(FAR_A, 16.0), (NEAR_A, -20.0)])
def test_going_back_to_the_bar_first_is_costed_as_two_trips_against_one(times, gain):
    # FAR_A, finishing first: A at 20 + 3 = 23 s, the bar at 48 s, loaded at 54 s, B at 62 s:
    # 85 s; the bar first: loaded at 5 + 6 = 11 s, B at 19 s, A at 19 + 28 + 3 = 50 s: 69 s.
    # NEAR_A: finishing first A at 5 s, B at 24 s (29 s); the bar first 19 + 30 = 49 s
    got = back_first_gain(times, [1.0, 0.0], [0.0, 1.0], [3.0, 0.0], [0.0, 3.0], 6.0)
    assert got == pytest.approx(gain)


def test_the_bar_first_serves_a_table_with_orders_on_the_tray_and_waiting_in_one_stop():
    # A has one order on the tray and one waiting: going back serves both at one stop
    times = [[0, 5, 20], [0, 0, 25], [0, 25, 0]]
    # finishing first: A at 23 s; back at 48 s, loaded at 54 s, A again at 82 s: 105 s.
    # the bar first: loaded at 11 s, A at 11 + 25 + 6 = 42 s for both orders: 84 s
    got = back_first_gain(times, [1.0], [1.0], [3.0], [3.0], 6.0)
    assert got == pytest.approx(105.0 - 84.0)
