"""The simulator: the embedded default driver, and what every test and benchmark runs on.

:class:`SimDriver` implements :class:`~waiterbt.drivers.base.Driver` over a
:class:`~waiterbt.world.model.World`: the omni base with wheel limits and motor lag
(:mod:`waiterbt.sim.base`), the glass's slosh (:mod:`waiterbt.motion.slosh`), the IR array
(:mod:`waiterbt.world.raycast`), polite guests (:mod:`waiterbt.sim.guests`) and collisions.

- ``read()`` returns the latest IR frame (noise, dropouts, range limits; a new frame every
  ``sensors / ir.rate_hz`` s, 0.16 s, as on the Multiflex, so ranges are up to one frame
  old) and the odometry pose and velocity, in the start frame (the robot starts at (0, 0)).
- ``command(vx, vy)`` sets the body velocity in m/s, held until the next command.
- ``advance(dt_s)`` moves the simulated clock on by ``dt_s``: the base, the liquid and the
  guests. There is no wall clock anywhere. When the robot's disc would touch a wall, an
  object or a guest, it stops at the contact (velocity to zero) and a collision is counted
  once per contact.
- ``notice(requests)`` judges the tree's :class:`~waiterbt.world.events.Serve` requests (offers,
  drinks taken, wasted docks: :mod:`waiterbt.sim.serving`, ``docs/serving.md``) and refills
  the tray on a :class:`~waiterbt.world.events.Restock` when the robot is at the bar; the
  tray's glasses come back in ``Observation.tray``.
- Guests may come in late and leave early (``arrive``/``leave`` in the world file): one not
  in the room is seen by nothing and touches nothing (:mod:`waiterbt.sim.guests`);
  ``guests()`` says who is there (``present``) and gives NaN places for the others.
- ``truth()`` is the ground truth, also in the start frame; ``origin`` is the start's world
  position, to draw a run on the world's map. Its ``events`` are typed
  (:mod:`waiterbt.world.events`: a collision, a spill, what a serve came to); its ``metrics``
  are the serving figures.
- Odometry drifts (``docs/navigation.md``): each wheel's effective radius is off by a
  relative error drawn once per run (``robot.sim.wheel_scale``), and each wheel's turn by a
  random relative error every tick (``robot.sim.odometry_slip``).

Everything random (IR noise, dropouts, guests, odometry slip, who takes a drink, the wheels'
scale errors) comes from its own stream spawned from ``SeedSequence(seed)``: the same world,
robot, seed and calls give the same observations and truth, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import partial

import numpy as np

from waiterbt.core.errors import Diagnostics, DriverError
from waiterbt.drivers.simulated import Guests, Measured, SimulatedDriver, Truth
from waiterbt.motion.slosh import Glass
from waiterbt.robot.perception import Observation
from waiterbt.robot.profile import RobotProfile
from waiterbt.sim.base import OmniBase
from waiterbt.sim.guests import Crowd
from waiterbt.sim.orders import TABLE_REACH_M, TableService
from waiterbt.sim.serving import BAR_REACH_M, Serving
from waiterbt.world.events import (
    Collision,
    HandOver,
    Load,
    Request,
    Restock,
    Restocked,
    RestockRefused,
    Serve,
    Spill,
    WorldEvent,
)
from waiterbt.world.geometry import ClearanceField, build_scene
from waiterbt.world.model import EMPTY, World, check_start
from waiterbt.world.orders import check_orders_fit, table_names
from waiterbt.world.raycast import IRArray, disc_gap, sweep_disc

_BLOCK = 512  # random numbers are drawn this many IR frames at a time
_BACK_OFF_M = 1e-6  # a stopped robot rests this far short of the contact


class SimDriver(SimulatedDriver):
    """A simulated robot in a simulated world (see the module docstring)."""

    name = "sim"

    def __init__(self, robot: RobotProfile, world: World, seed: int):
        self.robot = robot
        self.world = world
        self.seed = seed
        self.origin = world.start
        streams = np.random.SeedSequence(seed).spawn(6)
        ir_seq, drop_seq, guest_seq, slip_seq, serve_seq, scale_seq = streams
        self._rng_noise = np.random.default_rng(ir_seq)
        self._rng_drop = np.random.default_rng(drop_seq)
        self._rng_slip = np.random.default_rng(slip_seq)
        self.scene = build_scene(world)
        self.field = ClearanceField(world, cap_m=max(robot.radius_m, 0.3) + 0.3)
        self.glass = Glass.from_config(robot.glass)
        self.base = OmniBase(robot.wheels, robot.wheels.motor_lag_s, self.glass, world.start)
        self.ir = IRArray(robot.ir, robot.radius_m, self.scene)
        self.crowd = Crowd(
            world.guests,
            self.field,
            np.random.default_rng(guest_seq),
            sight_m=robot.radius_m + robot.ir.max_range_m,
            robot_speed_m_s=self.base.max_speed_m_s,
        )
        self._origin = np.array(world.start, dtype=float)
        self._guest_rows = np.zeros((len(self.crowd.radius), 3))
        self._guest_rows[:, 2] = self.crowd.radius
        self.t = 0.0
        self.odometry = [0.0, 0.0]
        self.odometry_velocity = (0.0, 0.0)
        self.collisions = 0
        self.distance_m = 0.0
        self.peak_rise_m = 0.0
        self.step_rise_m = 0.0  # the largest rise (m) during the last advance()
        self._over_rim = False
        self._touching = False
        self._events: list[WorldEvent] = []
        self._closed = False
        self._noise = np.zeros((0, 8))
        self._lost = np.zeros((0, 8), dtype=bool)
        self._noise_rows: list[list[float]] = []  # the same as lists, for measure()
        self._lost_rows: list[list[bool]] = []
        self._draw = 0
        self._frame_s = self.ir.sensors / robot.ir.rate_hz
        self._frame = -1
        self._guests_clear = (0.0, 0.0, 0.0, -math.inf)  # (x, y, t, clearance) last measured
        self._ranges: tuple[float, ...] = ()
        slip = robot.sim.odometry_slip
        self._slip = slip
        scale = robot.sim.wheel_scale
        self._scale = 1.0 + scale * np.random.default_rng(scale_seq).standard_normal(3)
        self._drifts = slip > 0 or scale > 0
        if self._drifts:
            base = self.base
            self._odo_in = base.inverse[:, :2].tolist()  # body displacement -> wheel angles
            self._odo_out = base.forward[:2, :].tolist()  # wheel angles -> body displacement
            self._scale_list = self._scale.tolist()
        self._slips: list[list[float]] = []
        present = self.crowd.present.tolist() if self.crowd.scheduled else None
        self.serving = Serving(
            [g.thirst for g in world.guests],
            robot.tray.glasses,
            np.random.default_rng(serve_seq),
            present,
        )
        self._tray = robot.tray.glasses is not None
        self._heading: tuple[float, float] | None = None  # last direction of travel
        #: table service (the world's orders; their draws have their own streams)
        self.tables: TableService | None = None
        if world.orders:
            self.tables = TableService(world.orders, table_names(world.solids()), int(seed))

    @classmethod
    def open(cls, robot: RobotProfile, world: World | None, seed: int) -> SimDriver:
        """Build the world for ``robot`` (an empty, unbounded world when ``world`` is None).

        Raises :class:`~waiterbt.core.errors.InvalidFile` (at the world's ``start``) when the
        robot's disc does not fit at its start.
        """
        world = EMPTY if world is None else world
        diags = Diagnostics()
        check_start(world, robot.radius_m, diags)
        check_orders_fit(world.orders, robot.tray.glasses, diags)
        diags.raise_if_errors()
        return cls(robot, world, int(seed))

    def _check_open(self) -> None:
        if self._closed:
            raise DriverError("simulator", None, "used after close()")

    def read(self) -> Observation:
        """The latest IR frame and the odometry, at the simulated time.

        Like the Multiflex, the array measures a new frame of all its sensors every
        ``sensors / ir.rate_hz`` seconds (0.16 s for 8 at 50 Hz); between frames the last
        one is returned again, so the ranges are up to one frame old. A frame is cast at the
        robot's true place at the first ``read()`` at or after its time.
        """
        self._check_open()
        frame = math.floor(self.t / self._frame_s + 1e-9)
        if frame != self._frame:
            self._frame = frame
            self._ranges = self._measure()
        pose = (self.odometry[0], self.odometry[1])
        return Observation(self.t, self._ranges, pose, self.odometry_velocity, self.serving.glasses)

    def _measure(self) -> tuple[float, ...]:
        """One IR frame: true ranges, noise, dropouts and range limits."""
        if self._draw >= len(self._noise):
            ir = self.robot.ir
            shape = (_BLOCK, self.ir.sensors)
            self._noise = self._rng_noise.standard_normal(shape) * ir.noise_sigma_m
            self._lost = self._rng_drop.random(shape) < ir.dropout_prob
            self._noise_rows = self._noise.tolist()
            self._lost_rows = self._lost.tolist()
            self._draw = 0
        k = self._draw
        self._draw += 1
        x, y = self.base.position
        crowd = self.crowd
        true_m = self.ir.true_ranges(x, y, crowd.pos, crowd.radius)
        return self.ir.measure(true_m, self._noise_rows[k], self._lost_rows[k])

    def command(self, vx: float, vy: float) -> None:
        """Command the body velocity (m/s) until the next command."""
        self._check_open()
        if not (math.isfinite(vx) and math.isfinite(vy)):
            raise DriverError("simulator", None, f"command ({vx}, {vy}) is not a finite velocity")
        self.base.command(float(vx), float(vy))

    def notice(self, requests: Sequence[Request]) -> None:
        """Judge the tree's serves and refill the tray on a restock (at the bar)."""
        self._check_open()
        for request in requests:
            if isinstance(request, Serve):
                crowd = self.crowd
                p = self.base.position
                guests = self.serving.in_reach(
                    p, self.robot.radius_m, self._heading, crowd.pos, crowd.radius
                )
                self._events += self.serving.serve(self.t, guests)
            elif isinstance(request, Restock):
                if self._at_bar():
                    self._events.append(Restocked(self.serving.restock()))
                else:
                    self._events.append(RestockRefused())
            elif self.tables is not None:
                self._table_service(request)

    def _table_service(self, request: Request) -> None:
        """Loads at the bar and hand-overs at the tables (waiterbt/sim/orders.py)."""
        tables = self.tables
        assert tables is not None
        if isinstance(request, Load):
            self._events.append(tables.load(self.serving, request.glasses, self._at_bar()))
        elif isinstance(request, HandOver):
            at = self._at_bar(request.table, TABLE_REACH_M)
            self._events.append(tables.hand_over(self.serving, request, self.t, at))

    def _at_bar(self, name: str = "bar", reach_m: float = BAR_REACH_M) -> bool:
        """Is the robot's rim within ``reach_m`` of an object named ``name``?"""
        p = self.base.position
        reach = self.robot.radius_m + reach_m
        return any(o.name == name and o.contains(p, reach) for o in self.world.solids())

    def advance(self, dt_s: float) -> None:
        """Let ``dt_s`` simulated seconds pass: robot, liquid, collisions, guests."""
        self._check_open()
        if not (dt_s > 0 and math.isfinite(dt_s)):
            raise ValueError(f"advance() needs a positive time step, got {dt_s!r}")
        self._events = []
        base, crowd, radius = self.base, self.crowd, self.robot.radius_m
        p0 = base.position
        peak = base.advance(dt_s)
        p1 = base.position
        step = math.hypot(p1[0] - p0[0], p1[1] - p0[1])
        hit = False
        if step > 0 and self._near(p1, radius + step):
            travel = sweep_disc(p0, p1, radius, self.scene, crowd.pos, crowd.radius)
            if travel is not None:
                hit = True
                along = max(travel - _BACK_OFF_M, 0.0) / step
                p1 = (p0[0] + along * (p1[0] - p0[0]), p0[1] + along * (p1[1] - p0[1]))
                base.place(p1)
                base.halt()
                step = math.hypot(p1[0] - p0[0], p1[1] - p0[1])
        if hit and not self._touching:
            self.collisions += 1
            self._events.append(Collision())
        if self._touching and not hit:
            self._touching = disc_gap(p1, radius, self.scene, crowd.pos, crowd.radius) < 1e-3
        else:
            self._touching = hit
        self.distance_m += step
        if step > 1e-6:
            self._heading = ((p1[0] - p0[0]) / step, (p1[1] - p0[1]) / step)
        self._odometry(p0, p1, dt_s)
        self.step_rise_m = max(peak, base.rise_m)
        self.peak_rise_m = max(self.peak_rise_m, self.step_rise_m)
        if self._tray:
            self.serving.slosh(self.step_rise_m / self.glass.freeboard_m)
        over = self.step_rise_m > self.glass.freeboard_m
        if over and not self._over_rim:
            self._events.append(Spill())
        self._over_rim = over
        crowd.step(dt_s, p1, radius)
        if crowd.changes:
            self._comings_and_goings()
        self.t += dt_s

    def _comings_and_goings(self) -> None:
        """Guests came in or went during the last step: the serving figures follow them, and
        the bound on the guests' clearance (:meth:`_near`) is measured afresh."""
        for t, g, came in self.crowd.changes:
            if came:
                self.serving.arrive(g, t)
                self._guests_clear = (0.0, 0.0, 0.0, -math.inf)
            else:
                self.serving.leave(g, t)
        self.crowd.changes.clear()

    def _near(self, p: tuple[float, float], reach_m: float) -> bool:
        """Could the disc reaching ``reach_m`` around ``p`` touch anything?

        The guests are measured exactly only when a bound says they might be near: the
        clearance found last time, less how far the robot and the fastest guest (one whole
        long step included) can have come since.
        """
        if self.field.at(p[0], p[1]) <= reach_m + self.field.error_m:
            return True
        crowd = self.crowd
        if not len(crowd.radius):
            return False
        x0, y0, t0, clear0 = self._guests_clear
        moved = math.hypot(p[0] - x0, p[1] - y0) + crowd.max_speed * (self.t - t0 + crowd.lod_s)
        if clear0 - moved > reach_m:
            return False
        rel = crowd.pos - p
        clear = float((np.sqrt(np.einsum("gj,gj->g", rel, rel)) - crowd.radius).min())
        self._guests_clear = (p[0], p[1], self.t, clear)
        return clear <= reach_m

    def _odometry(self, p0: tuple[float, float], p1: tuple[float, float], dt_s: float) -> None:
        """Dead reckoning from the wheels: each wheel's turn is off by its scale error
        (``robot.sim.wheel_scale``) and, with slip, by a random relative error
        (``robot.sim.odometry_slip``)."""
        dx, dy = p1[0] - p0[0], p1[1] - p0[1]
        vx, vy = self.base.velocity
        if self._drifts:
            f0, f1, f2 = self._scale_list
            if self._slip > 0:
                if not self._slips:  # drawn _BLOCK ticks at a time, in plain floats
                    block = self._rng_slip.standard_normal((_BLOCK, 3)) * self._slip + 1.0
                    self._slips = block.tolist()[::-1]
                n0, n1, n2 = self._slips.pop()
                f0, f1, f2 = f0 * n0, f1 * n1, f2 * n2
            (i0x, i0y), (i1x, i1y), (i2x, i2y) = self._odo_in
            (o00, o01, o02), (o10, o11, o12) = self._odo_out
            w0, w1, w2 = (
                f0 * (i0x * dx + i0y * dy),
                f1 * (i1x * dx + i1y * dy),
                f2 * (i2x * dx + i2y * dy),
            )
            u0, u1, u2 = (
                f0 * (i0x * vx + i0y * vy),
                f1 * (i1x * vx + i1y * vy),
                f2 * (i2x * vx + i2y * vy),
            )
            dx, dy = o00 * w0 + o01 * w1 + o02 * w2, o10 * w0 + o11 * w1 + o12 * w2
            vx, vy = o00 * u0 + o01 * u1 + o02 * u2, o10 * u0 + o11 * u1 + o12 * u2
        self.odometry[0] += float(dx)
        self.odometry[1] += float(dy)
        self.odometry_velocity = (float(vx), float(vy))

    def truth(self) -> Truth:
        """Ground truth in the start frame; ``events`` are those of the last ``advance()``."""
        x, y = self.base.position
        freeboard = self.glass.freeboard_m
        return Truth(
            x=x - self.origin[0],
            y=y - self.origin[1],
            slosh_ratio=self.step_rise_m / freeboard,
            slosh_peak_ratio=self.peak_rise_m / freeboard,
            spilled=self.peak_rise_m > freeboard,
            collisions=self.collisions,
            distance_m=self.distance_m,
            events=list(self._events),
            metrics=Measured(partial(self._metrics, self.t)),
        )

    def _metrics(self, t_s: float) -> dict:
        """The serving figures, and table service's when the world has orders."""
        out = self.serving.metrics(t_s)
        if self.tables is not None:
            out.update(self.tables.metrics(t_s))
        return out

    def guests(self) -> Guests:
        """Every guest as a row (x, y, radius), in the start frame; a guest not in the room
        (not yet arrived or gone: ``present``, in a world with arrivals or departures) has x
        and y NaN."""
        rows = self._guest_rows
        np.subtract(self.crowd.pos, self._origin, out=rows[:, :2])
        out = rows.copy()
        if not self.crowd.scheduled:
            return Guests(out)
        present = self.crowd.present.copy()
        out[~present, :2] = np.nan
        return Guests(out, present)

    def close(self) -> None:
        """Stop the simulated robot; later calls raise. Safe to call twice."""
        if not self._closed:
            self.base.command(0.0, 0.0)
        self._closed = True
