"""The wait to a first offer: censored at a departure or the run's end, never dropped
(waiterbt/sim/serving.py, docs/serving.md#waits-that-do-not-saturate)."""

from __future__ import annotations

import numpy as np
import pytest

from waiterbt.drivers.sim import SimDriver
from waiterbt.robot.profile import DEFAULT
from waiterbt.sim.serving import Serving
from waiterbt.world.model import Box, GuestSpec, World


def test_a_guest_who_leaves_is_censored_at_its_departure_and_one_never_offered_at_the_end():
    # five guests of a 600 s evening, four there from the start, one coming in at 100 s:
    #   0 offered at 60 s; 1 leaves at 90 s never offered; 2 offered at 120 s (and again at
    #   300 s: only the first offer counts); 3 never offered, still there at the end;
    #   4 comes in at 100 s and is offered at 400 s: it waited 300 s.
    s = Serving([1.0] * 5, None, np.random.default_rng(0), present=[True] * 4 + [False])
    s.serve(60.0, [0])
    s.leave(1, 90.0)
    s.arrive(4, 100.0)
    s.serve(120.0, [2])
    s.serve(300.0, [2])
    s.serve(400.0, [4])
    waits, seen = s.first_offer_waits(600.0)
    assert waits == [60.0, 90.0, 120.0, 600.0, 300.0]
    assert seen == [True, False, True, False, True]
    # Kaplan-Meier by hand: at 60 s 5 at risk, 1 offered: 4/5; guest 1 leaves the risk set
    # at 90 s; at 120 s 3 at risk (2, 3, 4): 4/5 * 2/3 = 8/15; at 300 s 2 at risk (3, 4):
    # 8/15 * 1/2 = 4/15.
    km = s.first_offer_survival(600.0)
    assert km.times == (60.0, 120.0, 300.0)
    assert km.survival == pytest.approx((4 / 5, 8 / 15, 4 / 15))
    m = s.metrics(600.0)
    assert m["wait_first_offer_p50_s"] == 300.0  # 1 - 8/15 = 0.47 at 120 s; 0.73 at 300 s
    assert m["wait_first_offer_p90_s"] is None  # the curve stops at 1 - 4/15: "over 600 s"
    assert m["offered_within_5min"] == pytest.approx(11 / 15, abs=1e-6)
    assert m["first_offer_waits_s"] == waits
    assert m["first_offer_observed"] == seen
    # the guest who left is neither dropped (that gives 3/4, 1/2, 1/4) nor counted offered
    assert m["guests_offered"] == 3


def test_a_guest_who_left_unoffered_and_came_back_stays_censored_at_its_first_departure():
    s = Serving([1.0], None, np.random.default_rng(0), present=[True])
    s.leave(0, 50.0)
    s.arrive(0, 200.0)
    s.serve(210.0, [0])
    assert s.first_offer_waits(600.0) == ([50.0], [False])


def test_waits_to_a_first_offer_in_a_run_of_the_simulator():
    # The robot stands still for 120 s, its IR facing two guests in reach, offering nothing;
    # one guest leaves at 30 s, one comes in at 40 s, one never comes: 2 of 3 in the room.
    here = GuestSpec("stand", (1.3, 0.0))
    gone = GuestSpec("stand", (0.0, 1.3), leave_s=30.0)
    late = GuestSpec("stand", (-1.3, 0.0), arrive_s=40.0)
    never = GuestSpec("stand", (0.0, -1.3), arrive_s=500.0)
    far = Box((6.0, 6.0), (0.2, 0.2))
    world = World(objects=(far,), guests=(here, gone, late, never), start=(0.0, 0.0))
    driver = SimDriver.open(DEFAULT, world, 0)
    for _ in range(int(120.0 / 0.05)):
        driver.advance(0.05)
    m = driver.truth().metrics
    waits, seen = m["first_offer_waits_s"], m["first_offer_observed"]
    assert seen == [False, False, False]
    assert waits == pytest.approx([120.0, 30.0, 80.0], abs=0.06)  # one 50 ms step of slack
    assert m["wait_first_offer_p50_s"] is None and m["offered_within_5min"] == 0.0
