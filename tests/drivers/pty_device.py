"""The device end of a pty, served by a thread: what both emulated devices share."""

from __future__ import annotations

import contextlib
import os
import threading
import tty


class PtyDevice:
    """Opens a raw pty; ``port`` is the path a driver opens. Subclasses define ``_run`` (the
    thread: read requests from ``self._master``, write replies) and may extend ``start``."""

    thread_name = "emulated-device"

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        self._thread = threading.Thread(target=self._run, name=self.thread_name, daemon=True)

    def _run(self) -> None:
        raise NotImplementedError

    def __enter__(self):  # noqa: ANN204 - the subclass
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
        for fd in (self._master, self._slave):
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._master = self._slave = None

    def vanish(self) -> None:
        """Unplug the device: the master side closes and the driver's port fails."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        os.close(self._master)
        self._master = None
