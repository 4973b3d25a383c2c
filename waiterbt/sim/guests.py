"""Guests: discs that stand, wander or walk a loop of waypoints, and behave politely.

Every guest checks its next step before taking it and stays put instead when that step would
bring it within ``keep_off_m`` of the robot's disc, overlap another guest (at its present or
its next place) or the furniture (the clearance field). A guest already too close (because
the robot came to it) may only step away. So a guest never walks into the robot: any contact
is the robot's doing. A blocked guest tries a few headings either side before it waits, and
a wanderer that stays blocked picks a new destination.

Random choices (a wanderer's destinations, speeds and pauses) come from the generator handed
in, so the crowd is reproducible from the simulator's seed.
"""

from __future__ import annotations

import numpy as np

from waiterbt.sim.geometry import ClearanceField
from waiterbt.sim.world import GuestSpec

STAND, WANDER, WAYPOINTS = 0, 1, 2
_KIND = {"stand": STAND, "wander": WANDER, "waypoints": WAYPOINTS}
_TURNS = np.radians([0.0, 40.0, -40.0, 80.0, -80.0])
_ARRIVED_M = 0.1
_GIVE_UP_S = 1.5


class Crowd:
    """The guests' positions and plans, stepped once per simulator tick."""

    def __init__(
        self,
        specs: tuple[GuestSpec, ...],
        field: ClearanceField,
        rng: np.random.Generator,
        keep_off_m: float = 0.1,
    ):
        self.specs = specs
        self.field = field
        self.rng = rng
        self.keep_off_m = keep_off_m
        n = len(specs)
        self.pos = np.array([s.start for s in specs], dtype=float).reshape(n, 2)
        self.radius = np.array([s.radius for s in specs], dtype=float)
        self.kind = np.array([_KIND[s.kind] for s in specs], dtype=int)
        self.speed = np.array([s.speed for s in specs], dtype=float)
        self.target = self.pos.copy()
        self.wait_s = np.zeros(n)  # wanderers: rest left before walking on
        self.blocked_s = np.zeros(n)
        self.leg = np.zeros(n, dtype=int)  # waypoint walkers: index of the point walked to
        self.moving = np.flatnonzero(self.kind != STAND)
        self._free: dict[float, np.ndarray] = {}
        for i in self.moving:
            if self.kind[i] == WAYPOINTS:
                self.leg[i] = 1
                self.target[i] = specs[i].path[1]
            else:
                self._new_destination(i)

    def _new_destination(self, i: int) -> None:
        """A wanderer picks a free place within 4 m, a walking speed and a pause."""
        spec = self.specs[i]
        clearance = round(spec.radius + 0.15, 3)
        free = self._free.get(clearance)
        if free is None:
            free = self._free[clearance] = self.field.free_cells(clearance)
        near = free[np.hypot(*(free - self.pos[i]).T) < 4.0] if len(free) else free
        if len(near):
            self.target[i] = near[self.rng.integers(len(near))]
        self.speed[i] = spec.speed * self.rng.uniform(0.6, 1.4)
        self.wait_s[i] = self.rng.exponential(spec.pause_s) if spec.pause_s > 0 else 0.0
        self.blocked_s[i] = 0.0

    def step(self, dt_s: float, robot_xy: tuple[float, float], robot_radius_m: float) -> None:
        """Move every guest that wants to and may, for ``dt_s`` seconds."""
        idx = self.moving
        if len(idx) == 0:
            return
        self.wait_s[idx] = np.maximum(self.wait_s[idx] - dt_s, 0.0)
        to_go = self.target[idx] - self.pos[idx]
        dist = np.hypot(to_go[:, 0], to_go[:, 1])
        for k in np.flatnonzero(dist < _ARRIVED_M):
            self._arrive(int(idx[k]))
        walking = idx[(self.wait_s[idx] == 0.0) & (dist >= _ARRIVED_M)]
        if len(walking) == 0:
            return
        heading = np.arctan2(to_go[:, 1], to_go[:, 0])[np.isin(idx, walking)]
        step = np.minimum(self.speed[walking] * dt_s, dist[np.isin(idx, walking)])
        angles = heading[None, :] + _TURNS[:, None]  # (turns, walkers)
        cand = self.pos[walking][None] + step[None, :, None] * np.stack(
            [np.cos(angles), np.sin(angles)], axis=-1
        )
        ok = self._allowed(walking, cand, np.asarray(robot_xy), robot_radius_m, dt_s)
        choice = np.argmax(ok, axis=0)
        can = ok[choice, np.arange(len(walking))]
        movers = walking[can]
        self.pos[movers] = cand[choice[can], np.flatnonzero(can)]
        self.blocked_s[movers] = 0.0
        stuck = walking[~can]
        self.blocked_s[stuck] += dt_s
        for i in stuck[self.blocked_s[stuck] > _GIVE_UP_S]:
            if self.kind[i] == WANDER:
                self._new_destination(int(i))

    def _arrive(self, i: int) -> None:
        if self.kind[i] == WAYPOINTS:
            path = self.specs[i].path
            self.leg[i] = (self.leg[i] + 1) % len(path)
            self.target[i] = path[self.leg[i]]
        else:
            self._new_destination(i)

    def _allowed(
        self,
        walking: np.ndarray,
        cand: np.ndarray,
        robot: np.ndarray,
        robot_r: float,
        dt_s: float,
    ) -> np.ndarray:
        """(turns, walkers) mask of the candidate steps a polite guest may take."""
        r = self.radius[walking]
        here = self.pos[walking]
        keep = r + robot_r + self.keep_off_m
        d_new = np.hypot(*(cand - robot).transpose(2, 0, 1))
        d_old = np.hypot(*(here - robot).T)
        ok = (d_new >= keep) | (d_new > d_old + 1e-9)
        ok &= self.field.many(cand) > r + self.field.error_m
        # other guests, at their present places; the gap leaves room for both to take a step,
        # since all guests step at once
        reach = self.speed * dt_s * (self.kind != STAND)
        gap = (r + reach[walking])[None, :, None] + (self.radius + reach)[None, None, :] + 0.02
        rel = cand[:, :, None, :] - self.pos[None, None, :, :]
        d = np.hypot(rel[..., 0], rel[..., 1])
        rel_old = here[:, None, :] - self.pos[None, :, :]
        d_old_g = np.hypot(rel_old[..., 0], rel_old[..., 1])[None]
        mine = walking[None, :, None] == np.arange(len(self.pos))[None, None, :]
        ok &= ((d >= gap) | (d > d_old_g + 1e-9) | mine).all(axis=2)
        return ok
