"""How the e-stop guard speaks to the nodes that move the robot: holds, and the clear rule.

An ``estop_guard`` and the motion leaves of a run never share loose flags: they speak through
the run's :class:`GuardChannel` (``MissionContext.guard``), which has two parts.

**Hold, resume, abort** -- :class:`HoldChannel`. A guard in ``resume`` mode puts the run on
hold when it stops the robot (:meth:`HoldChannel.hold`); it ends the hold once the way has
been clear long enough (:meth:`HoldChannel.release`), or gives up on it when its
``hold_timeout`` runs out (:meth:`HoldChannel.abort`). A motion leaf takes a
:class:`MotionGrant` each time it starts (:meth:`HoldChannel.grant`) and asks it on every
tick (:meth:`MotionGrant.check`), which answers with a :class:`HoldState`:

============  ================================================================================
``CLEAR``     nothing holds the robot: carry on
``HOLDING``   a guard holds the robot: wait (RUNNING) and leave the engine to the guard
``RELEASED``  a hold has ended since the leaf last asked: set the intent again, then carry on
``ABORTED``   the hold ran out: fail; the check has released the hold for whatever runs next
============  ================================================================================

:meth:`HoldChannel.release` is the only code that ends a hold: the guard calls it when the
way is clear (or when no leaf took an aborted hold by the guard's next tick), a grant when
it answers ``ABORTED``. ``waiterbt.nodes.base.MotionLeaf`` honours the grant for every
built-in motion node; a plug-in motion leaf derives from it, or takes a grant itself
(``docs/api.md``).

**The path swept** -- a leaf that follows a planned path shares it through its grant
(:meth:`MotionGrant.share`, a :class:`~waiterbt.robot.corridor.SweptPath`: the polyline, and
the named place it closes on, whose echoes it expects), and takes it back when it ends
(:meth:`MotionGrant.withdraw`); the guard reads it (:attr:`HoldChannel.swept`) and judges
the path the robot will sweep rather than a straight ray along the heading, and only the
echoes it does not expect.

**The clear rule** -- :class:`ClearRules`. Each guard provides its
:class:`~waiterbt.robot.corridor.ClearRule` in ``setup`` (:meth:`GuardChannel.provide`); a
node that chooses a way to go (``random_direction``), and the stop at the end of a run, ask
for the rules (:meth:`GuardChannel.clear_rules`) and get one live, read-only view of every
guard's rule in tree order -- so they never start a move a guard would stop at once, and a
rule provided after the request is seen all the same.

One channel per run, so two runs in one process share nothing.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from enum import Enum

from waiterbt.robot.corridor import Blocked, ClearRule, SweptPath


class HoldState(Enum):
    """Where a hold stands: the :class:`HoldChannel`'s state (``CLEAR``, ``HOLDING`` or
    ``ABORTED``), and what :meth:`MotionGrant.check` tells a motion leaf (also
    ``RELEASED``)."""

    #: nothing holds the robot
    CLEAR = "clear"
    #: a guard has stopped the robot and holds it: motion leaves wait
    HOLDING = "holding"
    #: (a grant's answer only) a hold has ended since the leaf last asked: command again
    RELEASED = "released"
    #: the guard's ``hold_timeout`` ran out: the held motion leaf fails
    ABORTED = "aborted"


_CLEAR = HoldState.CLEAR
_HOLDING = HoldState.HOLDING
_RELEASED = HoldState.RELEASED
_ABORTED = HoldState.ABORTED


class HoldChannel:
    """The run's hold: set and ended by the e-stop guard, honoured by motion leaves.

    Besides the state it keeps :attr:`reason`, what holds the robot now in words ("" when
    nothing does), for the runner's ``held`` outcome: the guard's hold, or a node that waits
    for a way to open (``random_direction`` when every direction is blocked).
    """

    __slots__ = ("_releases", "_state", "_swept", "_swept_by", "reason")

    def __init__(self) -> None:
        self._state = _CLEAR
        self._releases = 0
        self.reason = ""
        self._swept: SweptPath | None = None
        self._swept_by: MotionGrant | None = None

    @property
    def swept(self) -> SweptPath | None:
        """The path the moving leaf has shared (:meth:`MotionGrant.share`), or None: the
        guard judges that path instead of a straight ray along the heading."""
        return self._swept

    @property
    def state(self) -> HoldState:
        """``CLEAR``, ``HOLDING`` or ``ABORTED`` (never ``RELEASED``: that is a grant's news)."""
        return self._state

    @property
    def held(self) -> bool:
        """True while a hold is on, aborted or not: a motion leaf must not command."""
        return self._state is not _CLEAR

    @property
    def releases(self) -> int:
        """How many holds have ended so far in this run."""
        return self._releases

    # --- the guard's side --------------------------------------------------------------------
    def hold(self, reason: str) -> None:
        """Put the run on hold (the guard has just stopped the robot), saying why."""
        self._state = _HOLDING
        self.reason = reason

    def abort(self) -> None:
        """Give up on the hold (``hold_timeout``): the held leaf fails at its next check."""
        if self._state is _HOLDING:
            self._state = _ABORTED

    def release(self) -> None:
        """End the hold: motion leaves command again (their grants say ``RELEASED``).

        The one place a hold ends, whoever ends it.
        """
        self._state = _CLEAR
        self.reason = ""
        self._releases += 1

    # --- what holds the robot, in words ----------------------------------------------------
    def explain(self, reason: str) -> None:
        """Say what holds the robot now (the guard, or a node that waits for a way)."""
        self.reason = reason

    def withdraw(self, prefix: str) -> None:
        """Forget the reason if it is one's own (it starts with ``prefix``)."""
        if self.reason.startswith(prefix):
            self.reason = ""

    # --- the motion leaf's side ------------------------------------------------------------
    def grant(self) -> MotionGrant:
        """A motion leaf's grant, taken each time the leaf starts (``initialise``)."""
        return MotionGrant(self)


class MotionGrant:
    """A motion leaf's permission to command the engine, checked on every tick.

    Taken from :meth:`HoldChannel.grant` when the leaf starts; it remembers which holds had
    ended by then, so :meth:`check` can say when one ends later.
    """

    __slots__ = ("_channel", "_seen")

    def __init__(self, channel: HoldChannel):
        self._channel = channel
        self._seen = channel._releases

    @property
    def held(self) -> bool:
        """True while a hold is on: the leaf must not command (e.g. when it starts)."""
        return self._channel._state is not _CLEAR

    def share(self, swept: SweptPath | None) -> None:
        """Tell the guards the path this leaf now follows (None: none, e.g. waiting at rest),
        and the named place it closes on, if any: they judge that path, the robot's sweep,
        and leave the place's own echoes out (``waiterbt/robot/corridor.py``)."""
        channel = self._channel
        channel._swept = swept
        channel._swept_by = self if swept is not None else None

    def offer(self, swept: SweptPath | None) -> None:
        """:meth:`share` ``swept``, or :meth:`withdraw` this leaf's path when it is None."""
        if swept is None:
            self.withdraw()
        else:
            self.share(swept)

    def withdraw(self) -> None:
        """Take back this leaf's shared path (the leaf ends): the guards judge the heading."""
        channel = self._channel
        if channel._swept_by is self:
            channel._swept, channel._swept_by = None, None

    def check(self) -> HoldState:
        """What the leaf must do this tick.

        Returns:
            ``CLEAR`` (carry on), ``HOLDING`` (wait: RUNNING, no command), ``RELEASED`` (a
            hold ended since the last check: set the intent again, then carry on) or
            ``ABORTED`` (fail: this check has released the hold, so whatever runs next may
            move).
        """
        channel = self._channel
        state = channel._state
        if state is _CLEAR:
            if self._seen == channel._releases:
                return _CLEAR
            self._seen = channel._releases
            return _RELEASED
        if state is _HOLDING:
            return _HOLDING
        channel.release()
        return _ABORTED


class ClearRules:
    """Every guard's :class:`~waiterbt.robot.corridor.ClearRule` of the run, in tree order,
    asked as one: a live, read-only view (:meth:`GuardChannel.clear_rules`)."""

    __slots__ = ("_rules",)

    def __init__(self, rules: Sequence[ClearRule]):
        self._rules = rules

    def __bool__(self) -> bool:
        return bool(self._rules)

    def __len__(self) -> int:
        return len(self._rules)

    def __iter__(self) -> Iterator[ClearRule]:
        return iter(self._rules)

    def blocked(
        self, ranges: Sequence[float], pose: tuple[float, float], vx: float, vy: float
    ) -> Blocked | None:
        """What the first guard that would stop motion along (vx, vy) sees, or None when
        every guard lets it go (also when there is no guard)."""
        for rule in self._rules:
            why = rule.blocked(ranges, pose, vx, vy)
            if why is not None:
                return why
        return None


class GuardChannel:
    """How the run's e-stop guards speak to the other nodes: the hold and the clear rules.

    Attributes:
        hold: the run's :class:`HoldChannel`.
        last_estop: what the last e-stop saw, for the runner's ``held`` reason
            (``"estop_guard 'Estop Guard': sensor 2 at 0.051 m"``; "" before the first).
    """

    __slots__ = ("_rules", "hold", "last_estop")

    def __init__(self) -> None:
        self.hold = HoldChannel()
        self.last_estop = ""
        self._rules: list[ClearRule] = []

    def provide(self, rule: ClearRule) -> None:
        """A guard registers its rule for "clear" (in ``setup``; tree order)."""
        self._rules.append(rule)

    def clear_rules(self) -> ClearRules:
        """The rules every guard of the run provides, as one (asked for in ``setup``)."""
        return ClearRules(self._rules)

    def stopped(self, what: str) -> None:
        """A guard has stopped the robot: remember what it saw."""
        self.last_estop = what
