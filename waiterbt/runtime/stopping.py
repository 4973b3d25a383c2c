"""Bringing the robot to rest when a run ends, however it ends.

The tree finishing, the duration running out, Ctrl-C, a kill or a driver fault all end in
:func:`bring_to_rest`: the engine stops the robot (smoothly, or at the emergency limits when
interrupted) while the run keeps ticking without the tree -- so the stop is in the trace --
and the driver is then told zero whatever happened. The tree's e-stop guards still watch a
smooth stop: when one of their rules finds the way ahead blocked (someone walks into the
stopping robot), the rest of the stop is at the emergency limits. A stop that has not
finished after :data:`STOP_TIMEOUT_S` is cut short with a zero command.
"""

from __future__ import annotations

import logging
import time

from waiterbt.runtime.view import RunControl
from waiterbt.world.events import INCIDENTS

#: longest a stop at the end of a run may take before the driver is simply told zero
STOP_TIMEOUT_S = 5.0


def bring_to_rest(run: RunControl, emergency: bool = False) -> tuple[type, float] | None:
    """Stop the robot through the engine (recorded as ``stop`` ticks), then command zero.

    Args:
        run: the run whose robot to stop.
        emergency: stop at the emergency limits (Ctrl-C, a kill) instead of smoothly.

    Returns:
        The first incident of the stop, ``(Collision or Spill, mission time)``
        (:mod:`waiterbt.world.events`), or None.
    """
    incident: tuple[type, float] | None = None
    if run.driver is None:
        return None
    interrupts = run.interrupts
    noted = interrupts.count
    try:
        if run.ctx.moving():
            run.engine.stop("emergency" if emergency else "smooth")
            limit = run.ticks + round(STOP_TIMEOUT_S / run.dt)
            deadline = time.monotonic()
            # another Ctrl-C (noted between ticks) cuts the stop to zero at once
            while run.ctx.moving() and run.ticks < limit and interrupts.count == noted:
                if run.realtime:
                    deadline = run.wait(deadline)
                if not emergency and _guard_sees_danger(run):
                    emergency = True
                    run.engine.stop("emergency")
                t = run.ticks * run.dt
                run.tick(tree=False)
                truth = run.truth
                if incident is None and truth is not None and truth.events:
                    for kind in INCIDENTS:
                        if any(isinstance(event, kind) for event in truth.events):
                            incident = (kind, t)
                            break
    except KeyboardInterrupt:
        pass  # an interrupt not deferred (a third Ctrl-C, or off the main thread): zero now
    finally:
        run.driver.stop()
    return incident


def _guard_sees_danger(run: RunControl) -> bool:
    """Does one of the tree's e-stop guards find the way ahead blocked now?"""
    ctx = run.ctx
    rules = ctx.guard.clear_rules()
    if not rules or ctx.obs is None:
        return False
    vx, vy = ctx.motion.velocity
    return rules.blocked(ctx.obs.ranges, ctx.pose(), vx, vy) is not None


def halt(run: RunControl) -> None:
    """Command zero at once, with whatever the driver can still send (after a fault)."""
    if run.driver is not None:
        try:
            run.driver.stop()
        except Exception as exc:  # noqa: BLE001 - after a fault, whatever can be sent is sent
            logging.getLogger("waiterbt").error("the zero command after the fault failed: %s", exc)
