"""The buttock-contact FSR board's host driver (pyserial).

Reads SAMPLES frames (runtime/wire.py) in a thread, resynchronising after garbage and
counting CRC errors, sequence gaps and skipped bytes; corrects each 10-bit value A to
exp(A/100) and normalises it by exp(1023/100) (the robot description's `fsr`), and sums
each buttock's channels into F_lhip and F_rhip. Staleness (no fresh frame within
`stale_after`), an integrity problem, an out-of-range value or the port vanishing is a
fault, named with the board and its port; the driver reconnects when the port comes
back, and its health counters go to telemetry.
"""

from __future__ import annotations

import struct
import threading
import time

import serial

from . import wire


class FsrBoard:
    def __init__(self, port: str, left: list[int], right: list[int], fsr, clock, baud: int = 1_000_000,
                 stale_after: float = 0.5, max_errors: int = 0, name: str = "FSR board",
                 adc_max: int = 1023):
        self.port, self.baud, self.name = port, baud, name
        self.left, self.right = list(left), list(right)
        self.fsr, self.clock = fsr, clock
        self.stale_after, self.max_errors, self.adc_max = stale_after, max_errors, adc_max
        self.parser = wire.FrameParser()
        self.reconnects = 0
        self.connected = self._was_connected = False
        self._serial: serial.Serial | None = None
        self._latest: tuple[float, list[float]] | None = None
        self._fault: str | None = None
        self._replies: dict[int, bytes] = {}
        self._lock = threading.Condition()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name=f"{name} reader")

    # -- what the backend asks ----------------------------------------------------------

    def start(self, timeout: float = 5.0) -> "FsrBoard":
        self._thread.start()
        deadline = time.monotonic() + timeout
        with self._lock:
            while self._latest is None and time.monotonic() < deadline:
                self._lock.wait(0.05)
        if self._latest is None:
            raise OSError(f"{self.name} ({self.port}): no frame within {timeout} s "
                          f"({self._fault or 'is the board connected and flashed?'})")
        return self

    def latest(self) -> tuple[float, list[float]]:
        """(time of the newest frame, [F_lhip, F_rhip])."""
        with self._lock:
            return self._latest

    def fault(self) -> str | None:
        """The first problem met (latched), or staleness, named with the board."""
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

    def request(self, kind: int, payload: bytes = b"", answer: int = wire.PONG,
                timeout: float = 1.0) -> bytes:
        """Send a command frame and wait for its reply's payload."""
        with self._lock:
            self._replies.pop(answer, None)
            if self._serial is None:
                raise OSError(f"{self.name} ({self.port}): not connected")
            self._serial.write(wire.frame(kind, 0, payload))
            deadline = time.monotonic() + timeout
            while answer not in self._replies:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"{self.name} ({self.port}): no answer to command 0x{kind:02x}")
                self._lock.wait(left)
            return self._replies.pop(answer)

    def ping(self) -> None:
        self.request(wire.PING, answer=wire.PONG)

    def version(self) -> str:
        return self.request(wire.GET_VERSION, answer=wire.VERSION).decode("ascii", "replace")

    def set_rate(self, hz: int) -> int:
        return struct.unpack("<H", self.request(wire.SET_RATE, struct.pack("<H", hz),
                                                answer=wire.RATE_OK))[0]

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        if self._serial is not None:
            self._serial.close()

    # -- the reader thread --------------------------------------------------------------

    def _problem(self, text: str) -> None:
        with self._lock:
            if self._fault is None:
                self._fault = text

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._serial is None:
                try:
                    self._serial = serial.Serial(self.port, self.baud, timeout=0.05)
                    if self._was_connected:
                        self.reconnects += 1
                        self.parser.restart()  # frames sent while away are not a gap
                    self.connected = self._was_connected = True
                except (serial.SerialException, OSError):
                    time.sleep(0.05)
                    continue
            try:
                data = self._serial.read(4096)
            except (serial.SerialException, OSError) as err:
                self._problem(f"port vanished ({err})")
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
        errors_before = len(self.parser.problems)
        frames = self.parser.feed(data)
        problems = self.parser.problems[errors_before:]
        total = (self.parser.counters.crc_errors + self.parser.counters.gaps
                 + self.parser.counters.bad_frames + (1 if self.parser.counters.skipped_bytes else 0))
        if problems and total > self.max_errors:
            self._problem(problems[0])
        for kind, _, payload in frames:
            if kind != wire.SAMPLES:
                with self._lock:
                    self._replies[kind] = payload
                    self._lock.notify_all()
                continue
            try:
                values = wire.decode_samples(payload)
            except ValueError as err:
                self._problem(str(err))
                continue
            bad = [(i, v) for i, v in enumerate(values) if v > self.adc_max]
            if bad:
                self._problem(f"out-of-range value {bad[0][1]} on channel {bad[0][0]} "
                              f"(0..{self.adc_max})")
                continue
            try:
                left = sum(self.fsr.normalise(values[i]) for i in self.left)
                right = sum(self.fsr.normalise(values[i]) for i in self.right)
            except IndexError:
                self._problem(f"{len(values)} channels, the channel map needs more")
                continue
            with self._lock:
                self._latest = (self.clock.now(), [left, right])
                self._lock.notify_all()
