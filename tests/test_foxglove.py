"""The run in Foxglove: the live view (`FoxgloveLive`, a WebSocket server) read by a plain
`websockets` client speaking Foxglove's protocol, and the MCAP beside the log read back with
the `mcap` library; protobuf messages decoded from the schemas they carry, JSON as JSON;
both against the JSON Lines log of a real mock run, and against each other."""

from __future__ import annotations

import base64
import json
import logging
import math
import socket
import sys
import threading
import time
from contextlib import ExitStack
from datetime import datetime

import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from websockets.sync import client as sync_client

from helpers import MOTIONS, REPO, wait_until
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.kinematics import Model, links
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime import foxglove as fx
from seatedwalk_dsl.runtime.foxglove import write_mcap
from seatedwalk_dsl.runtime.telemetry import read_log

FORWARD = str(MOTIONS / "move_forward.sw")
PROTOBUF = {fx.SCENE: "foxglove.SceneUpdate", fx.TF: "foxglove.FrameTransforms",
            fx.POSE: "foxglove.PoseInFrame", fx.PATH: "foxglove.PosesInFrame",
            fx.LOG: "foxglove.Log"}
JSON = {fx.TELEMETRY: "seatedwalk.Telemetry", fx.TICK_TOPIC: "seatedwalk.Tick",
        fx.STATE: "seatedwalk.State", fx.THRESHOLDS: "seatedwalk.Thresholds"}
INFO, ERROR = 2, 4  # foxglove.LogLevel in the protobuf schema


@pytest.fixture(scope="module")
def forward(tmp_path_factory):
    """One loop of move_forward on the mock: (log, its MCAP, first line, ticks, summary)."""
    log = tmp_path_factory.mktemp("foxglove") / "forward.jsonl"
    assert main(["run", FORWARD, "--log", str(log), "--json"]) == 0
    run, ticks, summary = read_log(log)
    return log, log.with_suffix(".mcap"), run, ticks, summary


def _decoder(name: str, encoding: str, schema: bytes):
    """bytes -> message, from a channel's schema (a FileDescriptorSet for protobuf)."""
    if encoding == "jsonschema":
        return json.loads
    assert encoding == "protobuf", encoding
    files = descriptor_pb2.FileDescriptorSet.FromString(schema).file
    pool = descriptor_pool.DescriptorPool()
    waiting = list(files)
    while waiting:  # dependencies first, whatever the set's order
        left = []
        for proto in waiting:
            try:
                pool.Add(proto)
            except (TypeError, KeyError):
                left.append(proto)
        assert len(left) < len(waiting), "a FileDescriptorSet that does not resolve"
        waiting = left
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(name))
    return cls.FromString


class Client:
    """A Foxglove WebSocket client on its own thread: what the server advertised, the
    messages it sent (topic -> [(log time, decoded)]), its parameter answers."""

    def __init__(self, port: int):
        self._stack = ExitStack()
        self.ws = self._stack.enter_context(sync_client.connect(
            f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"], open_timeout=10))
        self.info: dict | None = None
        self.channels: dict[int, dict] = {}
        self.decoders: dict[int, object] = {}
        self.subscriptions: dict[int, int] = {}  # subscription id -> channel id
        self.received: dict[str, list] = {}
        self.answers: dict[str, list] = {}
        self.errors: list[str] = []
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        try:
            for frame in self.ws:
                self._take(frame)
        except Exception as err:  # the connection closed: recorded, the test decides
            self.errors.append(f"{type(err).__name__}: {err}")

    def _take(self, frame) -> None:
        with self._lock:
            if isinstance(frame, str):
                op = json.loads(frame)
                if op["op"] == "serverInfo":
                    self.info = op
                elif op["op"] == "advertise":
                    for channel in op["channels"]:
                        data = channel["schema"].encode() if channel["schemaEncoding"] == \
                            "jsonschema" else base64.b64decode(channel["schema"])
                        self.channels[channel["id"]] = channel
                        self.decoders[channel["id"]] = _decoder(
                            channel["schemaName"], channel["schemaEncoding"], data)
                elif op["op"] == "parameterValues":
                    self.answers[op.get("id")] = op["parameters"]
                return
            assert frame[0] == 1, frame[:1]  # message data
            sub = int.from_bytes(frame[1:5], "little")
            log_time = int.from_bytes(frame[5:13], "little")
            channel = self.subscriptions[sub]
            topic = self.channels[channel]["topic"]
            self.received.setdefault(topic, []).append(
                (log_time, self.decoders[channel](bytes(frame[13:]))))

    def topics(self) -> set[str]:
        with self._lock:
            return {c["topic"] for c in self.channels.values()}

    def subscribe_all(self) -> None:
        with self._lock:
            subs = [{"id": i, "channelId": cid} for i, cid in enumerate(self.channels, 1)]
            self.subscriptions.update({s["id"]: s["channelId"] for s in subs})
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def messages(self, topic: str) -> list:
        with self._lock:
            return list(self.received.get(topic, ()))

    def ask(self, op: dict, timeout: float = 10) -> list:
        self.ws.send(json.dumps(op))
        return wait_until(lambda: self.answers.get(op["id"]), timeout, f"an answer to {op}")

    def close(self) -> None:
        self._stack.close()
        self._thread.join(timeout=10)


def _subscribed(live, client: Client) -> None:
    wait_until(lambda: set(fx.TOPICS) <= client.topics(), 10, "every channel advertised")
    client.subscribe_all()
    wait_until(lambda: set(fx.TOPICS) <= live.subscribed, 10, "the subscriptions in place")


def _yaw(q) -> float:
    return math.degrees(2 * math.atan2(q.z, q.w))


def _frames(robot, joints):
    model = Model(robot)
    return {link.name: frame[1] for link, frame in zip(model.links,
                                                        model.frames(model.vector(joints)))}


def _close(a, b, tol=1e-6) -> bool:
    return all(abs(x - y) <= tol for x, y in zip(a, b))


# -- live -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def live_run(forward):
    """The log's ticks fed to a live view on a free port, one client subscribed to all:
    (client, the view, ticks, first line, wall-clock ns before and after). The scene's rate
    is lifted, so that every tick fed at once is drawn (its limit: `test_live_scene_rate`)."""
    _, _, run, ticks, _ = forward
    live = fx.FoxgloveLive(builtin(run["robot"]), run, port=0, scene_hz=1e9)
    client = Client(live.port)
    try:
        _subscribed(live, client)
        before = time.time_ns()
        for record in ticks:
            live(record)
        after = time.time_ns()
        wait_until(lambda: len(client.messages(fx.TELEMETRY)) == len(ticks), 20,
                   "every tick's /telemetry")
        wait_until(lambda: len(client.messages(fx.POSE)) == len(ticks), 20,
                   "every tick's /chair/pose")
        exits = sum(1 for t in ticks if "exit" in t)
        wait_until(lambda: sum(1 for _, s in client.messages(fx.STATE) if s["event"] == "exit")
                   == exits, 20, "every exit on /state")
        yield client, live, ticks, run, before, after
        assert live.failed is None
    finally:
        live.close()
        client.close()


def test_live_channels_have_foxglove_s_schemas(live_run):
    client, live, *_ = live_run
    assert live.port > 0 and client.info["name"].startswith("seatedwalk")
    assert "parameters" in client.info["capabilities"]
    schemas = {c["topic"]: (c["schemaName"], c["encoding"]) for c in client.channels.values()}
    assert {t: schemas[t] for t in PROTOBUF} == {t: (n, "protobuf") for t, n in PROTOBUF.items()}
    assert {t: schemas[t] for t in JSON} == {t: (n, "json") for t, n in JSON.items()}


def test_live_scene_draws_every_link_at_the_tick_s_posture(live_run):
    client, _, ticks, run, *_ = live_run
    robot = builtin(run["robot"])
    scenes = wait_until(lambda: len(client.messages(fx.SCENE)) == len(ticks) and
                        client.messages(fx.SCENE), 20, "every tick drawn")
    first = {e.id: e for e in scenes[0][1].entities}
    assert {link.name for link in links(robot)} | {"chair", "point/lfoot", "point/com"} \
        <= set(first)
    assert {e.frame_id for e in first.values()} == {"chair"}
    frames = _frames(robot, ticks[0]["joints"])
    for name in ("l_knee", "l_foot", "r_foot", "torso"):
        p = first[name].spheres[0].pose.position
        assert _close((p.x, p.y, p.z), frames[name]), name
    extended = min(range(len(ticks)), key=lambda i: ticks[i]["joints"]["lK-p"])
    at = {e.id: e for e in scenes[extended][1].entities}
    p = at["l_foot"].spheres[0].pose.position  # the knee extended: the foot forward
    assert _close((p.x, p.y, p.z), _frames(robot, ticks[extended]["joints"])["l_foot"])
    assert p.x > frames["l_foot"][0] + 0.1
    knee, foot = frames["l_knee"], frames["l_foot"]
    shank = first["l_foot"].lines[0].points  # the shank: from the knee to the ankle
    assert _close((shank[0].x, shank[0].y, shank[0].z), knee)
    assert _close((shank[1].x, shank[1].y, shank[1].z), foot)
    seat, *_, footprint = first["chair"].cylinders
    assert footprint.size.x == pytest.approx(2 * robot.chair.radius_m)
    assert seat.pose.position.z < 0  # just under the seat's frame


def test_live_pose_and_tf_follow_the_log(live_run):
    client, _, ticks, *_ = live_run
    poses = [m for _, m in client.messages(fx.POSE)]
    assert len(poses) == len(ticks)
    for message, tick in zip(poses, ticks):
        assert message.frame_id == "world"
        got = message.pose.position.x, message.pose.position.y, _yaw(message.pose.orientation)
        assert _close(got, (tick["pose"]["x"], tick["pose"]["y"], tick["pose"]["yaw_deg"]))
    assert ticks[-1]["pose"]["x"] > 0.15  # the chair did move forward
    tf = wait_until(lambda: len(client.messages(fx.TF)) == len(ticks) and
                    client.messages(fx.TF), 20, "a transform a tick")
    assert all(len(m.transforms) == 1 for _, m in tf)
    (last,) = tf[-1][1].transforms
    assert (last.parent_frame_id, last.child_frame_id) == ("world", "chair")
    assert last.translation.x == pytest.approx(ticks[-1]["pose"]["x"])
    assert last.translation.z > 0.3  # the seat above the floor
    path = client.messages(fx.PATH)[-1][1]
    assert path.frame_id == "world" and 2 <= len(path.poses) <= fx.PATH_MAX
    assert path.poses[0].position.x == pytest.approx(0.0, abs=1e-9)
    assert path.poses[-1].position.x == pytest.approx(ticks[-1]["pose"]["x"],
                                                      abs=fx.PATH_STEP_M)


def test_live_scene_rate_is_capped_and_nothing_else_is(forward):
    """Ticks fed as fast as they come (a --fast run): every /telemetry sample and every
    transition reaches the client, the scene at most 30 times a second."""
    _, _, run, ticks, _ = forward
    live = fx.FoxgloveLive(builtin(run["robot"]), run, port=0)
    client = Client(live.port)
    try:
        _subscribed(live, client)
        started = time.monotonic()
        for record in ticks * 5:
            live(record)
        spent = time.monotonic() - started
        wait_until(lambda: len(client.messages(fx.TELEMETRY)) == 5 * len(ticks), 20,
                   "every tick's /telemetry")
        exits = 5 * sum(1 for t in ticks if "exit" in t)
        wait_until(lambda: sum(1 for _, s in client.messages(fx.STATE) if s["event"] == "exit")
                   == exits, 20, "every exit on /state")
        scenes = len(client.messages(fx.SCENE))
        assert 1 <= scenes <= spent * fx.SCENE_HZ + 2
        assert len(client.messages(fx.TF)) == scenes
    finally:
        live.close()
        client.close()


def test_live_telemetry_is_every_tick_plottable(live_run):
    client, _, ticks, _, before, after = live_run
    samples = client.messages(fx.TELEMETRY)
    assert [m["tick"] for _, m in samples] == [t["tick"] for t in ticks]
    stamps = [stamp for stamp, _ in samples]
    assert stamps == sorted(stamps) and before <= stamps[0] and stamps[-1] <= after
    _, sample = samples[40]
    tick = ticks[40]
    assert sample["joints"]["lK_p"] == tick["joints"]["lK-p"]
    assert sample["sensors"]["F_lfoot"] == tick["sensors"]["F_lfoot"]
    assert sample["balancer"]["out"] == tick["balancer"]["out"]
    assert (sample["state"], sample["loop"], sample["u"], sample["C"]) == \
        (tick["state"], tick["loop"], tick["u"], tick["C"])
    raw = client.messages(fx.TICK_TOPIC)
    assert [m for _, m in raw] == ticks  # the record as logged, names unchanged


def test_live_state_and_log_say_each_transition(live_run):
    client, _, ticks, *_ = live_run
    states = [m for _, m in client.messages(fx.STATE)]
    exits = [m for m in states if m["event"] == "exit"]
    assert [(m["tick"], m["state"], m["exit"]) for m in exits] == \
        [(t["tick"], t["state"], t["exit"]) for t in ticks if "exit" in t]
    entered = [m["state"] for m in states if m["event"] == "enter"]
    assert entered == ["p_init", "lean_back", "extend", "lean_fwd", "bend_knees"]
    lines = [(m.level, m.message) for _, m in client.messages(fx.LOG)]
    assert (INFO, "move_forward loop 1: lean_back -> extend (until)") in lines
    assert (INFO, "move_forward loop 1: bend_knees -> loop (until)") in lines
    assert all(level == INFO for level, _ in lines)


def test_live_parameters_are_the_thresholds_and_read_only(live_run, forward):
    client, live, *_ = live_run
    _, _, run, _, _ = forward
    taught = {f"move_forward.{s['name']}.C": s["threshold"] for s in run["states"]["move_forward"]}
    assert taught["move_forward.extend.C"] == 51.3
    answer = client.ask({"op": "getParameters", "parameterNames": [], "id": "all"})
    values = {p["name"]: p["value"] for p in answer}
    assert {k: values[k] for k in taught} == taught
    assert values["move_forward.lean_fwd.condition"] == "F_foot >= C (N)"
    refused = client.ask({"op": "setParameters", "id": "set", "parameters": [
        {"name": "move_forward.extend.C", "value": 10.0, "type": "float64"}]})
    assert {p["name"]: p["value"] for p in refused} == {"move_forward.extend.C": 51.3}
    again = client.ask({"op": "getParameters", "parameterNames": ["move_forward.extend.C"],
                        "id": "again"})
    assert [(p["name"], p["value"]) for p in again] == [("move_forward.extend.C", 51.3)]
    (thresholds,) = [m for _, m in client.messages(fx.THRESHOLDS)]
    assert {r["parameter"]: r["threshold"] for r in thresholds["thresholds"]} == taught


def test_a_client_that_vanishes_never_reaches_the_engine(forward):
    _, _, run, ticks, _ = forward
    live = fx.FoxgloveLive(builtin(run["robot"]), run, port=0)
    try:
        gone = Client(live.port)
        _subscribed(live, gone)
        live(ticks[0])
        gone.ws.socket.shutdown(socket.SHUT_RDWR)  # no closing handshake: the peer vanishes
        gone.ws.socket.close()
        wait_until(lambda: not live.subscribed, 10, "the server noticing the client gone")
        for record in ticks * 3:
            live(record)
        later = Client(live.port)
        _subscribed(live, later)
        for record in ticks[:5]:
            live(record)
        wait_until(lambda: len(later.messages(fx.TELEMETRY)) == 5, 10, "a new client served")
        wait_until(lambda: later.messages(fx.THRESHOLDS), 10, "/thresholds for the newcomer")
        assert live.failed is None
        # what the SDK logs of the client gone ("Broken pipe") is kept off the terminal
        assert any(isinstance(h, fx._SdkLog) for h in logging.getLogger("foxglove").handlers)
        later.close()
    finally:
        live.close()
        live.close()  # idempotent
    live(ticks[0])  # after close: nothing, no error


def test_the_view_in_a_real_session_fast_and_never_failing(forward):
    """Attached to a run through a Session, as the command attaches it: every tick seen,
    the run unaffected, a tick's cost small even with a client subscribed."""
    from seatedwalk_dsl.loader import Loader
    from seatedwalk_dsl.runtime.session import Session

    _, _, run, _, _ = forward
    program, _ = Loader().program(MOTIONS / "move_forward.sw")
    robot = program.robots["musashi_olegs"]
    with Session(robot, "mock") as session:
        live = fx.FoxgloveLive(robot, run, port=0)
        session.attach(live, close=live.close)
        client = Client(live.port)
        try:
            _subscribed(live, client)
            seen: list = []
            session.attach(seen.append)
            started = time.perf_counter()
            result = session.run(session.plan(program, "move_forward", loops=10))
            spent = time.perf_counter() - started
            assert result.faults == [] and result.loops == 10 and len(seen) == result.ticks
            wait_until(lambda: len(client.messages(fx.TELEMETRY)) == result.ticks, 20,
                       "every tick on /telemetry")
            assert live.failed is None
            assert spent / result.ticks < 0.005, spent  # the view's share included
        finally:
            client.close()
    live.close()  # closed with the session already: a second close is nothing


def test_a_port_in_use_is_one_plain_sentence(forward):
    _, _, run, _, _ = forward
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen()
    port = taken.getsockname()[1]
    try:
        with pytest.raises(OSError) as caught:
            fx.FoxgloveLive(builtin(run["robot"]), run, port=port)
    finally:
        taken.close()
    text = str(caught.value)
    assert f"127.0.0.1:{port}" in text and "in use" in text and "\n" not in text
    assert "FoxgloveError" not in text and "Traceback" not in text
    with pytest.raises(ValueError, match="0 to 65535"):
        fx.FoxgloveLive(builtin(run["robot"]), run, port=70000)


# -- the MCAP ---------------------------------------------------------------------------------

def _read_mcap(path) -> tuple[dict, dict, dict]:
    """(topic -> [(log time, decoded)], topic -> (schema name, message encoding), metadata)"""
    out, schemas, decoders = {}, {}, {}
    with open(path, "rb") as handle:
        reader = make_reader(handle)
        for schema, channel, message in reader.iter_messages():
            if channel.id not in decoders:
                decoders[channel.id] = _decoder(schema.name, schema.encoding, schema.data)
                schemas[channel.topic] = (schema.name, channel.message_encoding)
            out.setdefault(channel.topic, []).append(
                (message.log_time, decoders[channel.id](message.data)))
        handle.seek(0)
        metadata = {m.name: m.metadata for m in make_reader(handle).iter_metadata()}
    return out, schemas, metadata


def test_mcap_has_the_live_channels_and_schemas(forward, live_run):
    _, mcap, *_ = forward
    client = live_run[0]
    _, schemas, _ = _read_mcap(mcap)
    live = {c["topic"]: (c["schemaName"], c["encoding"]) for c in client.channels.values()}
    assert schemas == live and set(schemas) == set(fx.TOPICS)
    live_json = {c["topic"]: json.loads(c["schema"]) for c in client.channels.values()
                 if c["encoding"] == "json"}
    with open(mcap, "rb") as handle:
        recorded = {c.topic: json.loads(s.data) for s, c, _ in make_reader(handle).iter_messages()
                    if c.message_encoding == "json"}
    assert recorded == live_json  # the same JSON Schemas, not only their names


def test_mcap_times_are_the_run_s_start_plus_each_tick_s_time(forward):
    _, mcap, run, ticks, _ = forward
    messages, _, _ = _read_mcap(mcap)
    start = datetime.fromisoformat(run["started"]).timestamp()
    samples = messages[fx.TELEMETRY]
    assert [m["tick"] for _, m in samples] == [t["tick"] for t in ticks]
    for (stamp, _), tick in zip(samples, ticks):
        assert stamp == round((start + tick["time"]) * 1e9)
    for stamp, pose in messages[fx.POSE]:  # a message's own stamp is its log time
        assert pose.timestamp.seconds * 10**9 + pose.timestamp.nanos == stamp
    (first_tf,) = messages[fx.TF][0][1].transforms
    assert first_tf.timestamp.seconds == int(start)


def test_mcap_holds_the_robot_pose_path_and_every_tick(forward):
    _, mcap, run, ticks, _ = forward
    robot = builtin(run["robot"])
    messages, _, _ = _read_mcap(mcap)
    assert [m for _, m in messages[fx.TICK_TOPIC]] == ticks
    scenes = messages[fx.SCENE]
    assert len(scenes) == len(ticks)  # 5 Hz ticks: under the scene's rate, every one drawn
    index = 30
    scene = {e.id: e for e in scenes[index][1].entities}
    frames = _frames(robot, ticks[index]["joints"])
    p = scene["l_foot"].spheres[0].pose.position
    assert _close((p.x, p.y, p.z), frames["l_foot"])
    poses = [(m.pose.position.x, _yaw(m.pose.orientation)) for _, m in messages[fx.POSE]]
    assert _close([x for x, _ in poses], [t["pose"]["x"] for t in ticks])
    path = messages[fx.PATH][-1][1].poses
    assert path[-1].position.x == pytest.approx(ticks[-1]["pose"]["x"], abs=fx.PATH_STEP_M)


def test_mcap_transitions_thresholds_and_summary(forward):
    _, mcap, run, ticks, summary = forward
    messages, _, metadata = _read_mcap(mcap)
    exits = [m for _, m in messages[fx.STATE] if m["event"] == "exit"]
    assert [(m["tick"], m["exit"]["to"]) for m in exits] == \
        [(t["tick"], t["exit"]["to"]) for t in ticks if "exit" in t]
    lines = [m.message for _, m in messages[fx.LOG]]
    assert "move_forward loop 1: lean_back -> extend (until)" in lines
    assert lines[-1] == (f"move_forward ended: {summary['loops']} loop, {summary['ticks']} "
                         f"ticks, {summary['duration_s']} s")
    (thresholds,) = [m for _, m in messages[fx.THRESHOLDS]]
    assert [(r["state"], r["threshold"]) for r in thresholds["thresholds"]] == \
        [(s["name"], s["threshold"]) for s in run["states"]["move_forward"]]
    assert metadata["seatedwalk.thresholds"]["move_forward.extend.C"] == "51.3"
    assert json.loads(metadata["seatedwalk.summary"]["loops"]) == summary["loops"]
    assert metadata["seatedwalk.run"]["plan"] == "move_forward"


def test_mcap_fault_is_a_log_at_error_level(forward, tmp_path):
    log, _, run, ticks, summary = forward
    broken = [dict(t) for t in ticks[:20]]
    broken[-1]["fault"] = "F_lfoot: no fresh frame within 0.5 s"
    faulty = tmp_path / "fault.jsonl"
    faulty.write_text("\n".join(json.dumps(line) for line in [
        {"run": run}, *broken, {"summary": {**summary, "faults": [broken[-1]["fault"]]}}]) + "\n")
    messages, _, _ = _read_mcap(write_mcap(faulty, tmp_path / "fault.mcap"))
    errors = [m.message for _, m in messages[fx.LOG] if m.level == ERROR]
    last = broken[-1]
    assert errors[0] == (f"fault in move_forward loop {last['loop']}, {last['state']}: "
                         "F_lfoot: no fresh frame within 0.5 s")
    assert errors[-1].endswith("; faults: F_lfoot: no fresh frame within 0.5 s")  # the end
    assert [m["event"] for _, m in messages[fx.STATE]][-1] == "fault"


def test_mcap_of_a_log_without_start_time_or_known_robot(forward, tmp_path):
    _, _, run, ticks, _ = forward
    log = tmp_path / "old.jsonl"
    header = {k: v for k, v in run.items() if k not in ("started",)}
    header["robot"] = "robots/gone.yaml"
    log.write_text("\n".join(json.dumps(line) for line in [{"run": header}, *ticks[:10]]) + "\n")
    messages, _, _ = _read_mcap(write_mcap(log, tmp_path / "old.mcap"))
    assert [stamp for stamp, _ in messages[fx.TELEMETRY]] == \
        [round(t["time"] * 1e9) for t in ticks[:10]]
    assert [e.id for e in messages[fx.SCENE][0][1].entities] == ["chair"]  # no robot to draw
    assert set(messages[fx.TELEMETRY][0][1]["joints"]) >= {"lK_p", "T_r"}


def test_a_full_disk_leaves_no_truncated_mcap_and_the_earlier_one(forward, tmp_path,
                                                                   monkeypatch):
    log, *_ = forward
    out = tmp_path / "run.mcap"
    out.write_bytes(b"the earlier one")
    written = []

    class Full:
        def __init__(self, handle):
            self.handle, self.used = handle, 0

        def __getattr__(self, name):
            return getattr(self.handle, name)

        def write(self, data):
            if self.used + len(data) > 20_000:
                raise OSError(28, "No space left on device")
            self.used += len(data)
            written.append(len(data))
            return self.handle.write(data)

    real = fx._Guarded.__init__
    monkeypatch.setattr(fx._Guarded, "__init__", lambda self, handle: real(self, Full(handle)))
    with pytest.raises(OSError, match="No space left"):
        write_mcap(log, out)
    assert written and out.read_bytes() == b"the earlier one"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]  # no temp file left


def test_nothing_that_runs_the_robot_or_lints_imports_foxglove():
    import subprocess

    code = ("import sys; import seatedwalk_dsl.runtime.session, seatedwalk_dsl.runtime.engine, "
            "seatedwalk_dsl.runtime.telemetry; from seatedwalk_dsl.commands import main; "
            f"main(['lint', {FORWARD!r}]); "
            "assert 'foxglove' not in sys.modules, 'foxglove imported'; "
            "assert 'seatedwalk_dsl.runtime.foxglove' not in sys.modules")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr


def test_sw_run_foxglove_serves_the_live_run(tmp_path):
    """`sw run --foxglove` as a user runs it: the address on stderr, a client subscribed
    gets every channel while the robot moves, and the run ends as without it."""
    import re
    import subprocess

    err = tmp_path / "err"
    with open(err, "w") as stderr:
        proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "run",
                                 "motions/move_forward.sw", "--realtime", "--rate", "25",
                                 "--foxglove", "127.0.0.1:0", "--log", str(tmp_path / "r.jsonl")],
                                cwd=REPO, stdout=subprocess.DEVNULL, stderr=stderr)
    try:
        port = int(wait_until(lambda: re.search(r"ws://127\.0\.0\.1:(\d+)", err.read_text()),
                              30, "the Foxglove address", proc=proc).group(1))
        client = Client(port)
        try:
            wait_until(lambda: set(fx.TOPICS) <= client.topics(), 10, "every channel advertised")
            client.subscribe_all()
            wait_until(lambda: len(client.messages("/telemetry")) > 5, 20, "live telemetry",
                       proc=proc)
            assert client.messages("/robot/scene") and client.messages("/chair/pose")
        finally:
            client.close()
        assert proc.wait(timeout=60) == 0, err.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
