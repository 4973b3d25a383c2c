"""Serving metrics: who was offered a drink, who took one, who waited longest (the simulator's
judge of a waiter, ``docs/serving.md``).

The ``serve`` node emits a :class:`~waiterbt.world.events.Serve` when it starts; the simulator
hands it to :meth:`Serving.serve` with the robot's true place and its heading of travel. A
serve is an **offer** when at least one guest is *within reach in front of the robot*:

- within reach: the gap between the guest's rim and the robot's rim is at most
  :data:`REACH_M` (0.9 m: the dock range of the cocktail roam, 0.8 m, plus what the robot
  rolls while it stops);
- in front: the bearing of the guest's centre is within :data:`FRONT_DEG` (60 degrees) of the
  robot's last heading of travel (the way it came in to dock). Before the robot has moved
  at all, every bearing counts.

Otherwise the serve is a **wasted dock**. In order of distance, every guest within reach in
front is offered a drink while the tray has one, and takes it with the probability of its
``thirst`` (world files, ``docs/worlds.md``); a serve to guests in reach with an empty tray
offers nothing and is no offer (``empty_tray_serves``). A **wait** is the time a guest spends
in the room without an offer: from its arrival (the start of the run for a guest there from
the start) or its last offer to its next offer, its departure or the end of the run;
``longest_wait_s`` is the longest of them all (kept, but no target: it saturates at the run's
length as soon as one guest is never offered a drink). The **wait to a first offer** runs
from a guest's (first) arrival to its first offer; a guest never offered is *censored* at
its departure or at the end of the run, and the waits of all guests make a Kaplan–Meier
curve (:mod:`waiterbt.core.survival`): its median and 90th percentile (None: the curve
never gets there, "over T s") and the share offered within 5 minutes. Only guests present
can be in reach (the simulator parks the absent far away, :mod:`waiterbt.sim.guests`);
:meth:`Serving.arrive` and :meth:`Serving.leave` open and close their waits.

The tray (``tray: {glasses: N}`` in the robot profile) holds ``N`` places; a drink taken
empties one, a restock at the bar fills them all. Each glass's peak slosh is followed from
the moment it is loaded to the moment it is taken (or the run ends). Without a tray the
robot carries as many drinks as are wanted and no per-glass figures are kept.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from waiterbt.core.survival import Survival, kaplan_meier
from waiterbt.world.events import DrinkTaken, EmptyTrayServe, Offer, WastedDock, WorldEvent

#: a guest is within reach when its rim is at most this far from the robot's rim (m)
REACH_M = 0.9
#: ... and in front when its bearing is within this angle of the heading of travel (deg)
FRONT_DEG = 60.0
#: a restock counts when the robot's rim is at most this far from the bar's outline (m)
BAR_REACH_M = 0.5
#: the share of guests offered a drink within this long of their arrival is a summary field (s)
WITHIN_S = 300.0


class Serving:
    """The offers, drinks and waits of one run, and the tray's glasses.

    ``thirst`` is each guest's chance of taking an offered drink; ``glasses`` the tray's
    places (None: no tray, drinks never run out); ``rng`` decides who takes one;
    ``present`` who is there at the start (None: everyone, and no one comes or goes).
    """

    def __init__(
        self,
        thirst: Sequence[float],
        glasses: int | None,
        rng: np.random.Generator,
        present: Sequence[bool] | None = None,
    ):
        n = len(thirst)
        self.thirst = [float(p) for p in thirst]
        self.rng = rng
        self.capacity = glasses
        self.glasses = glasses
        self.serves = 0
        self.offers = 0
        self.drinks = 0
        self.wasted = 0
        self.empty = 0  # serves with guests in reach but no glass on the tray
        self.restocks = 0
        self.offered: set[int] = set()
        #: how many offers each guest has had (a serve to several guests is one each)
        self.offers_to: list[int] = [0] * n
        #: comings and goings are followed (else everyone is there from start to end)
        self.scheduled = present is not None
        #: each guest's open wait began then (s); None: the guest is not in the room
        self._last_offer: list[float | None] = [0.0] * n
        if present is not None:
            self._last_offer = [0.0 if here else None for here in present]
        #: the guests who have been in the room at some time
        self.came = {g for g, last in enumerate(self._last_offer) if last is not None}
        #: when each guest first came in (s); the wait to a first offer starts there
        self.arrived_at: dict[int, float] = {g: 0.0 for g in self.came}
        #: when each guest was first offered a drink (s)
        self.first_offer_at: dict[int, float] = {}
        #: when each guest never offered a drink first left (s): its wait is censored there
        self.left_unoffered_at: dict[int, float] = {}
        self._longest_closed = 0.0
        #: the peak slosh ratio of each glass on the tray (loaded places only)
        self._carried: list[float] = [0.0] * (glasses or 0)
        #: the peak slosh ratio of each glass carried and taken
        self.delivered_peaks: list[float] = []

    # --- what the robot does -------------------------------------------------------------------
    def in_reach(
        self,
        robot_xy: tuple[float, float],
        robot_r: float,
        heading: tuple[float, float] | None,
        pos: np.ndarray,
        radius: np.ndarray,
    ) -> list[int]:
        """The guests within reach in front of the robot, nearest first."""
        if not len(radius):
            return []
        rel = pos - np.asarray(robot_xy, dtype=float)
        dist = np.sqrt(np.einsum("gj,gj->g", rel, rel))
        gap = dist - radius - robot_r
        near = gap <= REACH_M
        if heading is not None:
            hx, hy = heading
            cos = (rel[:, 0] * hx + rel[:, 1] * hy) / np.maximum(dist, 1e-12)
            near &= cos >= math.cos(math.radians(FRONT_DEG))
        idx = np.flatnonzero(near)
        return [int(i) for i in idx[np.argsort(gap[idx], kind="stable")]]

    def serve(self, t_s: float, guests: Sequence[int]) -> list[WorldEvent]:
        """A serve at ``t_s`` to ``guests`` (from :meth:`in_reach`); returns what came of it."""
        self.serves += 1
        if not guests:
            self.wasted += 1
            return [WastedDock()]
        if self.glasses is not None and self.glasses <= 0:
            self.empty += 1  # nothing to offer: not an offer, and no guest's wait ends
            return [EmptyTrayServe()]
        self.offers += 1
        events: list[WorldEvent] = []
        offered = 0
        for g in guests:
            if self.glasses is not None and self.glasses <= 0:
                break  # the last glass went to a nearer guest: the others were not offered one
            offered += 1
            last = self._last_offer[g]
            if last is None:  # not in the room: in_reach never returns such a guest
                raise ValueError(f"guest {g} was offered a drink while not in the room")
            self._longest_closed = max(self._longest_closed, t_s - last)
            self._last_offer[g] = t_s
            if g not in self.first_offer_at and g not in self.left_unoffered_at:
                self.first_offer_at[g] = t_s
            self.offered.add(g)
            self.offers_to[g] += 1
            if self.rng.random() < self.thirst[g]:
                self.drinks += 1
                events.append(DrinkTaken())
                if self.glasses is not None:
                    self.glasses -= 1
                    self.delivered_peaks.append(self._carried.pop(0))
        return [Offer(offered), *events]

    def arrive(self, g: int, t_s: float) -> None:
        """Guest ``g`` came into the room at ``t_s``: its wait begins."""
        self._last_offer[g] = t_s
        self.came.add(g)
        self.arrived_at.setdefault(g, t_s)

    def leave(self, g: int, t_s: float) -> None:
        """Guest ``g`` left at ``t_s``: its wait ends there, offered or not."""
        last = self._last_offer[g]
        if last is not None:
            self._longest_closed = max(self._longest_closed, t_s - last)
            if g not in self.first_offer_at:
                self.left_unoffered_at.setdefault(g, t_s)
        self._last_offer[g] = None

    def restock(self) -> int:
        """Fill every empty place of the tray; returns the glasses added."""
        if self.capacity is None or self.glasses is None:
            return 0
        added = self.capacity - self.glasses
        self.glasses = self.capacity
        self._carried += [0.0] * added
        self.restocks += 1
        return added

    # --- table service (waiterbt/sim/orders.py) --------------------------------------------------
    def load(self, glasses: int) -> int:
        """Put up to ``glasses`` glasses on the tray's empty places; returns the glasses added."""
        if self.capacity is None or self.glasses is None:
            return 0
        added = max(min(glasses, self.capacity - self.glasses), 0)
        self.glasses += added
        self._carried += [0.0] * added
        return added

    def hand_over(self, glasses: int) -> list[float]:
        """``glasses`` glasses leave the tray at a table, oldest loaded first; returns the peak
        slosh ratio of each (they join ``delivered_slosh_peak_ratios``)."""
        if self.glasses is None:
            return []
        taken = self._carried[:glasses]
        del self._carried[:glasses]
        self.glasses -= len(taken)
        self.delivered_peaks += taken
        return taken

    def slosh(self, ratio: float) -> None:
        """The liquid's rise over the freeboard now: every glass on the tray felt it."""
        carried = self._carried
        for i, peak in enumerate(carried):
            if ratio > peak:
                carried[i] = ratio

    # --- the figures ---------------------------------------------------------------------------
    def longest_wait_s(self, t_s: float) -> float:
        """The longest any guest went without an offer, up to ``t_s`` (open waits included)."""
        if self.scheduled:
            open_waits = [t_s - last for last in self._last_offer if last is not None]
        else:
            open_waits = [t_s - last for last in self._last_offer]  # type: ignore[operator]
        return max([self._longest_closed, *open_waits])

    def first_offer_waits(self, t_s: float) -> tuple[list[float], list[bool]]:
        """Each guest's wait to a first offer up to ``t_s``, and whether the offer came.

        Guests in order of their index, those who came in only. A guest offered a drink
        waited from its first arrival to its first offer (observed); one never offered is
        censored at its first departure, or at ``t_s`` if still in the room. A guest who left
        unoffered and came back stays censored at that departure: its first visit counts.
        """
        waits: list[float] = []
        seen: list[bool] = []
        for g in sorted(self.came):
            start = self.arrived_at[g]
            if g in self.first_offer_at:
                waits.append(self.first_offer_at[g] - start)
                seen.append(True)
            else:
                waits.append(self.left_unoffered_at.get(g, t_s) - start)
                seen.append(False)
        return waits, seen

    def first_offer_survival(self, t_s: float) -> Survival:
        """The Kaplan–Meier curve of the waits to a first offer, up to ``t_s``."""
        return kaplan_meier(*self.first_offer_waits(t_s))

    def metrics(self, t_s: float) -> dict[str, Any]:
        """The summary fields at simulated time ``t_s`` (``docs/serving.md``)."""
        hours = t_s / 3600.0

        def per_hour(count: int) -> float | None:
            return round(count / hours, 6) if hours > 0 else None

        out: dict[str, Any] = {
            "guests": len(self.came),
            **({"guests_total": len(self.thirst)} if self.scheduled else {}),
            "serves": self.serves,
            "offers": self.offers,
            "guests_offered": len(self.offered),
            "drinks_served": self.drinks,
            "wasted_docks": self.wasted,
            "longest_wait_s": round(self.longest_wait_s(t_s), 6),
            **wait_fields(*self.first_offer_waits(t_s)),
            "offers_per_hour": per_hour(self.offers),
            "guests_offered_per_hour": per_hour(len(self.offered)),
            "drinks_per_hour": per_hour(self.drinks),
        }
        if self.capacity is not None:
            peaks = self.delivered_peaks + self._carried
            out["tray_glasses"] = self.glasses
            out["empty_tray_serves"] = self.empty
            out["restocks"] = self.restocks
            out["glass_slosh_peak_ratio"] = round(max(peaks), 6) if peaks else None
            out["delivered_slosh_peak_ratios"] = [round(p, 6) for p in self.delivered_peaks]
        return out


def wait_fields(waits: Sequence[float], seen: Sequence[bool]) -> dict[str, Any]:
    """The summary fields of the waits to a first offer (``docs/serving.md``).

    ``wait_first_offer_p50_s`` and ``wait_first_offer_p90_s`` are None when the curve never
    gets there ("over T s", T the run's length); ``offered_within_5min`` is ``1 - S(300 s)``
    (None with no guest); the per-guest waits and flags let a sweep pool every guest.
    """
    km = kaplan_meier(waits, seen)

    def q(p: float) -> float | None:
        value = km.quantile(p)
        return None if value is None else round(value, 6)

    return {
        "wait_first_offer_p50_s": q(0.5),
        "wait_first_offer_p90_s": q(0.9),
        "offered_within_5min": round(km.share_by(WITHIN_S), 6) if km.n else None,
        "first_offer_waits_s": [round(w, 6) for w in waits],
        "first_offer_observed": [bool(x) for x in seen],
    }
