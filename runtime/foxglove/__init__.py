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

This package alone imports `foxglove` (the foxglove-sdk package), and nothing imports this
package but lazily, where a live view or an MCAP is asked for: the engine, `sw lint` and the
benchmarks never load it.

Its modules: `schemas` (the topics and frames, their JSON schemas, the JSON helpers),
`scene` (the robot and the chair drawn), `translate` (the `Translator`), `channels` (the
`_Channels` both sinks publish through), `live` (`FoxgloveLive`, the server's listener,
the SDK's log) and `mcap` (`write_mcap`). Importing the package loads none of the SDK:
each imports `foxglove` only in the functions that need it.
"""

from __future__ import annotations

from .channels import SCENE_HZ
from .live import FoxgloveLive, _SdkLog
from .mcap import _Guarded, write_mcap
from .schemas import LOG, PATH, POSE, SCENE, STATE, TELEMETRY, TF, THRESHOLDS, TICK_TOPIC, TOPICS
from .translate import PATH_MAX, PATH_STEP_M, PATH_TURN_DEG, Translator

__all__ = ["FoxgloveLive", "write_mcap", "Translator", "TOPICS", "SCENE", "TF", "POSE", "PATH",
           "TELEMETRY", "TICK_TOPIC", "STATE", "LOG", "THRESHOLDS", "SCENE_HZ", "PATH_STEP_M",
           "PATH_TURN_DEG", "PATH_MAX", "_Guarded", "_SdkLog"]
