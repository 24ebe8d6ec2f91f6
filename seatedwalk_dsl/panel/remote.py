"""The teaching panel across machines: the robot teaches (`sw teach --panel zenoh`, `sw
record --panel zenoh`), the operator's machine serves the page (`sw panel`).

On the robot, `ZenohOperator` stands where the web server stood: it keeps the page's own
operator (`WebOperator`, `FreeOperator`), whose `accept` validates every message exactly
as for a page (the robot's `RobotLink` hands it the signed commands it receives), and
publishes that operator's view on `sw/<robot>/panel/view` ten times a second; the
queryable `sw/<robot>/panel` answers which page it is and its description (`hello`).

On the operator's machine, `RemoteOperator` is what the page's server (`web.make_app`)
talks to: the description and the latest view from the robot, and `accept`, which signs
the page's message and sends it to the robot, answering with the robot's verdict. It
holds the liveliness token `sw/<robot>/alive/operator/<id>`: the robot stops safely if
this side goes away while it runs.
"""

from __future__ import annotations

import json
import threading
import time

from .web import MAX_MESSAGE, dumps

VIEW_PERIOD = 0.1  # s: the view ten times a second, as the page's own server pushes it


class ZenohOperator:
    """The robot's side: `inner` (a page's operator) polled by the teacher, its view
    published, its page's description served."""

    def __init__(self, inner, network, page: str):
        self.inner, self.network, self.page = inner, network, page
        self.accept = inner.accept  # for `RobotLink`: the panel's validation and queue
        self._sent = 0.0
        z, keys = network.session, network.keys
        self._view = z.declare_publisher(keys.view)
        self._hello = z.declare_queryable(keys.of("panel"), self._answer)

    def _answer(self, query) -> None:
        try:
            query.reply(query.key_expr, dumps({"page": self.page,
                                               "hello": self.inner.description,
                                               "view": self.inner.view()}))
        except Exception:
            pass

    def poll(self, view) -> list[tuple]:
        commands = self.inner.poll(view)
        now = time.monotonic()
        if now - self._sent >= VIEW_PERIOD:
            self._sent = now
            self._send()
        return commands

    def publish(self, view) -> None:
        """How the session ended, for the remote page."""
        self.inner.publish(view)
        self._send()

    def _send(self) -> None:
        try:
            self._view.put(dumps(self.inner.view()))
        except Exception:  # a remote page's loss is not the robot's
            pass

    def close(self) -> None:
        for entity in (self._hello, self._view):
            try:
                entity.undeclare()
            except Exception:
                pass


class RobotGone(Exception):
    """No robot answers (its teaching session is not running, or not reachable)."""


class RemoteOperator:
    """The operator's side, for `web.make_app`: `description`, `view()`, `accept(raw)`."""

    def __init__(self, network, wait: float | None = None, timeout: float = 1.0):
        """Wait up to `wait` s (None: until found) for the robot's teaching session."""
        import zenoh

        self.network, self.timeout = network, timeout
        z, keys = network.session, network.keys
        self._lock = threading.Lock()
        self.gone: str | None = None
        hello = self._hello(wait)
        self.page, self.description = hello["page"], hello["hello"]
        self._latest = hello["view"]
        self._sub = z.declare_subscriber(keys.view, self._on_view)
        self._robot = z.liveliness().declare_subscriber(keys.alive("robot"), self._on_robot,
                                                        history=True)
        self.id = str(z.zid())[:16]
        self._token = z.liveliness().declare_token(keys.alive(f"operator/{self.id}"))
        self._kind = zenoh.SampleKind

    def _hello(self, wait: float | None) -> dict:
        deadline = None if wait is None else time.monotonic() + wait
        key = self.network.keys.of("panel")
        while True:
            for reply in self.network.session.get(key, timeout=self.timeout):
                if reply.ok is not None:
                    try:
                        data = json.loads(reply.ok.payload.to_bytes())
                        if isinstance(data, dict) and {"page", "hello", "view"} <= set(data):
                            return data
                    except ValueError:
                        pass
            if deadline is not None and time.monotonic() > deadline:
                raise RobotGone(f"no teaching session of {self.network.keys.robot} answered "
                                f"on {key} within {wait:g} s (is `sw teach --panel zenoh` "
                                "running, on the same Zenoh network?)")
            time.sleep(0.2)

    def _on_view(self, sample) -> None:
        try:
            view = json.loads(sample.payload.to_bytes())
        except ValueError:
            return
        if isinstance(view, dict):
            with self._lock:
                self._latest = view

    def _on_robot(self, sample) -> None:
        if sample.kind != self._kind.PUT:
            with self._lock:
                self.gone = "the robot's session ended (or the network to it went away)"

    def view(self) -> dict:
        with self._lock:
            view, gone = self._latest, self.gone
        if gone and view.get("phase") not in ("done", "stopped", "e-stop", "fault"):
            view = {**view, "message": gone}
        return view

    def publish(self, view) -> None:
        """The robot publishes how its session ended; nothing to add here."""

    def accept(self, raw: str) -> str | None:
        """Sign and send one message of the page; the robot's answer (None: taken)."""
        data = raw.encode("utf-8", "replace")
        if len(data) > MAX_MESSAGE:
            return f"message too long (at most {MAX_MESSAGE} bytes)"
        if self.gone:
            return self.gone
        try:
            replies = list(self.network.session.get(
                self.network.keys.of("command"), payload=data,
                attachment=self.network.sign(data), timeout=self.timeout))
        except Exception as err:
            return f"not sent to the robot: {err}"
        for reply in replies:
            if reply.ok is None:
                continue
            try:
                answer = json.loads(reply.ok.payload.to_bytes())
            except ValueError:
                continue
            if isinstance(answer, dict) and answer.get("ok") is True:
                return None
            if isinstance(answer, dict) and isinstance(answer.get("error"), str):
                return answer["error"][:300]
        return f"the robot did not answer within {self.timeout:g} s"

    def close(self) -> None:
        for entity in (self._token, self._robot, self._sub):
            try:
                entity.undeclare()
            except Exception:
                pass
