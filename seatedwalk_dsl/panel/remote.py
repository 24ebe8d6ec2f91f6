"""The teaching panel across machines: the robot teaches (`sw teach --panel zenoh`, `sw
record --panel zenoh`), the operator's machine serves the page (`sw panel`).

On the robot, `ZenohOperator` stands where the web server stood: it keeps the page's own
operator (`WebOperator`, `FreeOperator`), whose `accept` validates every message exactly
as for a page (the robot's `RobotLink` hands it the commands of signed sessions), and has
the link publish that operator's view ten times a second, signed; every session's hello
carries the page and its description.

On the operator's machine, `RemoteOperator` is what the page's server (`web.make_app`)
talks to: the description and the latest view from the robot (only views signed in the
robot's stream), and `submit`, which sends the page's message in the signed session
(`runtime.remote.Commander`: in order, the e-stop at once, the robot's pings answered) and
answers with the robot's verdict. It also holds the liveliness token
`sw/<robot>/alive/operator/<id>`: the robot stops safely when this side goes away while it
runs, at once when the session closes and within `stale_after` when it stops answering
the robot's pings.
"""

from __future__ import annotations

import json
import threading
import time
from concurrent.futures import Future

from .web import MAX_MESSAGE, plain

VIEW_PERIOD = 0.1  # s: the view ten times a second, as the page's own server pushes it


class ZenohOperator:
    """The robot's side: `inner` (a page's operator) polled by the teacher, its view
    published by the link (`link`, set when the link serves the panel)."""

    def __init__(self, inner, page: str):
        self.inner, self.page = inner, page
        self.description = inner.description
        self.accept = inner.accept  # for `RobotLink`: the panel's validation and queue
        self.view = inner.view
        self.link = None
        self._sent = 0.0
        self._view = None  # the teacher's view, as last polled

    def poll(self, view) -> list[tuple]:
        self._view = view
        commands = self.inner.poll(view)
        now = time.monotonic()
        if self.link is not None and now - self._sent >= VIEW_PERIOD:
            self._sent = now
            self.link.publish_view(plain(self.inner.view()))
        return commands

    def finish(self) -> None:
        """How the session ended, for the remote page (before the link closes)."""
        if self._view is not None:
            self.inner.publish(self._view)
        if self.link is not None:
            self.link.publish_view(plain(self.inner.view()))


class RobotGone(Exception):
    """No robot answers (its teaching session is not running, or not reachable)."""


class RemoteOperator:
    """The operator's side, for `web.make_app`: `description`, `view()`, `submit(raw)`."""

    def __init__(self, network, wait: float | None = None, stop: threading.Event | None = None,
                 timeout: float = 1.0):
        """Wait up to `wait` s (None: until found, or `stop` is set) for the robot's
        teaching session."""
        import zenoh

        from ..runtime.remote import Commander

        self.network = network
        z, keys = network.session, network.keys
        self.id = str(z.zid())[:16]
        self._lock = threading.Lock()
        self.gone: str | None = None
        self.commander = self._connect(Commander, wait, stop or threading.Event(), timeout)
        panel = self.commander.hello["panel"]
        self.page, self.description, self._latest = panel["page"], panel["hello"], panel["view"]
        self._view_stream = self.commander.session.server_stream("view")
        self._kind = zenoh.SampleKind
        self._entities = [
            z.declare_subscriber(keys.view, self._on_view),
            z.liveliness().declare_subscriber(keys.alive("robot"), self._on_robot,
                                              history=True),
            z.liveliness().declare_token(keys.alive(f"operator/{self.id}"))]

    def _connect(self, make, wait, stop, timeout):
        from ..runtime.remote import NotServed
        from ..runtime.signed import Refused

        deadline = None if wait is None else time.monotonic() + wait
        why = "nobody answered"
        while True:
            try:  # a session only with a robot that teaches over Zenoh
                return make(self.network, self.id, timeout, want=lambda h: "panel" in h)
            except NotServed:
                why = "the robot answered, but teaches with no --panel zenoh"
            except Refused as err:
                why = str(err).partition(": ")[2] or str(err)
                if "not signed" in why:
                    raise RobotGone(f"{self.network.keys.robot} {why}") from None
            if stop.is_set():
                raise RobotGone("stopped while waiting for the robot")
            if deadline is not None and time.monotonic() > deadline:
                raise RobotGone(f"no teaching session of {self.network.keys.robot} within "
                                f"{wait:g} s ({why}; is `sw teach --panel zenoh` running, on "
                                "the same Zenoh network?)")
            stop.wait(0.2)

    def _on_view(self, sample) -> None:
        data = bytes(sample.payload.to_bytes())
        taken = self.commander.session.accepted.take(self.network.keys.view, data,
                                                     sample.attachment)
        if taken is None or taken[0] != self._view_stream:
            return  # not the robot's
        try:
            view = json.loads(data)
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

    def submit(self, raw: str) -> Future:
        """One message of the page, sent to the robot in order (the e-stop at once): a
        future of the robot's answer (None: taken)."""
        data = raw.encode("utf-8", "replace")
        if len(data) > MAX_MESSAGE or self.gone:
            done: Future = Future()
            done.set_result(f"message too long (at most {MAX_MESSAGE} bytes)"
                            if len(data) > MAX_MESSAGE else self.gone)
            return done
        return self.commander.submit(data)

    def close(self) -> None:
        for entity in self._entities:
            try:
                entity.undeclare()
            except Exception:
                pass
        self.commander.close()
