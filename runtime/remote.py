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
  `{"for": N, "ok": true}` or `{"for": N, "ok": false, "error": "..."}`. An e-stop (also a
  signed put on `sw/<robot>/estop`) is taken whatever runs: the next snapshot raises
  `EStop`;
- an operator that opened a session sends signed heartbeats on `sw/<robot>/heartbeat`;
  one that falls silent for the robot's `stale_after` (it stopped, its machine froze, the
  network went away) is a safe stop, named. Liveliness (`.../alive/operator/*`) is the
  faster path when a session closes: an operator token lost is a safe stop too.

Publishing never stops the robot: a put that fails is said once and the run goes on (the
log on disk is the record of truth).
"""

from __future__ import annotations

import json
import queue
import sys
import threading
import time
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
        self._operators: set[str] = set()
        self._beats: dict[str, float] = {}  # an operator's name -> its last heartbeat
        self._noted: set[str] = set()
        self._last: tuple | None = None  # `state_of` the latest record
        self._exit = None  # the exit the latest record took
        self._faults: set[str] = set()
        z, keys = network.session, network.keys
        self._pubs = {name: z.declare_publisher(keys.of(name))
                      for name in ("run", "telemetry", "state", "fault", "summary")}
        self._view = z.declare_publisher(keys.view)
        self.streams = {"reply": signed.Stream(network.secret),
                        "view": signed.Stream(network.secret)}
        self.server = signed.Server(network, keys.of("command"), self.streams,
                                    ("command", "heartbeat", "estop"), self._hello,
                                    self._opened)
        self._token = z.liveliness().declare_token(keys.alive("robot"))
        self._entities = [
            z.declare_queryable(keys.of("command"), self._on_command),
            z.declare_subscriber(keys.of("heartbeat"), self._on_heartbeat),
            z.declare_subscriber(keys.of("estop"), self._on_estop),
            z.liveliness().declare_subscriber(keys.alive("operator/*"), self._on_operator,
                                              history=True)]

    # -- what the session asks ------------------------------------------------------------

    def check(self) -> str | None:
        """With each snapshot: an e-stop asked (raised), an operator lost (its fault)."""
        now = time.monotonic()
        with self._lock:
            estop, lost = self._estop, self._lost
            if lost is None:
                silent = [(now - t, who) for who, t in self._beats.items()
                          if now - t > self.stale_after]
                if silent:
                    age, who = max(silent)
                    lost = self._lost = (f"remote operator {who} lost: no heartbeat for "
                                         f"{age:.2f} s (stale_after {self.stale_after} s)")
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
        self.server.close()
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
        self._note(f"opened:{who}", f"zenoh: remote operator {who} connected")

    def _on_operator(self, sample) -> None:
        import zenoh

        who = str(sample.key_expr).rpartition("/")[2]
        with self._lock:
            if sample.kind == zenoh.SampleKind.PUT:
                self._operators.add(who)
                joined = True
            elif who in self._operators:
                self._operators.discard(who)
                self._lost = self._lost or (f"remote operator {who} lost (its Zenoh session "
                                            "is gone: it stopped, or the network between went "
                                            "away)")
                joined = False
            else:
                return
        print(f"zenoh: remote operator {who} {'joined' if joined else 'left'}", file=self.out,
              flush=True)

    def _taken(self, key: str, payload: bytes, attachment) -> str | None:
        """The name of the operator whose session signed this message on `key` (the tag
        binds the key: a heartbeat is no e-stop), or None."""
        taken = self.server.accepted.take(key, payload, attachment)
        if taken is None:
            self._note("unsigned", "zenoh: refused a message without a valid signature (a peer "
                       "without the secret, or one played again); further ones are refused "
                       "silently")
            return None
        return self.server.sessions.get(taken[0], "?")

    def _on_heartbeat(self, sample) -> None:
        data = bytes(sample.payload.to_bytes())
        who = self._taken(self.network.keys.of("heartbeat"), data, sample.attachment)
        if who is not None:
            with self._lock:
                self._beats[who] = time.monotonic()

    def _on_estop(self, sample) -> None:
        data = bytes(sample.payload.to_bytes())
        if self._taken(self.network.keys.of("estop"), data, sample.attachment) is not None:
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
            answer = {"for": None, "ok": False,
                      "error": "not authorised: not signed in a session opened with the "
                               "robot's secret (or played again)"}
        else:
            try:
                problem = self._command(raw)
            except Exception as err:  # never let a peer's message crash the link
                problem = f"command not taken: {type(err).__name__}"
            answer = {"for": taken[1], "ok": problem is None,
                      **({"error": problem} if problem else {})}
        data = json.dumps(answer).encode()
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


class Commander:
    """A remote operator's side: a signed session with the robot's command, heartbeats
    while it is open, commands sent one at a time in order (`submit`, a future of the
    robot's answer), the e-stop sent at once."""

    def __init__(self, network: Network, name: str, timeout: float = 1.0,
                 heartbeat: bool = True):
        self.network, self.timeout = network, timeout
        keys = network.keys
        self.session = signed.connect(network, keys.of("command"), name, timeout)
        self.hello = self.session.hello
        self.stale_after = float(self.hello.get("stale_after", network.stale_after))
        self._stop = threading.Event()
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        z = network.session
        self._beat = z.declare_publisher(keys.of("heartbeat"))
        self._estop = z.declare_publisher(keys.of("estop"))
        self._threads = [threading.Thread(target=self._send, daemon=True, name="commands")]
        if heartbeat:
            self._threads.append(threading.Thread(target=self._heartbeat, daemon=True,
                                                  name="heartbeat"))
        for thread in self._threads:
            thread.start()

    def _heartbeat(self) -> None:
        key, stream = self.network.keys.of("heartbeat"), self.session.stream("heartbeat")
        while not self._stop.wait(self.stale_after / 5):
            try:
                self._beat.put(b"", attachment=stream.seal(key, b""))
            except Exception:
                pass

    def submit(self, raw: bytes) -> Future:
        """Send `raw` (a JSON command) after those before it; an e-stop goes at once, also
        as a put that no queryable can answer in the robot's stead."""
        future: Future = Future()
        try:
            if json.loads(raw) == ESTOP:
                key = self.network.keys.of("estop")
                self._estop.put(raw, attachment=self.session.stream("estop").seal(key, raw))
        except (ValueError, UnicodeDecodeError):
            pass
        except Exception as err:
            future.set_result(f"not sent to the robot: {err}")
            return future
        self._queue.put((raw, future))
        return future

    def command(self, message) -> str | None:
        """Send one command (a dict, or its JSON bytes); the robot's problem with it, or
        None when taken."""
        raw = message if isinstance(message, bytes) else json.dumps(message).encode()
        return self.submit(raw).result()

    def _send(self) -> None:
        import zenoh

        key = self.network.keys.of("command")
        stream = self.session.stream("command")
        accepted = self.session.accepted
        while True:
            item = self._queue.get()
            if item is None:
                return
            raw, future = item
            answer = f"the robot did not answer within {self.timeout:g} s"
            try:
                attachment = stream.seal(key, raw)
                number = int.from_bytes(attachment[signed.ID:signed.ID + signed.COUNT], "big")
                for reply in self.network.session.get(
                        key, payload=raw, attachment=attachment, timeout=self.timeout,
                        target=zenoh.QueryTarget.ALL,
                        consolidation=zenoh.ConsolidationMode.NONE):
                    if reply.ok is None:
                        continue
                    data = bytes(reply.ok.payload.to_bytes())
                    if accepted.take(key, data, reply.ok.attachment) is None:
                        continue  # not the robot's (a peer answering in its stead)
                    found = json.loads(data)
                    if found.get("for") == number:
                        answer = None if found.get("ok") is True else \
                            str(found.get("error"))[:300]
                        break
            except Exception as err:
                answer = f"not sent to the robot: {err}"
            future.set_result(answer)

    def close(self) -> None:
        self._stop.set()
        self._queue.put(None)
        for thread in self._threads:
            thread.join(timeout=2)
        for entity in (self._beat, self._estop):
            try:
                entity.undeclare()
            except Exception:
                pass
