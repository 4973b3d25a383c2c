"""Ctrl-C and a kill taken between two ticks, never in the middle of one.

A ``KeyboardInterrupt`` raised by Python's default SIGINT handler lands wherever the main
thread happens to be: in the middle of a recorder writing a chunk of an MCAP file, between
two entries of a message index, half-way through a CSV row. The run then stops the robot
and closes its records, but what was being written is left half done -- a recording whose
summary points at the wrong offsets, or a chunk written twice. So while a run's loop goes,
:func:`deferred` notes the signal instead, and the runner acts on it at the next tick
boundary (:meth:`Interrupts.check`): the tick that was under way is finished and recorded,
then the run ends ``interrupted`` exactly as before (``docs/outcomes.md``).

- The first Ctrl-C (or SIGTERM): the robot stops at the emergency limits, every record is
  finished and closed.
- A second one during that stop: the stop is cut short and the driver told zero at once
  (:func:`~waiterbt.runtime.stopping.bring_to_rest`); the records are still closed whole.
- A third: ``KeyboardInterrupt`` at once, wherever it lands -- the way out of a loop that
  no longer reaches a tick boundary (a driver that blocks).

Only handlers that would have raised ``KeyboardInterrupt`` are taken over: SIGINT when it
has Python's default handler, SIGTERM when the caller made it an interrupt (``waiterbt
run`` and ``waiterbt view`` do; a plain SIGTERM still ends the process). A signal that is
ignored (a sweep's workers ignore Ctrl-C, their parent handles it) stays ignored, and off
the main thread nothing is installed (Python allows signal handlers only there).
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

#: what :func:`signal.getsignal` returns
Handler = Callable[[int, FrameType | None], Any] | int | None
#: the signals a run defers
SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: the signal count at which ``KeyboardInterrupt`` is raised at once
AT_ONCE = 3


class Interrupts:
    """The interrupts noted since the run's loop started (see the module docstring)."""

    __slots__ = ("count",)

    def __init__(self) -> None:
        self.count = 0

    def note(self, signum: int, frame: FrameType | None) -> None:
        """The signal handler: note it; the third raises at once."""
        self.count += 1
        if self.count >= AT_ONCE:
            raise KeyboardInterrupt

    def check(self) -> None:
        """At a tick boundary: raise ``KeyboardInterrupt`` if an interrupt came."""
        if self.count:
            raise KeyboardInterrupt


def _takes_over(signum: int, handler: Handler) -> bool:
    """Whether ``handler`` (the one installed for ``signum``) would raise KeyboardInterrupt."""
    if signum == signal.SIGINT:
        return handler is signal.default_int_handler
    return callable(handler)  # SIGTERM: only a handler someone chose (SIG_DFL/SIG_IGN are ints)


@contextmanager
def deferred(interrupts: Interrupts) -> Iterator[Interrupts]:
    """Note SIGINT and SIGTERM in ``interrupts`` for as long as the block runs, then put
    the previous handlers back (see the module docstring for which are taken over)."""
    if threading.current_thread() is not threading.main_thread():
        yield interrupts
        return
    previous: dict[signal.Signals, Handler] = {}
    try:
        for signum in SIGNALS:
            handler = signal.getsignal(signum)
            if _takes_over(signum, handler):
                previous[signum] = handler
                signal.signal(signum, interrupts.note)
        yield interrupts
    finally:
        for number, old in previous.items():
            signal.signal(number, old)
