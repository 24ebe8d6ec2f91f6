"""Boards across the network: a serial board's bytes over Zenoh, both ways.

`sw bridge` runs beside the boards (`BoardBridge`, one per serial port): what the port
gives is published on `sw/<robot>/boards/<KEY>/rx`, what arrives on `.../tx` is written
to it, and a liveliness token `sw/<robot>/alive/board/<KEY>` says the bridge is there
while its port is open. On the robot, a board whose port is `zenoh:KEY` reads through a
`ZenohLink`, which stands where the serial port stood: the board's driver (framing,
CRC, sequence gaps, staleness, faults) is the same code either way.

Every message is signed (`Network.sign`, its attachment); one that is not is dropped and
counted, so a peer that does not know the secret cannot feed the robot frames nor drive
the muscles. The bridge leaving (its token gone: it stopped, its machine froze, the
router between went away) is the link lost, which the driver latches as the board's
fault; bytes that stop coming are its staleness.
"""

from __future__ import annotations

import threading
import time

import serial
import zenoh

from ..network import Network

ALIVE = "board"


class ZenohLink:
    """A bridged board's port as a driver reads it: `read(n)`, `in_waiting`, `write`,
    `close` (pyserial's names). Opening waits up to `wait` s for the bridge's token (short:
    the driver's reader tries again, and closing the board waits for it)."""

    def __init__(self, network: Network, key: str, timeout: float = 0.02, wait: float = 0.25):
        self.network, self.key, self.timeout = network, key, timeout
        self.unsigned = 0  # messages dropped for a missing or wrong signature
        self._buffer = bytearray()
        self._cond = threading.Condition()
        self._present = False
        self._gone: str | None = None
        z, keys = network.session, network.keys
        self._alive = z.liveliness().declare_subscriber(keys.alive(f"{ALIVE}/{key}"),
                                                        self._on_alive, history=True)
        self._rx = z.declare_subscriber(keys.board(key, "rx"), self._on_rx)
        # a command is one whole frame a put: under congestion it is dropped whole (the
        # next tick sends the next), never blocking the engine's tick
        self._tx = z.declare_publisher(keys.board(key, "tx"),
                                       congestion_control=zenoh.CongestionControl.DROP,
                                       priority=zenoh.Priority.REAL_TIME)
        deadline = time.monotonic() + wait
        with self._cond:
            while not self._present and time.monotonic() < deadline:
                self._cond.wait(0.02)
            present = self._present
        if not present:
            self.close()
            raise OSError(f"no bridge serves zenoh:{key} (is `sw bridge` running beside the "
                          "board, on the same Zenoh network?)")

    def _on_alive(self, sample) -> None:
        with self._cond:
            if sample.kind == zenoh.SampleKind.PUT:
                self._present = True
            elif self._present:
                self._gone = (f"the bridge of zenoh:{self.key} is gone: it stopped, its "
                              "serial port vanished or the network between went away")
            self._cond.notify_all()

    def _on_rx(self, sample) -> None:
        data = sample.payload.to_bytes()
        if not self.network.signed(data, sample.attachment):
            self.unsigned += 1
            return
        with self._cond:
            self._buffer += data
            self._cond.notify_all()

    @property
    def in_waiting(self) -> int:
        with self._cond:
            return len(self._buffer)

    def read(self, size: int = 1) -> bytes:
        """Up to `size` bytes: what is there, or wait up to the timeout for the first."""
        with self._cond:
            if not self._buffer and self._gone is None:
                self._cond.wait(self.timeout)
            if self._gone is not None and not self._buffer:
                raise OSError(self._gone)
            out = bytes(self._buffer[:size])
            del self._buffer[:size]
            return out

    def write(self, data: bytes) -> int:
        if self._gone is not None:
            raise OSError(self._gone)
        data = bytes(data)
        self._tx.put(data, attachment=self.network.sign(data))
        return len(data)

    def close(self) -> None:
        for entity in (self._alive, self._rx, self._tx):
            try:
                entity.undeclare()
            except Exception:  # already undeclared, or the session closed first
                pass


class BoardBridge:
    """One serial port served on the network as `KEY` (`sw bridge`): a reader thread puts
    what the port gives; written what arrives signed; the token while the port is open.
    The port vanishing drops the token (the robot's driver sees its link lost) and the
    bridge reopens it when it comes back."""

    def __init__(self, network: Network, key: str, port: str, baud: int, out=None):
        self.network, self.key, self.port, self.baud = network, key, port, baud
        self.out = out  # where what happens is said (a stream), or None
        self.unsigned = 0
        self.reads_out = 0
        self._serial: serial.Serial | None = None
        self._token = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        z, keys = network.session, network.keys
        # the byte stream whole: a chunk dropped under congestion would be a broken frame
        # on the robot (a fault); blocking holds only this reader, and the robot's driver
        # finds the silence stale
        self._rx = z.declare_publisher(keys.board(key, "rx"),
                                       congestion_control=zenoh.CongestionControl.BLOCK,
                                       priority=zenoh.Priority.REAL_TIME)
        self._tx = z.declare_subscriber(keys.board(key, "tx"), self._on_tx)
        self._thread = threading.Thread(target=self._run, daemon=True, name=f"bridge {key}")

    def start(self, timeout: float = 5.0) -> "BoardBridge":
        """Open the port (OSError if it cannot be within `timeout`) and serve it."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                self._open()
                break
            except (serial.SerialException, OSError, ValueError) as err:
                if time.monotonic() > deadline:
                    raise OSError(f"zenoh:{self.key}: cannot open {self.port}: {err}") from None
                time.sleep(0.05)
        self._thread.start()
        return self

    def _say(self, text: str) -> None:
        if self.out is not None:
            print(f"bridge zenoh:{self.key} ({self.port}): {text}", file=self.out, flush=True)

    def _open(self) -> None:
        link = serial.Serial(self.port, self.baud, timeout=0.02)
        with self._lock:
            self._serial = link
        self._token = self.network.session.liveliness().declare_token(
            self.network.keys.alive(f"{ALIVE}/{self.key}"))

    def _drop(self, why: str) -> None:
        """The port is gone: the token first (the robot stops), then the port."""
        self._say(f"port lost ({why}); its token dropped, reopening")
        if self._token is not None:
            try:
                self._token.undeclare()
            except Exception:
                pass
            self._token = None
        with self._lock:
            link, self._serial = self._serial, None
        try:
            link.close()
        except Exception:
            pass

    def _on_tx(self, sample) -> None:
        data = sample.payload.to_bytes()
        if not self.network.signed(data, sample.attachment):
            self.unsigned += 1
            if self.unsigned == 1:
                self._say("refused bytes without a valid signature (is SW_ZENOH_SECRET the "
                          "robot's?); further ones are counted")
            return
        with self._lock:
            link = self._serial
        if link is None:
            return  # the port is away: the robot's driver is in fault already
        try:
            link.write(data)
        except (serial.SerialException, OSError):
            pass  # the reader finds the port gone and drops the token

    def _run(self) -> None:
        while not self._stop.is_set():
            link = self._serial
            if link is None:
                try:
                    self._open()
                    self._say("port back; serving again")
                except (serial.SerialException, OSError, ValueError):
                    time.sleep(0.05)
                continue
            try:
                data = link.read(max(1, min(4096, link.in_waiting)))
            except (serial.SerialException, OSError, TypeError) as err:
                if not self._stop.is_set():
                    self._drop(str(err))
                continue
            if data:
                self._rx.put(data, attachment=self.network.sign(data))
                self.reads_out += 1

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2)
        for entity in (self._token, self._tx, self._rx):
            if entity is not None:
                try:
                    entity.undeclare()
                except Exception:
                    pass
        if self._serial is not None:
            try:
                self._serial.close()
            except Exception:
                pass
