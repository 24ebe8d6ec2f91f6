"""`_Channels`: every topic's channel on one `foxglove.Context`, the live server's or the
MCAP writer's, and what a tick publishes on them, the same for both sinks."""

from __future__ import annotations

import json
import math

from ..telemetry import TICK_SCHEMA, TICK_TOPIC
from .schemas import (LOG, PATH, POSE, SCENE, STATE, STATE_SCHEMA, TELEMETRY, TF, THRESHOLDS,
                      THRESHOLDS_SCHEMA, _json)
from .translate import Translator

SCENE_HZ = 30.0  # the scene, /tf and the path at most this often (on the sink's clock)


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
