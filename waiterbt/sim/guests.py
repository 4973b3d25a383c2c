"""Guests: discs that stand, wander or walk a loop of waypoints, and behave politely.

Every guest checks its next step before taking it and stays put instead when that step would
bring it within ``keep_off_m`` of the robot's disc, too near another guest (leaving room for
both to step at once) or onto the furniture (the clearance field). A guest already too close
(because the robot came to it) may only step away. So a guest never walks into the robot:
any contact is the robot's doing. A blocked guest tries headings either side before it
waits. A guest that stays blocked (1.5 s), or has only been able to step aside for 3 s (it
circles someone standing at its destination), gives up: a wanderer picks a new destination,
a walker heads for its next waypoint.

Guests step every ``period_s`` (0.1 s) of simulated time, whatever the simulator's tick --
the ones near the robot. Level of detail: every ``lod_s`` (0.5 s) the moving guests are
sorted by their distance to the robot. Those farther than :attr:`Crowd.fine_m` take one long
step of ``lod_s`` there and then stand until the next sort; the others take fine steps until
then. ``fine_m`` is ``sight_m`` (how far the robot can see or touch, from its centre) plus
the largest guest radius, a long step of the fastest guest and the robot's own travel in
``lod_s``: so a far guest stays beyond the robot's sight for the whole interval, and what the
robot sees always moves in fine steps. Far guests only matter by their statistics (where they
are when they come near); a long step obeys the same politeness checks, with the room left
for others sized for it.

Comings and goings: a guest with an ``arrive`` time (``docs/worlds.md``) is absent until
then, and one with a ``leave`` time absent from then on. An absent guest is parked far
outside the room (:data:`PARKED_M`), so that nothing -- the IR, collisions, the serving
reach, the other guests' pushes and room to leave -- has to test who is there: it is beyond
all of their reach; and it does not step. :attr:`Crowd.present` says who is there. A guest
whose time has come appears at its place as soon as that place is clear of the robot's disc
(by ``keep_off_m``) and of the guests present; until then it keeps waiting outside. A guest
vanishes at its departure wherever it is. A crowd without arrivals or departures runs
exactly the code it ran before they existed.

Random choices (a wanderer's destinations, speeds and pauses) come from the generator handed
in, so the crowd is reproducible from the simulator's seed.

One step is worked out two ways: in NumPy for many guests (:meth:`Crowd._step`) and in plain
floats for a few (:meth:`Crowd._step_few`, where NumPy's per-call overhead costs more than
the arithmetic). Both read the same constants (the table below) and compute every rule with
the same functions (:func:`push_weight`, :func:`step_length`, :func:`heading`,
:func:`room_to_leave`, :func:`may_step`, :func:`gives_up`), which take a float or an array
alike, given the matching :class:`Ops` (:data:`FLOATS` or :data:`ARRAYS`). So a rule is
changed in one place, and the two paths give the same results bit for bit
(``tests/sim/test_guests.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from waiterbt.world.geometry import ClearanceField
from waiterbt.world.model import GuestSpec

STAND, WANDER, WAYPOINTS = 0, 1, 2
_KIND = {"stand": STAND, "wander": WANDER, "waypoints": WAYPOINTS}
_TURNS = np.radians([0.0, 40.0, -40.0, 80.0, -80.0, 120.0, -120.0])
_PERSONAL_M = 0.4  # guests steer away from anyone whose body is closer than this
_PUSH = 0.5  # how strongly, relative to the pull of the destination
_ARRIVED_M = 0.1
_GIVE_UP_S = 1.5  # a guest that cannot step at all for this long goes elsewhere
_DETOUR_S = 3.0  # and so does one that has only stepped aside for this long
_WANDER_RANGE_M = 4.0
_SPEED_SPREAD = (0.6, 1.4)  # a wanderer's speed on each walk, relative to its own
_MARGIN_M = 0.02  # extra room between two guests stepping at once
_INV_PERSONAL = 1.0 / _PERSONAL_M
#: absent guests wait this far out (m, x and y), 10 m apart: beyond everything's reach
PARKED_M = 1.0e6
_PARKED_GAP_M = 10.0
_DUE_EPS_S = 1e-9  # an arrival or departure falls due this much before its time (round-off)
#: up to this many stepping guests, steps are worked out in plain floats (NumPy's per-call
#: overhead costs more than the arithmetic); both paths give the same results
FEW = 32
_ADD = np.add


def _norm2(v: np.ndarray) -> np.ndarray:
    """``v[..., 0]**2 + v[..., 1]**2`` as two products and one sum, in that order (what
    _step_few computes; no einsum, whose SIMD loop may fuse the multiply-add)."""
    return v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1]


# --- the rules of a step, shared by both implementations ---------------------------------------
@dataclass(frozen=True)
class Ops:
    """The few operations the rules need that differ between floats and arrays."""

    clip01: Callable[[Any], Any]  # clamp to [0, 1]
    at_least: Callable[[Any, float], Any]  # max(x, floor), elementwise
    at_most: Callable[[Any, Any], Any]  # min(x, y), elementwise
    sqrt: Callable[[Any], Any]


def _clip01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


#: the rules on Python floats (the few-guest path)
FLOATS = Ops(clip01=_clip01, at_least=max, at_most=min, sqrt=math.sqrt)
#: the rules on NumPy arrays (the many-guest path)
ARRAYS = Ops(
    clip01=lambda x: np.minimum(np.maximum(x, 0.0), 1.0),
    at_least=np.maximum,
    at_most=np.minimum,
    sqrt=np.sqrt,
)


def push_weight(d: Any, rsum: Any, ops: Ops) -> Any:
    """How hard someone at centre distance ``d`` (bodies ``rsum`` apart when touching) pushes:
    1 when touching, falling to 0 at :data:`_PERSONAL_M` between the bodies, divided by ``d``
    (so that times the offset it is a direction); a guest's own term has an offset of 0."""
    return ops.clip01(1.0 - (d - rsum) * _INV_PERSONAL) / ops.at_least(d, 1e-9)


def step_length(speed: Any, dt: Any, dist: Any, ops: Ops) -> Any:
    """A step's length (m): ``speed`` for ``dt`` seconds, but never past the destination."""
    return ops.at_most(speed * dt, dist)


def heading(gx: Any, gy: Any, dist: Any, px: Any, py: Any, ops: Ops) -> tuple[Any, Any, Any]:
    """The unscaled step direction -- the pull of the destination (offset ``gx, gy`` at
    ``dist``) plus :data:`_PUSH` times the push ``px, py`` -- and its length."""
    hx = gx / dist + _PUSH * px
    hy = gy / dist + _PUSH * py
    return hx, hy, ops.sqrt(hx * hx + hy * hy)


def room_to_leave(gap0: Any, reach_other: Any, reach_self: Any) -> Any:
    """Centre distance to keep from another guest: both bodies plus :data:`_MARGIN_M`
    (``gap0``) plus both steps (a guest not stepping now has a reach of 0)."""
    return gap0 + reach_other + reach_self


def room_to_robot(r: Any, robot_r: float, keep_off_m: float) -> Any:
    """Centre distance to keep from the robot: both bodies plus ``keep_off_m``."""
    return r + robot_r + keep_off_m


def may_step(new_d2: Any, gap2: Any, d2: Any) -> Any:
    """May a guest step to where it is ``new_d2`` (squared) from someone ``d2`` away now?
    Yes when it keeps the room (``gap2``, squared) or comes no nearer."""
    return (new_d2 >= gap2) | (new_d2 > d2)


def gives_up(blocked_s: Any, detour_s: Any) -> Any:
    """A guest gives up its destination when blocked for :data:`_GIVE_UP_S` or stepping aside
    for :data:`_DETOUR_S`."""
    return (blocked_s > _GIVE_UP_S) | (detour_s > _DETOUR_S)


class Crowd:
    """The guests' positions (``pos``, (G, 2) m) and radii (``radius``, m) and their plans.

    ``sight_m`` and ``robot_speed_m_s`` bound what the robot can see and how fast it moves
    (for the level of detail, see the module docstring); with ``sight_m`` infinite every
    guest steps every ``period_s``.
    """

    def __init__(
        self,
        specs: tuple[GuestSpec, ...],
        field: ClearanceField,
        rng: np.random.Generator,
        keep_off_m: float = 0.1,
        period_s: float = 0.1,
        lod_s: float = 0.5,
        sight_m: float = math.inf,
        robot_speed_m_s: float = 0.0,
    ):
        self.specs = specs
        self.field = field
        self.rng = rng
        self.keep_off_m = keep_off_m
        self.period_s = period_s
        self._lod_every = max(1, round(lod_s / period_s))
        self.lod_s = self._lod_every * period_s
        n = len(specs)
        self.pos = np.array([s.start for s in specs], dtype=float).reshape(n, 2)
        self.radius = np.array([s.radius for s in specs], dtype=float)
        kind = np.array([_KIND[s.kind] for s in specs], dtype=int)
        self.moving = np.flatnonzero(kind != STAND)
        self.kind = kind[self.moving]
        m = len(self.moving)
        self.speed = np.array([specs[i].speed for i in self.moving], dtype=float)
        self._top = self.speed * np.where(self.kind == WANDER, _SPEED_SPREAD[1], 1.0)
        #: the fastest any guest moves, m/s (the simulator's collision bound uses it)
        self.max_speed = float(self._top.max()) if m else 0.0
        #: moving guests farther than this from the robot (centre to centre, m) step coarsely
        self.fine_m = (
            sight_m
            + (float(self.radius.max()) if n else 0.0)
            + (self.max_speed + robot_speed_m_s) * self.lod_s
        )
        self._r = self.radius[self.moving]
        # columns: every guest, then the robot (its radius is added per step)
        self._rsum = np.zeros((m, n + 1))
        self._rsum[:, :n] = self._r[:, None] + self.radius[None, :]
        self._rsum[:, n] = self._r
        self._gap0 = self._rsum + _MARGIN_M
        # the same as Python floats, for the few-guest path
        self._rsum_rows = self._rsum[:, :n].tolist()
        self._gap0_rows = self._gap0[:, :n].tolist()
        self._rsum_max = self._rsum[:, :n].max(axis=1).tolist() if n else []
        self._reach_max = float(self._top.max()) * self.lod_s if m else 0.0
        # what never changes, as Python numbers, for the few-guest path
        self._moving_list = self.moving.tolist()
        self._top_list = self._top.tolist()
        self._r_list = self._r.tolist()
        self._rows = np.arange(m)
        self._fine = self._rows
        self._steps = 0
        self.target = self.pos[self.moving].copy()
        self.wait_s = np.zeros(m)
        self.blocked_s = np.zeros(m)
        self.detour_s = np.zeros(m)
        self.leg = np.ones(m, dtype=int)
        self._free: dict[float, np.ndarray] = {}
        c, s = np.cos(_TURNS[1:]), np.sin(_TURNS[1:])
        self._rotations = np.stack([np.stack([c, -s], axis=1), np.stack([s, c], axis=1)], axis=1)
        self._turns_cs = list(zip(c.tolist(), s.tolist()))
        self._clock_s = 0.0
        for k, i in enumerate(self.moving):
            if self.kind[k] == WAYPOINTS:
                self.target[k] = specs[i].path[1]
            else:
                self._new_destination(k)
        self._schedule(specs)

    # --- comings and goings -----------------------------------------------------------------
    def _schedule(self, specs: tuple[GuestSpec, ...]) -> None:
        """Park the late guests and queue every arrival and departure (module docstring)."""
        #: which guests are in the room now; the simulator, recorders and plots read it
        self.present = np.array([s.arrive_s <= 0 for s in specs], dtype=bool)
        #: does any guest arrive late or leave? (False: everyone is there all the time)
        self.scheduled = any(s.scheduled for s in specs)
        #: the simulated time (s), kept only when :attr:`scheduled`
        self.t_s = 0.0
        #: (time s, guest, True: came in / False: went) since the simulator last took them
        self.changes: list[tuple[float, int, bool]] = []
        #: the moving guests' rows (into ``self.moving``) that are present; None: all of them
        self._here_rows: np.ndarray | None = None
        self._mover_row = {int(g): k for k, g in enumerate(self.moving)}
        self._places = self.pos.copy()  # where each guest appears
        events = [(s.arrive_s, g, True) for g, s in enumerate(specs) if s.arrive_s > 0]
        events += [(s.leave_s, g, False) for g, s in enumerate(specs) if s.leave_s < math.inf]
        self._events = sorted(events, key=lambda e: (e[0], e[1], e[2]), reverse=True)  # pop()
        self._due: list[int] = []  # arrivals whose time has come, waiting for a clear place
        for g in np.flatnonzero(~self.present):
            self.pos[g] = self._parked(int(g))
        self._update_rows()
        self._next_s = self._next_due()

    def _parked(self, g: int) -> tuple[float, float]:
        return (PARKED_M + _PARKED_GAP_M * g, PARKED_M)

    def _next_due(self) -> float:
        """When :meth:`_comings_and_goings` must next run (every step while one waits)."""
        if self._due:
            return -math.inf
        return self._events[-1][0] - _DUE_EPS_S if self._events else math.inf

    def _update_rows(self) -> None:
        """The present moving guests (``_here_rows``) and the fine set, after a change."""
        here = self.present[self.moving]
        self._here_rows = None if here.all() else self._rows[here]
        self._fine = self._fine[here[self._fine]]

    def _comings_and_goings(self, robot_xy: tuple[float, float], robot_r: float) -> None:
        """Guests whose time has come leave, or come in where there is room."""
        t, events, changed = self.t_s, self._events, False
        while events and events[-1][0] - _DUE_EPS_S <= t:
            _, g, coming = events.pop()
            if coming:
                self._due.append(g)
            elif g in self._due:  # it could never come in: it goes without having been here
                self._due.remove(g)
            elif self.present[g]:
                self.present[g] = False
                self.pos[g] = self._parked(g)
                self.changes.append((t, g, False))
                changed = True
        waiting = []
        for g in self._due:
            if self._clear(g, robot_xy, robot_r):
                self.present[g] = True
                self.pos[g] = self._places[g]
                k = self._mover_row.get(g)
                if k is not None:
                    self.blocked_s[k] = 0.0
                    self.detour_s[k] = 0.0
                self.changes.append((t, g, True))
                changed = True
            else:
                waiting.append(g)
        self._due = waiting
        if changed:
            self._update_rows()
        self._next_s = self._next_due()

    def _clear(self, g: int, robot_xy: tuple[float, float], robot_r: float) -> bool:
        """Is guest ``g``'s place clear of the robot (by ``keep_off_m``) and of the guests?"""
        x, y = self._places[g]
        r = float(self.radius[g])
        if math.hypot(x - robot_xy[0], y - robot_xy[1]) < r + robot_r + self.keep_off_m:
            return False
        here = np.flatnonzero(self.present)
        rel = self.pos[here] - self._places[g]
        gap = self.radius[here] + r + _MARGIN_M
        return not bool((_norm2(rel) < gap * gap).any())

    def _new_destination(self, k: int) -> None:
        """Wanderer ``k`` picks a free place within reach, a walking speed and a pause."""
        spec = self.specs[self.moving[k]]
        clearance = round(spec.radius + 0.15, 3)
        free = self._free.get(clearance)
        if free is None:
            free = self.field.free_cells(clearance)[::7]
            self._free[clearance] = free
        here = self.pos[self.moving[k]]
        for _ in range(30):
            if not len(free):
                break
            place = free[self.rng.integers(len(free))]
            if math.dist(place, here) < _WANDER_RANGE_M:
                self.target[k] = place
                break
        self.speed[k] = spec.speed * self.rng.uniform(*_SPEED_SPREAD)
        self.wait_s[k] = self.rng.exponential(spec.pause_s) if spec.pause_s > 0 else 0.0
        self.blocked_s[k] = 0.0
        self.detour_s[k] = 0.0

    def step(self, dt_s: float, robot_xy: tuple[float, float], robot_radius_m: float) -> None:
        """Let ``dt_s`` seconds pass; guests step whenever a whole period has gone by."""
        self._clock_s += dt_s
        if self.scheduled:
            self.t_s += dt_s
            if self.t_s >= self._next_s:
                self._comings_and_goings(robot_xy, robot_radius_m)
        while self._clock_s >= self.period_s - 1e-12:
            self._clock_s -= self.period_s
            if len(self.moving):
                self._period(robot_xy, robot_radius_m)

    def _period(self, robot_xy: tuple[float, float], robot_r: float) -> None:
        """One ``period_s``: every ``lod_s`` sort and step them all, else only the near."""
        if self._steps % self._lod_every == 0:
            rows = self._here_rows
            if rows is None:  # every moving guest is here
                rel = self.pos[self.moving] - np.array(robot_xy, dtype=float)
                far = _norm2(rel) > self.fine_m * self.fine_m
                self._fine = np.flatnonzero(~far)
                rows = self._rows
            else:  # the same for those present
                rel = self.pos[self.moving[rows]] - np.array(robot_xy, dtype=float)
                far = _norm2(rel) > self.fine_m * self.fine_m
                self._fine = rows[~far]
            if len(rows):
                self._step_some(rows, np.where(far, self.lod_s, self.period_s), robot_xy, robot_r)
        elif len(self._fine):
            fine = self._fine
            if len(fine) <= FEW:  # _step_some's plain-float step, without the arrays
                self._step_few(fine.tolist(), [self.period_s] * len(fine), robot_xy, robot_r)
            else:
                self._step_some(fine, np.full(len(fine), self.period_s), robot_xy, robot_r)
        self._steps += 1

    def _step_some(
        self, idx: np.ndarray, dt: np.ndarray, robot_xy: tuple[float, float], robot_r: float
    ) -> None:
        """Step guests ``idx``: in plain floats when they are few, else in NumPy."""
        if len(idx) <= FEW:
            self._step_few(idx.tolist(), dt.tolist(), robot_xy, robot_r)
        else:
            self._step(idx, dt, np.array(robot_xy, dtype=float), robot_r)

    def _step(self, idx: np.ndarray, dt: np.ndarray, robot: np.ndarray, robot_r: float) -> None:
        """Moving guests ``idx`` (sorted) step, each for its ``dt`` (s)."""
        wait = np.maximum(self.wait_s[idx] - dt, 0.0)
        self.wait_s[idx] = wait
        here = self.pos[self.moving[idx]]
        to_go = self.target[idx] - here
        dist = np.sqrt(_norm2(to_go))
        arrived = dist < _ARRIVED_M
        if arrived.any():
            for k in idx[arrived]:
                self._arrive(int(k))
            wait = self.wait_s[idx]
            to_go = self.target[idx] - here
            dist = np.sqrt(_norm2(to_go))
        walking = (wait == 0.0) & (dist >= _ARRIVED_M)
        if not walking.all():
            if not walking.any():
                return
            idx, dt, here, to_go, dist = (a[walking] for a in (idx, dt, here, to_go, dist))
        guests = self.moving[idx]
        others = np.concatenate([self.pos, robot[None]])  # (G + 1, 2): the robot last
        rel = here[:, None, :] - others  # (M, G + 1, 2)
        d2 = _norm2(rel)
        # pull to the destination, push from anyone near (a simple social force)
        d = np.sqrt(d2)
        rsum = self._rsum[idx]
        rsum[:, -1] += robot_r
        # the push summed over everyone in order, from 0.0, as _step_few does (own term: rel
        # 0); accumulate adds strictly left to right, no pairwise or fused sums
        w = push_weight(d, rsum, ARRAYS)
        push = np.stack(
            [
                _ADD.accumulate(w * rel[..., 0], axis=1)[:, -1] + 0.0,
                _ADD.accumulate(w * rel[..., 1], axis=1)[:, -1] + 0.0,
            ],
            axis=1,
        )
        hx, hy, norm = heading(to_go[:, 0], to_go[:, 1], dist, push[:, 0], push[:, 1], ARRAYS)
        step = step_length(self.speed[idx], dt, dist, ARRAYS)
        f = step / ARRAYS.at_least(norm, 1e-12)
        move = np.stack([hx * f, hy * f], axis=1)
        # the room to leave: both bodies, both steps (others stand still unless stepping now)
        reach = np.zeros(len(others))
        reach[guests] = self._top[idx] * dt
        gap = room_to_leave(self._gap0[idx], reach, reach[guests, None])
        gap[:, -1] = room_to_robot(self._r[idx], robot_r, self.keep_off_m)
        gap2 = gap * gap
        gap2[np.arange(len(idx)), guests] = -1.0  # never blocked by itself
        r_field = self._r[idx] + self.field.error_m
        options = here + move
        ok = self._allowed(options, others, gap2, d2, r_field)
        self.pos[guests[ok]] = options[ok]
        if ok.all():
            self.blocked_s[idx] = 0.0
            self.detour_s[idx] = 0.0
            return
        self.detour_s[idx[ok]] = 0.0
        # the step turned either side, for the refused only: (turns, refused, 2)
        s = np.flatnonzero(~ok)
        rot, m = self._rotations, move[s]  # rot[t] = [[c, -s], [s, c]]: _step_few's sums
        turned_options = here[s] + (
            rot[:, None, :, 0] * m[None, :, None, 0] + rot[:, None, :, 1] * m[None, :, None, 1]
        )
        turned_ok = self._allowed(turned_options, others, gap2[s], d2[s], r_field[s])
        turned = turned_ok.any(axis=0)
        choice = np.argmax(turned_ok, axis=0)
        self.pos[guests[s[turned]]] = turned_options[choice[turned], np.flatnonzero(turned)]
        aside, stuck = idx[s[turned]], idx[s[~turned]]
        self.blocked_s[idx[ok]] = 0.0
        self.blocked_s[aside] = 0.0
        self.blocked_s[stuck] += dt[s[~turned]]
        self.detour_s[aside] += dt[s[turned]]
        give_up = gives_up(self.blocked_s[idx], self.detour_s[idx])
        for k in idx[give_up]:
            # a wanderer goes somewhere else; a walker heads for its next waypoint instead
            self._arrive(int(k))
            self.blocked_s[k] = 0.0
            self.detour_s[k] = 0.0

    def _step_few(
        self, idx: list[int], dt: list[float], robot_xy: tuple[float, float], robot_r: float
    ) -> None:
        """:meth:`_step` in plain floats, the same arithmetic in the same order, for a few
        guests. Only the others within reach of a guest's push or step are looked at: the
        rest have no weight in the push and can never be too near after the step."""
        moving, wait_s, target = self._moving_list, self.wait_s, self.target
        pos = self.pos.tolist()
        # the rows as floats, read once (an arrival below changes only its own row, and
        # that row is read again from the arrays after it)
        waits, targets = wait_s.tolist(), target.tolist()
        walkers = []
        for k, dt_k in zip(idx, dt):
            wait = waits[k] - dt_k
            wait = wait if wait > 0.0 else 0.0
            wait_s[k] = wait
            hx, hy = pos[moving[k]]
            tx, ty = targets[k]
            gx, gy = tx - hx, ty - hy
            dist = math.sqrt(gx * gx + gy * gy)
            if dist < _ARRIVED_M:
                self._arrive(k)
                wait = float(wait_s[k])
                tx, ty = target[k].tolist()
                gx, gy = tx - hx, ty - hy
                dist = math.sqrt(gx * gx + gy * gy)
            if wait == 0.0 and dist >= _ARRIVED_M:
                walkers.append((k, dt_k, hx, hy, gx, gy, dist))
        if not walkers:
            return
        n = len(pos)
        pos.append(list(robot_xy))  # the robot last, as in _step
        reach = [0.0] * (n + 1)
        top = self._top_list
        for k, dt_k, *_ in walkers:
            reach[moving[k]] = top[k] * dt_k
        reach_max = max(reach)
        field = self.field
        # the shared rules, bound once: this loop runs for every guest near every walker
        weight_of, room_of, floats = push_weight, room_to_leave, FLOATS
        moves = []
        speeds, radii = self.speed.tolist(), self._r_list
        for k, dt_k, hx, hy, gx, gy, dist in walkers:
            g = moving[k]
            r = radii[k]
            step = step_length(speeds[k], dt_k, dist, FLOATS)
            rsum_row, gap0_row, reach_g = self._rsum_rows[k], self._gap0_rows[k], reach[g]
            rsum_robot = r + robot_r
            cut = max(
                max(self._rsum_max[k], rsum_robot) + _PERSONAL_M,
                self._rsum_max[k] + _MARGIN_M + reach_max + reach_g + step,
                rsum_robot + self.keep_off_m + step,
            )
            cut2 = cut * cut * (1.0 + 1e-9) + 1e-9
            near = []  # (other, rel x, rel y, d2, room to leave squared)
            px = py = 0.0
            for o, (ox, oy) in enumerate(pos):
                rx, ry = hx - ox, hy - oy
                d2 = rx * rx + ry * ry
                if d2 > cut2 or o == g:
                    continue
                d = math.sqrt(d2)
                if o < n:
                    rsum = rsum_row[o]
                    gap = room_of(gap0_row[o], reach[o], reach_g)
                else:
                    rsum = rsum_robot
                    gap = room_to_robot(r, robot_r, self.keep_off_m)
                w = weight_of(d, rsum, floats)
                px += w * rx
                py += w * ry
                near.append((ox, oy, d2, gap * gap))
            hdx, hdy, norm = heading(gx, gy, dist, px, py, FLOATS)
            f = step / FLOATS.at_least(norm, 1e-12)
            moves.append((k, g, dt_k, hx, hy, hdx * f, hdy * f, near, r + field.error_m))
        allowed, pos_now = self._allowed_one, self.pos
        for k, g, dt_k, hx, hy, mx, my, near, r_field in moves:
            x, y = hx + mx, hy + my
            ok = allowed(x, y, near, r_field)
            if not ok:
                for c, s in self._turns_cs:
                    x, y = hx + (c * mx + -s * my), hy + (s * mx + c * my)
                    if allowed(x, y, near, r_field):
                        break
                else:
                    self.blocked_s[k] += dt_k
                    continue
                self.detour_s[k] += dt_k
            else:
                self.detour_s[k] = 0.0
            pos_now[g, 0] = x  # two scalar stores: cheaper than a row from a tuple
            pos_now[g, 1] = y
            self.blocked_s[k] = 0.0
        for k, *_ in walkers:
            if gives_up(self.blocked_s[k], self.detour_s[k]):
                self._arrive(k)
                self.blocked_s[k] = 0.0
                self.detour_s[k] = 0.0

    def _allowed_one(self, x: float, y: float, near: list, r_field: float) -> bool:
        """:meth:`_allowed` for one option (``x``, ``y``) against the others ``near``."""
        if not self.field.one(x, y) > r_field:
            return False
        allowed = may_step
        for ox, oy, d2, gap2 in near:
            rx, ry = x - ox, y - oy
            if not allowed(rx * rx + ry * ry, gap2, d2):
                return False
        return True

    def _arrive(self, k: int) -> None:
        if self.kind[k] == WAYPOINTS:
            path = self.specs[self.moving[k]].path
            self.leg[k] = (self.leg[k] + 1) % len(path)
            self.target[k] = path[self.leg[k]]
        else:
            self._new_destination(k)

    def _allowed(
        self,
        options: np.ndarray,
        others: np.ndarray,
        gap2: np.ndarray,
        d2: np.ndarray,
        r_field: np.ndarray,
    ) -> np.ndarray:
        """May each stepping guest go to its option? ``options`` is (..., M, 2); ``gap2`` and
        ``d2`` (M, G + 1) the squared room to leave to everyone and their squared distance
        now; ``r_field`` (M,) the clearance needed. The mask has the leading shape of
        ``options``. A step that brings a guest no nearer to someone is always allowed."""
        ok = self.field.many(options) > r_field
        rel = options[..., None, :] - others
        new = _norm2(rel)
        ok &= may_step(new, gap2, d2).all(axis=-1)
        return ok
