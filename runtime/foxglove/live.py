"""`FoxgloveLive`: the run served live over Foxglove's WebSocket protocol as it goes, with
the server's listener (subscriptions, the read-only parameters) and the handler that keeps
the SDK's own log off the terminal (`_sdk_log`, the MCAP writer's too)."""

from __future__ import annotations

import errno
import logging
import time
from collections import deque

from .channels import SCENE_HZ, _Channels
from .schemas import THRESHOLDS
from .translate import Translator

BACKLOG = 4096  # messages the server queues per client before it drops that client's oldest


class _Listener:
    """The server's callbacks (its own threads): who subscribes to what, the parameters
    (read-only). Nothing here raises or blocks."""

    def __init__(self, parameters: dict):
        self.parameters = parameters
        self.subscribed: dict[str, int] = {}
        self.thresholds_wanted = False

    def _values(self, names):
        import foxglove

        names = set(names or self.parameters)
        return [foxglove.Parameter(name, value=value) for name, value in self.parameters.items()
                if name in names and value is not None]

    def on_subscribe(self, client, channel) -> None:
        topic = channel.topic
        self.subscribed[topic] = self.subscribed.get(topic, 0) + 1
        if topic == THRESHOLDS:
            self.thresholds_wanted = True  # published by the next tick, on the engine's thread

    def on_unsubscribe(self, client, channel) -> None:
        topic = channel.topic
        self.subscribed[topic] = max(0, self.subscribed.get(topic, 0) - 1)

    def on_get_parameters(self, client, param_names, request_id=None):
        return self._values(param_names)

    def on_set_parameters(self, client, parameters, request_id=None):
        # refused: the thresholds are the run's; the client gets them back unchanged
        return self._values([p.name for p in parameters])

    def on_parameters_subscribe(self, param_names) -> None:
        pass

    def on_parameters_unsubscribe(self, param_names) -> None:
        pass

    def on_client_advertise(self, client, channel) -> None:
        pass

    def on_client_unadvertise(self, client, client_channel_id) -> None:
        pass

    def on_message_data(self, client, client_channel_id, data) -> None:
        pass

    def on_connection_graph_subscribe(self) -> None:
        pass

    def on_connection_graph_unsubscribe(self) -> None:
        pass


class _SdkLog(logging.Handler):
    """The foxglove SDK's own log (Python's `foxglove.*` loggers: "Error sending message
    to client ...: Broken pipe" when a viewer vanishes), kept off the terminal, where it
    would cut through the run's output: its latest lines are kept. An application that
    configured logging still gets them through its own handlers."""

    def __init__(self):
        super().__init__(logging.WARNING)
        self.lines: deque[str] = deque(maxlen=20)

    def emit(self, record) -> None:
        try:
            self.lines.append(record.getMessage())
        except Exception:
            pass


def _sdk_log() -> _SdkLog:
    logger = logging.getLogger("foxglove")
    for handler in logger.handlers:
        if isinstance(handler, _SdkLog):
            return handler
    handler = _SdkLog()
    logger.addHandler(handler)
    return handler


class FoxgloveLive:
    """A Foxglove WebSocket server showing the run as it goes: an engine listener
    (`session.attach(live)`), `close()` when the run is over (idempotent).

    `robot` is the robot description, `header` the log's first line (`states` gives the
    parameters). The server runs on its own `foxglove.Context()` on `host`:`port` (0: any
    free port; `.port` is the one taken). A port that cannot be had is an `OSError` whose
    message is one sentence; a port outside 0-65535 a `ValueError`. `scene_hz` is the
    scene's highest rate.

    Each tick costs little and never raises: what no client subscribes to is not even
    made; a client that vanishes is the server's business. Every tick's `/telemetry`,
    `/seatedwalk/tick` and `/chair/pose`, and every transition and fault (`/state`,
    `/log`), is handed to the server; the 3D scene, `/tf` and the path at most 30 times a
    second of the wall clock (the scene is the costly one), so a `--fast` run of thousands
    of ticks a second stays cheap: about 0.1 ms a tick with a client subscribed to all,
    5 us without one. The server queues up to `BACKLOG` messages per client; a client
    slower than that loses the oldest. A failure of this view's own (a bug) stops
    the view, never the robot: `failed` says what it was, the run goes on. What the SDK
    itself logs (a client gone) stays off the terminal: `sdk_log` has its latest lines.
    """

    def __init__(self, robot, header: dict, host: str = "127.0.0.1", port: int = 8765, *,
                 scene_hz: float = SCENE_HZ):
        import foxglove
        from foxglove.websocket import Capability

        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise ValueError(f"the Foxglove port must be a number from 0 to 65535, not {port!r}")
        self.host, self.failed = host, None
        self._closed = False
        self._sdk = _sdk_log()
        self._translator = Translator(robot, header)
        self._context = foxglove.Context()
        self._channels = _Channels(self._context, self._translator, scene_hz=scene_hz)
        self._listener = _Listener(self._translator.parameters)
        try:
            self._server = foxglove.start_server(
                name=f"seatedwalk {self._translator.plan}", host=host, port=port,
                context=self._context, capabilities=[Capability.Parameters],
                server_listener=self._listener, message_backlog_size=BACKLOG)
        except (RuntimeError, OverflowError, TypeError, ValueError) as err:
            self._channels.close()
            self._closed = True
            raise _start_error(host, port, err) from None
        self.port = self._server.port
        self._thresholds_sent = False

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    @property
    def sdk_log(self) -> list[str]:
        """The latest lines the foxglove SDK logged (this process's, not only this view's)."""
        return list(self._sdk.lines)

    @property
    def subscribed(self) -> set[str]:
        """The topics some client subscribes to now."""
        return {topic for topic, n in dict(self._listener.subscribed).items() if n > 0}

    def __call__(self, record: dict) -> None:
        if self._closed or self.failed is not None:
            return
        try:
            stamp = time.time_ns()
            if not self._thresholds_sent or self._listener.thresholds_wanted:
                self._listener.thresholds_wanted = False
                self._thresholds_sent = True
                self._channels.publish_thresholds(stamp)
            self._channels.publish(record, stamp, time.monotonic())
        except Exception as err:  # never into the engine: a listener's exception stops the robot
            self.failed = f"{type(err).__name__}: {err}"

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if self.failed is None:
                self._channels.flush(time.time_ns())
        except Exception:
            pass
        try:
            self._server.stop()
        except Exception:
            pass
        self._channels.close()


def _start_error(host: str, port: int, err: Exception) -> OSError:
    text = str(err).removeprefix("FoxgloveError: ").strip()
    where = f"{host}:{port}"
    if "in use" in text:
        problem = OSError(f"cannot serve Foxglove on {where}: the port is in use (is another "
                          "live view or Foxglove bridge running?); choose another, or 0 for any "
                          "free port")
        problem.errno = errno.EADDRINUSE
    elif "ermission denied" in text:
        problem = OSError(f"cannot serve Foxglove on {where}: permission denied (ports below "
                          "1024 need privileges); choose a port above 1024")
        problem.errno = errno.EACCES
    else:
        text = text.removeprefix("Failed to bind port: ")
        problem = OSError(f"cannot serve Foxglove on {where}: {text}")
    return problem
