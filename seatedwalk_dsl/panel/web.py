"""The web teaching panel: an ASGI app (starlette, served by uvicorn) with a websocket.

The page is plain HTML and JavaScript (`static/index.html`, no build step). The server
pushes the teacher's view ten times a second; the page sends what the operator does.

Only the operator's page may drive the robot (docs/security.md says it for users):

- every request, page or websocket, carries the session's token (random unless `--token`
  is given, printed in the address), on loopback too;
- its `Host` must name this server (the bound address, or localhost, 127.0.0.1, [::1])
  on its port, so a page reached through DNS rebinding is refused;
- an `Origin`, when a browser sends one, must be this server's own, so another page open
  in the same browser is refused even on another loopback port;
- every message is validated (JSON, known type, numbers that are JSON numbers, finite and
  within the target's limits, an exit that the current state has and that has a taught
  value); what is wrong is answered with an error and never moves a joint. While a state
  runs by itself only *stop* and *e-stop* are taken. Refusals are a 403 with a plain
  sentence, never a server error.
"""

from __future__ import annotations

import asyncio
import base64
import dataclasses
import hashlib
import hmac
import ipaddress
import json
import logging
import math
import numbers
import queue
import re
import secrets
import socket
import threading
from importlib import resources
from typing import Annotated, Literal
from urllib.parse import quote

from pydantic import (BaseModel, ConfigDict, Field, StrictFloat, StrictInt, TypeAdapter,
                      ValidationError)

from ..runtime.teaching.view import exit_problem

MAX_MESSAGE = 1024  # bytes: every message the page sends is tiny
MAX_FRAME = 64 * 1024  # bytes: larger frames close the websocket (1009) before we read them

_log = logging.getLogger("uvicorn.error")  # uvicorn's: its lines and ours in one place


class _Msg(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)


class SetU(_Msg):
    type: Literal["set_u"]
    value: StrictFloat = Field(allow_inf_nan=False)  # a JSON number: not "5", not true


class ChooseExit(_Msg):
    """The exit the operator demonstrates: its place among the state's `until` exits."""

    type: Literal["exit"]
    index: StrictInt = Field(ge=0)  # a JSON integer: not 1.0, not "1", not true


class Button(_Msg):
    type: Literal["next", "back", "stop", "estop"]


Message = TypeAdapter(Annotated[SetU | ChooseExit | Button, Field(discriminator="type")])


def parse(raw: str, kind: TypeAdapter):
    """(the message, None) from one frame of the page, or (None, what is wrong with it)."""
    if len(raw.encode("utf-8", "replace")) > MAX_MESSAGE:
        return None, f"message too long (at most {MAX_MESSAGE} bytes)"
    try:
        return kind.validate_json(raw), None
    except ValidationError as err:
        problem = err.errors()[0]
        where = ".".join(map(str, problem["loc"])) or "-"
        return None, f"invalid message: {problem['msg']} at {where}"


def serve(operator, view, token: str, host: str, port: int, what: str,
          page: str = "index.html"):
    """Start the panel's server for `operator`; print its address (and a warning off
    loopback); the `close` that shows the page how the session ended (`view`) and stops it."""
    import sys

    from ..usage import UsageError

    server = PanelServer(make_app(operator, token, host, page), host, port)
    try:
        bound = server.start()
    except OSError as err:
        raise UsageError(str(err)) from None
    print(f"{what} panel: {url(host, bound, token)}", flush=True)
    if not is_loopback(host):
        print(f"note: the panel listens on {host}, off loopback, unencrypted: whoever "
              f"learns the address can drive the robot", file=sys.stderr)

    def close():
        operator.publish(view)  # the page shows how the session ended
        threading.Event().wait(0.5)
        server.stop()

    return close


def is_loopback(host: str) -> bool:
    if host.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def new_token() -> str:
    """A per-session secret for the address (as Jupyter makes one)."""
    return secrets.token_urlsafe(32)


def plain(value):
    """`value` as JSON data: non-finite numbers become null, strings stay as they are."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return str(value)


def dumps(data) -> str:
    """Strict JSON for the page: `NaN` or `Infinity` never reach it (they are null)."""
    return json.dumps(plain(data), allow_nan=False)


class PageOperator:
    """An operator at a page: its commands queued until the next tick; the view, published
    each tick for the page (`_encode`: the view as the page reads it)."""

    def __init__(self, view):
        self.commands: queue.SimpleQueue = queue.SimpleQueue()
        self._lock = threading.Lock()
        self._view = self._encode(view)

    @staticmethod
    def _encode(view) -> dict:
        return plain(dataclasses.asdict(view))

    def poll(self, view) -> list[tuple]:
        self.publish(view)
        out = []
        while True:
            try:
                out.append(self.commands.get_nowait())
            except queue.Empty:
                return out

    def publish(self, view) -> None:
        with self._lock:
            self._view = self._encode(view)

    def view(self) -> dict:
        with self._lock:
            return self._view


class WebOperator(PageOperator):
    """The teaching page's operator: the teacher's view, the states without their code."""

    def __init__(self, view):
        super().__init__(view)
        self.description = plain({"motion": view.motion, "states": view.states})

    @staticmethod
    def _encode(view) -> dict:
        data = dataclasses.asdict(view)
        data["states"] = [{"name": s["name"], "taught": s["taught"], "values": s["values"]}
                          for s in view.states]
        return plain(data)

    def accept(self, raw: str) -> str | None:
        """Validate one message from the page; queue it, or say what is wrong with it."""
        message, problem = parse(raw, Message)
        if problem:
            return problem
        view = self.view()
        state = self.description["states"][view["index"]]
        if view["phase"] in ("running", "replay") and message.type not in ("stop", "estop"):
            return (f"replaying `{state['name']}` to reach the state to teach: wait"
                    if view["phase"] == "replay" else
                    f"`{state['name']}` runs by itself: wait for it to finish")
        if isinstance(message, SetU):
            lower, upper = view["lower"], view["upper"]  # where the state began: this tick's
            if lower is None or upper is None or not math.isfinite(lower + upper):
                lower, upper = state["lower"], state["upper"]
            if not lower <= message.value <= upper:
                return (f"u = {message.value:g} is outside [{lower:g}, {upper:g}] "
                        f"{state['target_unit']}")
            self.commands.put(("u", message.value))
        elif isinstance(message, ChooseExit):
            problem = exit_problem(state, message.index)
            if problem:
                return problem
            self.commands.put(("exit", message.index))
        else:
            self.commands.put((message.type,))
        return None


def _shown(values: list[str]) -> str:
    """Header values from a client, safe to print in a terminal (escaped, cut short)."""
    return ", ".join(repr(v[:80]) for v in values) or "missing"


def _split_host(value: str) -> tuple[str, int] | None:
    """`name[:port]` or `[v6][:port]` -> (lower-case name, port; 80 if none), or None."""
    if value.startswith("["):
        name, bracket, rest = value[1:].partition("]")
        if not bracket:
            return None
    else:
        name, colon, port = value.partition(":")
        rest = colon + port
    if rest and not re.fullmatch(r":[0-9]{1,5}", rest):
        return None
    if not name or not re.fullmatch(r"[A-Za-z0-9.\-:%]+", name):
        return None
    return name.lower(), int(rest[1:]) if rest else 80


class Guard:
    """ASGI middleware: the Host, the Origin and the token of every request and upgrade."""

    def __init__(self, app, token: str, host: str):
        if not token:
            raise ValueError("the web panel needs a token")
        self.app = app
        self.token = token.encode("utf-8")
        self._noted: set[str] = set()
        bound = host.strip("[]").lower()
        self.names = {"localhost", "127.0.0.1", "::1", bound}
        self.wildcard = bound in ("0.0.0.0", "::", "")
        if self.wildcard:  # reached by the machine's own names, or any address literal
            self.names |= {socket.gethostname().lower(), socket.getfqdn().lower()}

    def _name_ok(self, name: str) -> bool:
        if name in self.names:
            return True
        if self.wildcard:  # an address literal cannot be rebound by a DNS answer
            try:
                ipaddress.ip_address(name)
                return True
            except ValueError:
                return False
        return False

    def problem(self, scope) -> tuple[str, str] | None:
        """Why this request is refused (for the client, for the operator's log), or None."""
        headers: dict[bytes, list[str]] = {}
        for key, value in scope.get("headers", []):
            headers.setdefault(key.lower(), []).append(value.decode("latin-1"))
        port = (scope.get("server") or (None, None))[1]
        hosts = headers.get(b"host", [])
        host = _split_host(hosts[0]) if len(hosts) == 1 else None
        if host is None or host[1] != port or not self._name_ok(host[0]):
            return ("this address is not the teaching panel's (Host refused)",
                    f"Host {_shown(hosts)}")
        origins = headers.get(b"origin")
        if origins is not None:
            scheme, sep, rest = origins[0].partition("://")
            origin = _split_host(rest) if sep and scheme.lower() == "http" else None
            if len(origins) != 1 or origin != host:
                return ("requests from another page are refused (Origin is not the panel's own)",
                        f"Origin {_shown(origins)}")
        if not self._token_ok(scope.get("query_string", b"")):
            return "a token is needed: open the address sw teach printed", "no valid token"
        return None

    def _token_ok(self, query_string: bytes) -> bool:
        from starlette.datastructures import QueryParams

        given = QueryParams(query_string).getlist("token")
        return len(given) == 1 and hmac.compare_digest(given[0].encode("utf-8", "replace"),
                                                       self.token)

    def _note(self, scope, detail: str) -> None:
        """A refusal, once per kind, in the operator's terminal: someone tried."""
        if detail in self._noted or len(self._noted) >= 20:
            return
        self._noted.add(detail)
        what = "a websocket" if scope["type"] == "websocket" else "a request"
        _log.warning("teaching panel: refused %s (%s)", what, detail)

    async def __call__(self, scope, receive, send):
        if scope["type"] not in ("http", "websocket"):
            return await self.app(scope, receive, send)
        refused = self.problem(scope)
        if refused is None:
            return await self.app(scope, receive, send)
        problem, detail = refused
        self._note(scope, detail)
        body = (problem + "\n").encode("utf-8")
        headers = [(b"content-type", b"text/plain; charset=utf-8"),
                   (b"content-length", str(len(body)).encode())]
        if scope["type"] == "http":
            await send({"type": "http.response.start", "status": 403, "headers": headers})
            await send({"type": "http.response.body", "body": body})
            return
        if (await receive())["type"] != "websocket.connect":
            return  # gone already
        if "websocket.http.response" in scope.get("extensions", {}):
            await send({"type": "websocket.http.response.start", "status": 403, "headers": headers})
            await send({"type": "websocket.http.response.body", "body": body})
        else:
            await send({"type": "websocket.close", "code": 1008})


def _page(name: str = "index.html") -> tuple[str, str]:
    """The page `static/NAME`, and its Content-Security-Policy (its inline script by hash,
    nothing else)."""
    page = resources.files("seatedwalk_dsl.panel").joinpath(f"static/{name}").read_text("utf-8")
    hashes = " ".join(
        "'sha256-" + base64.b64encode(hashlib.sha256(s.encode("utf-8")).digest()).decode() + "'"
        for s in re.findall(r"<script>(.*?)</script>", page, re.DOTALL))
    policy = (f"default-src 'none'; script-src {hashes}; style-src 'unsafe-inline'; "
              "connect-src 'self'; img-src 'self'; frame-ancestors 'none'; base-uri 'none'; "
              "form-action 'none'")
    return page, policy


def make_app(operator: WebOperator, token: str, host: str = "127.0.0.1",
             page: str = "index.html"):
    """The panel's app: `page` (the teaching page; `record.html` for free teaching, whose
    operator is `free.FreeOperator`) and its websocket, behind the `Guard`."""
    from starlette.applications import Starlette
    from starlette.responses import HTMLResponse
    from starlette.routing import Route, WebSocketRoute
    from starlette.websockets import WebSocketDisconnect

    page, policy = _page(page)
    page_headers = {"Content-Security-Policy": policy, "X-Frame-Options": "DENY",
                    "Referrer-Policy": "no-referrer", "Cache-Control": "no-store",
                    "X-Content-Type-Options": "nosniff"}

    async def index(request):
        return HTMLResponse(page, headers=page_headers)

    async def ws(websocket):
        await websocket.accept()

        async def say(data: dict) -> None:
            await websocket.send_text(dumps(data))

        async def push():
            try:
                while True:
                    await say({"type": "view", **operator.view()})
                    await asyncio.sleep(0.1)
            except (WebSocketDisconnect, RuntimeError, OSError):
                pass  # the page went away; the receiving side ends the session

        async def answer(future) -> None:
            """A remote operator's verdict, when the robot gives it (`sw panel`)."""
            problem = await asyncio.wrap_future(future)
            if problem:
                try:
                    await say({"type": "error", "message": problem})
                except (WebSocketDisconnect, RuntimeError, OSError):
                    pass

        await say({"type": "hello", **operator.description})
        pusher = asyncio.create_task(push())
        waiting: set = set()  # the answers still to come (kept: a task needs a reference)
        try:
            while True:
                message = await websocket.receive()
                if message["type"] == "websocket.disconnect":
                    break
                problem = None
                if message.get("text") is None:
                    problem = "binary messages are not accepted: send JSON text"
                elif hasattr(operator, "submit"):  # across the network: never wait here
                    task = asyncio.create_task(answer(operator.submit(message["text"])))
                    waiting.add(task)
                    task.add_done_callback(waiting.discard)
                else:
                    problem = operator.accept(message["text"])
                if problem:
                    await say({"type": "error", "message": problem})
        except (WebSocketDisconnect, RuntimeError, OSError):
            pass
        finally:
            pusher.cancel()

    app = Starlette(routes=[Route("/", index), WebSocketRoute("/ws", ws)])
    return Guard(app, token, host)


class _ClientFault(logging.Filter):
    """A text frame that is not UTF-8 is the client's fault, not a bug of the panel: one line
    in the operator's terminal, not a traceback (the server closes it with 1007)."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.exc_info and isinstance(record.exc_info[1], UnicodeDecodeError):
            record.exc_info, record.exc_text = None, None
            record.levelno, record.levelname = logging.WARNING, "WARNING"
            record.msg, record.args = "a websocket text message that was not UTF-8 was refused", ()
        return True


class PanelServer:
    """uvicorn in a background thread; the teacher keeps the main thread."""

    def __init__(self, app, host: str, port: int):
        import uvicorn

        config = uvicorn.Config(app, host=host, port=port, log_level="warning", lifespan="off",
                                ws_max_size=MAX_FRAME, proxy_headers=False, server_header=False)
        if not any(isinstance(f, _ClientFault) for f in _log.filters):
            _log.addFilter(_ClientFault())
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, daemon=True)
        self.host = host

    def start(self, timeout: float = 10.0) -> int:
        self.thread.start()
        waited = 0.0
        while not self.server.started:
            if not self.thread.is_alive() or waited > timeout:
                raise OSError("the web panel could not start (is the port free?)")
            threading.Event().wait(0.02)
            waited += 0.02
        return self.server.servers[0].sockets[0].getsockname()[1]

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=5)


def url(host: str, port: int, token: str) -> str:
    """The address to open; for a panel on every interface, by the machine's name."""
    if host.strip("[]") in ("0.0.0.0", "::", ""):
        host = socket.gethostname()
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/?token={quote(token, safe='')}"
