"""Guests: discs that stand, wander or walk a loop of waypoints, and behave politely.

Every guest checks its next step before taking it and stays put instead when that step would
bring it within ``keep_off_m`` of the robot's disc, too near another guest (leaving room for
both to step at once) or onto the furniture (the clearance field). A guest already too close
(because the robot came to it) may only step away. So a guest never walks into the robot:
any contact is the robot's doing. A blocked guest tries headings either side before it
waits, and a wanderer that stays blocked picks a new destination.

Guests step every ``period_s`` (0.1 s) of simulated time, whatever the simulator's tick.
Random choices (a wanderer's destinations, speeds and pauses) come from the generator handed
in, so the crowd is reproducible from the simulator's seed.
"""

from __future__ import annotations

import math

import numpy as np

from waiterbt.sim.geometry import ClearanceField
from waiterbt.sim.world import GuestSpec

STAND, WANDER, WAYPOINTS = 0, 1, 2
_KIND = {"stand": STAND, "wander": WANDER, "waypoints": WAYPOINTS}
_TURNS = np.radians([0.0, 40.0, -40.0, 80.0, -80.0, 120.0, -120.0])
_PERSONAL_M = 0.4  # guests steer away from anyone whose body is closer than this
_PUSH = 0.5  # how strongly, relative to the pull of the destination
_ARRIVED_M = 0.1
_GIVE_UP_S = 1.5
_WANDER_RANGE_M = 4.0
_SPEED_SPREAD = (0.6, 1.4)  # a wanderer's speed on each walk, relative to its own


class Crowd:
    """The guests' positions (``pos``, (G, 2) m) and radii (``radius``, m) and their plans."""

    def __init__(
        self,
        specs: tuple[GuestSpec, ...],
        field: ClearanceField,
        rng: np.random.Generator,
        keep_off_m: float = 0.1,
        period_s: float = 0.1,
    ):
        self.specs = specs
        self.field = field
        self.rng = rng
        self.keep_off_m = keep_off_m
        self.period_s = period_s
        n = len(specs)
        self.pos = np.array([s.start for s in specs], dtype=float).reshape(n, 2)
        self.radius = np.array([s.radius for s in specs], dtype=float)
        kind = np.array([_KIND[s.kind] for s in specs], dtype=int)
        self.moving = np.flatnonzero(kind != STAND)
        self.kind = kind[self.moving]
        m = len(self.moving)
        self.speed = np.array([specs[i].speed for i in self.moving], dtype=float)
        top_speed = self.speed * np.where(self.kind == WANDER, _SPEED_SPREAD[1], 1.0)
        #: the fastest any guest moves, m/s (the simulator's collision bound uses it)
        self.max_speed = float(top_speed.max()) if m else 0.0
        reach = np.zeros(n)
        reach[self.moving] = top_speed * period_s
        # a moving guest keeps this far (centre to centre) from every other guest
        gap = self.radius[self.moving, None] + self.radius[None, :] + reach[self.moving, None]
        self._gap2 = (gap + reach[None, :] + 0.02) ** 2
        self._gap2[np.arange(m), self.moving] = -1.0  # never blocked by itself
        self._r = self.radius[self.moving]
        self.target = self.pos[self.moving].copy()
        self.wait_s = np.zeros(m)
        self.blocked_s = np.zeros(m)
        self.leg = np.ones(m, dtype=int)
        self._free: dict[float, np.ndarray] = {}
        c, s = np.cos(_TURNS), np.sin(_TURNS)
        self._rotations = np.stack([np.stack([c, -s], axis=1), np.stack([s, c], axis=1)], axis=1)
        self._clock_s = 0.0
        for k, i in enumerate(self.moving):
            if self.kind[k] == WAYPOINTS:
                self.target[k] = specs[i].path[1]
            else:
                self._new_destination(k)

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

    def step(self, dt_s: float, robot_xy: tuple[float, float], robot_radius_m: float) -> None:
        """Let ``dt_s`` seconds pass; guests step whenever a whole period has gone by."""
        self._clock_s += dt_s
        while self._clock_s >= self.period_s - 1e-12:
            self._clock_s -= self.period_s
            if len(self.moving):
                self._step(self.period_s, np.asarray(robot_xy, dtype=float), robot_radius_m)

    def _step(self, dt_s: float, robot: np.ndarray, robot_r: float) -> None:
        self.wait_s = np.maximum(self.wait_s - dt_s, 0.0)
        here = self.pos[self.moving]
        to_go = self.target - here
        dist = np.sqrt(np.einsum("kj,kj->k", to_go, to_go))
        arrived = dist < _ARRIVED_M
        if arrived.any():
            for k in np.flatnonzero(arrived):
                self._arrive(int(k))
            to_go = self.target - here
            dist = np.sqrt(np.einsum("kj,kj->k", to_go, to_go))
        walking = (self.wait_s == 0.0) & (dist >= _ARRIVED_M)
        if not walking.any():
            return
        near = _Near(self, here, robot, robot_r)
        heading = to_go / np.maximum(dist, 1e-12)[:, None] + _PUSH * near.push()
        norm = np.sqrt(np.einsum("kj,kj->k", heading, heading))
        move = heading * (np.minimum(self.speed * dt_s, dist) / np.maximum(norm, 1e-12))[:, None]
        moves = walking & self._allowed(here + move, near)
        self.pos[self.moving[moves]] = (here + move)[moves]
        stuck = walking & ~moves
        if stuck.any():
            # the step turned either side, for the blocked only: (turns, stuck, 2)
            idx = np.flatnonzero(stuck)
            options = here[idx][None] + np.einsum("tab,kb->tka", self._rotations, move[idx])
            ok = self._allowed(options, near.subset(idx))
            turned = ok.any(axis=0)
            choice = np.argmax(ok, axis=0)
            self.pos[self.moving[idx[turned]]] = options[choice[turned], np.flatnonzero(turned)]
            stuck[idx[turned]] = False
        self.blocked_s[walking & ~stuck] = 0.0
        self.blocked_s[stuck] += dt_s
        for k in np.flatnonzero(stuck & (self.blocked_s > _GIVE_UP_S)):
            # a wanderer goes somewhere else; a walker heads for its next waypoint instead
            self._arrive(int(k))
            self.blocked_s[k] = 0.0

    def _arrive(self, k: int) -> None:
        if self.kind[k] == WAYPOINTS:
            path = self.specs[self.moving[k]].path
            self.leg[k] = (self.leg[k] + 1) % len(path)
            self.target[k] = path[self.leg[k]]
        else:
            self._new_destination(k)

    def _allowed(self, options: np.ndarray, near: _Near) -> np.ndarray:
        """May each moving guest step to its option? ``options`` is (..., M, 2) for the M
        guests of ``near``; the mask has the leading shape of ``options``."""
        keep2 = (near.r + near.robot_r + self.keep_off_m) ** 2
        new = options - near.robot
        d2_new = np.einsum("...j,...j->...", new, new)
        ok = (d2_new >= keep2) | (d2_new > near.robot_d2)
        ok &= self.field.many(options) > near.r + self.field.error_m
        rel = options[..., None, :] - self.pos
        d2 = np.einsum("...j,...j->...", rel, rel)
        ok &= ((d2 >= near.gap2) | (d2 > near.d2)).all(axis=-1)
        return ok


class _Near:
    """Where everyone is relative to the moving guests, before they step."""

    def __init__(self, crowd: Crowd, here: np.ndarray, robot: np.ndarray, robot_r: float):
        self.crowd = crowd
        self.here = here
        self.robot, self.robot_r = robot, robot_r
        self.r = crowd._r
        self.gap2 = crowd._gap2
        self.rel = here[:, None, :] - crowd.pos[None, :, :]  # (M, G, 2)
        self.d2 = np.einsum("kgj,kgj->kg", self.rel, self.rel)
        self.robot_rel = here - robot
        self.robot_d2 = np.einsum("kj,kj->k", self.robot_rel, self.robot_rel)

    def subset(self, idx: np.ndarray) -> _Near:
        out = object.__new__(_Near)
        out.crowd, out.here, out.robot, out.robot_r = (
            self.crowd,
            self.here[idx],
            self.robot,
            self.robot_r,
        )
        out.r, out.gap2, out.rel, out.d2 = self.r[idx], self.gap2[idx], self.rel[idx], self.d2[idx]
        out.robot_rel, out.robot_d2 = self.robot_rel[idx], self.robot_d2[idx]
        return out

    def push(self) -> np.ndarray:
        """(M, 2): away from the guests and the robot within personal distance, stronger the
        closer they are (a simple social force)."""
        crowd = self.crowd
        d = np.sqrt(self.d2)
        surface = d - (self.r[:, None] + crowd.radius[None, :])
        weight = np.maximum(1.0 - surface * (1.0 / _PERSONAL_M), 0.0)
        weight = np.minimum(weight, 1.0) / np.maximum(d, 1e-9)
        weight[np.arange(len(self.here)), crowd.moving] = 0.0
        push = np.einsum("kg,kgj->kj", weight, self.rel)
        d_robot = np.sqrt(self.robot_d2)
        w_robot = 1.0 - (d_robot - self.r - self.robot_r) * (1.0 / _PERSONAL_M)
        w_robot = np.minimum(np.maximum(w_robot, 0.0), 1.0) / np.maximum(d_robot, 1e-9)
        return push + w_robot[:, None] * self.robot_rel
