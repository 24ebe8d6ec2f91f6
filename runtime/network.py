"""The network between the robot, its boards and its operators: a Zenoh session and the key
expressions everything is published under (docs/network.md says it for users).

Every key is under `sw/<robot>/`, `<robot>` the robot description's name:

    sw/<robot>/run              the run's first log line, once at its start (JSON)
    sw/<robot>/telemetry        one tick's record a tick, as in the log (JSON)
    sw/<robot>/state            a transition: the state entered and the exit taken (JSON)
    sw/<robot>/fault            a fault, as the log names it (JSON)
    sw/<robot>/summary          the log's last line, when the run ends (JSON)
    sw/<robot>/command          queryable: e-stop and teaching commands (JSON), answered;
                                `.../command/hello`, `.../command/open`: the sessions' handshake
    sw/<robot>/estop            the e-stop, also as a put (signed)
    sw/<robot>/operators/<S>/ping  a remote operator's session, pinged by the robot (signed)
    sw/<robot>/panel/view       with `--panel zenoh`: the panel's view, ten times a second
    sw/<robot>/boards/<KEY>/rx  a bridged board's bytes, as its serial port gave them
    sw/<robot>/boards/<KEY>/tx  bytes for a bridged board's serial port
    sw/<robot>/boards/<KEY>/ping, .../hello, .../open: queryables of the bridge
    sw/<robot>/alive/robot           liveliness: a command is driving the robot
    sw/<robot>/alive/operator/<id>   liveliness: a remote operator (`sw panel`)
    sw/<robot>/alive/board/<KEY>     liveliness: a bridged board (`sw bridge`)

Sessions are peers (or clients of a router), multicast scouting off (nothing is found that
was not named), with the transport's lease half the robot's `stale_after`: a session's
liveliness tokens are gone soon after it closes or falls silent. Safety does not rest on
that (a token can be held by anyone): what can move the robot travels in signed sessions
(runtime/signed.py), and the answers to its pings, signed too, of a remote operator and of
a bridge are what is held to `stale_after`.
"""

from __future__ import annotations

import json
import os
import re
import secrets
import socket
from dataclasses import dataclass
from pathlib import Path

SECRET_ENV = "SW_ZENOH_SECRET"
# a key chunk: no wildcard, no separator, nothing Zenoh reserves
_CHUNK = re.compile(r"[A-Za-z0-9_.\-]{1,64}")
_BOARD_KEY = re.compile(r"[A-Za-z0-9_.\-]{1,64}(/[A-Za-z0-9_.\-]{1,64}){0,3}")


class NetworkError(Exception):
    """The network cannot be used as asked (a bad endpoint, a port in use, a bad key)."""


def plain_error(err: Exception) -> str:
    """Zenoh's error as one line: its message, without the Rust source locations (a
    configuration's error: the position and what was expected)."""
    text = str(err)
    found = re.search(r'msg: "(.*?)"(?:, location|\s*\})', text, re.DOTALL)
    if found:
        text = found.group(1)
    text = re.sub(r"\s+at\s+/\S+\.rs:\d+\.?", "", text)
    where, expected = re.search(r"--> (\d+:\d+)", text), re.search(r"= (.+)", text)
    if where and expected:
        text = f"at {where.group(1)}: {expected.group(1)}"
    return " ".join(text.split()).rstrip(".") or type(err).__name__


def chunk(name: str, what: str) -> str:
    """`name` if it can be one key chunk (a robot's name), else NetworkError."""
    if not _CHUNK.fullmatch(name):
        raise NetworkError(f"{what} `{name}` cannot be a Zenoh key: use letters, digits, "
                           "`_`, `-` and `.` (at most 64)")
    return name


def board_key(key: str) -> str:
    """The KEY of a `zenoh:KEY` port: one to four chunks separated by `/`, no wildcards."""
    if not _BOARD_KEY.fullmatch(key):
        raise NetworkError(f"zenoh:{key}: a board's key is one to four words of letters, "
                           "digits, `_`, `-`, `.` separated by `/` (e.g. zenoh:fsr)")
    return key


@dataclass(frozen=True)
class Keys:
    """The key expressions of one robot (the module's docstring lists them)."""

    robot: str

    def __post_init__(self):
        chunk(self.robot, "robot name")

    def of(self, name: str) -> str:
        """`sw/<robot>/<name>`: run, telemetry, state, fault, summary, command, estop, ...
        (the module's docstring lists them)."""
        return f"sw/{self.robot}/{name}"

    @property
    def view(self) -> str:
        return f"sw/{self.robot}/panel/view"

    def alive(self, who: str = "**") -> str:
        """The liveliness token of `who` (`robot`, `operator/<id>`, `board/<KEY>`)."""
        return f"sw/{self.robot}/alive/{who}"

    def board(self, key: str, way: str = "") -> str:
        """A bridged board's key: with `way`, its bytes `rx` (from the board) or `tx` (to
        it), its `ping`; without, the base of its sessions' handshake."""
        return f"sw/{self.robot}/boards/{board_key(key)}" + (f"/{way}" if way else "")


@dataclass(frozen=True)
class Endpoints:
    """Where a session listens and what it connects to (`--zenoh-listen`,
    `--zenoh-connect`), a Zenoh configuration file to start from (`--zenoh-config`: TLS,
    access control), and its mode (`--zenoh-mode`): a peer (the default) talks to every
    peer it finds, directly; a client only through its router (a `zenohd`), so that the
    router going away is everything gone."""

    listen: tuple[str, ...] = ()
    connect: tuple[str, ...] = ()
    config: Path | None = None
    mode: str = "peer"  # or "client": only through the router it connects to

    def __post_init__(self):
        if self.mode not in ("peer", "client"):
            raise NetworkError(f"zenoh mode `{self.mode}`: peer or client")
        if self.mode == "client" and self.listen:
            raise NetworkError("a Zenoh client connects to a router (--zenoh-connect); it "
                               "does not listen")

    def __bool__(self) -> bool:
        return bool(self.listen or self.connect or self.config)


def _check_connect(endpoint: str) -> None:
    """A connect endpoint's address, checked now: Zenoh would retry a typo forever."""
    proto, _, rest = endpoint.partition("/")
    if proto not in ("tcp", "udp", "tls", "quic", "ws"):
        return  # (unix sockets, serial links and the like: Zenoh's to judge)
    address = re.split(r"[?#]", rest, maxsplit=1)[0]
    host, colon, port = address.rpartition(":")
    host = host.strip("[]")
    if not colon or not host or not port.isdigit() or not 0 < int(port) <= 65535:
        raise NetworkError(f"zenoh: {endpoint[:200]}: give {proto}/HOST:PORT, e.g. "
                           f"{proto}/127.0.0.1:7447")
    try:
        socket.getaddrinfo(host, int(port))
    except (OSError, UnicodeError) as err:
        raise NetworkError(f"zenoh: {endpoint[:200]}: cannot resolve `{host[:100]}` "
                           f"({getattr(err, 'strerror', None) or err})") from None


def open_session(endpoints: Endpoints, lease_s: float = 0.5):
    """A Zenoh session on `endpoints`; NetworkError with Zenoh's reason."""
    import zenoh

    for endpoint in endpoints.connect:
        _check_connect(endpoint)
    try:
        config = zenoh.Config.from_file(str(endpoints.config)) if endpoints.config \
            else zenoh.Config()
    except zenoh.ZError as err:
        raise NetworkError(f"--zenoh-config {endpoints.config}: not a Zenoh configuration "
                           f"({plain_error(err)})") from None
    try:
        config.insert_json5("mode", json.dumps(endpoints.mode))
        for key, values in (("listen/endpoints", endpoints.listen),
                            ("connect/endpoints", endpoints.connect)):
            if values:
                config.insert_json5(key, json.dumps(list(values)))
        scouting = json.loads(config.get_json("scouting/multicast/enabled"))
        if endpoints.config is None or scouting is None:  # (a config that says nothing)
            config.insert_json5("scouting/multicast/enabled", "false")
        lease_ms = max(100, int(lease_s * 1000))
        config.insert_json5("transport/link/tx/lease", str(lease_ms))
        config.insert_json5("transport/link/tx/keep_alive", "4")
        # a handshake with a peer that froze must not hold a command's exit for Zenoh's
        # default 10 s: a few leases
        config.insert_json5("transport/unicast/open_timeout", str(4 * lease_ms))
        config.insert_json5("transport/unicast/accept_timeout", str(4 * lease_ms))
        return zenoh.open(config)
    except zenoh.ZError as err:
        raise NetworkError(f"zenoh: {plain_error(err)}") from None


def secret(make: bool) -> tuple[bytes, bool]:
    """The shared secret (`SW_ZENOH_SECRET`) that signs the sessions of commands and of
    bridged boards: (it, made here). Without it, `make` makes one (the robot's side prints
    it for its operators and its bridges)."""
    given = os.environ.get(SECRET_ENV, "")
    if given:
        if len(given) < 16:
            raise NetworkError(f"{SECRET_ENV} is too short: use at least 16 characters (e.g. "
                               "python3 -c 'import secrets; print(secrets.token_urlsafe())')")
        return given.encode("utf-8"), False
    if not make:
        raise NetworkError(f"the robot's commands and boards are signed with a shared secret: "
                           f"set {SECRET_ENV} to the one the robot's command printed (or "
                           "was given)")
    return secrets.token_urlsafe(24).encode("ascii"), True


class Network:
    """One Zenoh session for a robot's keys, the secret its messages are signed with, and
    the robot's `stale_after` (a lost peer is found within it).

    What can move something (a command, a board's bytes) and what answers it travels in
    signed sessions (runtime/signed.py): a peer that does not know the secret can neither
    drive the robot nor feed it a board's frames, a message recorded earlier cannot be
    played again, and the secret itself never travels. Who may see the traffic at all is
    Zenoh's to decide (TLS, access control: `--zenoh-config`)."""

    def __init__(self, endpoints: Endpoints, robot: str, stale_after: float = 0.5,
                 make_secret: bool = True):
        self.keys = Keys(robot)
        self.stale_after = stale_after
        self.secret, self.made_secret = secret(make_secret)
        self.session = open_session(endpoints, stale_after / 2)
        self.endpoints = endpoints
        self._closed = False

    def where(self) -> str:
        """Where the session is, for a person: its endpoints, and whether any peer was
        reached yet (Zenoh keeps trying the ones it could not)."""
        parts = [f"listening on {', '.join(self.endpoints.listen)}"] if self.endpoints.listen \
            else []
        if self.endpoints.connect:
            info = self.session.info
            reached = list(info.peers_zid()) + list(info.routers_zid())
            parts.append(f"{'connected to' if reached else 'nobody reached yet at'} "
                         f"{', '.join(self.endpoints.connect)}"
                         + ("" if reached else " (Zenoh keeps trying)"))
        return "; ".join(parts) or f"configured by {self.endpoints.config}"

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            try:
                self.session.close()
            except Exception:  # closing twice, or a session Zenoh already dropped
                pass
