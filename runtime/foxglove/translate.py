"""The `Translator`: a run's records (the engine's ticks, or the JSON Lines log's lines) as
Foxglove messages, for either sink: `/telemetry`, the `/state` events and `/log` lines, the
chair's pose and path, `/tf`, the 3D scene (`scene.Scene` draws it) and the thresholds."""

from __future__ import annotations

import math

from ..telemetry import state_of
from .scene import Scene
from .schemas import CHAIR, WORLD, _num, _safe, telemetry_schema

PATH_STEP_M, PATH_TURN_DEG = 0.01, 1.0  # a pose joins the path when it moved this far
PATH_MAX = 1000


class Translator:
    """A run's records as Foxglove messages: the robot (`robot`, a RobotDescription, or
    None: no robot drawn) and the log's first line (`header`). It keeps what a record
    means only beside the ones before it: the path, the state last entered."""

    def __init__(self, robot, header: dict):
        from foxglove import messages

        self.m = messages
        self.robot, self.header = robot, dict(header or {})
        self.plan = str(self.header.get("plan") or "seatedwalk")
        self.drawing = Scene(messages, robot)
        self.seat_height = self.drawing.seat_height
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
        key = state_of(record)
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

    def scene(self, record: dict, stamp: int):
        """The robot at the record's commanded posture and the chair, in frame `chair`."""
        return self.drawing.update(record, self._stamp(stamp))
