"""Signed sessions over Zenoh: that a message which can move something comes from a peer
holding the shared secret, that it is fresh, and that the peer is still there.

A message travels in a *stream*: its Zenoh attachment is the stream's id (16 bytes), a
counter (8) and a tag (16), an HMAC-SHA256 with the secret of the key it was sent on, the
id, the counter and the payload. A receiver takes a message only in a stream a handshake
told it of, only while that session lasts, and only with a counter above the last it took
in that stream. So a peer without the secret cannot forge a message, and one recorded
earlier cannot be played again: in its own session the counter has passed it, and a session
that ended is forgotten.

A client (an operator's panel, a bridged board's link) opens a session with a server (the
robot's command, a bridge), under the server's key `BASE`:

    client -> server   query BASE/hello   a nonce N (16 random bytes), tagged
    server -> client   reply              {"session": S, "streams": {name: [id, counter]}, ...}
                                          tagged with N: fresh, and from a holder of the secret
    client -> server   query BASE/open    S + N + the client's name, tagged
    server -> client   reply              "opened", tagged with S

A hello that is not tagged is answered with a refusal and costs the server nothing kept; a
nonce is taken once, ever (a recorded hello played again is not answered); a hello not
opened within `PENDING_S` is forgotten. The client then
sends in streams derived from S (`Session.stream(purpose)`); it takes the server's own
streams (`streams`) from the counters it was told.

Who holds a session is watched by pings (`Pinger`, `answer_pings`): a signed query four
times per `stale_after`, on a fixed schedule, answered signed; a peer whose answers stop, or
come later than `stale_after`, is gone, and so is its session.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import re
import threading
import time

ID, COUNT, TAG = 16, 8, 16
ATTACHMENT = ID + COUNT + TAG
PENDING_S = 2.0  # an open follows its hello within a round trip
MAX_PENDING = 256
NAME = re.compile(r"[A-Za-z0-9_.\-]{1,64}")  # a client's name, as the robot prints it


def mac(secret: bytes, *parts: bytes) -> bytes:
    """The tag of `parts` (each length-prefixed: no two lists of parts tag alike)."""
    h = hmac.new(secret, digestmod=hashlib.sha256)
    for part in parts:
        h.update(len(part).to_bytes(4, "big"))
        h.update(part)
    return h.digest()[:TAG]


def derived(session: bytes, purpose: str) -> bytes:
    """The id of a session's stream for one purpose (commands, pings, a board's bytes):
    each its own counter, so messages on different keys never overtake one another's."""
    return hashlib.sha256(session + purpose.encode()).digest()[:ID]


def _bytes(value) -> bytes:
    return b"" if value is None else bytes(value.to_bytes() if hasattr(value, "to_bytes")
                                           else value)


class Stream:
    """The sending side of one stream."""

    def __init__(self, secret: bytes, ident: bytes | None = None):
        self.secret = secret
        self.id = ident or os.urandom(ID)
        self.count = 0
        self._lock = threading.Lock()

    def seal(self, key: str, payload: bytes) -> bytes:
        """The attachment of `payload` sent on `key`."""
        with self._lock:
            self.count += 1
            count = self.count.to_bytes(COUNT, "big")
        return self.id + count + mac(self.secret, key.encode(), self.id, count, payload)


class Accepted:
    """The receiving side: the streams a handshake made known, and their last counters."""

    def __init__(self, secret: bytes):
        self.secret = secret
        self._last: dict[bytes, int] = {}
        self._lock = threading.Lock()

    def know(self, ident: bytes, after: int = 0) -> None:
        with self._lock:
            self._last.setdefault(ident, after)

    def forget(self, ident: bytes) -> None:
        with self._lock:
            self._last.pop(ident, None)

    def take(self, key: str, payload: bytes, attachment) -> tuple[bytes, int] | None:
        """(stream id, counter) when the message is signed, known and fresh; else None."""
        raw = _bytes(attachment)
        if len(raw) != ATTACHMENT:
            return None
        ident, count, tag = raw[:ID], raw[ID:ID + COUNT], raw[ID + COUNT:]
        number = int.from_bytes(count, "big")
        with self._lock:
            last = self._last.get(ident)
        if last is None or number <= last:
            return None
        if not hmac.compare_digest(tag, mac(self.secret, key.encode(), ident, count, payload)):
            return None
        with self._lock:
            if number <= self._last.get(ident, number):
                return None
            self._last[ident] = number
        return ident, number


class Server:
    """The side that opens sessions, under `base`: it sends in `streams` (by name), and
    takes what its clients send (`accepted`) in the streams of `purposes`. `extra()` is
    added to every hello's answer (the robot's panel, its `stale_after`); `on_open(session,
    name)` is told of each session opened. `exclusive`: a new session ends the others (a
    board has one robot)."""

    def __init__(self, network, base: str, streams: dict[str, Stream], purposes=(),
                 extra=None, on_open=None, exclusive: bool = False):
        self.network, self.base = network, base
        self.streams, self.purposes = streams, tuple(purposes)
        self.extra = extra or (lambda: {})
        self.on_open, self.exclusive = on_open, exclusive
        self.accepted = Accepted(network.secret)
        self.sessions: dict[bytes, str] = {}  # session id -> the client's name
        self._of: dict[bytes, bytes] = {}  # a purpose's stream id -> its session id
        self._pending: dict[bytes, tuple[bytes, float]] = {}
        # every tagged nonce ever taken: a hello is answered once (only a holder of the
        # secret makes new ones, so this grows with legitimate traffic alone)
        self._nonces: set[bytes] = set()
        self._lock = threading.Lock()
        z = network.session
        self._queryables = [z.declare_queryable(f"{base}/hello", self._hello),
                            z.declare_queryable(f"{base}/open", self._open)]

    def session_of(self, ident: bytes) -> bytes | None:
        """The session a stream id belongs to (None: none open)."""
        with self._lock:
            return self._of.get(ident)

    def forget(self, session: bytes) -> None:
        """The session is over: nothing in its streams is taken any more."""
        with self._lock:
            self.sessions.pop(session, None)
            idents = [i for i, s in self._of.items() if s == session]
            for ident in idents:
                del self._of[ident]
        for ident in idents:
            self.accepted.forget(ident)

    def _hello(self, query) -> None:
        payload = _bytes(query.payload)
        nonce, tag = payload[:ID], payload[ID:]
        secret, base = self.network.secret, self.base.encode()
        if len(nonce) != ID or not hmac.compare_digest(tag, mac(secret, b"hello?", base, nonce)):
            try:  # said, kept nowhere: the client learns its secret is another
                query.reply(query.key_expr, b'{"refused": "not signed with this secret"}')
            except Exception:
                pass
            return
        session = os.urandom(ID)
        now = time.monotonic()
        with self._lock:
            self._pending = {s: p for s, p in self._pending.items() if now - p[1] < PENDING_S}
            if nonce in self._nonces or len(self._pending) >= MAX_PENDING:
                return  # a hello played again, or too many at once: no answer
            self._nonces.add(nonce)
            self._pending[session] = (nonce, now)
        try:
            extra = self.extra()
        except Exception:  # (the server's own: a hello is answered all the same)
            extra = {}
        body = json.dumps({"session": session.hex(),
                           "streams": {n: [s.id.hex(), s.count] for n, s in self.streams.items()},
                           **extra}).encode()
        try:
            query.reply(query.key_expr, body, attachment=mac(secret, b"hello", base, nonce, body))
        except Exception:
            pass

    def _open(self, query) -> None:
        payload = _bytes(query.payload)
        session, nonce, name = payload[:ID], payload[ID:2 * ID], payload[2 * ID:2 * ID + 64]
        tag = mac(self.network.secret, b"open", self.base.encode(), payload)
        if len(payload) < 2 * ID or not hmac.compare_digest(_bytes(query.attachment), tag):
            return
        with self._lock:
            pending = self._pending.pop(session, None)
        if pending is None or pending[0] != nonce or time.monotonic() - pending[1] > PENDING_S:
            return
        who = name.decode("utf-8", "replace")
        who = who if NAME.fullmatch(who) else session.hex()[:16]
        if self.exclusive:
            for other in list(self.sessions):
                self.forget(other)
        with self._lock:
            self.sessions[session] = who
            for purpose in self.purposes:
                self._of[derived(session, purpose)] = session
        for purpose in self.purposes:
            self.accepted.know(derived(session, purpose))
        if self.on_open is not None:
            try:
                self.on_open(session, who)
            except Exception:  # never raise into Zenoh's thread
                pass
        try:
            query.reply(query.key_expr, b"opened", attachment=mac(
                self.network.secret, b"opened", self.base.encode(), session))
        except Exception:
            pass

    def close(self) -> None:
        for queryable in self._queryables:
            try:
                queryable.undeclare()
            except Exception:
                pass


class Refused(OSError):
    """No server with the same secret answered the handshake."""


class Session:
    """A client's side of an open session: its own streams (`stream(purpose)`), the
    server's (`accepted`, `server_stream(name)`), and what the hello said (`hello`)."""

    def __init__(self, network, base: str, session: bytes, hello: dict):
        self.network, self.base, self.id, self.hello = network, base, session, hello
        self.accepted = Accepted(network.secret)
        self._streams: dict[str, Stream] = {}
        self._server: dict[str, bytes] = {}
        for name, (ident, count) in hello.get("streams", {}).items():
            self._server[name] = bytes.fromhex(ident)
            self.accepted.know(self._server[name], int(count))

    def stream(self, purpose: str) -> Stream:
        if purpose not in self._streams:
            self._streams[purpose] = Stream(self.network.secret, derived(self.id, purpose))
        return self._streams[purpose]

    def server_stream(self, name: str) -> bytes | None:
        return self._server.get(name)


def query(network, key: str, timeout: float, **kw):
    """A query that reaches every queryable on `key` and hears every answer: none can
    answer in another's stead."""
    import zenoh

    return network.session.get(key, timeout=timeout, target=zenoh.QueryTarget.ALL,
                               consolidation=zenoh.ConsolidationMode.NONE, **kw)


def hello(network, base: str, timeout: float = 1.0) -> tuple[bytes, dict]:
    """The first half of the handshake: (the nonce, the server's answer); `Refused` when
    none answers signed with this secret."""
    nonce = os.urandom(ID)
    secret, key = network.secret, base.encode()
    answered, found = False, None
    for reply in query(network, f"{base}/hello", timeout,
                      payload=nonce + mac(secret, b"hello?", key, nonce)):
        if reply.ok is None:
            continue
        answered = True
        body = _bytes(reply.ok.payload)
        if found is None and hmac.compare_digest(_bytes(reply.ok.attachment),
                                                 mac(secret, b"hello", key, nonce, body)):
            try:
                found = json.loads(body)
            except ValueError:
                continue
    if found is None:
        raise Refused(f"{base}: answered, but not signed with this SW_ZENOH_SECRET (the two "
                      "sides must have the same one)" if answered else
                      f"{base}: nobody answered")
    return nonce, found


def open_session(network, base: str, nonce: bytes, found: dict, name: str,
                 timeout: float = 1.0) -> Session:
    """The second half: the session the hello offered, opened."""
    session = bytes.fromhex(found["session"])
    payload = session + nonce + name.encode("utf-8")[:64]
    opened = mac(network.secret, b"opened", base.encode(), session)
    for reply in query(network, f"{base}/open", timeout, payload=payload,
                      attachment=mac(network.secret, b"open", base.encode(), payload)):
        if reply.ok is not None and hmac.compare_digest(_bytes(reply.ok.attachment), opened):
            return Session(network, base, session, found)
    raise Refused(f"{base}: the session was not opened (it answered the hello, not the open)")


def connect(network, base: str, name: str, timeout: float = 1.0) -> Session:
    """Open a session with the server under `base`; `Refused` when none answers signed
    with this secret (`OSError` subclasses: a board's link, a panel, a tool say why)."""
    nonce, found = hello(network, base, timeout)
    return open_session(network, base, nonce, found, name, timeout)


class Pinger:
    """Pings `key` four times per `stale_after` on a fixed schedule (a query sealed in
    `stream`), taking answers as they come: those signed in the peer's stream `peer`
    (known to `accepted`) and echoing a ping. `silent()`: how long ago the newest ping
    that was answered was sent (a network that delays, a peer that froze, both grow it)."""

    def __init__(self, network, key: str, stream: Stream, accepted: Accepted, peer: bytes,
                 stale_after: float):
        self.network, self.key, self.stream, self.accepted, self.peer = \
            network, key, stream, accepted, peer
        self.stale_after = stale_after
        self.answered = time.monotonic()  # counted from the start: a peer that never answers
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name=f"ping {key}")
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(self.stale_after / 4):
            payload = time.monotonic().hex().encode()
            try:
                query(self.network, self.key, self.stale_after, payload=payload,
                     attachment=self.stream.seal(self.key, payload), handler=self._answer)
            except Exception:  # the session closing
                pass

    def _answer(self, reply) -> None:
        try:
            if reply.ok is None:
                return
            data = _bytes(reply.ok.payload)
            taken = self.accepted.take(self.key, data, reply.ok.attachment)
            if taken is None or taken[0] != self.peer:
                return
            sent = float.fromhex(data.decode("ascii"))
        except (ValueError, UnicodeDecodeError, OverflowError):
            return
        with self._lock:
            self.answered = max(self.answered, sent)

    def silent(self) -> float:
        with self._lock:
            return time.monotonic() - self.answered

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout=1)


def answer_pings(network, key: str, accepted: Accepted, stream: Stream, heard=None):
    """The queryable that answers pings on `key`: a ping sealed in a stream `accepted`
    knows is echoed, sealed in `stream`; `heard(stream id)` is told of each (the peer is
    there)."""
    def answer(query) -> None:
        payload = _bytes(query.payload)
        taken = accepted.take(key, payload, query.attachment)
        if taken is None:
            return
        if heard is not None and not heard(taken[0]):
            return  # (not serving now: no answer, the peer finds it)
        try:
            query.reply(query.key_expr, payload, attachment=stream.seal(key, payload))
        except Exception:
            pass

    return network.session.declare_queryable(key, answer)
