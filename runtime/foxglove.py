"""The run in Foxglove, live (`FoxgloveLive`, a WebSocket server) and after it (`write_mcap`,
an MCAP file), with the same channels and schemas, so a recording looks like the live run.

One `Translator` turns a log's records (the engine's ticks, or the JSON Lines log's lines)
into Foxglove messages; both sinks publish what it makes through the same `_Channels`.
Topics (docs/foxglove.md says it for users):

- `/robot/scene`, `foxglove.SceneUpdate`: the robot drawn from the description's forward
  kinematics (`seatedwalk_dsl.kinematics`) at the tick's commanded posture, one entity per
  link (its id the link's name: a line from its parent's joint, a sphere at its own), one
  per named point (`point/lfoot`, ..., `point/com`), and `chair`: the seat, its post and
  its footprint, a disc of the description's `chair.radius_m`; all in frame `chair`.
- `/tf`, `foxglove.FrameTransforms`: `world` (the run's frame, on the floor) -> `chair`
  (the seat's frame of the kinematics: x forward, y left, z up, origin at the seat's
  centre) from the tick's `pose`, the seat its height above the floor; none without a pose.
- `/chair/pose`, `foxglove.PoseInFrame`: the chair's pose in `world`, on the floor.
- `/chair/path`, `foxglove.PosesInFrame`: the path so far in `world`, a pose kept each
  `PATH_STEP_M` or `PATH_TURN_DEG`, at most `PATH_MAX` (thinned by half beyond that).
- `/telemetry`, JSON (`seatedwalk.Telemetry`): each tick, plottable: time, tick, item,
  motion, state, loop, u, s, C, joints, sensors, balancer, pose, fault (health on
  hardware). Joint and sensor names are keys with every character but letters, digits and
  `_` as `_` (`lK-p` is `joints.lK_p`): Foxglove's message paths allow no others.
- `/seatedwalk/tick`, JSON (`seatedwalk.Tick`, `telemetry.TICK_SCHEMA`): the record as
  logged, names unchanged, as before for whatever reads it.
- `/state`, JSON (`seatedwalk.State`): on each state entered (`event: enter`), each exit
  taken (`exit`, with the record's `exit` object) and a fault (`fault`).
- `/log`, `foxglove.Log`: the same as lines: "move_forward loop 1: lean_back -> extend
  (until)", a fault at error level; in the MCAP also the run's end (its summary).
- `/thresholds`, JSON (`seatedwalk.Thresholds`): the log's first line's `states`, one row
  per state with a condition, its parameter name `MOTION.STATE.C`. Live, the same values
  are the server's parameters (`MOTION.STATE.C`, the threshold in the sensor's unit, and
  `MOTION.STATE.condition`, e.g. `F_foot <= C (N)`): read-only, a set request is answered
  with the values unchanged. An MCAP has no parameters: there they are this channel's one
  message, at the start, and the metadata record `seatedwalk.thresholds`.

Timestamps (log times and the messages' own stamps): live, the wall clock when the tick is
published; in the MCAP the run's `started` (the first line's, UTC) plus the tick's `time`
(0 plus `time` in a log without `started`).

This module alone imports `foxglove` (the foxglove-sdk package), and nothing imports this
module but lazily, where a live view or an MCAP is asked for: the engine, `sw lint` and the
benchmarks never load it.
"""

from __future__ import annotations

import errno
import json
import logging
import math
import os
import time
from collections import deque
from datetime import datetime, timezone
from pathlib import Path

from seatedwalk_dsl import kinematics

from .telemetry import TICK_SCHEMA, TICK_TOPIC, read_log

SCENE = "/robot/scene"
TF = "/tf"
POSE = "/chair/pose"
PATH = "/chair/path"
TELEMETRY = "/telemetry"
STATE = "/state"
LOG = "/log"
THRESHOLDS = "/thresholds"
TOPICS = (SCENE, TF, POSE, PATH, TELEMETRY, TICK_TOPIC, STATE, LOG, THRESHOLDS)

WORLD, CHAIR = "world", "chair"
SCENE_HZ = 30.0  # the scene, /tf and the path at most this often (on the sink's clock)
PATH_STEP_M, PATH_TURN_DEG = 0.01, 1.0  # a pose joins the path when it moved this far
PATH_MAX = 1000
BACKLOG = 4096  # messages the server queues per client before it drops that client's oldest

# Drawing only (the description has no seat): the seat cushion, its post, line widths.
SEAT_DIAMETER, SEAT_THICKNESS, POST_DIAMETER = 0.40, 0.03, 0.05
LINK_WIDTH, JOINT_DIAMETER, POINT_DIAMETER, COM_DIAMETER = 0.03, 0.045, 0.03, 0.06
SOLE_BELOW_PADS = 0.01  # the floor below the foot pads' centres (kinematics.PAD_Z)
GREY, LEFT, RIGHT = (0.72, 0.72, 0.76, 1.0), (0.25, 0.55, 0.95, 1.0), (0.95, 0.40, 0.30, 1.0)
JOINT, POINT, COM = (0.15, 0.15, 0.18, 1.0), (0.95, 0.85, 0.2, 1.0), (1.0, 0.55, 0.0, 1.0)
SEAT, FOOTPRINT = (0.30, 0.30, 0.32, 0.85), (0.20, 0.65, 0.35, 0.18)


def _safe(name: str) -> str:
    """A key Foxglove's message paths can name: letters, digits and `_`."""
    return "".join(c if c.isascii() and (c.isalnum() or c == "_") else "_" for c in name) or "_"


def _num(value):
    """A number for JSON: None for a missing or non-finite one."""
    if value is None or isinstance(value, bool):
        return value
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _finite(value):
    """`value` with every NaN or infinite number in it as None (JSON has neither)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value


def _json(message: dict) -> bytes:
    """Compact JSON; a message with a NaN (a sensor not read) is cleaned first, only then
    (a tick must stay cheap)."""
    try:
        return json.dumps(message, separators=(",", ":"), allow_nan=False).encode()
    except ValueError:
        return json.dumps(_finite(message), separators=(",", ":"), allow_nan=False).encode()


def _schema(title: str, properties: dict, **more) -> dict:
    return {"title": title, "type": "object", "properties": properties, **more}


# One type per field, never ["number", "null"]: Foxglove reads a JSON Schema's fields for
# its message paths and panels, and a list of types is not one it reads.
NUMBER = {"type": "number", "description": "null when missing (not read, not known)"}
STRING = {"type": "string"}
INTEGER = {"type": "integer"}
EXIT = {"type": "object", "description": "the exit that fired (the log's `exit`)",
        "properties": {"by": STRING, "index": INTEGER, "to": STRING, "dwell": INTEGER}}
STATE_SCHEMA = _schema("seatedwalk.State", {
    "time": {"type": "number", "description": "s since the run began, on its clock"},
    "tick": INTEGER, "item": INTEGER, "motion": STRING, "state": STRING, "loop": INTEGER,
    "event": {"type": "string", "enum": ["enter", "exit", "fault"]},
    "exit": EXIT, "fault": STRING, "text": STRING})
THRESHOLDS_SCHEMA = _schema("seatedwalk.Thresholds", {
    "plan": STRING, "robot": STRING,
    "thresholds": {"type": "array", "items": _schema("seatedwalk.Threshold", {
        "parameter": STRING, "motion": STRING, "state": STRING, "sensor": STRING,
        "op": STRING, "threshold": NUMBER, "unit": STRING, "u_unit": STRING})}})


def telemetry_schema(joints, sensors, angle_unit: str) -> dict:
    """The JSON Schema of `/telemetry` for these joints and sensors (their keys `_safe`)."""
    def names(items, what):
        return {"type": "object", "additionalProperties": NUMBER, "properties": {
            _safe(n): {"type": "number", "description": f"{n}, {what}"} for n in items}}

    return _schema("seatedwalk.Telemetry", {
        "time": {"type": "number", "description": "s since the run began, on its clock"},
        "tick": INTEGER, "item": INTEGER, "motion": STRING, "state": STRING, "loop": INTEGER,
        "u": NUMBER, "s": NUMBER, "C": NUMBER,
        "joints": names(joints, f"commanded, {angle_unit}"),
        "sensors": names(sensors, "measured (null: not read)"),
        "balancer": {"type": "object", "description": "null while the balancer is off",
                     "properties": {"d": NUMBER, "D": NUMBER, "out": NUMBER}},
        "pose": {"type": "object", "description": "the chair in the run's frame (m, m, deg)",
                 "properties": {"x": NUMBER, "y": NUMBER, "yaw_deg": NUMBER}},
        "fault": {"type": "string", "description": "null, or the fault found on this tick"},
        "health": {"type": "object", "additionalProperties": NUMBER},
    })


def robot_of(run: dict):
    """The robot description a log's first line names (a built-in name, or a path as the
    command showed it), or None when it cannot be read."""
    from seatedwalk_dsl import robot as robots

    name = str(run.get("robot") or "")
    try:
        if name in robots.BUILTIN:
            return robots.builtin(name)
        return robots.load(Path(name)) if name else None
    except (OSError, robots.RobotError):
        return None


def _epoch_ns(started) -> int:
    """The run's start as ns since the Unix epoch, from the first line's `started`; 0 when
    the log has none (times are then the run's own, from 0)."""
    if not isinstance(started, str):
        return 0
    try:
        when = datetime.fromisoformat(started.replace("Z", "+00:00"))
    except ValueError:
        return 0
    if when.tzinfo is None:
        when = when.replace(tzinfo=timezone.utc)
    delta = when - datetime(1970, 1, 1, tzinfo=timezone.utc)
    return (delta.days * 86400 + delta.seconds) * 1_000_000_000 + delta.microseconds * 1000


class Translator:
    """A run's records as Foxglove messages: the robot (`robot`, a RobotDescription, or
    None: no robot drawn) and the log's first line (`header`). It keeps what a record
    means only beside the ones before it: the path, the state last entered."""

    def __init__(self, robot, header: dict):
        from foxglove import messages

        self.m = messages
        self.robot, self.header = robot, dict(header or {})
        self.plan = str(self.header.get("plan") or "seatedwalk")
        self._model = None
        if robot is not None:
            try:
                self._model = kinematics.Model(robot)
            except kinematics.KinematicsError:
                self._model = None  # a robot without a body: the chair alone
        self.radius = float(robot.chair.radius_m) if robot is not None else None
        self.seat_height = self._seat_height()
        self._drawing()
        self._keys: dict[str, str] = {}
        self._path: list[tuple[float, float, float]] = []
        self._poses: list = []  # their messages, made when first sent
        self.path_changed = False
        self._last: tuple | None = None
        self._last_record: dict | None = None
        self._exited = False
        self.thresholds, self.parameters = self._thresholds()

    # -- what the header says --------------------------------------------------------------

    def _thresholds(self) -> tuple[dict, dict]:
        rows, parameters = [], {}
        states = self.header.get("states") or {}
        for motion, items in (states.items() if isinstance(states, dict) else ()):
            for state in items or ():
                if not isinstance(state, dict) or "sensor" not in state:
                    continue  # a state that compares nothing
                key = f"{motion}.{state.get('name')}"
                rows.append({"parameter": f"{key}.C", "motion": motion,
                             "state": state.get("name"), "sensor": state.get("sensor"),
                             "op": state.get("op"), "threshold": _num(state.get("threshold")),
                             "unit": state.get("unit"), "u_unit": state.get("u_unit")})
                parameters[f"{key}.C"] = _num(state.get("threshold"))
                parameters[f"{key}.condition"] = \
                    f"{state.get('sensor')} {state.get('op')} C ({state.get('unit')})"
        return ({"plan": self.plan, "robot": str(self.header.get("robot") or ""),
                 "thresholds": rows}, parameters)

    def telemetry_schema(self, first: dict | None = None) -> dict:
        if self.robot is not None:
            joints, sensors = list(self.robot.joints), list(self.robot.sensors)
            unit = self.robot.angle_unit
        else:
            joints = list((first or {}).get("joints") or ())
            sensors = list((first or {}).get("sensors") or ())
            unit = "the robot's angle unit"
        return telemetry_schema(joints, sensors, unit)

    # -- per tick ------------------------------------------------------------------------

    def _key(self, name: str) -> str:
        key = self._keys.get(name)
        if key is None:
            key = self._keys[name] = _safe(name)
        return key

    def telemetry(self, record: dict) -> dict:
        """The `/telemetry` message (NaN left for `_json` to clean)."""
        keys = self._keys
        key = self._key
        bal = record.get("balancer")
        pose = record.get("pose")
        out = {
            "time": record.get("time"), "tick": record.get("tick"),
            "item": record.get("item"), "motion": record.get("motion"),
            "state": record.get("state"), "loop": record.get("loop"),
            "u": record.get("u"), "s": record.get("s"), "C": record.get("C"),
            "joints": {keys.get(k) or key(k): v for k, v in (record.get("joints") or {}).items()},
            "sensors": {keys.get(k) or key(k): v
                        for k, v in (record.get("sensors") or {}).items()},
            "balancer": None if not bal else {k: bal.get(k) for k in ("d", "D", "out")},
            "pose": None if not pose else {k: pose.get(k) for k in ("x", "y", "yaw_deg")},
            "fault": record.get("fault"),
        }
        if record.get("health"):
            out["health"] = {key(k): v for k, v in record["health"].items()}
        return out

    def events(self, record: dict) -> list[tuple[dict, object]]:
        """(the `/state` message, the `/log` message or None) for what this record changed:
        a state entered, an exit taken, a fault."""
        m = self.m
        motion, state, loop = record.get("motion"), record.get("state"), record.get("loop")
        key = (record.get("item"), motion, state, loop)
        base = {"time": _num(record.get("time")), "tick": record.get("tick"),
                "item": record.get("item"), "motion": motion, "state": state, "loop": loop}
        out = []
        if key != self._last:
            before = self._last_record
            if before is not None and before.get("motion") == motion:
                text = f"{motion} loop {loop}: {before.get('state')} -> {state}"
            else:
                text = f"{motion} loop {loop}: {state}"
            # after an exit its own line said where it led
            out.append(({**base, "event": "enter", "text": text},
                        None if self._exited else (m.LogLevel.Info, text)))
        exit_ = record.get("exit")
        if isinstance(exit_, dict):
            text = f"{motion} loop {loop}: {state} -> {exit_.get('to')} ({exit_.get('by')})"
            out.append(({**base, "event": "exit", "exit": exit_, "text": text},
                        (m.LogLevel.Info, text)))
        if record.get("fault"):
            text = f"fault in {motion} loop {loop}, {state}: {record['fault']}"
            out.append(({**base, "event": "fault", "fault": str(record["fault"]), "text": text},
                        (m.LogLevel.Error, text)))
        self._last, self._last_record = key, record
        self._exited = isinstance(exit_, dict)
        return out

    def log(self, level, text: str, stamp: int):
        return self.m.Log(timestamp=self._stamp(stamp), level=level, message=text,
                          name=self.plan)

    def follow(self, pose: dict) -> None:
        """The pose joins the path if the chair moved far enough since the last one kept."""
        x, y, yaw = _num(pose.get("x")), _num(pose.get("y")), _num(pose.get("yaw_deg"))
        if x is None or y is None or yaw is None:
            return
        if self._path:
            px, py, pyaw = self._path[-1]
            if math.hypot(x - px, y - py) < PATH_STEP_M and abs(yaw - pyaw) < PATH_TURN_DEG:
                return
        self._path.append((x, y, yaw))
        self._poses.append(None)
        if len(self._path) > PATH_MAX:  # thinned by half, the first and the latest kept
            self._path = self._path[:-1:2] + self._path[-1:]
            self._poses = self._poses[:-1:2] + self._poses[-1:]
        self.path_changed = True

    # -- messages ------------------------------------------------------------------------

    @staticmethod
    def _ns(stamp: int) -> tuple[int, int]:
        return stamp // 1_000_000_000, stamp % 1_000_000_000

    def _stamp(self, stamp: int):
        sec, nsec = self._ns(stamp)
        return self.m.Timestamp(sec=sec, nsec=nsec)

    def _floor_pose(self, x: float, y: float, yaw_deg: float, z: float = 0.0):
        m = self.m
        half = math.radians(yaw_deg) / 2
        return m.Pose(position=m.Vector3(x=x, y=y, z=z),
                      orientation=m.Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)))

    def chair_pose(self, pose: dict, stamp: int):
        x, y, yaw = (_num(pose.get(k)) for k in ("x", "y", "yaw_deg"))
        if x is None or y is None or yaw is None:
            return None
        return self.m.PoseInFrame(timestamp=self._stamp(stamp), frame_id=WORLD,
                                  pose=self._floor_pose(x, y, yaw))

    def transforms(self, pose: dict, stamp: int):
        m = self.m
        x, y, yaw = (_num(pose.get(k)) for k in ("x", "y", "yaw_deg"))
        if x is None or y is None or yaw is None:
            return None
        half = math.radians(yaw) / 2
        return m.FrameTransforms(transforms=[m.FrameTransform(
            timestamp=self._stamp(stamp), parent_frame_id=WORLD, child_frame_id=CHAIR,
            translation=m.Vector3(x=x, y=y, z=self.seat_height),
            rotation=m.Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)))])

    def path(self, stamp: int):
        self.path_changed = False
        poses = self._poses
        for i, pose in enumerate(poses):  # each pose made once, when it first goes out
            if pose is None:
                poses[i] = self._floor_pose(*self._path[i])
        return self.m.PosesInFrame(timestamp=self._stamp(stamp), frame_id=WORLD, poses=poses)

    def _seat_height(self) -> float:
        """The seat above the floor: the soles' depth below it at the seated posture."""
        if self._model is None:
            return 0.0
        seated = {name: joint.default for name, joint in self.robot.joints.items()}
        frames = self._model.frames(self._model.vector(seated))
        lowest = min(p[2] for _, p in frames)
        return -(lowest + kinematics.PAD_Z - SOLE_BELOW_PADS)

    def points(self, joints: dict) -> tuple[list, list]:
        """(each link's (origin, parent's origin), each named point's (position, its link's
        origin or None for the centre of mass)) at the commanded posture, seat frame."""
        model = self._model
        frames = model.frames(model.vector(joints))
        links = [(p, frames[k.parent][1] if k.parent >= 0 else (0.0, 0.0, 0.0))
                 for k, (_, p) in zip(model.links, frames)]
        named = []
        for name, point in model.points.items():
            total, acc = 0.0, [0.0, 0.0, 0.0]
            for index, at, weight in model.weights(name):
                (c0, c1, c2), p = frames[index]
                for i in range(3):
                    acc[i] += weight * (p[i] + c0[i] * at[0] + c1[i] * at[1] + c2[i] * at[2])
                total += weight
            where = tuple(a / total for a in acc)
            named.append((name, where, None if point.link == "com"
                          else frames[model.lindex[point.link]][1]))
        return links, named

    def _color(self, c):
        color = self._colors.get(c)
        if color is None:
            color = self._colors[c] = self.m.Color(r=c[0], g=c[1], b=c[2], a=c[3])
        return color

    def _at(self, p):
        m = self.m
        return m.Pose(position=m.Vector3(x=p[0], y=p[1], z=p[2]), orientation=self._upright)

    def scene(self, record: dict, stamp: int):
        """The robot at the record's commanded posture and the chair, in frame `chair`."""
        m = self.m
        when = self._stamp(stamp)
        color, at, sizes = self._color, self._at, self._sizes
        line_type, origin = m.LinePrimitiveLineType.LineStrip, self._origin

        def sphere(p, size, c):
            return m.SpherePrimitive(pose=at(p), size=sizes[size], color=color(c))

        def line(a, b, c):
            return m.LinePrimitive(type=line_type, pose=origin, thickness=LINK_WIDTH,
                                   scale_invariant=False, color=color(c),
                                   points=[m.Point3(x=a[0], y=a[1], z=a[2]),
                                           m.Point3(x=b[0], y=b[1], z=b[2])])

        def entity(name, **parts):
            return m.SceneEntity(timestamp=when, frame_id=CHAIR, id=name, frame_locked=True,
                                 **parts)

        entities = [entity("chair", cylinders=self._chair)]
        joints = record.get("joints")
        if self._model is not None and joints:
            try:
                links, named = self.points(joints)
            except (KeyError, TypeError, ValueError):
                links, named = [], []  # a record without every joint: no posture to draw
            for link, (p, parent) in zip(self._model.links, links):
                c = LEFT if link.name.startswith("l_") else \
                    RIGHT if link.name.startswith("r_") else GREY
                lines = [line(parent, p, c)] if math.dist(p, parent) > 1e-6 else []
                entities.append(entity(link.name, lines=lines,
                                       spheres=[sphere(p, JOINT_DIAMETER, JOINT)]))
            for name, p, base in named:
                if base is None:
                    entities.append(entity(f"point/{name}",
                                           spheres=[sphere(p, COM_DIAMETER, COM)]))
                else:
                    entities.append(entity(f"point/{name}", lines=[line(base, p, POINT)],
                                           spheres=[sphere(p, POINT_DIAMETER, POINT)]))
        return m.SceneUpdate(entities=entities)

    def _drawing(self) -> None:
        """What every scene shares: colours, sizes, the chair's primitives."""
        m = self.m
        self._colors: dict = {}
        self._upright = m.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)
        self._origin = self._at((0.0, 0.0, 0.0))
        self._sizes = {d: m.Vector3(x=d, y=d, z=d)
                       for d in (JOINT_DIAMETER, POINT_DIAMETER, COM_DIAMETER)}
        h, color = self.seat_height, self._color
        parts = [m.CylinderPrimitive(
            pose=self._at((0.0, 0.0, -SEAT_THICKNESS / 2)), color=color(SEAT),
            size=m.Vector3(x=SEAT_DIAMETER, y=SEAT_DIAMETER, z=SEAT_THICKNESS))]
        if h > SEAT_THICKNESS:
            parts.append(m.CylinderPrimitive(
                pose=self._at((0.0, 0.0, -(h + SEAT_THICKNESS) / 2)), color=color(SEAT),
                size=m.Vector3(x=POST_DIAMETER, y=POST_DIAMETER, z=h - SEAT_THICKNESS)))
        if self.radius:
            parts.append(m.CylinderPrimitive(
                pose=self._at((0.0, 0.0, -h + 0.005)), color=color(FOOTPRINT),
                size=m.Vector3(x=2 * self.radius, y=2 * self.radius, z=0.01)))
        self._chair = parts


class _Channels:
    """Every topic's channel on one context, and what a tick publishes on them: each tick
    `/telemetry`, `/seatedwalk/tick` and `/chair/pose`; `/state` and `/log` on every event;
    the scene, `/tf` and the path at most `SCENE_HZ` times a second of the sink's clock
    (`clock_s`; the first tick always), and the last tick's with `flush`. A channel no sink
    subscribes to is skipped before its message is made."""

    def __init__(self, context, translator: Translator, first: dict | None = None,
                 scene_hz: float = SCENE_HZ):
        import foxglove
        from foxglove import channels

        def json_channel(topic, schema, **more):
            return foxglove.Channel(topic, schema=foxglove.Schema(
                name=schema["title"], encoding="jsonschema", data=json.dumps(schema).encode()),
                message_encoding="json", context=context, **more)

        self.t = translator
        self.scene = channels.SceneUpdateChannel(SCENE, context=context)
        self.tf = channels.FrameTransformsChannel(TF, context=context)
        self.pose = channels.PoseInFrameChannel(POSE, context=context)
        self.path = channels.PosesInFrameChannel(PATH, context=context)
        self.telemetry = json_channel(TELEMETRY, translator.telemetry_schema(first))
        self.tick = json_channel(TICK_TOPIC, {"title": "seatedwalk.Tick", **TICK_SCHEMA},
                                 metadata={"plan": translator.plan})
        self.state = json_channel(STATE, STATE_SCHEMA)
        self.log = channels.LogChannel(LOG, context=context)
        self.thresholds = json_channel(THRESHOLDS, THRESHOLDS_SCHEMA)
        self._all = (self.scene, self.tf, self.pose, self.path, self.telemetry, self.tick,
                     self.state, self.log, self.thresholds)
        self._period = 1.0 / scene_hz
        self._drawn = -math.inf
        self._pending: dict | None = None

    def publish_thresholds(self, stamp: int) -> None:
        if self.thresholds.has_sinks():
            self.thresholds.log(_json(self.t.thresholds), log_time=stamp)

    def publish(self, record: dict, stamp: int, clock_s: float) -> None:
        t = self.t
        if self.telemetry.has_sinks():
            self.telemetry.log(_json(t.telemetry(record)), log_time=stamp)
        if self.tick.has_sinks():
            self.tick.log(_json(record), log_time=stamp)
        pose = record.get("pose")
        if pose:
            t.follow(pose)
            if self.pose.has_sinks():
                message = t.chair_pose(pose, stamp)
                if message is not None:
                    self.pose.log(message, log_time=stamp)
        events = t.events(record)
        for state, line in events:
            if self.state.has_sinks():
                self.state.log(_json(state), log_time=stamp)
            if line is not None and self.log.has_sinks():
                self.log.log(t.log(line[0], line[1], stamp), log_time=stamp)
        if clock_s - self._drawn >= self._period:
            self._draw(record, stamp)
            self._drawn = clock_s
        else:
            self._pending = record

    def flush(self, stamp: int) -> None:
        """The last tick's scene, if the rate held it back."""
        if self._pending is not None:
            self._draw(self._pending, stamp)

    def _draw(self, record: dict, stamp: int) -> None:
        self._pending = None
        t = self.t
        if self.scene.has_sinks():
            self.scene.log(t.scene(record, stamp), log_time=stamp)
        pose = record.get("pose")
        if pose and self.tf.has_sinks():
            message = t.transforms(pose, stamp)
            if message is not None:
                self.tf.log(message, log_time=stamp)
        if t.path_changed and self.path.has_sinks():
            self.path.log(t.path(stamp), log_time=stamp)

    def note(self, level, text: str, stamp: int) -> None:
        if self.log.has_sinks():
            self.log.log(self.t.log(level, text, stamp), log_time=stamp)

    def close(self) -> None:
        for channel in self._all:
            try:
                channel.close()
            except Exception:
                pass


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


class _Guarded:
    """The file the MCAP writer writes to. The writer only logs a write error (on stderr,
    once per message after it) and goes on: here the first error is kept, and from then on
    nothing is written and nothing fails, so that `write_mcap` stops and raises it; a full
    disk never passes for a whole file."""

    def __init__(self, handle):
        self.handle = handle
        self.error: OSError | None = None
        self._at = 0  # where the writer thinks it is, once the file is given up

    def _failed(self, err: OSError) -> None:
        if self.error is None:
            self.error = err

    def write(self, data) -> int:
        if self.error is None:
            try:
                self.handle.write(data)
            except OSError as err:
                self._failed(err)
        self._at += len(data)
        return len(data)

    def seek(self, offset: int, whence: int = os.SEEK_SET) -> int:
        if self.error is None:
            try:
                self._at = self.handle.seek(offset, whence)
                return self._at
            except OSError as err:
                self._failed(err)
        self._at = offset if whence == os.SEEK_SET else self._at + offset
        return self._at

    def tell(self) -> int:
        return self.seek(0, os.SEEK_CUR)

    def flush(self) -> None:
        if self.error is None:
            try:
                self.handle.flush()
            except OSError as err:
                self._failed(err)


def write_mcap(log: Path, out: Path) -> Path:
    """The run in the JSON Lines `log` as the MCAP file `out`, on the channels of the live
    view (the module's docstring), its times the run's start plus each tick's `time`.

    Written to `.<out's name>.tmp` beside `out` and renamed over it when complete and
    synced: a full disk (any write error) leaves no truncated MCAP behind, an earlier `out`
    stays as it was, the error is raised (the JSON Lines log stays the record of truth)."""
    import foxglove

    run, ticks, summary = read_log(log)
    _sdk_log()  # what the writer would log goes to the error raised, not the terminal
    epoch = _epoch_ns(run.get("started"))
    translator = Translator(robot_of(run), run)
    out = Path(out)
    tmp = out.with_name(f".{out.name}.tmp")

    def stamp(record) -> int:
        return epoch + int(round(float(record.get("time") or 0.0) * 1e9))

    try:
        with open(tmp, "wb") as handle:
            guarded = _Guarded(handle)
            context = foxglove.Context()
            writer = foxglove.open_mcap(guarded, context=context)
            channels = None
            try:
                channels = _Channels(context, translator, ticks[0] if ticks else None)
                start = stamp(ticks[0]) if ticks else epoch
                channels.publish_thresholds(start)
                for record in ticks:
                    if guarded.error is not None:
                        break  # the disk is full: nothing more can reach the file
                    when = stamp(record)
                    channels.publish(record, when, when / 1e9)
                last = stamp(ticks[-1]) if ticks else start
                channels.flush(last)
                if summary is not None:
                    channels.note(translator.m.LogLevel.Error if summary.get("faults")
                                  else translator.m.LogLevel.Info, _ended(run, summary), last)
                _metadata(writer, run, summary, translator)
            finally:
                if channels is not None:
                    channels.close()
                writer.close()
            if guarded.error is not None:
                raise guarded.error
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out


def _ended(run: dict, summary: dict) -> str:
    if "teaching" in summary:
        return f"teaching ended: {summary['teaching'].get('status')}"
    loops, ticks = summary.get("loops"), summary.get("ticks")
    text = (f"{summary.get('motion', run.get('plan'))} ended: {loops} "
            f"loop{'' if loops == 1 else 's'}, {ticks} ticks, {summary.get('duration_s')} s")
    faults = summary.get("faults") or []
    return text + (f"; faults: {'; '.join(map(str, faults))}" if faults else "")


def _metadata(writer, run: dict, summary: dict | None, translator: Translator) -> None:
    """What an MCAP has instead of parameters: metadata records of string values."""
    def text(value):
        return value if isinstance(value, str) else json.dumps(value)

    writer.write_metadata("seatedwalk.run", {k: text(v) for k, v in run.items()})
    writer.write_metadata("seatedwalk.thresholds", {
        k: text(v) for k, v in translator.parameters.items() if v is not None})
    if summary is not None:
        writer.write_metadata("seatedwalk.summary", {k: text(v) for k, v in summary.items()})
