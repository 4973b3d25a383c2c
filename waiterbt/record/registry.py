"""Recorders chosen by a registry, as python-can's ``can.io.Logger``: the built-ins and the
``waiterbt.recorders`` entry points, each with the ``waiterbt run`` flag it declares.

A recorder is any object of the :class:`~waiterbt.runtime.records.Recorder` protocol:
``open(run)`` once the driver is open (``run`` is a read-only
:class:`~waiterbt.runtime.view.RunView`), ``tick(run, record)`` after every tick (with
``wants_transitions = True``, ``record.transitions`` holds the tick's node status changes),
``close(run)`` however the run ends (``run.status`` and ``run.ending`` are the outcome).

A :class:`RecorderKind` says how ``waiterbt run`` offers one: its flag (``--NAME``), its help
and its argument (a metavar; ``None``: a switch without one), and how to build the recorder
from the argument. The built-ins are named by ``"module:Class"`` and imported only when
chosen (``--record`` needs the ``record`` extra, ``--live`` the ``live`` one). A plug-in
declares a class in the ``waiterbt.recorders`` entry-point group::

    [project.entry-points."waiterbt.recorders"]
    beeps = "waiterbt_beep.recorder:BeepLog"    # waiterbt run --beeps FILE

whose class attributes ``HELP`` (one line, required) and ``ARGUMENT`` (the metavar, default
``"FILE"``; ``None``: a switch) declare its flag; ``waiterbt run --beeps X`` then builds
``BeepLog("X")`` (a switch: ``BeepLog()``). In code, pass recorder objects to
``waiterbt.run_mission(..., recorders=[...])``.

A :class:`RecorderOption` is a ``waiterbt run`` option that is not a recorder but tells
some how to record (``--ros-distro``: the ROS 2 message definitions of ``--record`` and
``--live``): :data:`OPTIONS` lists them; a recorder reads one in its
``from_flag(value, given)`` as ``given[option.dest]``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from waiterbt.core.errors import UsageError
from waiterbt.plugins import PluginError, plugin_entry_points, plugin_load, plugin_where
from waiterbt.record.ros2msg import DEFAULT_DISTRO, DISTROS
from waiterbt.runtime.records import Recorder

RECORDER_GROUP = "waiterbt.recorders"


@dataclass(frozen=True)
class RecorderKind:
    """One recorder ``waiterbt run`` offers: ``--NAME [ARGUMENT]``."""

    name: str
    #: the recorder class, or ``"module:Class"`` imported when chosen
    target: type | str
    help: str
    #: the flag's argument (argparse metavar); None: a switch that takes none
    argument: str | None = "FILE"
    #: argparse ``nargs``/``const``/``type`` for a built-in's optional or typed argument
    nargs: str | None = None
    const: Any = None
    type: Callable[[str], Any] | None = None
    #: the extra to install when the import fails (``record``, ``live``)
    extra: str | None = None
    #: where it comes from: ``waiterbt`` or a plug-in's distribution
    origin: str = "waiterbt"
    #: the argparse attribute of its value (default ``recorder_NAME``); ``--trace`` and
    #: ``--summary`` keep ``trace`` and ``summary``, which ``--plot`` and scripts read
    option: str | None = None

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    @property
    def dest(self) -> str:
        return self.option or "recorder_" + self.name.replace("-", "_")

    def recorder_class(self) -> Any:
        """The class (a built-in's imported now).

        Raises:
            UsageError: the extra it needs is not installed.
        """
        if not isinstance(self.target, str):
            return self.target
        module, cls = self.target.split(":")
        try:
            return getattr(importlib.import_module(module), cls)
        except ImportError as exc:
            if self.extra is None:
                raise
            raise UsageError(
                f"{self.flag} needs the {exc.name} package: pip install 'waiterbt[{self.extra}]'"
            ) from None

    def build(self, value: Any, given: Mapping[str, Any] | None = None) -> Recorder:
        """The recorder for the flag's ``value``.

        Args:
            value: the flag's argument (True for a switch).
            given: every ``waiterbt run`` option by name (``trace``, ...), for a built-in
                whose ``from_flag(value, given)`` reads another (``--plot`` the ``--trace``).
        """
        cls = self.recorder_class()
        from_flag = getattr(cls, "from_flag", None)
        if from_flag is not None:
            return from_flag(value, given or {})
        return cls() if self.argument is None else cls(value)


#: the built-in recorders, in the order ``waiterbt run --help`` lists them (and a run opens,
#: ticks and closes them: the trace is complete before ``--plot`` draws it)
BUILTIN: tuple[RecorderKind, ...] = (
    RecorderKind(
        "trace",
        "waiterbt.runtime.records:CsvTrace",
        "write one CSV row per tick",
        "FILE.csv",
        option="trace",
    ),
    RecorderKind(
        "summary",
        "waiterbt.runtime.records:SummaryJson",
        "write the summary as JSON",
        "FILE.json",
        option="summary",
    ),
    RecorderKind(
        "plot",
        "waiterbt.record.plot:PlotRecorder",
        "plot the run (needs 'plot' extra)",
        "FILE.png",
    ),
    RecorderKind(
        "record",
        "waiterbt.record.mcap_recorder:McapRecorder",
        "record the run as a rosbag2 MCAP file (needs the 'record' extra)",
        "FILE.mcap",
        extra="record",
    ),
    RecorderKind(
        "live",
        "waiterbt.record.live:LiveRecorder",
        "serve the run to Foxglove on ws://127.0.0.1:PORT (default 8765; 0: a free port;"
        " needs the 'live' extra)",
        "PORT",
        nargs="?",
        const=8765,
        type=int,
        extra="live",
    ),
    RecorderKind(
        "timeline",
        "waiterbt.record.timeline:TimelineRecorder",
        "write the nodes' RUNNING spans as a Chrome trace (open in ui.perfetto.dev)",
        "FILE.json",
    ),
    RecorderKind(
        "btlog",
        "waiterbt.record.btlog:BtlogRecorder",
        "write node transitions for Groot2 (BT.CPP log)",
        "FILE.btlog",
    ),
)


@dataclass(frozen=True)
class RecorderOption:
    """A ``waiterbt run --NAME VALUE`` option the recorders read (not a recorder itself)."""

    name: str
    help: str
    choices: tuple[str, ...]
    default: str
    metavar: str | None = None

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    @property
    def dest(self) -> str:
        return self.name.replace("-", "_")


#: the options of the built-in recorders (``waiterbt run`` adds each after the recorders)
OPTIONS: tuple[RecorderOption, ...] = (
    RecorderOption(
        "ros-distro",
        "the ROS 2 distribution whose message definitions --record and --live write"
        " (default jazzy; a Humble reader needs humble)",
        DISTROS,
        DEFAULT_DISTRO,
    ),
)


def plugin_recorders(scanned: Any = None) -> list[RecorderKind]:
    """Every installed ``waiterbt.recorders`` entry point, imported and checked.

    Raises:
        PluginError: one cannot be imported, is not a class with ``open``, ``tick`` and
            ``close``, has no ``HELP``, or takes a built-in recorder's name.
    """
    builtin = {k.name for k in BUILTIN} | {o.name for o in OPTIONS}
    out: list[RecorderKind] = []
    for ep in plugin_entry_points(RECORDER_GROUP, scanned):
        if ep.name in builtin:
            raise PluginError(
                f"{plugin_where(ep)}: recorder '{ep.name}' clashes with the built-in one"
            )
        cls = plugin_load(ep)
        missing = [m for m in ("open", "tick", "close") if not callable(getattr(cls, m, None))]
        if not isinstance(cls, type) or missing:
            raise PluginError(
                f"{plugin_where(ep)}: {cls!r} is not a recorder class (open, tick, close)"
            )
        help_text = getattr(cls, "HELP", None)
        if not isinstance(help_text, str) or not help_text:
            raise PluginError(f"{plugin_where(ep)}: {cls.__qualname__} declares no HELP")
        argument = getattr(cls, "ARGUMENT", "FILE")
        dist = getattr(ep, "dist", None)
        origin = f"{dist.metadata['Name']} {dist.version}" if dist is not None else ep.value
        out.append(RecorderKind(ep.name, cls, help_text, argument, origin=origin))
    return out


def recorder_kinds() -> list[RecorderKind]:
    """The built-ins, then every installed plug-in's.

    Raises:
        PluginError: a recorder plug-in is broken (:func:`plugin_recorders`).
    """
    return [*BUILTIN, *plugin_recorders()]


def check_recorders() -> None:
    """Import and check every installed recorder plug-in now.

    Raises:
        PluginError: the first broken one.
    """
    plugin_recorders(metadata.entry_points())


def chosen(kinds: Sequence[RecorderKind], values: dict[str, Any]) -> list[Recorder]:
    """The recorders of the flags given: ``values`` maps each kind's ``dest`` to the flag's
    value (None or False: not given), as argparse leaves them."""
    out = []
    for kind in kinds:
        value = values.get(kind.dest)
        if value is None or value is False:
            continue
        out.append(kind.build(value, values))
    return out
