"""Boards across the network: a serial board's bytes over Zenoh, both ways.

`sw bridge` runs beside the boards (`BoardBridge`, one per serial port): what the port
gives is published on `sw/<robot>/boards/<KEY>/rx`, what arrives on `.../tx` is written
to it, and a liveliness token `sw/<robot>/alive/board/<KEY>` says the bridge is there
while its port is open. On the robot, a board whose port is `zenoh:KEY` reads through a
`ZenohLink`, which stands where the serial port stood: the board's driver (framing,
CRC, sequence gaps, staleness, faults) is the same code either way.

Everything travels signed (runtime/signed.py): the link opens a session with the bridge
(`.../hello`, `.../open`; a new one ends the one before: one robot drives a board), sends
its bytes in that session, and takes the bridge's only in the bridge's own stream; a
message without a valid signature, or one played again, is dropped and counted. So a peer
that does not know the secret can neither feed the robot frames nor drive the muscles, not
even with bytes it recorded.

The link pings the bridge (`Pinger`) four times per `stale_after`: no answer to a
ping sent within the last `stale_after` — the bridge stopped or froze, the network between
went away or delays everything past `stale_after` — is the link lost, which the driver
latches as the board's fault; so is the bridge's token going away. The bridge in turn
writes to the board only what a session pinging it within `stale_after` sent. Bytes that
stop coming are the driver's staleness, as on a serial port.
"""

from __future__ import annotations

import threading
import time

import serial
import zenoh

from ..signed import Pinger, Refused, Server, Stream, answer_pings, connect
from ..network import Network

ALIVE = "board"


class ZenohLink:
    """A bridged board's port as a driver reads it: `read(n)`, `in_waiting`, `write`,
    `close` (pyserial's names). Opening finds the bridge's token and opens a signed session
    within `wait` s (short: the driver's reader tries again, and closing the board waits
    for it); OSError saying why otherwise."""

    def __init__(self, network: Network, key: str, timeout: float = 0.02, wait: float = 0.5):
        self.network, self.key, self.timeout = network, key, timeout
        self.stale_after = network.stale_after
        self.unsigned = 0  # messages dropped: not signed in the bridge's stream, or replayed
        self._buffer = bytearray()
        self._cond = threading.Condition()
        self._present = False
        self._gone: str | None = None
        z, keys = network.session, network.keys
        self._entities = [z.liveliness().declare_subscriber(
            keys.alive(f"{ALIVE}/{key}"), self._on_alive, history=True)]
        deadline = time.monotonic() + wait
        with self._cond:
            while not self._present and time.monotonic() < deadline:
                self._cond.wait(0.02)
            present = self._present
        try:
            if not present:
                raise OSError(f"no bridge serves zenoh:{key} (is `sw bridge` running beside "
                              "the board, on the same Zenoh network?)")
            try:
                self.session = connect(network, keys.board(key), "robot",
                                       max(0.1, deadline - time.monotonic()))
            except Refused as err:
                raise OSError(f"the bridge of zenoh:{key}: {err}") from None
            theirs = self.session.hello.get("stale_after")
            if theirs != self.stale_after:
                raise OSError(f"the bridge of zenoh:{key} holds the robot to stale_after "
                              f"{theirs} s, this robot's is {self.stale_after} s: give `sw "
                              "bridge --robot-description` this robot's description")
            self._rx_key, self._tx_key = keys.board(key, "rx"), keys.board(key, "tx")
            self._entities.append(z.declare_subscriber(self._rx_key, self._on_rx))
            # a command is one whole frame a put: under congestion it is dropped whole (the
            # next tick sends the next), never blocking the engine's tick
            self._tx = z.declare_publisher(self._tx_key,
                                           congestion_control=zenoh.CongestionControl.DROP,
                                           priority=zenoh.Priority.REAL_TIME)
            self._entities.append(self._tx)
        except Exception as err:  # nothing half-made is left behind
            self.close()
            if isinstance(err, OSError):
                raise
            raise OSError(f"zenoh:{key}: {err}") from None
        self._pinger = Pinger(network, keys.board(key, "ping"), self.session.stream("ping"),
                              self.session.accepted, self.session.server_stream("pong"),
                              self.stale_after)

    def _on_alive(self, sample) -> None:
        with self._cond:
            if sample.kind == zenoh.SampleKind.PUT:
                self._present = True
            elif self._present:
                self._lose(f"the bridge of zenoh:{self.key} is gone: it stopped, its serial "
                           "port vanished or the network between went away")
            self._cond.notify_all()

    def _lose(self, why: str) -> None:
        with self._cond:
            self._gone = self._gone or why
            self._cond.notify_all()

    def _on_rx(self, sample) -> None:
        data = bytes(sample.payload.to_bytes())
        taken = self.session.accepted.take(self._rx_key, data, sample.attachment)
        if taken is None or taken[0] != self.session.server_stream("rx"):
            self.unsigned += 1
            return
        with self._cond:
            self._buffer += data
            self._cond.notify_all()

    def _problem(self) -> str | None:
        """Why the link is lost (a gone bridge, pings unanswered), or None."""
        silent = self._pinger.silent()
        if self._gone is None and silent > self.stale_after:
            self._gone = (f"the bridge of zenoh:{self.key} answered no ping for {silent:.2f} s "
                          f"(stale_after {self.stale_after} s): it froze, or the network "
                          "between is down or that slow")
        if self._gone is not None and self.unsigned:
            return f"{self._gone}; {self.unsigned} unsigned messages dropped"
        return self._gone

    @property
    def in_waiting(self) -> int:
        with self._cond:
            return len(self._buffer)

    def read(self, size: int = 1) -> bytes:
        """Up to `size` bytes: what is there, or wait up to the timeout for the first."""
        with self._cond:
            if not self._buffer and self._gone is None:
                self._cond.wait(self.timeout)
            problem = self._problem()
            if problem is not None:
                raise OSError(problem)
            out = bytes(self._buffer[:size])
            del self._buffer[:size]
            return out

    def write(self, data: bytes) -> int:
        with self._cond:
            problem = self._problem()
        if problem is not None:
            raise OSError(problem)
        data = bytes(data)
        self._tx.put(data, attachment=self.session.stream("tx").seal(self._tx_key, data))
        return len(data)

    def close(self) -> None:
        if hasattr(self, "_pinger"):
            self._pinger.stop()
        for entity in self._entities:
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
        self.reads_out = 0  # the port's reads published
        self._serial: serial.Serial | None = None
        self._token = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        keys = network.keys
        self._rx_key, self._tx_key = keys.board(key, "rx"), keys.board(key, "tx")
        self._ping_key = keys.board(key, "ping")
        self.streams = {"rx": Stream(network.secret),
                        "pong": Stream(network.secret)}
        # one robot drives a board: a session opened ends the one before
        self.server = Server(network, keys.board(key), self.streams, ("tx", "ping"),
                             lambda: {"stale_after": network.stale_after},
                             exclusive=True, on_open=self._opened)
        self._pinged: dict[bytes, float] = {}  # a session -> when it last pinged
        self.write_failures = 0  # in a row
        z = network.session
        # the byte stream whole: a chunk dropped under congestion would be a broken frame
        # on the robot (a fault); blocking holds only this reader, and the robot's driver
        # finds the silence stale
        self._rx = z.declare_publisher(self._rx_key,
                                       congestion_control=zenoh.CongestionControl.BLOCK,
                                       priority=zenoh.Priority.REAL_TIME)
        self._entities = [self._rx, z.declare_subscriber(self._tx_key, self._on_tx),
                          answer_pings(network, self._ping_key, self.server.accepted,
                                       self.streams["pong"], self._heard)]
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
        # a write that cannot go within a tick is dropped, not waited for (a Zenoh thread
        # writes it)
        link = serial.Serial(self.port, self.baud, timeout=0.02, write_timeout=0.05)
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

    def _refused(self) -> None:
        self.unsigned += 1
        if self.unsigned == 1:
            self._say("refused a message without a valid signature (is SW_ZENOH_SECRET the "
                      "robot's? or one played again); further ones are counted")

    def _opened(self, session: bytes, who: str) -> None:
        """A session opened is live from now, as if it had pinged."""
        with self._lock:
            self._pinged = {session: time.monotonic()}  # (the one before is over)

    def _heard(self, ident: bytes) -> bool:
        """A ping of a session: it is there (answered only while the port is open)."""
        session = self.server.session_of(ident)
        if session is None:
            return False
        with self._lock:
            self._pinged[session] = time.monotonic()
            return self._serial is not None

    def _live(self, ident: bytes) -> bool:
        """The session of `ident` is open and pinged within `stale_after`: a robot's link
        that went away drives nothing, not even with bytes it sent before."""
        session = self.server.session_of(ident)
        with self._lock:
            pinged = self._pinged.get(session) if session is not None else None
        return pinged is not None and time.monotonic() - pinged <= self.network.stale_after

    def _on_tx(self, sample) -> None:
        data = bytes(sample.payload.to_bytes())
        taken = self.server.accepted.take(self._tx_key, data, sample.attachment)
        if taken is None or not self._live(taken[0]):
            self._refused()
            return
        with self._lock:
            link = self._serial
        if link is None:
            return  # the port is away: the robot's driver is in fault already
        try:
            link.write(data)
            self.write_failures = 0
        except (serial.SerialException, OSError) as err:
            self.write_failures += 1
            if self.write_failures >= 3:  # commands not reaching the board: the robot stops
                self._drop(f"{self.write_failures} writes failed ({err})")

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
                self._rx.put(data, attachment=self.streams["rx"].seal(self._rx_key, data))
                self.reads_out += 1

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2)
        self.server.close()
        for entity in (self._token, *self._entities):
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
