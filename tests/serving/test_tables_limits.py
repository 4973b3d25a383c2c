"""The table-service missions' limits (``missions/tables.yaml``, ``tables_single.yaml``):
the legs start and stop at 0.5 m/s², 2 m/s³ (the speed 0.3 m/s and the emergency stop
unchanged), inside the slosh margin the delivered glasses are judged by, e-stops included
(docs/serving.md#table-service; docs/benchmarks.md, "Ninth round")."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from waiterbt.mission.loader import load_mission
from waiterbt.motion.limits import Limits

ROOT = Path(__file__).resolve().parents[2]
TABLES = ROOT / "missions" / "tables.yaml"
SINGLE = ROOT / "missions" / "tables_single.yaml"
ROBOT = ROOT / "robots" / "esther_tray.yaml"
#: the limits of the tables missions before this round (main at 332583c)
BEFORE = Limits(0.3, 0.3, 0.5)
#: deliver's slosh_margin (navigate's default): a delivered glass's peak must stay within it
MARGIN = 0.5

_SPEC = importlib.util.spec_from_file_location(
    "tables_estop_start", ROOT / "bench" / "tables_estop_start.py"
)
assert _SPEC is not None and _SPEC.loader is not None
BENCH = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(BENCH)

ROOM = """\
room: {width: 6, height: 5}
robot: {start: [3, 3.85]}
objects:
  - box: {name: bar, at: [3, 4.7], size: [2, 0.6]}
  - table: {name: t1, at: [1.2, 1.2], radius: 0.4}
  - table: {name: t2, at: [4.8, 1.2], radius: 0.4}
orders:
  - {at: 0 s, table: t1, drinks: 2}
  - {at: 0 s, table: t2, drinks: 1}
"""


def _mission(tmp_path: Path, limits: Limits) -> Path:
    (tmp_path / "room.yaml").write_text(ROOM)
    path = tmp_path / f"m_{limits.accel:g}_{limits.jerk:g}.yaml"
    path.write_text(
        "mission: t\nduration: 150\n"
        f"limits: {{speed: {limits.speed}, accel: {limits.accel}, jerk: {limits.jerk},"
        " emergency: {accel: 1.0, jerk: 5.0}}\n"
        f"robot: {ROBOT}\nworld: room.yaml\ntree:\n  sequence:\n"
        "    - navigate: {to: bar}\n    - next_orders: {wait_for: 10 s}\n"
        "    - load: {seconds_per_glass: 2 s}\n    - deliver: {seconds_per_glass: 1 s}\n"
        "    - navigate: {to: bar}\n"
    )
    return path


def test_both_tables_missions_drive_at_the_same_limits():
    # one table a trip stays a fair comparison: the same legs, the same e-stops
    a, b = load_mission(TABLES), load_mission(SINGLE)
    assert (a.limits, a.emergency, a.profile) == (b.limits, b.emergency, b.profile)


def test_the_tables_legs_get_the_drinks_to_the_tables_sooner_inside_the_margin(run, tmp_path):
    """Two orders, two tables 3.6 m apart and the way back: the same trip at the tables
    missions' limits against those before (0.3 m/s², 0.5 m/s³). On main (the same limits)
    the times are the same and this fails."""
    limits = load_mission(TABLES).limits
    assert limits.speed == BEFORE.speed  # the guard's stop from the top speed unchanged
    times, ends = {}, {}
    for lim in (BEFORE, limits):
        ran = run(str(_mission(tmp_path, lim)), seed=1)
        s = ran.summary
        assert s["status"] == "success" and s["collisions"] == 0 and not s["spilled"]
        assert s["orders_delivered"] == 2 and s["delivered_glasses_in_margin"] is True
        assert s["delivered_glass_slosh_max"] <= MARGIN
        times[lim] = sum(handed - at for at, _t, _d, handed in s["order_log"])
        ends[lim] = s["sim_time_s"]
    # a rest-to-rest leg at 0.5 m/s², 2 m/s³ starts and stops about 0.75 s sooner than at
    # 0.3 m/s², 0.5 m/s³ (travel_time_s): the two orders' times summed 33.1 -> 29.35 s, the
    # trip and the way back 30.8 -> 27.8 s
    assert times[limits] < times[BEFORE] - 2.5, times
    assert ends[limits] < ends[BEFORE] - 2.0, ends


@pytest.mark.parametrize("mission", [TABLES, SINGLE], ids=["tables", "tables_single"])
def test_an_emergency_stop_anywhere_in_a_start_or_a_stop_keeps_the_glass_in_the_margin(mission):
    # at every tick of a start from rest and of a smooth stop from the top speed (the liquid
    # ringing from the start), the e-stop at the mission's emergency limits: the worst peak
    # stays within deliver's margin, as at the limits before
    case = BENCH.case_of(str(mission))
    worst, own, _leg = BENCH.worst(case)
    before, _, _ = BENCH.worst(BENCH.Case(BEFORE, case.emergency, case.robot, case.dt))
    assert worst <= MARGIN and own <= MARGIN
    assert before <= MARGIN
