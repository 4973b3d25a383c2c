"""A WebSocket front for the live server that speaks both names of the Foxglove protocol.

foxglove-sdk's server accepts only the subprotocol ``foxglove.sdk.v1``; the open-source
client (``@foxglove/ws-protocol``, the one Lichtblick and many tools use) asks for
``foxglove.websocket.v1``, the same protocol under its older name, and is refused with HTTP
400. This relay listens where ``--live`` says, accepts either name, and for each viewer opens
a connection of its own to the SDK's server (on another loopback port) with the name the SDK
wants, passing every frame, text or binary, both ways unchanged until either side closes.

It runs its own asyncio loop in a daemon thread (``websockets``, the ``live`` extra), so the
run's tick never waits for a viewer.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from typing import Any

#: the subprotocols a viewer may ask for, the SDK's own first
SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
SDK_SUBPROTOCOL = "foxglove.sdk.v1"


class Relay:
    """Serve ``host:port`` (0: a free port) in front of the SDK's server at ``upstream``."""

    def __init__(self, host: str, port: int, upstream: str):
        self.host = host
        self.port = port
        self.upstream = upstream
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="live-relay", daemon=True)

    def start(self) -> Relay:
        """Listen; raise what stopped it from listening (a port in use ...)."""
        self._thread.start()
        self._ready.wait(10)
        if self._error is not None:
            raise self._error
        return self

    def stop(self) -> None:
        if self._loop is not None and self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(5)

    def _run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as exc:  # reported to start() if it came before listening
            self._error = exc
            self._ready.set()

    async def _main(self) -> None:
        from websockets.asyncio.server import serve
        from websockets.typing import Subprotocol

        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        async with serve(
            self._viewer,
            self.host,
            self.port,
            subprotocols=[Subprotocol(p) for p in SUBPROTOCOLS],
            max_size=None,
        ) as server:
            self.port = next(iter(server.sockets)).getsockname()[1]
            self._ready.set()
            await self._stop.wait()

    async def _viewer(self, viewer: Any) -> None:
        from websockets.asyncio.client import connect

        try:
            async with connect(self.upstream, subprotocols=[SDK_SUBPROTOCOL], max_size=None) as sdk:  # type: ignore[list-item]
                await _pump_both(viewer, sdk)
        except OSError:  # the SDK's server has gone: the run is ending
            await viewer.close()


async def _pump_both(a: Any, b: Any) -> None:
    """Pass frames a -> b and b -> a until either closes; then close both."""

    async def pump(src: Any, dst: Any) -> None:
        with contextlib.suppress(Exception):
            async for frame in src:
                await dst.send(frame)

    tasks = [asyncio.create_task(pump(a, b)), asyncio.create_task(pump(b, a))]
    await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    for task in tasks:
        task.cancel()
    for ws in (a, b):
        with contextlib.suppress(Exception):
            await ws.close()
