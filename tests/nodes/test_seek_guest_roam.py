"""seek_guest's roam shares its path with the guard and eases up before people on it."""

from __future__ import annotations

from pathlib import Path

import waiterbt

ROBOT = Path(__file__).resolve().parents[2] / "robots" / "esther_tray.yaml"

ROOM = """\
room: {width: 6, height: 6}
robot: {start: [1, 1]}
objects:
  - table: {name: table, at: [3, 4.5], radius: 0.5}
  - box: {name: bar, at: [5.5, 1], size: [0.6, 1.5]}
"""
MISSION = """\
mission: roam
duration: 40
limits: {{speed: 0.3, accel: 0.3, jerk: 0.5, emergency: {{accel: 1.0, jerk: 5.0}}}}
robot: {robot}
world: {world}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {{range: 0.3}}
        - seek_guest: {{dock_range: 0.8}}
"""


class _Shared:
    """Counts the ticks seek_guest roams, and those in which the guard has its path."""

    def __init__(self) -> None:
        self.roaming = self.shared = 0

    def open(self, run) -> None:  # noqa: ANN001 - the RunView protocol
        pass

    def tick(self, run, record) -> None:  # noqa: ANN001
        tip = record._tree.tip() if record._tree is not None else None
        if tip is None or getattr(tip, "TYPE", "") != "seek_guest" or tip.follower is None:
            return
        self.roaming += 1
        self.shared += run.ctx.guard.hold.swept is not None

    def close(self, run) -> None:  # noqa: ANN001
        pass


def test_the_roam_shares_its_path_with_the_guard(tmp_path):
    # before, only navigate shared its path: the guard judged the roam by a straight ray
    # along the heading, and the roam had no slow-down before the people on its path
    (tmp_path / "room.yaml").write_text(ROOM)
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION.format(robot=ROBOT, world=tmp_path / "room.yaml"))
    seen = _Shared()
    summary = waiterbt.run_mission(waiterbt.load_mission(mission), seed=2, recorders=[seen])
    assert summary.as_dict()["collisions"] == 0
    assert seen.roaming > 200  # it roamed most of the 40 s (800 ticks)
    assert seen.shared == seen.roaming


class _People:
    """While seek_guest roams: the ticks whose shared path says which echoes are people, and
    those in which it marks one (a guest's echo the map does not explain)."""

    def __init__(self) -> None:
        self.roaming = self.told = self.marked = 0

    def open(self, run) -> None:  # noqa: ANN001 - the RunView protocol
        pass

    def tick(self, run, record) -> None:  # noqa: ANN001
        tip = record._tree.tip() if record._tree is not None else None
        swept = run.ctx.guard.hold.swept
        if tip is None or getattr(tip, "TYPE", "") != "seek_guest" or swept is None:
            return
        self.roaming += 1
        if swept.people is not None:
            self.told += 1
            self.marked += bool(any(swept.people(record.obs.ranges, record.obs.pose)))

    def close(self, run) -> None:  # noqa: ANN001
        pass


def test_the_roam_tells_the_guard_which_echoes_are_people():
    # the evening in the randomised ballroom, seeds 95 and 27 (speed3 merged, before): the
    # roam drove at 0.28 m/s into a standing guest seen at a cone's edge straight along its
    # motion, 11-18 degrees off the way to its next vertex: the roam did not mark people on
    # the path it shared, so the guard judged that straight way over the stopping distance
    # only (navigate's path marks them: someone ahead within the range stops the robot).
    # Now the roam marks them too: the guard's person-ahead check and the wedge beside a
    # cone hold for it
    summary = waiterbt.run_mission(
        "missions/evening.yaml",
        world="missions/worlds/ballroom_random.yaml",
        seed=95,
        duration=40,
        recorders=[seen := _People()],
    )
    assert summary.as_dict()["collisions"] == 0
    assert seen.roaming >= 20  # ticks it roamed with a shared path (26 in these 40 s)
    assert seen.told == seen.roaming
    assert seen.marked > 0
