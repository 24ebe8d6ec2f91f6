"""The robot's side of the network while a command drives it (`--zenoh-listen`,
`--zenoh-connect` on `sw run`, `sw go`, `sw teach`, `sw record`).

`RobotLink` is an engine listener and a session watch (`Session.watch`):

- it publishes the run's first log line on `sw/<robot>/run`, every tick's record on
  `.../telemetry`, each state entered (with the exit taken) on `.../state`, each fault on
  `.../fault`, and the summary on `.../summary` (runtime/network.py lists the keys);
- it answers commands on the queryable `.../command`: JSON messages as the web panel's
  (`{"type": "estop"}`; while teaching also `set_u`, `exit`, `next`, `back`, `stop`, or
  while recording `set`, `mark`), each signed with the shared secret (its attachment,
  `Network.sign`), at most 1024 bytes, validated by the same code as the panel's
  messages; the answer is `{"ok": true}` or `{"ok": false, "error": "..."}`. An e-stop is
  taken whatever runs: the next snapshot raises `EStop`;
- it holds the token `sw/<robot>/alive/robot` and watches `.../alive/operator/*`: an
  operator seen and then lost (it stopped, its machine froze, the network went away, for
  longer than the lease, half the robot's `stale_after`) is a safe stop, named.

Publishing never stops the robot: a put that fails is said once and the run goes on (the
log on disk is the record of truth).
"""

from __future__ import annotations

import json
import sys
import threading

from .engine import EStop
from .network import Network
from .telemetry import _clean

MAX_COMMAND = 1024  # bytes: every command is tiny (as the web panel's messages)


class RobotLink:
    def __init__(self, network: Network, accept=None, out=None):
        """`accept(raw) -> problem | None`: the teaching operator's validation, which queues
        what it accepts (`panel.web.WebOperator.accept`); None while nothing is taught (a
        run takes only the e-stop)."""
        self.network, self.accept = network, accept
        self.out = out if out is not None else sys.stderr
        self._lock = threading.Lock()
        self._estop: str | None = None
        self._lost: str | None = None
        self._operators: set[str] = set()
        self._noted: set[str] = set()
        self._last: tuple | None = None  # (item, motion, state) of the latest record
        self._exit = None  # the exit the latest record took
        self._faults: set[str] = set()
        z, keys = network.session, network.keys
        self._pubs = {name: z.declare_publisher(keys.of(name))
                      for name in ("run", "telemetry", "state", "fault", "summary")}
        self._token = z.liveliness().declare_token(keys.alive("robot"))
        self._commands = z.declare_queryable(keys.of("command"), self._on_command)
        self._watch = z.liveliness().declare_subscriber(keys.alive("operator/*"),
                                                        self._on_operator, history=True)

    # -- what the session asks ------------------------------------------------------------

    def check(self) -> str | None:
        """With each snapshot: an e-stop asked (raised), an operator lost (its fault)."""
        with self._lock:
            estop, lost = self._estop, self._lost
        if estop is not None:
            raise EStop(estop)
        return lost

    def start(self, header: dict) -> None:
        self._put("run", {"run": header})

    def finish(self, summary: dict) -> None:
        self._put("summary", {"summary": summary})

    def __call__(self, record: dict) -> None:
        """A tick: its record; a state entered, with the exit the tick before took; a
        fault."""
        self._put("telemetry", record)
        where = (record.get("item"), record.get("motion"), record.get("state"))
        if where != self._last:
            self._put("state", {"time": record.get("time"), "tick": record.get("tick"),
                                "motion": where[1], "state": where[2], "loop": record.get("loop"),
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
        for entity in (self._watch, self._commands, self._token, *self._pubs.values()):
            try:
                entity.undeclare()
            except Exception:  # the session closed first
                pass

    # -- the network's side ---------------------------------------------------------------

    def _put(self, name: str, data: dict) -> None:
        try:
            self._pubs[name].put(json.dumps(_clean(data), separators=(",", ":"),
                                            allow_nan=False))
        except Exception as err:  # a viewer's loss is not the robot's
            self._note(f"publish:{name}", f"zenoh: cannot publish on {name} ({err}); the "
                       "run goes on, the log is complete")

    def _note(self, kind: str, text: str) -> None:
        """Said once per kind in the robot's terminal (a refused peer may retry forever)."""
        if kind in self._noted or len(self._noted) > 50:
            return
        self._noted.add(kind)
        print(text, file=self.out, flush=True)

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

    def _on_command(self, query) -> None:
        try:
            problem = self._command(query)
        except Exception as err:  # never let a peer's message crash the link
            problem = f"command not taken: {type(err).__name__}"
        answer = {"ok": True} if problem is None else {"ok": False, "error": problem}
        try:
            query.reply(query.key_expr, json.dumps(answer))
        except Exception:
            pass

    def _command(self, query) -> str | None:
        raw = query.payload.to_bytes() if query.payload is not None else b""
        if len(raw) > MAX_COMMAND:
            return f"message too long (at most {MAX_COMMAND} bytes)"
        if not self.network.signed(raw, query.attachment):
            self._note("unsigned", "zenoh: refused a command without a valid signature (a "
                       "peer without the secret); further ones are refused silently")
            return "not authorised: the command is not signed with the robot's secret"
        try:
            text = raw.decode("utf-8")
            message = json.loads(text)
        except (UnicodeDecodeError, ValueError):
            return "invalid message: not JSON in UTF-8"
        if message == {"type": "estop"}:
            with self._lock:
                self._estop = self._estop or "remote operator (Zenoh)"
            print("zenoh: e-stop from a remote operator", file=self.out, flush=True)
            return None
        if self.accept is None:
            return ("this command only takes the e-stop over Zenoh: "
                    '{"type": "estop"}')
        return self.accept(text)  # the panel's own validation, and its queue
