"""random_direction: warm-up, averaging, acceptance, fall-back, reproducible draws."""

from __future__ import annotations

from tests.conftest import MISSIONS

HALLWAY = MISSIONS / "worlds" / "hallway.yaml"


def _directions(ran) -> list[tuple[int, str]]:
    return [
        (i, e)
        for i, row in enumerate(ran.trace["event"])
        for e in row.split(";")
        if e.startswith("direction")
    ]


def _mission(**params) -> str:
    args = ", ".join(f"{k}: {v}" for k, v in params.items())
    return f"""\
mission: pick
world: {HALLWAY}
tree:
  random_direction: {{{args}}}
"""


def test_hallway_only_forward_is_accepted(run):
    for seed in range(4):
        ran = run(_mission(), seed=seed)
        assert [e for _, e in _directions(ran)] == ["direction 3"]


def test_warm_up_then_samples_per_draw(run):
    ran = run(_mission(warmup=50, samples=3))
    ((tick, _),) = _directions(ran)
    # 50 warm-up ticks, then a whole number of 3-reading draws
    assert tick >= 52 and (tick - 52) % 3 == 0


def test_the_reports_fallback_goes_forward_at_once(run):
    ran = run(_mission(warmup=0, samples=3, fallback="forward"), seed=1)
    ((tick, event),) = _directions(ran)
    assert event == "direction 3" and tick == 2


BOXED_IN = """\
world: boxed in
room: {width: 1.1, height: 1.1}
robot: {start: [0.55, 0.55]}
"""


def test_max_draws_fails_when_every_direction_is_blocked(run, tmp_path):
    (tmp_path / "boxed.yaml").write_text(BOXED_IN)
    tree = "tree:\n  random_direction: {warmup: 0, samples: 1, max_draws: 4}\n"
    ran = run(f"mission: boxed in\nworld: {tmp_path / 'boxed.yaml'}\n" + tree)
    assert ran.exit_code == 1 and ran.summary["status"] == "failure"
    assert ran.summary["ticks"] == 4  # one reading per draw, four draws
    # with max_draws 0 (the default) it keeps waiting for a way to open
    tree = "duration: 5\ntree:\n  random_direction: {warmup: 0}\n"
    waits = run(f"mission: boxed in\nworld: {tmp_path / 'boxed.yaml'}\n" + tree)
    assert waits.exit_code == 0 and waits.summary["status"] == "completed"
    assert _directions(waits) == []


DRAWS = """\
mission: draws
tree:
  repeat: {count: 12, child: {random_direction: {warmup: 0, samples: 1}}}
"""


def test_draws_are_reproducible_from_the_seed_and_differ_between_seeds(run):
    """In the empty world every direction is free: the draws are the seed's random stream."""
    draws = {seed: [e for _, e in _directions(run(DRAWS, seed=seed))] for seed in range(4)}
    assert all(len(d) == 12 for d in draws.values())
    assert [e for _, e in _directions(run(DRAWS, seed=2))] == draws[2]
    assert len({tuple(d) for d in draws.values()}) == 4  # every seed its own sequence
    assert len({e for d in draws.values() for e in d}) >= 6  # not stuck on a few directions


def test_a_direction_the_guard_blocks_is_never_drawn(run, tmp_path):
    """A guest 7 cm from the rim at the robot's left: the guard's corridor blocks the
    directions towards it (Y+, and X-Y+/X+Y+), so the roam never draws them."""
    (tmp_path / "beside.yaml").write_text(
        "world: beside\nroom: {width: 6, height: 6}\nrobot: {start: [3, 3]}\n"
        "guests:\n  - stand: {at: [3.0, 3.57]}\n"
    )
    tree = (
        "tree:\n  selector:\n    - estop_guard: {range: 0.3}\n"
        "    - repeat: {count: 30, child: {random_direction: {warmup: 5, samples: 1}}}\n"
    )
    drawn = set()
    for seed in range(3):
        ran = run(f"mission: m\nworld: {tmp_path / 'beside.yaml'}\n" + tree, seed=seed)
        drawn |= {e for _, e in _directions(ran)}
    assert "direction 7" not in drawn and "direction 1" not in drawn
    assert "direction 2" not in drawn
    assert {"direction 8", "direction 5", "direction 6"} <= drawn  # away from the guest


POCKET = """\
world: pocket
room: {width: 3, height: 3}
robot: {start: [0.5, 0.5]}
objects:
  - box: {name: east, at: [1.5, 0.45], size: [0.3, 0.9]}
  - box: {name: north, at: [0.45, 1.5], size: [0.9, 0.3]}
"""

POCKET_ROAM = """\
mission: pocket
duration: 150
limits: {{speed: 0.1, accel: 0.1, jerk: 0.1, emergency: {{accel: 1.0, jerk: 5.0}}}}
world: {world}
tree:
  repeat:
    child:
      selector:
        - estop_guard: {{range: 0.3}}
        - sequence:
            - random_direction: {{samples: 3, clear_range: 0.8{extra}}}
            - accelerate
            - cruise: {{dock_range: 0.8, dock_radius: 0.2}}
            - dock
            - serve: {{seconds: 10}}
"""


def test_a_roam_hemmed_in_a_corner_takes_the_clearest_way_out(run, tmp_path):
    # the robot starts in a corner between two boxes 0.6 m off: no direction is clear beyond
    # clear_range (0.8 m; the best 0.66 m). With the default it draws for ever and the run
    # ends `held` after 60 s (as on 0bdaa24, where there was nothing else); with
    # `hemmed_in: clearest` it takes the clearest way the guard allows, never straight back,
    # and leaves the pocket
    world = tmp_path / "pocket.yaml"
    world.write_text(POCKET)
    held = run(POCKET_ROAM.format(world=world, extra=""), seed=0)
    assert held.summary["status"] == "held"
    ran = run(POCKET_ROAM.format(world=world, extra=", hemmed_in: clearest"), seed=0)
    s = ran.summary
    assert s["status"] == "completed" and s["collisions"] == 0
    events = [e for row in ran.trace["event"] for e in row.split(";") if e]
    assert any(e.startswith("random_direction: hemmed in: the clearest way") for e in events)
    out = [
        (float(x), float(y))
        for x, y in zip(ran.trace["true_x"], ran.trace["true_y"])
        if float(x) > 0.6 and float(y) > 0.6  # past both boxes' inner corners (odometry)
    ]
    assert out  # out of the pocket
