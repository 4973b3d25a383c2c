"""Emergency stops that never spill, for the default S-curve too (docs/motion.md): from the
top speed with the liquid ringing at half the freeboard, at 16 phases of its sloshing."""

from __future__ import annotations

import math

import pytest

from tests.test_motion_estop import GLASS, estop

PHASES = [2.0 * math.pi * k / 16 for k in range(16)]


@pytest.mark.parametrize("profile", ["optimal", "slosh"])
def test_no_emergency_stop_spills_at_any_phase(profile: str) -> None:
    runs = [estop(profile, phase, 0.5 * GLASS.freeboard_m) for phase in PHASES]
    assert max(r[0] for r in runs) < 0.9  # the stop is chosen for a predicted 0.8
    assert max(r[1] for r in runs) < 0.25


def test_the_default_profile_stops_as_today_when_that_is_safe() -> None:
    """A still glass: the emergency limits themselves (the shortest of the ladder)."""
    ratio, distance, engine = estop("optimal", 0.0, 0.0)
    assert engine.last_stop is not None
    assert engine.last_stop[0] == engine.emergency_limits
    assert ratio < 0.8 and distance < 0.14


def test_a_stop_within_the_guards_room_is_kept_within_it() -> None:
    _, _, free = estop("optimal", PHASES[3], 0.5 * GLASS.freeboard_m)
    assert free.last_stop is not None
    limit = 0.9 * free.last_stop[2]
    _, _, bound = estop("optimal", PHASES[3], 0.5 * GLASS.freeboard_m, within=limit)
    assert bound.last_stop is not None and bound.last_stop[2] <= limit


def test_the_guard_bounds_the_stop_by_its_range(tmp_path) -> None:
    """The guard's range less the latency's run-on (and its spare) is the engine's room."""
    from waiterbt.mission.loader import load_mission_text
    from waiterbt.runtime.runner import Run, RunOptions

    (tmp_path / "ahead.yaml").write_text(
        "world: box ahead\nrobot: {start: [0, 0]}\n"
        "objects:\n  - box: {at: [1.35, 0], size: [0.2, 2]}\n"
    )
    text = f"""\
mission: guard room
duration: 30
world: {tmp_path / "ahead.yaml"}
tree:
  selector:
    - estop_guard: {{range: 0.3, stop: emergency}}
    - sequence:
        - accelerate: {{direction: 3}}
        - wait: {{seconds: 60}}
"""
    r = Run(load_mission_text(text, base=tmp_path), RunOptions(seed=0))
    summary = r.execute().summary
    assert summary["estops"] == 1 and summary["collisions"] == 0
    # 0.3 m less 0.1 m/s x 0.1 s of motor lag less the guard's 3 cm spare
    assert r.engine.stop_within_m == pytest.approx(0.3 - 0.1 * 0.1 - 0.03, abs=1e-3)
