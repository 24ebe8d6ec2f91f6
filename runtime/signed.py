"""Signed sessions over Zenoh: that a message which can move something comes from a peer
holding the shared secret, and that it is fresh.

A message travels in a *stream*: its Zenoh attachment is the stream's id (16 bytes), a
counter (8) and a tag (16), an HMAC-SHA256 with the secret of the key it was sent on, the
id, the counter and the payload. A receiver takes a message only in a stream a handshake
told it of, and only with a counter above the last it took in that stream. So a peer
without the secret cannot forge a message, and one recorded earlier cannot be played
again: in its own session the counter has passed it, and an older session's stream is not
known any more to a server started since, nor ever to a client.

A client (an operator's panel, a bridged board's link) opens a session with a server (the
robot's command, a bridge), under the server's key `BASE`:

    client -> server   query BASE/hello   a nonce N (16 random bytes)
    server -> client   reply              {"session": S, "streams": {name: [id, counter]}, ...}
                                          tagged with N: fresh, and from a holder of the secret
    client -> server   query BASE/open    S + N + the client's name, tagged
    server -> client   reply              "opened", tagged with S

The client then sends in streams derived from S (`Session.stream(purpose)`); it takes the
server's own streams (`streams`) from the counters it was told. A hello not opened within
`PENDING_S` is forgotten, at most `MAX_PENDING` wait at once; a peer asking hellos cannot
fill the server's memory.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import threading
import time

ID, COUNT, TAG = 16, 8, 16
ATTACHMENT = ID + COUNT + TAG
PENDING_S = 2.0  # an open follows its hello within a round trip
MAX_PENDING = 256


def mac(secret: bytes, *parts: bytes) -> bytes:
    """The tag of `parts` (each length-prefixed: no two lists of parts tag alike)."""
    h = hmac.new(secret, digestmod=hashlib.sha256)
    for part in parts:
        h.update(len(part).to_bytes(4, "big"))
        h.update(part)
    return h.digest()[:TAG]


def derived(session: bytes, purpose: str) -> bytes:
    """The id of a session's stream for one purpose (commands, heartbeats, a board's bytes):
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
    added to every hello's answer (the robot's panel, its `stale_after`)."""

    def __init__(self, network, base: str, streams: dict[str, Stream], purposes=(),
                 extra=None, on_open=None):
        self.network, self.base = network, base
        self.streams, self.purposes = streams, tuple(purposes)
        self.extra = extra or (lambda: {})
        self.on_open = on_open  # on_open(session id, client's name)
        self.accepted = Accepted(network.secret)
        self.sessions: dict[bytes, str] = {}  # the purposes' stream ids -> the client's name
        self._pending: dict[bytes, tuple[bytes, float]] = {}
        self._lock = threading.Lock()
        z = network.session
        self._queryables = [z.declare_queryable(f"{base}/hello", self._hello),
                            z.declare_queryable(f"{base}/open", self._open)]

    def _hello(self, query) -> None:
        nonce = _bytes(query.payload)
        if len(nonce) != ID:
            return
        session = os.urandom(ID)
        now = time.monotonic()
        with self._lock:
            self._pending = {s: p for s, p in self._pending.items() if now - p[1] < PENDING_S}
            if len(self._pending) >= MAX_PENDING:
                return  # someone is asking hellos in a loop: no answer until they expire
            self._pending[session] = (nonce, now)
        body = json.dumps({"session": session.hex(),
                           "streams": {n: [s.id.hex(), s.count] for n, s in self.streams.items()},
                           **self.extra()}).encode()
        try:
            query.reply(query.key_expr, body, attachment=mac(
                self.network.secret, b"hello", self.base.encode(), nonce, body))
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
        who = name.decode("utf-8", "replace") or session.hex()[:8]
        for purpose in self.purposes:
            ident = derived(session, purpose)
            self.accepted.know(ident)
            self.sessions[ident] = who
        if self.on_open is not None:
            self.on_open(session, who)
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


def connect(network, base: str, name: str, timeout: float = 1.0) -> Session:
    """Open a session with the server under `base`; `Refused` when none answers signed
    with this secret (`OSError` subclasses: a board's link, a panel, a tool say why)."""
    import zenoh

    z = network.session
    nonce = os.urandom(ID)
    answered = False
    found = None
    for reply in z.get(f"{base}/hello", payload=nonce, timeout=timeout,
                       target=zenoh.QueryTarget.ALL,
                       consolidation=zenoh.ConsolidationMode.NONE):
        if reply.ok is None:
            continue
        answered = True
        body = _bytes(reply.ok.payload)
        tag = mac(network.secret, b"hello", base.encode(), nonce, body)
        if found is None and hmac.compare_digest(_bytes(reply.ok.attachment), tag):
            try:
                found = json.loads(body)
            except ValueError:
                continue
    if found is None:
        raise Refused(f"{base}: answered, but not signed with this SW_ZENOH_SECRET (the two "
                      "sides must have the same one)" if answered else
                      f"{base}: nobody answered")
    session = bytes.fromhex(found["session"])
    payload = session + nonce + name.encode("utf-8")[:64]
    opened = mac(network.secret, b"opened", base.encode(), session)
    for reply in z.get(f"{base}/open", payload=payload, timeout=timeout,
                       attachment=mac(network.secret, b"open", base.encode(), payload),
                       target=zenoh.QueryTarget.ALL,
                       consolidation=zenoh.ConsolidationMode.NONE):
        if reply.ok is not None and hmac.compare_digest(_bytes(reply.ok.attachment), opened):
            return Session(network, base, session, found)
    raise Refused(f"{base}: the session was not opened (it answered the hello, not the open)")
