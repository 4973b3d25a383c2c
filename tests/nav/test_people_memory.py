"""The people memory: where people were seen lately, kept across a step back, a turn or the
gap between two IR cones (docs/navigation.md#people-remembered)."""

from __future__ import annotations

import math

import numpy as np

from waiterbt.nav.people import MEMORY_S, PeopleMemory

#: the default IR: eight sensors 45 degrees apart, 17 degree cones, 1.2 m range
BEARINGS = np.radians([157.5, 112.5, 67.5, 22.5, -22.5, -67.5, -112.5, -157.5])
RADIUS = 0.2
INF = math.inf


def _frame(sensor: int, reading: float) -> tuple[list[float], np.ndarray]:
    ranges = [INF] * 8
    ranges[sensor] = reading
    mask = np.zeros(8, dtype=bool)
    mask[sensor] = True
    return ranges, mask


def _seen_ahead(memory: PeopleMemory) -> tuple[float, float]:
    # a guest 0.4 m from the rim along sensor 3 (22.5 degrees), seen from the origin
    ranges, mask = _frame(3, 0.4)
    memory.see(0.0, (0.0, 0.0), ranges, BEARINGS, RADIUS, mask)
    (point, ray), = memory.echoes()
    assert math.isclose(math.hypot(*ray), 1.0)
    return point


def test_a_guest_out_of_the_irs_sight_is_remembered_until_the_memory_runs_out():
    memory = PeopleMemory(17.0, 1.2)
    x, y = _seen_ahead(memory)
    assert math.isclose(math.hypot(x, y), 0.6)  # the robot's radius plus the reading
    # stepped back 1.5 m away from them: beyond the IR's range, nothing seen -- kept
    nothing = np.zeros(8, dtype=bool)
    back = (-1.5 * math.cos(BEARINGS[3]), -1.5 * math.sin(BEARINGS[3]))
    memory.see(MEMORY_S - 1.0, back, [INF] * 8, BEARINGS, RADIUS, nothing)
    assert [p for p, _ in memory.echoes()] == [(x, y)]
    # ... and forgotten once MEMORY_S has passed since they were last seen
    memory.see(MEMORY_S + 0.1, back, [INF] * 8, BEARINGS, RADIUS, nothing)
    assert memory.echoes() == []


def test_a_guest_in_the_gap_between_two_cones_is_remembered():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    # the robot turns (its sensors, in the map frame, turn by 22.5 degrees): the guest is
    # 22.5 degrees, between the cones of sensors 2 and 3, now at 45 and 0 degrees (each
    # 8.5 degrees either side of its bearing): no cone covers them, nothing is seen
    turned = BEARINGS - math.radians(22.5)
    memory.see(1.0, (0.0, 0.0), [INF] * 8, turned, RADIUS, np.zeros(8, dtype=bool))
    assert len(memory.echoes()) == 1


def test_a_guest_the_ir_sees_through_is_forgotten_at_once():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    # the same cone reads nothing within its 1.2 m: the guest has moved on
    memory.see(1.0, (0.0, 0.0), [INF] * 8, BEARINGS, RADIUS, np.zeros(8, dtype=bool))
    assert memory.echoes() == []
    # ... and a reading beyond where they stood (a wall behind them) says the same
    _seen_ahead(memory)
    ranges = [INF] * 8
    ranges[3] = 0.9
    memory.see(1.0, (0.0, 0.0), ranges, BEARINGS, RADIUS, np.zeros(8, dtype=bool))
    assert memory.echoes() == []


def test_a_nearer_reading_or_a_lost_one_does_not_forget_a_guest():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    for reading in (0.3, math.nan, -INF):  # someone nearer, no data, closer than the minimum
        ranges = [INF] * 8
        ranges[3] = reading
        memory.see(1.0, (0.0, 0.0), ranges, BEARINGS, RADIUS, np.zeros(8, dtype=bool))
        assert len(memory.echoes()) == 1, reading


def test_a_guest_seen_again_is_refreshed_not_doubled():
    memory = PeopleMemory(17.0, 1.2)
    _seen_ahead(memory)
    for t in range(1, 30):  # seen again every second, a centimetre apart: one echo, kept
        ranges, mask = _frame(3, 0.4 + 0.01 * (t % 2))
        memory.see(float(t), (0.0, 0.0), ranges, BEARINGS, RADIUS, mask)
    assert len(memory.echoes()) == 1
