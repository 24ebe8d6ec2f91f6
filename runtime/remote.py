"""The robot's side of the network while a command drives it (`--zenoh-listen`,
`--zenoh-connect` on `sw run`, `sw go`, `sw teach`, `sw record`), and a remote operator's
side of it (`Commander`).

`RobotLink` is an engine listener and a session watch (`Session.watch`):

- it publishes the run's first log line on `sw/<robot>/run`, every tick's record on
  `.../telemetry`, each state entered (with the exit taken) on `.../state`, each fault on
  `.../fault`, and the summary on `.../summary` (runtime/network.py lists the keys);
- it opens signed sessions with remote operators under `sw/<robot>/command`
  (runtime/signed.py) and takes their commands on that queryable: JSON messages as the
  web panel's (`{"type": "estop"}`; while teaching with `--panel zenoh` also `set_u`,
  `exit`, `next`, `back`, `stop`, or while recording `set`, `mark`), at most 1024 bytes,
  validated by the same code as the panel's messages, answered in its own signed stream:
  `{"for": [STREAM, N], "ok": true}` or `{..., "ok": false, "error": "..."}` (the command's
  stream and counter). An e-stop (also a signed put on `sw/<robot>/estop`) is taken
  whatever runs: the next snapshot raises `EStop`;
- it pings every operator that opened a session, signed, four times per `stale_after`;
  one whose answers stop or come later than `stale_after` (it stopped, its machine froze,
  the network went away or is that slow) is a safe stop, named, whatever its Zenoh lease.
  Liveliness (`.../alive/operator/<name>`) is the faster path when a session closes: the
  token of an operator with a session, lost, is a safe stop too (any other is ignored).

Publishing never stops the robot: a put that fails is said once and the run goes on (the
log on disk is the record of truth).
"""

from __future__ import annotations

import json
import queue
import sys
import threading
from concurrent.futures import Future

from . import signed
from .engine import EStop
from .network import Network
from .telemetry import _clean, state_of

MAX_COMMAND = 1024  # bytes: every command is tiny (as the web panel's messages)
ESTOP = {"type": "estop"}


class RobotLink:
    def __init__(self, network: Network, accept=None, out=None):
        """`accept(raw) -> problem | None`: the teaching operator's validation, which queues
        what it accepts (`panel.web.WebOperator.accept`); None while nothing is taught (a
        run takes only the e-stop)."""
        self.network, self.accept = network, accept
        self.out = out if out is not None else sys.stderr
        self.stale_after = network.stale_after
        self.panel = None  # (page, operator) with `--panel zenoh`: `serve_panel`
        self._lock = threading.Lock()
        self._estop: str | None = None
        self._lost: str | None = None
        self._pingers: dict[bytes, tuple[str, signed.Pinger]] = {}  # session -> operator
        self._closed = False
        self._noted: set[str] = set()
        self._last: tuple | None = None  # `state_of` the latest record
        self._exit = None  # the exit the latest record took
        self._faults: set[str] = set()
        z, keys = network.session, network.keys
        self._pubs = {name: z.declare_publisher(keys.of(name))
                      for name in ("run", "telemetry", "state", "fault", "summary")}
        self._view = z.declare_publisher(keys.view)
        self.streams = {name: signed.Stream(network.secret) for name in ("reply", "view", "ping")}
        self.server = signed.Server(network, keys.of("command"), self.streams,
                                    ("command", "estop", "pong"), self._hello, self._opened)
        self._token = z.liveliness().declare_token(keys.alive("robot"))
        self._entities = [
            z.declare_queryable(keys.of("command"), self._on_command),
            z.declare_subscriber(keys.of("estop"), self._on_estop),
            z.liveliness().declare_subscriber(keys.alive("operator/*"), self._on_token)]

    # -- what the session asks ------------------------------------------------------------

    def check(self) -> str | None:
        """With each snapshot: an e-stop asked (raised), an operator lost (its fault)."""
        with self._lock:
            estop, lost, pingers = self._estop, self._lost, list(self._pingers.values())
        if lost is None:
            silent = [(p.silent(), who) for who, p in pingers if p.silent() > self.stale_after]
            if silent:
                age, who = max(silent)
                with self._lock:
                    lost = self._lost = self._lost or (
                        f"remote operator {who} lost: no answer to pings for {age:.2f} s "
                        f"(stale_after {self.stale_after} s)")
        if estop is not None:
            raise EStop(estop)
        return lost

    def serve_panel(self, page: str, operator) -> None:
        """`--panel zenoh`: the page's description and view in every hello, the view
        published as the operator polls (`publish_view`), its commands validated by it."""
        self.panel = (page, operator)
        self.accept = operator.accept

    def publish_view(self, view: dict) -> None:
        data = json.dumps(view, allow_nan=False).encode()
        try:
            self._view.put(data, attachment=self.streams["view"].seal(self.network.keys.view,
                                                                      data))
        except Exception:  # a remote page's loss is not the robot's
            pass

    def start(self, header: dict) -> None:
        self._put("run", {"run": header})

    def finish(self, summary: dict) -> None:
        self._put("summary", {"summary": summary})

    def __call__(self, record: dict) -> None:
        """A tick: its record; a state entered, with the exit the tick before took; a
        fault."""
        self._put("telemetry", record)
        where = state_of(record)
        if where != self._last:
            self._put("state", {"time": record.get("time"), "tick": record.get("tick"),
                                "motion": where[1], "state": where[2], "loop": where[3],
                                "from": None if self._last is None else self._last[2],
                                "exit": self._exit})
            self._last = where
        self._exit = record.get("exit")
        fault = record.get("fault")
        if fault and fault not in self._faults:
            self._faults.add(fault)
            self._put("fault", {"time": record.get("time"), "tick": record.get("tick"),
                                "motion": where[1], "state": where[2], "fault": fault})

    def close(self) -> None:
        self.server.close()  # first: no session opens while the pings stop
        with self._lock:
            self._closed = True
            pingers, self._pingers = list(self._pingers.values()), {}
        for _, pinger in pingers:
            pinger.stop()
        for entity in (*self._entities, self._token, self._view, *self._pubs.values()):
            try:
                entity.undeclare()
            except Exception:  # the session closed first
                pass

    # -- the network's side (Zenoh's threads: quick, never raising) ------------------------

    def _put(self, name: str, data: dict) -> None:
        try:
            self._pubs[name].put(json.dumps(_clean(data), separators=(",", ":"),
                                            allow_nan=False))
        except Exception as err:  # a viewer's loss is not the robot's
            self._note(f"publish:{name}", f"zenoh: cannot publish on {name} ({err}); the "
                       "run goes on, the log is complete")

    def _note(self, kind: str, text: str) -> None:
        """Said once per kind in the robot's terminal (a refused peer may retry forever)."""
        with self._lock:
            if kind in self._noted or len(self._noted) > 50:
                return
            self._noted.add(kind)
        print(text, file=self.out, flush=True)

    def _hello(self) -> dict:
        extra = {"stale_after": self.stale_after}
        if self.panel is not None:
            page, operator = self.panel
            extra["panel"] = {"page": page, "hello": operator.description,
                              "view": operator.view()}
        return extra

    def _opened(self, session: bytes, who: str) -> None:
        """A session opened: its operator is watched from now on (`who` is a plain name)."""
        keys = self.network.keys
        with self._lock:
            if self._closed:
                return
            pinger = signed.Pinger(self.network, keys.of(f"operators/{session.hex()}/ping"),
                                   self.streams["ping"], self.server.accepted,
                                   signed.derived(session, "pong"), self.stale_after)
            self._pingers[session] = (who, pinger)
        self._note(f"opened:{who}", f"zenoh: remote operator {who} connected")

    def _on_token(self, sample) -> None:
        """An operator's token gone: a safe stop, if it is one with a session."""
        import zenoh

        if sample.kind == zenoh.SampleKind.PUT:
            return
        who = str(sample.key_expr).rpartition("/")[2]
        with self._lock:
            if who not in {name for name, _ in self._pingers.values()}:
                return  # a token of no session's: whoever made it moves nothing
            first = self._lost is None
            self._lost = self._lost or (f"remote operator {who} lost (its Zenoh session is "
                                        "gone: it stopped, or the network between went away)")
        if first:
            print(f"zenoh: remote operator {who} left", file=self.out, flush=True)

    def _taken(self, key: str, payload: bytes, attachment) -> bool:
        """The message is signed in a session open now (the tag binds the key: a ping
        answer is no e-stop); a refusal noted once."""
        if self.server.accepted.take(key, payload, attachment) is None:
            self._note("unsigned", "zenoh: refused a message without a valid signature (a peer "
                       "without the secret, or one played again); further ones are refused "
                       "silently")
            return False
        return True

    def _on_estop(self, sample) -> None:
        data = bytes(sample.payload.to_bytes())
        if self._taken(self.network.keys.of("estop"), data, sample.attachment):
            self._stop()

    def _stop(self) -> None:
        with self._lock:
            first, self._estop = self._estop is None, self._estop or "remote operator (Zenoh)"
        if first:
            print("zenoh: e-stop from a remote operator", file=self.out, flush=True)

    def _on_command(self, query) -> None:
        key = self.network.keys.of("command")
        raw = bytes(query.payload.to_bytes()) if query.payload is not None else b""
        taken = self.server.accepted.take(key, raw, query.attachment)
        if taken is None:
            self._taken(key, raw, query.attachment)  # noted once
            try:  # unsigned: the robot's stream is for its sessions' answers
                query.reply(query.key_expr, json.dumps({
                    "ok": False, "error": "not authorised: not signed in a session opened "
                    "with the robot's secret (or played again)"}).encode())
            except Exception:
                pass
            return
        try:
            problem = self._command(raw)
        except Exception as err:  # never let a peer's message crash the link
            problem = f"command not taken: {type(err).__name__}"
        data = json.dumps({"for": [taken[0].hex(), taken[1]], "ok": problem is None,
                           **({"error": problem} if problem else {})}).encode()
        try:
            query.reply(query.key_expr, data, attachment=self.streams["reply"].seal(key, data))
        except Exception:
            pass

    def _command(self, raw: bytes) -> str | None:
        if len(raw) > MAX_COMMAND:
            return f"message too long (at most {MAX_COMMAND} bytes)"
        try:
            text = raw.decode("utf-8")
            message = json.loads(text)
        except (UnicodeDecodeError, ValueError):
            return "invalid message: not JSON in UTF-8"
        if message == ESTOP:
            self._stop()
            return None
        if self.accept is None:
            return 'this command only takes the e-stop over Zenoh: {"type": "estop"}'
        return self.accept(text)  # the panel's own validation, and its queue


MAX_IN_FLIGHT = 16  # commands waiting for the robot: a page cannot queue without end


class Commander:
    """A remote operator's side: a signed session with the robot's command, the robot's
    pings answered while it is open (the robot stops when they are not), commands sent one
    at a time in order (`submit`, a future of the robot's answer), the e-stop sent at once.
    `want(hello)`: open only a session whose hello it accepts (`NotServed` otherwise: e.g.
    a panel waiting for a robot that teaches over Zenoh)."""

    def __init__(self, network: Network, name: str, timeout: float = 1.0, want=None):
        self.network, self.timeout = network, timeout
        keys = network.keys
        base = keys.of("command")
        nonce, hello = signed.hello(network, base, timeout)
        if want is not None and not want(hello):
            raise NotServed(hello)
        self.session = signed.open_session(network, base, nonce, hello, name, timeout)
        self.hello = hello
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._in_flight = threading.Semaphore(MAX_IN_FLIGHT)
        z = network.session
        self._estop = z.declare_publisher(keys.of("estop"))
        ping = keys.of(f"operators/{self.session.id.hex()}/ping")
        self._pings = signed.answer_pings(network, ping, self.session.accepted,
                                          self.session.stream("pong"))
        self._thread = threading.Thread(target=self._send, daemon=True, name="commands")
        self._thread.start()

    def submit(self, raw: bytes) -> Future:
        """Send `raw` (a JSON command) after those before it; an e-stop goes at once too,
        as a put that no queryable can answer in the robot's stead."""
        future: Future = Future()
        try:
            estop = json.loads(raw) == ESTOP
        except (ValueError, UnicodeDecodeError):
            estop = False
        if estop:
            key = self.network.keys.of("estop")
            try:
                self._estop.put(raw, attachment=self.session.stream("estop").seal(key, raw))
            except Exception:
                pass  # the query below goes all the same
        elif not self._in_flight.acquire(blocking=False):
            future.set_result(f"too many commands waiting for the robot (at most "
                              f"{MAX_IN_FLIGHT}): wait for its answers")
            return future
        self._queue.put((raw, future, not estop))
        return future

    def command(self, message) -> str | None:
        """Send one command (a dict, or its JSON bytes); the robot's problem with it, or
        None when taken."""
        raw = message if isinstance(message, bytes) else json.dumps(message).encode()
        return self.submit(raw).result()

    def _send(self) -> None:
        key = self.network.keys.of("command")
        stream, robot = self.session.stream("command"), self.session.server_stream("reply")
        while True:
            item = self._queue.get()
            if item is None:
                return
            raw, future, counted = item
            answer = f"the robot did not answer within {self.timeout:g} s"
            try:
                attachment = stream.seal(key, raw)
                mine = [stream.id.hex(), int.from_bytes(
                    attachment[signed.ID:signed.ID + signed.COUNT], "big")]
                for reply in signed.query(self.network, key, self.timeout, payload=raw,
                                         attachment=attachment):
                    if reply.ok is None:
                        continue
                    data = bytes(reply.ok.payload.to_bytes())
                    taken = self.session.accepted.take(key, data, reply.ok.attachment)
                    if taken is None or taken[0] != robot:
                        continue  # not the robot's (a peer answering in its stead)
                    found = json.loads(data)
                    if found.get("for") == mine:
                        answer = None if found.get("ok") is True else \
                            str(found.get("error"))[:300]
                        break
            except Exception as err:
                answer = f"not sent to the robot: {err}"
            if counted:
                self._in_flight.release()
            future.set_result(answer)

    def close(self) -> None:
        self._queue.put(None)
        self._thread.join(timeout=2)
        for entity in (self._pings, self._estop):
            try:
                entity.undeclare()
            except Exception:
                pass


class NotServed(OSError):
    """The robot answered, but not with what was wanted (`Commander(want=...)`)."""

    def __init__(self, hello: dict):
        super().__init__("the robot answered, but not with what was asked")
        self.hello = hello
