"""A board on a serial port: the part every board driver shares.

A reader thread keeps the port open (reconnecting when it comes back), feeds the bytes
to a `wire.FrameParser`, hands SAMPLES-like frames to the subclass and replies to
whoever sent a command. Any problem — an integrity error beyond `max_errors`, a value
the subclass refuses, the port vanishing — is latched as the board's fault, named with
the board and its port; so is staleness (no fresh data within `stale_after`).
"""

from __future__ import annotations

import threading
import time
from abc import ABC, abstractmethod

import serial

from . import wire


class BoardError(Exception):
    """A frame the board sent that cannot be used (the subclass raises it)."""


class SerialBoard(ABC):
    data_types: tuple[int, ...] = (wire.SAMPLES,)

    def __init__(self, port: str, clock, baud: int = 1_000_000, stale_after: float = 0.5,
                 max_errors: int = 0, name: str = "board", network=None):
        self.port, self.baud, self.name = port, baud, name
        self.network = network  # `runtime.network.Network`, for a `zenoh:KEY` port
        self.clock, self.stale_after, self.max_errors = clock, stale_after, max_errors
        self.parser = wire.FrameParser()
        self.reconnects = 0
        self.connected = self._was_connected = False
        self._serial: serial.Serial | None = None
        self._latest: tuple[float, list[float]] | None = None
        self._fault: str | None = None
        self._unreached: str | None = None  # why the link could not be opened, lately
        self._replies: dict[int, bytes] = {}
        self._lock = threading.Condition()
        self._write_lock = threading.Lock()
        self._sent = 0  # sequence numbers of the frames we send
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name=f"{name} reader")

    # -- what a backend asks ------------------------------------------------------------

    def start(self, timeout: float = 5.0):
        self._thread.start()
        deadline = time.monotonic() + timeout
        with self._lock:
            while self._latest is None and time.monotonic() < deadline:
                self._lock.wait(0.05)
        if self._latest is None:
            why = self._fault or self._unreached or "is the board connected and flashed?"
            raise OSError(f"{self.name} ({self.port}): no data within {timeout} s ({why})")
        return self

    def latest(self) -> tuple[float, list[float]]:
        """(time of the newest data, its values)."""
        with self._lock:
            return self._latest

    def fault(self) -> str | None:
        with self._lock:
            fault, latest = self._fault, self._latest
        if fault:
            return f"{self.name} ({self.port}): {fault}"
        if latest is not None and self.clock.now() - latest[0] > self.stale_after:
            return (f"{self.name} ({self.port}): no frame for {self.clock.now() - latest[0]:.2f} s "
                    f"(stale; stale_after {self.stale_after} s)")
        return None

    def reset(self) -> None:
        with self._lock:
            self._fault = None

    def health(self) -> dict:
        return {**self.parser.counters.as_dict(), "reconnects": self.reconnects,
                "connected": int(self.connected)}

    def send(self, kind: int, payload: bytes = b"") -> None:
        with self._write_lock:
            link = self._serial
            if link is None:
                raise OSError(f"{self.name} ({self.port}): not connected")
            try:
                link.write(wire.frame(kind, self._sent, payload))
                self._sent = (self._sent + 1) & 0xFF
            except (serial.SerialException, OSError) as err:
                raise OSError(f"{self.name} ({self.port}): write failed ({err})") from err

    def request(self, kind: int, payload: bytes = b"", answer: int = wire.PONG,
                timeout: float = 1.0) -> bytes:
        """Send a command frame and wait for its reply's payload."""
        with self._lock:
            self._replies.pop(answer, None)
        self.send(kind, payload)
        with self._lock:
            deadline = time.monotonic() + timeout
            while answer not in self._replies:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"{self.name} ({self.port}): no answer to command "
                                       f"0x{kind:02x}")
                self._lock.wait(left)
            return self._replies.pop(answer)

    def ping(self) -> None:
        self.request(wire.PING, answer=wire.PONG)

    def version(self) -> str:
        return self.request(wire.GET_VERSION, answer=wire.VERSION).decode("ascii", "replace")

    def stop(self) -> None:
        """Ask the reader to end (`close` waits for it): several boards end together."""
        self._stop.set()

    def close(self) -> None:
        self.stop()
        self._thread.join(timeout=2)
        if self._serial is not None:
            self._serial.close()

    # -- for subclasses -----------------------------------------------------------------

    @abstractmethod
    def decode(self, kind: int, payload: bytes) -> list[float]:
        """The values of a data frame, or BoardError."""

    # -- the reader thread --------------------------------------------------------------

    def _problem(self, text: str) -> None:
        with self._lock:
            if self._fault is None:
                self._fault = text

    @property
    def LOST(self) -> str:  # noqa: N802  (what losing the link is called in the fault)
        return "link lost" if self.port.startswith("zenoh:") else "port vanished"

    def _connect(self):
        """The link, opened: the serial port, or for `zenoh:KEY` the bridged board's
        (runtime/boards/bridge.py); a subclass may reach its device another way."""
        if self.port.startswith("zenoh:"):
            if self.network is None:
                raise OSError(f"{self.port}: a bridged board needs the command's Zenoh "
                              "session (--zenoh-connect or --zenoh-listen)")
            from .bridge import ZenohLink  # (Zenoh loaded only for a bridged board)

            return ZenohLink(self.network, self.port.removeprefix("zenoh:"))
        return serial.Serial(self.port, self.baud, timeout=0.02)

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._serial is None:
                try:
                    self._serial = self._connect()
                    if self._was_connected:
                        self.reconnects += 1
                        self.parser.restart()  # frames sent while away are not a gap
                    self.connected = self._was_connected = True
                except (serial.SerialException, OSError, ValueError) as err:
                    self._unreached = str(err)  # said if the board never answers
                    time.sleep(0.05)
                    continue
            try:
                # what is there now, or wait (up to the timeout) for the first byte:
                # a frame is handled as soon as it has arrived, not when a buffer fills
                data = self._serial.read(max(1, min(4096, self._serial.in_waiting)))
            except (serial.SerialException, OSError) as err:
                self._problem(f"{self.LOST} ({err})")
                self.connected = False
                try:
                    self._serial.close()
                except Exception:
                    pass
                self._serial = None
                continue
            if data:
                self._handle(data)

    def _handle(self, data: bytes) -> None:
        seen = len(self.parser.problems)
        frames = self.parser.feed(data)
        problems = self.parser.problems[seen:]
        c = self.parser.counters
        errors = c.crc_errors + c.gaps + c.bad_frames + (1 if c.skipped_bytes else 0)
        if problems and errors > self.max_errors:
            self._problem(problems[0])
        for kind, _, payload in frames:
            if kind not in self.data_types:
                with self._lock:
                    self._replies[kind] = payload
                    self._lock.notify_all()
                continue
            try:
                values = self.decode(kind, payload)
            except (BoardError, ValueError) as err:
                self._problem(str(err))
                continue
            with self._lock:
                self._latest = (self.clock.now(), values)
                self._lock.notify_all()
