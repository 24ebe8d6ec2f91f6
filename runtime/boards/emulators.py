"""Device emulators: boards on real pseudo-terminals, speaking runtime/boards/wire.py.

The host side opens the emulator's port exactly as it would open /dev/ttyACM0 (the
path is a symlink to the pty, so a board can vanish and come back under the same
name), and faults can be injected: garbage, a bad CRC, a truncated frame, a sequence
gap, a stall, out-of-range values, the port vanishing.
"""

from __future__ import annotations

import os
import select
import struct
import threading
import time
import tty
from pathlib import Path
from typing import Callable

from . import wire


def damaged(data: bytes, faults: list[str]) -> bytes:
    """A frame as the faults injected into it damage it (a bad CRC, cut short, garbage
    before it)."""
    if "bad_crc" in faults:
        data = data[:-1] + bytes((data[-1] ^ 0xFF,))
    if "truncate" in faults:
        data = data[: len(data) // 2]
    if "garbage" in faults:
        data = b"\x00\x13\x37garbage\xff" + data
    return data


class BoardEmulator:
    """A board that sends data frames at `rate_hz` and answers PING, VERSION? and SET_RATE.

    `kind` is the data frame (SAMPLES: uint16 values, SAMPLES32: int32, MUSCLES: three
    floats per muscle); `on_command(kind, payload)` gets every other command.
    """

    def __init__(self, link: Path, values: Callable[[], list], rate_hz: float = 50.0,
                 version: str = "fsr_board 1.0 (emulated)", kind: int = wire.SAMPLES,
                 on_command: Callable[[int, bytes], None] | None = None):
        self.link = Path(link)
        self.values = values
        self.rate_hz = rate_hz
        self.version = version
        self.kind = kind
        self.on_command = on_command
        self.seq = 0
        self._inject: list[str] = []
        self._stalled = False
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._open()
        self._thread = threading.Thread(target=self._run, daemon=True)

    # -- the pseudo-terminal ------------------------------------------------------------

    def _open(self) -> None:
        self.leader, self._follower = os.openpty()
        tty.setraw(self._follower)  # bytes through unchanged: no echo, no line discipline
        if self.link.is_symlink() or self.link.exists():
            self.link.unlink()
        self.link.symlink_to(os.ttyname(self._follower))

    def _close(self) -> None:
        for fd in (self.leader, self._follower):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.link.is_symlink():
            self.link.unlink()

    @property
    def port(self) -> str:
        return str(self.link)

    # -- faults -----------------------------------------------------------------------

    def inject(self, fault: str) -> None:
        """One of: garbage, bad_crc, truncate, gap, out_of_range (applied to the next frame)."""
        with self._lock:
            self._inject.append(fault)

    def stall(self, stalled: bool = True) -> None:
        self._stalled = stalled

    def vanish(self) -> None:
        """The cable is pulled: the port disappears."""
        with self._lock:
            self._close()
            self.leader = -1

    def come_back(self) -> None:
        with self._lock:
            self._open()

    # -- running ------------------------------------------------------------------------

    def start(self) -> "BoardEmulator":
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self._close()

    def _send(self, data: bytes) -> None:
        if self.leader >= 0:
            try:
                os.write(self.leader, data)
            except OSError:
                pass

    def _frame(self, kind: int, payload: bytes = b"") -> bytes:
        data = wire.frame(kind, self.seq, payload)
        self.seq = (self.seq + 1) & 0xFF
        return data

    def _samples(self) -> bytes:
        values = list(self.values())
        with self._lock:
            faults, self._inject = self._inject, []
        if "out_of_range" in faults:
            values[0] = 4095 if self.kind == wire.SAMPLES else 2 ** 30
        if "gap" in faults:
            self.seq = (self.seq + 3) & 0xFF
        if self.kind == wire.MUSCLES:
            payload = wire.floats([x for item in values for x in item])
            payload = bytes((len(values),)) + payload[1:]
        else:
            code = "H" if self.kind == wire.SAMPLES else "i"
            payload = bytes((len(values),)) + struct.pack(f"<{len(values)}{code}", *values)
        data = self._frame(self.kind, payload)
        return damaged(data, faults)

    def _answer(self, buffer: bytearray, parser: wire.FrameParser) -> None:
        for kind, _, payload in parser.feed(bytes(buffer)):
            if kind == wire.PING:
                self._send(self._frame(wire.PONG))
            elif kind == wire.GET_VERSION:
                self._send(self._frame(wire.VERSION, self.version.encode()))
            elif kind == wire.SET_RATE and len(payload) == 2:
                rate = struct.unpack("<H", payload)[0]
                if 1 <= rate <= 1000:
                    self.rate_hz = rate
                self._send(self._frame(wire.RATE_OK, struct.pack("<H", int(self.rate_hz))))
            elif self.on_command is not None:
                self.on_command(kind, payload)
        buffer.clear()

    def _run(self) -> None:
        parser = wire.FrameParser()
        next_at = time.monotonic()
        while not self._stop.is_set():
            leader = self.leader
            timeout = max(0.0, next_at - time.monotonic())
            if leader < 0:
                time.sleep(min(timeout, 0.01) or 0.01)
            else:
                try:
                    ready, _, _ = select.select([leader], [], [], timeout)
                    if ready:
                        self._answer(bytearray(os.read(leader, 1024)), parser)
                except OSError:
                    pass
            if time.monotonic() >= next_at:
                next_at += 1.0 / self.rate_hz
                if not self._stalled:
                    self._send(self._samples())
