"""Glass-aware emergency stops of the ``slosh`` profile (docs/motion.md).

The worst case: cruising at the top speed (the diagonal wheel cap, 0.4879 m/s) with the liquid
already ringing at half the freeboard (the most the ``slosh`` profile's margin lets a motion
leave), at every phase of its sloshing.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

from waiterbt.motion.engine import MotionEngine
from waiterbt.motion.limits import EMERGENCY, Limits
from waiterbt.motion.slosh import Glass

DT = 0.05
GLASS = Glass()
TOP = 0.4879
LIMITS = Limits(TOP, 1.52, 512.0)  # missions/rhombus_slosh.yaml
#: the e-stop from cruise, run as bench/estop_phase.py runs it (one harness, not two)
_SPEC = importlib.util.spec_from_file_location(
    "estop_phase", Path(__file__).resolve().parent.parent / "bench" / "estop_phase.py"
)
assert _SPEC is not None and _SPEC.loader is not None
BENCH = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(BENCH)
assert BENCH.DT == DT and BENCH.TOP == TOP
PHASES = [2.0 * math.pi * k / 24 for k in range(24)]


def estop(
    profile: str,
    phase: float,
    amplitude_m: float,
    within: float | None = None,
    glass_stops: bool | None = None,
    limits: Limits = LIMITS,
):
    """(peak rise / freeboard, true stopping distance m, engine) of an e-stop from cruise."""
    engine = MotionEngine(limits, EMERGENCY, profile=profile, glass=GLASS, glass_stops=glass_stops)
    engine.stop_within_m = within
    ratio, distance = BENCH.estop(engine, GLASS, phase, amplitude_m)  # bench/estop_phase.py's
    return ratio, distance, engine


def test_an_emergency_stop_from_the_top_speed_never_spills_at_any_slosh_phase():
    runs = [estop("slosh", phase, 0.5 * GLASS.freeboard_m) for phase in PHASES]
    worst = max(r[0] for r in runs)
    assert worst < 0.9  # measured 0.813 (the stop is chosen for a predicted 0.8)
    assert max(r[1] for r in runs) < 0.21  # measured 0.110-0.203 m, by phase


def test_the_fixed_emergency_stop_spills_where_the_glass_aware_one_does_not():
    # the same mission's fixed rule (the harder of the emergency and mission limits:
    # 1.52 m/s², 512 m/s³) from the same states: measured 1.127 of the freeboard at worst
    worst = max(
        estop("optimal", phase, 0.5 * GLASS.freeboard_m, glass_stops=False)[0] for phase in PHASES
    )
    assert worst > 1.0


def test_a_stop_with_a_still_glass_is_short():
    ratio, distance, engine = estop("slosh", 0.0, 0.0)
    assert ratio < 0.8
    assert distance < 0.14  # measured 0.130 m (0.093 m commanded; the 0.1 s lag overruns)
    assert engine.last_stop is not None and engine.last_stop[0].accel >= 1.6  # measured 2.0


def test_a_stop_within_a_distance_is_kept_within_it_when_one_is_safe():
    _, free_distance, free = estop("slosh", PHASES[20], 0.5 * GLASS.freeboard_m)
    assert free.last_stop is not None
    limit = 0.8 * free.last_stop[2]
    ratio, _, bound = estop("slosh", PHASES[20], 0.5 * GLASS.freeboard_m, within=limit)
    assert bound.last_stop is not None
    assert bound.last_stop[2] <= limit  # within the room, even if it is harder on the glass
    assert bound.last_stop[1] >= free.last_stop[1]
