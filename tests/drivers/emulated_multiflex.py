"""An emulated TeraRanger Multiflex on a pseudo-terminal, for tests without hardware.

A thread plays the device on the master side of a pty; the driver opens the slave path
(:attr:`EmulatedMultiflex.port`) like a real ``/dev/ttyACM0``. It answers the mode and mask
commands with ACKs (or NACKs), streams text lines until binary mode is selected and binary
frames after, at ``rate_hz``, from :attr:`ranges` -- a list of 8 ranges in metres or a
callable ``ranges(t_s) -> 8 ranges`` (so a simulator can drive it). In those ranges
``inf`` is sent as 0xFFFF (no measurement), ``-inf`` as 0 mm (too close) and NaN as a
sensor missing from the frame's mask. Faults: :meth:`inject` raw bytes, corrupt or
truncate the next frames, go :attr:`silent`, or :meth:`vanish` (close the master fd).

Its own CRC-8 is written out here on purpose, independent of the driver's.
"""

from __future__ import annotations

import contextlib
import math
import os
import select
import time
from collections.abc import Callable, Sequence

from tests.drivers.pty_device import PtyDevice

RangeSource = Sequence[float] | Callable[[float], Sequence[float]]


def crc8_smbus(data: bytes) -> int:
    crc = 0
    for byte in data:
        crc ^= byte
        for _ in range(8):
            crc = (crc << 1) ^ 0x07 if crc & 0x80 else crc << 1
            crc &= 0xFF
    return crc


def encode_frame(distances_mm: Sequence[int], mask: int = 0xFF) -> bytes:
    """A binary frame ``MF d0..d7 mask crc`` (distances big-endian)."""
    body = b"MF" + b"".join(int(d).to_bytes(2, "big") for d in distances_mm) + bytes([mask])
    return body + bytes([crc8_smbus(body)])


def to_mm(ranges_m: Sequence[float], mask: int) -> tuple[list[int], int]:
    """Ranges in metres -> (distances in mm, mask) as the device would report them."""
    out = []
    for i, r in enumerate(ranges_m):
        if math.isnan(r):
            out.append(0xFFFF)
            mask &= ~(1 << i)
        elif r == math.inf:
            out.append(0xFFFF)
        elif r == -math.inf:
            out.append(0)
        else:
            out.append(max(0, min(0xFFFE, round(r * 1000.0))))
    return out, mask


class EmulatedMultiflex(PtyDevice):
    """The device side of a Multiflex; use as a context manager (starts and stops the thread)."""

    thread_name = "emulated-multiflex"

    def __init__(
        self,
        ranges: RangeSource = (1.0,) * 8,
        rate_hz: float = 50.0,
        mask: int = 0xFF,
        ack: bool = True,
        answer: bool = True,
        binary_at_start: bool = False,
    ):
        self.ranges = ranges
        self.rate_hz = rate_hz
        self.mask = mask  # sensors physically connected
        self.ack = ack  # False: NACK every command
        self.answer = answer  # False: ignore commands entirely
        self.binary = binary_at_start
        self.host_mask = 0xFF
        self.silent = False
        self.corrupt_next = 0  # frames to send with a wrong CRC
        self.truncate_next = 0  # frames to cut to half their length
        self.commands: list[bytes] = []
        self.frames_sent = 0
        self.bytes_lost = 0
        self._pending = bytearray()
        super().__init__()
        self._t0 = time.monotonic()

    def start(self) -> None:
        self._t0 = time.monotonic()
        super().start()

    def inject(self, data: bytes) -> None:
        """Send ``data`` as it is, before the next frame."""
        with self._lock:
            self._pending.extend(data)

    def current_ranges(self) -> Sequence[float]:
        source = self.ranges
        return source(time.monotonic() - self._t0) if callable(source) else source

    def _run(self) -> None:
        inbox = bytearray()
        next_frame = time.monotonic()
        while not self._stop.is_set():
            wait = max(0.0, min(0.005, next_frame - time.monotonic()))
            ready, _, _ = select.select([self._master], [], [], wait)
            if ready:
                with contextlib.suppress(OSError):  # nobody has the slave open yet
                    inbox.extend(os.read(self._master, 1024))
                self._handle(inbox)
            with self._lock:
                pending, self._pending = bytes(self._pending), bytearray()
            if pending:
                self._send(pending)
            now = time.monotonic()
            if now >= next_frame:
                next_frame = max(next_frame + 1.0 / self.rate_hz, now)
                if not self.silent:
                    self._send(self._next_frame())

    def _handle(self, inbox: bytearray) -> None:
        # commands are 00 cmd data... crc: mode (4 bytes) or mask (5 bytes)
        while len(inbox) >= 4:
            if inbox[0] != 0x00 or inbox[1] not in (0x11, 0x52):
                del inbox[0]
                continue
            size = 4 if inbox[1] == 0x11 else 5
            if len(inbox) < size:
                return
            packet = bytes(inbox[:size])
            del inbox[:size]
            self.commands.append(packet)
            if not self.answer:
                continue
            good = crc8_smbus(packet[:-1]) == packet[-1] and self.ack
            if good and packet[1] == 0x11:
                self.binary = packet[2] == 0x02
            if good and packet[1] == 0x52:
                self.host_mask = packet[3]
            reply = bytes([0x52, 0x45, packet[1], 0x00 if good else 0xFF])
            self._send(reply + bytes([crc8_smbus(reply)]))

    def _next_frame(self) -> bytes:
        mm, mask = to_mm(self.current_ranges(), self.mask & self.host_mask)
        self.frames_sent += 1
        if not self.binary:
            return ("MF" + "".join(f"\t{-1 if d == 0xFFFF else d}" for d in mm) + "\r\n").encode()
        frame = bytearray(encode_frame(mm, mask))
        if self.corrupt_next:
            self.corrupt_next -= 1
            frame[-1] ^= 0x5A
        if self.truncate_next:
            self.truncate_next -= 1
            frame = frame[:10]
        return bytes(frame)

    def _send(self, data: bytes) -> None:
        try:
            written = os.write(self._master, data)
        except BlockingIOError:
            written = 0  # the driver is not reading: the pty buffer is full
        except OSError:
            return
        self.bytes_lost += len(data) - written
