"""``short_wait``: stopped short of a standing guest on the way to a table, ``deliver`` plans
a way round after ``short_wait`` instead of the guard's ``hold_timeout``
(docs/serving.md#stopped-short-on-a-leg)."""

from __future__ import annotations

from pathlib import Path

import pytest

ROBOT = Path(__file__).resolve().parents[2] / "robots" / "esther_tray.yaml"

# a guest stands on the straight way from the bar to t1, which the map does not know: the IR
# sees them on the way, the speed cap stops the robot short of them (no e-stop)
ROOM = """\
room: {width: 6, height: 7}
robot: {start: [3, 5.7]}
objects:
  - box: {name: bar, at: [3, 6.7], size: [2, 0.6]}
  - table: {name: t1, at: [3, 1.0], radius: 0.4}
guests:
  - stand: {at: [3, 3.3]}
orders:
  - {at: 1 s, table: t1, drinks: 1}
"""

MISSION = """\
mission: t
duration: 60
limits: {{speed: 0.3, accel: 0.5, jerk: 2.0, emergency: {{accel: 1.0, jerk: 5.0}}}}
robot: {robot}
world: room.yaml
tree:
  selector:
    - estop_guard: {{range: 0.3, mode: resume, clear_for: 1 s, hold_timeout: 5 s}}
    - sequence:
        - navigate: {{to: bar}}
        - next_orders: {{wait_for: 10 s}}
        - load: {{seconds_per_glass: 2 s}}
        - deliver: {{seconds_per_glass: 1 s{extra}}}
"""


def events(ran) -> list[tuple[float, str]]:
    tr = ran.trace
    return [(t, x) for t, e in zip(tr["t"], tr["event"], strict=True) if e for x in e.split(";")]


@pytest.mark.parametrize(
    ("extra", "wait_s", "handed_s"), [("", 5.0, 25.3), (", short_wait: 2 s", 2.0, 22.3)]
)
def test_stopped_short_of_a_guest_the_leg_plans_round_after_short_wait(
    run, tmp_path, extra, wait_s, handed_s
):
    # without short_wait the leg waits the guard's hold_timeout (5 s) before it plans round
    # the guest; with 2 s it plans round 2 s after stopping, and the drinks come 3 s sooner
    (tmp_path / "room.yaml").write_text(ROOM)
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION.format(robot=ROBOT, extra=extra))
    ran = run(str(mission), seed=1)
    s = ran.summary
    assert s["status"] == "success" and s["collisions"] == 0 and not s["spilled"]
    assert s["estops"] == 0
    evs = events(ran)
    stopped = [t for t, e in evs if e == "navigate: stopped short of something on the way to t1"]
    assert len(stopped) == 1
    replans = [t for t, e in evs if t > stopped[0] and e.endswith(" legs to t1")]
    assert replans and replans[0] - stopped[0] == pytest.approx(wait_s, abs=1e-6)
    ((_, _, _, handed),) = s["order_log"]
    assert handed == pytest.approx(handed_s, abs=1e-6)
