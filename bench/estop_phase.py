"""Emergency stops from the top speed at every slosh phase: glass-aware against today's fixed
rule, for the default S-curve and the slosh profile (docs/motion.md#glass-aware-emergency-stops).

    python bench/estop_phase.py [--phases 16] [--amplitude 0.5]

Cruising at the top speed (0.4879 m/s, the diagonal wheel cap) with the liquid ringing at
``--amplitude`` of the freeboard, at each of ``--phases`` phases of its sloshing, the engine
is told to stop (``emergency``) and the simulator's base (0.1 s motor lag) and glass are run
until 3 s after the command is at rest. Printed per mission limits and stop rule: the worst
peak rise over the freeboard, how many phases spill, and the true stopping distance (m).
"""

from __future__ import annotations

import argparse
import math

from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import EMERGENCY, Limits
from waiterbt.motion.slosh import Glass
from waiterbt.robot.profile import DEFAULT
from waiterbt.sim.base import OmniBase

DT = 0.05
TOP = 0.4879
CASES = (
    ("rhombus_slosh 1.52/512", Limits(TOP, 1.52, 512.0)),
    ("evening accel 0.3/0.5", Limits(TOP, 0.3, 0.5)),
)


def estop(engine: MotionEngine, glass: Glass, phase: float, amplitude_m: float):
    """(peak rise / freeboard, true stopping distance m) of an e-stop from cruise."""
    base = OmniBase(DEFAULT.wheels, DEFAULT.wheels.motor_lag_s, glass)
    base.command(TOP, 0.0)
    base.x[1, 0] = TOP
    eta = amplitude_m * math.cos(phase)
    eta_dot = -amplitude_m * glass.omega1 * math.sin(phase)
    base.x[2, 0], base.x[3, 0] = eta, eta_dot
    if engine.observer is not None:  # the engine's model of the glass knows it too
        engine.observer.x[:, 0] = (TOP, eta, eta_dot)
    state = MotionState(velocity=(TOP, 0.0))
    engine.velocity(TOP, 0.0)
    state = engine.step(state, DT).state
    base.command(*state.velocity)
    base.advance(DT)
    x0 = base.position[0]
    engine.stop("emergency")
    peak = 0.0
    for _ in range(400):
        out = engine.step(state, DT)
        state = out.state
        base.command(*state.velocity)
        peak = max(peak, base.advance(DT))
        if out.reached:
            break
    for _ in range(round(3.0 / DT)):
        peak = max(peak, base.advance(DT))
    return peak / glass.freeboard_m, base.position[0] - x0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phases", type=int, default=16)
    parser.add_argument("--amplitude", type=float, default=0.5, help="share of the freeboard")
    args = parser.parse_args()
    glass = Glass()
    phases = [2.0 * math.pi * k / args.phases for k in range(args.phases)]
    print(
        f"| mission limits | profile | stop rule | worst peak | spills of {args.phases} |"
        " distance m (min-max) |"
    )
    print("|---|---|---|---|---|---|")
    for name, limits in CASES:
        for profile, aware in (("optimal", False), ("optimal", True), ("slosh", True)):
            runs = []
            for phase in phases:
                engine = MotionEngine(
                    limits, EMERGENCY, profile=profile, glass=glass, glass_stops=aware
                )
                runs.append(estop(engine, glass, phase, args.amplitude * glass.freeboard_m))
            rule = "glass-aware" if aware else "fixed (today's default)"
            print(
                f"| {name} | {profile} | {rule} | {max(r[0] for r in runs):.3f} |"
                f" {sum(r[0] > 1.0 for r in runs)} |"
                f" {min(r[1] for r in runs):.3f}-{max(r[1] for r in runs):.3f} |"
            )


if __name__ == "__main__":
    main()
