"""The web teaching panel: an ASGI app (starlette, served by uvicorn) with a websocket.

The page is plain HTML and JavaScript (`static/index.html`, no build step). The server
pushes the teacher's view ten times a second; the page sends what the operator does.
Every message is validated: a malformed or out-of-range message is answered with an
error and never moves a joint. The panel listens on 127.0.0.1 unless told otherwise,
and any other address needs `--token`.
"""

from __future__ import annotations

import asyncio
import dataclasses
import hmac
import ipaddress
import json
import queue
import threading
from importlib import resources
from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

MAX_MESSAGE = 1024  # bytes: every message the page sends is tiny


class _Msg(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class SetU(_Msg):
    type: Literal["set_u"]
    value: float = Field(allow_inf_nan=False)


class Button(_Msg):
    type: Literal["next", "back", "stop", "estop"]


Message = TypeAdapter(Annotated[Union[SetU, Button], Field(discriminator="type")])


def is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class WebOperator:
    """Commands from the page, queued until the teacher's next tick; the view, for the page."""

    def __init__(self, view):
        self.commands: queue.SimpleQueue = queue.SimpleQueue()
        self._lock = threading.Lock()
        self._view = self._encode(view)
        self.description = {"motion": view.motion, "states": view.states}

    @staticmethod
    def _encode(view) -> dict:
        data = dataclasses.asdict(view)
        data["states"] = [{"name": s["name"], "taught": s["taught"]} for s in view.states]
        return json.loads(json.dumps(data, default=str).replace("NaN", "null"))

    def poll(self, view) -> list[tuple]:
        with self._lock:
            self._view = self._encode(view)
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

    def accept(self, raw: str) -> str | None:
        """Validate one message from the page; queue it, or say what is wrong with it."""
        if len(raw.encode("utf-8", "replace")) > MAX_MESSAGE:
            return "message too long"
        try:
            message = Message.validate_json(raw)
        except ValidationError as err:
            problem = err.errors()[0]
            return f"invalid message: {problem['msg']} at {'.'.join(map(str, problem['loc'])) or '-'}"
        if isinstance(message, SetU):
            view = self.view()
            state = self.description["states"][view["index"]]
            if not state["lower"] <= message.value <= state["upper"]:
                return (f"u = {message.value:g} is outside [{state['lower']:g}, "
                        f"{state['upper']:g}] {state['target_unit']}")
            self.commands.put(("u", message.value))
        else:
            self.commands.put((message.type,))
        return None


def make_app(operator: WebOperator, token: str | None):
    from starlette.applications import Starlette
    from starlette.responses import HTMLResponse, PlainTextResponse
    from starlette.routing import Route, WebSocketRoute
    from starlette.websockets import WebSocketDisconnect

    page = resources.files("seatedwalk_dsl.panel").joinpath("static/index.html").read_text("utf-8")

    def allowed(params) -> bool:
        return token is None or hmac.compare_digest(params.get("token", ""), token)

    async def index(request):
        if not allowed(request.query_params):
            return PlainTextResponse("a token is needed: open the address sw teach printed", 403)
        return HTMLResponse(page)

    async def ws(websocket):
        if not allowed(websocket.query_params):
            await websocket.close(code=1008)
            return
        await websocket.accept()
        await websocket.send_text(json.dumps({"type": "hello", **operator.description}))

        async def push():
            while True:
                await websocket.send_text(json.dumps({"type": "view", **operator.view()}))
                await asyncio.sleep(0.1)

        pusher = asyncio.create_task(push())
        try:
            while True:
                raw = await websocket.receive_text()
                problem = operator.accept(raw)
                if problem:
                    await websocket.send_text(json.dumps({"type": "error", "message": problem}))
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            pusher.cancel()

    return Starlette(routes=[Route("/", index), WebSocketRoute("/ws", ws)])


class PanelServer:
    """uvicorn in a background thread; the teacher keeps the main thread."""

    def __init__(self, app, host: str, port: int):
        import uvicorn

        config = uvicorn.Config(app, host=host, port=port, log_level="warning", lifespan="off",
                                ws_max_size=MAX_MESSAGE * 4)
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


def url(host: str, port: int, token: str | None) -> str:
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/" + (f"?token={token}" if token else "")

