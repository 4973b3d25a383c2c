"""What happens in a simulated run, as typed objects rather than strings to parse.

Two directions, both through a simulated driver (``waiterbt/drivers/simulated.py``):

- a :data:`Request` is what the tree asks of the simulated world: a ``serve`` leaf starting
  (:class:`Serve`: who in reach takes a drink?) or a ``restock`` (:class:`Restock`: refill the
  tray at the bar). A node emits one with ``context.emit(Serve())``; the runner hands the
  tick's requests to the driver's ``notice``.
- a :data:`WorldEvent` is what the simulator saw happen during a step, in its ground truth's
  ``events``: a :class:`Collision` or a :class:`Spill` (either ends the run), and what a serve
  or a restock came to (:class:`Offer`, :class:`DrinkTaken`, :class:`WastedDock` ...).

Each one's ``str()`` is its text in the trace's ``event`` column (``serve``, ``offer 2``,
``restocked 3`` ...), so a trace reads as it always has.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Serve:
    """A ``serve`` leaf started: the guests within reach in front of the robot are offered a
    drink (``docs/serving.md``)."""

    def __str__(self) -> str:
        return "serve"


@dataclass(frozen=True)
class Restock:
    """The tray should be refilled: done when the robot is at the bar."""

    def __str__(self) -> str:
        return "restock"


@dataclass(frozen=True)
class Load:
    """Table service: the bar staff should put ``glasses`` filled glasses on the tray (done
    when the robot is at the bar, ``docs/serving.md#table-service``)."""

    glasses: int

    def __str__(self) -> str:
        return f"load {self.glasses}"


@dataclass(frozen=True)
class HandOver:
    """Table service: the robot hands ``table`` the drinks of ``orders`` (order ids) from its
    tray; ``margin`` is the share of the freeboard the robot kept the slosh within (its
    ``slosh_margin``), against which each delivered glass is judged."""

    table: str
    orders: tuple[str, ...]
    drinks: int
    margin: float

    def __str__(self) -> str:
        return f"hand over {self.drinks} to {self.table}"


#: what the tree asks of a simulated world
Request = Serve | Restock | Load | HandOver


@dataclass(frozen=True)
class Collision:
    """The robot's disc touched a wall, an object or a guest (once per contact)."""

    def __str__(self) -> str:
        return "collision"


@dataclass(frozen=True)
class Spill:
    """The drink rose over the glass's rim (once each time it goes over)."""

    def __str__(self) -> str:
        return "spill"


@dataclass(frozen=True)
class Offer:
    """A serve offered a drink to ``guests`` guests within reach in front of the robot."""

    guests: int

    def __str__(self) -> str:
        return f"offer {self.guests}"


@dataclass(frozen=True)
class DrinkTaken:
    """A guest who was offered a drink took one."""

    def __str__(self) -> str:
        return "drink taken"


@dataclass(frozen=True)
class WastedDock:
    """A serve with no guest within reach in front of the robot."""

    def __str__(self) -> str:
        return "wasted dock"


@dataclass(frozen=True)
class EmptyTrayServe:
    """A serve to guests in reach with nothing on the tray: no offer."""

    def __str__(self) -> str:
        return "serve with an empty tray"


@dataclass(frozen=True)
class Restocked:
    """The tray was refilled at the bar with ``glasses`` glasses."""

    glasses: int

    def __str__(self) -> str:
        return f"restocked {self.glasses}"


@dataclass(frozen=True)
class RestockRefused:
    """A restock asked for away from the bar: nothing was refilled."""

    def __str__(self) -> str:
        return "restock refused: not at the bar"


@dataclass(frozen=True)
class Loaded:
    """Table service: ``glasses`` glasses were put on the tray at the bar."""

    glasses: int

    def __str__(self) -> str:
        return f"loaded {self.glasses}"


@dataclass(frozen=True)
class Delivered:
    """Table service: ``table`` took ``drinks`` drinks of ``orders`` orders."""

    table: str
    orders: int
    drinks: int

    def __str__(self) -> str:
        return f"delivered {self.drinks} to {self.table}"


@dataclass(frozen=True)
class Refused:
    """Table service: a load or a hand-over that could not be done, and why."""

    why: str

    def __str__(self) -> str:
        return f"refused: {self.why}"


#: what a simulated world reports in its ground truth's ``events``
WorldEvent = (
    Collision
    | Spill
    | Offer
    | DrinkTaken
    | WastedDock
    | EmptyTrayServe
    | Restocked
    | RestockRefused
    | Loaded
    | Delivered
    | Refused
)
#: the world events that end a run at once -> their status (``docs/outcomes.md``)
INCIDENTS = (Collision, Spill)
