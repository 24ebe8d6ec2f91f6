"""A telemetry log as a ROS 2 bag (`sw run --ros2`): ROS 2 message types, CDR-encoded, in
a rosbag2 folder (`metadata.yaml` + one MCAP file) that `ros2 bag`, rosbags, PlotJuggler
and Foxglove read.

Made from the JSON Lines log after the run, like the Foxglove MCAP, so the log stays the
record of truth. Topics (ROS 2 Humble types), one message per tick unless said:

- `/run`, std_msgs/msg/String: the log's first line (`run`) as JSON, once, at the start.
- `/joint_states`, sensor_msgs/msg/JointState: every joint's commanded angle in rad (the
  log has them in the robot's angle unit: converted); no velocity, no effort.
- `/chair/pose`, geometry_msgs/msg/PoseStamped: the chair's pose in frame `odom` (the
  run's frame, whose origin is the start, as REP 105's odom), z 0, the yaw as a quaternion
  about z; none on a tick without a pose (hardware without odometry).
- `/sensors/<name>`, std_msgs/msg/Float64: each measured sensor in its unit in the robot
  description (N, raw); NaN where it could not be read. A character a ROS name does not
  allow becomes `_`.
- `/state`, std_msgs/msg/String: `MOTION/STATE loop N` (`p_init`, loop 0, on the way to
  the initial posture).
- `/balancer/d`, `/balancer/D`, `/balancer/out`, std_msgs/msg/Float64: the imbalance
  (raw), its sum (raw·ticks), the T-r command (rad); none while the balancer is off.
- `/fault`, std_msgs/msg/String: the fault, on the tick it was found.
- `/summary`, std_msgs/msg/String: the log's last line (`summary`) as JSON, at the last
  tick; none when the run ended abruptly.

Stamps (each header's, and the bag's receive times) are the run's start (the header's
`started`, UTC) plus the tick's `time`, so the bag lines up with other ROS data of the same
run; on the simulated clock the ticks are spaced by the control period, not the wall clock.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import tempfile
from datetime import datetime, timezone
from pathlib import Path

from seatedwalk_dsl import units
from seatedwalk_dsl.paths import OutputError, check_folder

from .telemetry import read_log

FRAME = "odom"
MISSING = "--ros2 needs the rosbags library: pip install 'seatedwalk_dsl[ros2]'"


class Ros2Unavailable(RuntimeError):
    """rosbags is not installed."""


def require_rosbags() -> None:
    """Raise `Ros2Unavailable` (its message says what to install) without rosbags."""
    try:
        import rosbags.rosbag2  # noqa: F401
    except ImportError:
        raise Ros2Unavailable(MISSING) from None


def check_bag_folder(out: Path) -> Path:
    """Raise `OutputError` unless `out` can become the bag: new, an empty folder, or a bag
    an earlier run wrote (replaced whole). Nothing is written."""
    out = Path(out)
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        raise OutputError(f"{out}: is not a folder; the ROS 2 bag is a folder (metadata.yaml "
                          "and an MCAP file): move it away or give --log another name")
    if out.is_dir() and any(out.iterdir()) and not _is_bag(out):
        raise OutputError(f"{out}: is a folder that is not a ROS 2 bag; not replacing it: "
                          "move it away or give --log another name")
    check_folder(out.parent, "ROS 2 bag")
    return out


def _is_bag(folder: Path) -> bool:
    """A rosbag2 folder as this module writes it: metadata.yaml and MCAP files, no more."""
    entries = list(folder.iterdir())
    names = {e.name for e in entries}
    if "metadata.yaml" not in names or any(
            e.is_symlink() or not e.is_file() or
            (e.name != "metadata.yaml" and e.suffix != ".mcap") for e in entries):
        return False
    try:
        return "rosbag2_bagfile_information" in (folder / "metadata.yaml").read_text("utf-8")
    except (OSError, UnicodeDecodeError):
        return False


def write_rosbag(log: Path, out: Path, angle_unit: str | None = None) -> Path:
    """The run in `log` as the rosbag2 folder `out` (its MCAP is `<out's name>.mcap`).

    `angle_unit` is the robot's (`deg` or `rad`); without it, the unit of the log's
    angle-driven states' `u`. Written in a hidden folder beside `out` and moved into place
    when complete: a full disk leaves no half bag, an earlier bag stays until then."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    out = check_bag_folder(out)
    run, ticks, summary = read_log(log)
    unit = angle_unit or _angle_unit(run)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        bag = staging / out.name
        with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
            _Topics(writer, get_typestore(Stores.ROS2_HUMBLE)).write(run, ticks, summary, unit)
        for path in bag.iterdir():
            _sync(path)
        if out.exists():
            out.rename(staging / "replaced")
        bag.rename(out)
        _sync(out.parent)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return out


def write_ros2_mcap(log: Path, out: Path, angle_unit: str | None = None) -> Path:
    """The run in `log` as one MCAP file `out` in ROS 2 types (the bag's own, without its
    folder: `ros2 bag info`, rosbags' AnyReader and Foxglove read it). Moved into place
    when complete."""
    out = Path(out)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        bag = write_rosbag(log, staging / "bag", angle_unit)
        os.replace(bag / "bag.mcap", out)
        _sync(out.parent)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return out


def _angle_unit(run: dict) -> str:
    found = {s.get("u_unit") for states in run.get("states", {}).values() for s in states}
    angles = found & {"deg", "rad"}
    if len(angles) != 1:
        raise ValueError("the log does not say its joints' angle unit (deg or rad)")
    return angles.pop()


def _sync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def topic_name(sensor: str) -> str:
    """`/sensors/<name>` with the characters a ROS name does not allow as `_`."""
    name = re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9_]", "_", sensor)).strip("_") or "unnamed"
    return f"/sensors/{'s' + name if name[0].isdigit() else name}"


class _Topics:
    """The bag's connections, made as their first message comes, and its messages."""

    def __init__(self, writer, store):
        self.writer, self.store = writer, store
        self.types = store.types
        self.connections: dict[str, object] = {}

    def put(self, topic: str, msgtype: str, stamp_ns: int, message) -> None:
        if topic not in self.connections:
            self.connections[topic] = self.writer.add_connection(topic, msgtype,
                                                                 typestore=self.store)
        self.writer.write(self.connections[topic], stamp_ns,
                          self.store.serialize_cdr(message, msgtype))

    def text(self, topic: str, stamp_ns: int, text: str) -> None:
        self.put(topic, "std_msgs/msg/String", stamp_ns, self.types["std_msgs/msg/String"](
            data=text))

    def number(self, topic: str, stamp_ns: int, value) -> None:
        self.put(topic, "std_msgs/msg/Float64", stamp_ns, self.types["std_msgs/msg/Float64"](
            data=math.nan if value is None else float(value)))

    def header(self, stamp_ns: int, frame: str = ""):
        stamp = self.types["builtin_interfaces/msg/Time"](sec=stamp_ns // 10**9,
                                                          nanosec=stamp_ns % 10**9)
        return self.types["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def write(self, run: dict, ticks: list[dict], summary: dict | None, unit: str) -> None:
        start = _start_ns(run)
        self.text("/run", start, json.dumps(run))
        stamp = start
        for record in ticks:
            stamp = start + round(record["time"] * 1e9)
            self.tick(record, stamp, unit)
        if summary is not None:
            self.text("/summary", stamp, json.dumps(summary))

    def tick(self, record: dict, stamp: int, unit: str) -> None:
        import numpy as np

        joints = record["joints"]
        empty = np.array([], dtype=np.float64)
        self.put("/joint_states", "sensor_msgs/msg/JointState", stamp,
                 self.types["sensor_msgs/msg/JointState"](
                     header=self.header(stamp), name=list(joints),
                     position=np.array([_radians(v, unit) for v in joints.values()],
                                       dtype=np.float64),
                     velocity=empty, effort=empty))
        if record.get("pose") is not None:
            self.put("/chair/pose", "geometry_msgs/msg/PoseStamped", stamp,
                     self._pose(record["pose"], stamp))
        for name, value in record["sensors"].items():
            self.number(topic_name(name), stamp, value)
        self.text("/state", stamp, f"{record['motion']}/{record['state']} loop {record['loop']}")
        balancer = record.get("balancer")
        if balancer is not None:
            self.number("/balancer/d", stamp, balancer["d"])
            self.number("/balancer/D", stamp, balancer["D"])
            self.number("/balancer/out", stamp, _radians(balancer["out"], unit))
        if record.get("fault"):
            self.text("/fault", stamp, record["fault"])

    def _pose(self, pose: dict, stamp: int):
        t = self.types
        half = math.radians(pose["yaw_deg"]) / 2
        return t["geometry_msgs/msg/PoseStamped"](
            header=self.header(stamp, FRAME),
            pose=t["geometry_msgs/msg/Pose"](
                position=t["geometry_msgs/msg/Point"](x=float(pose["x"]), y=float(pose["y"]),
                                                      z=0.0),
                orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(half),
                                                              w=math.cos(half))))


def _start_ns(run: dict) -> int:
    """The run's start (the header's `started`) in ns since the epoch; 0 without one."""
    started = run.get("started")
    if not started:
        return 0
    try:
        when = datetime.fromisoformat(started.replace("Z", "+00:00"))
    except (AttributeError, ValueError):
        raise ValueError(f"the log's `started` is not an ISO 8601 time: {started!r}") from None
    if when.tzinfo is None:  # written in UTC
        when = when.replace(tzinfo=timezone.utc)
    return round(when.timestamp() * 1e9)


def _radians(value, unit: str) -> float:
    """An angle of the log in rad; NaN for a value that was not a number (null)."""
    return math.nan if value is None else units.convert(value, unit, "rad")
