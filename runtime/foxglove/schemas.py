"""The topics and frames of the run in Foxglove (the package's docstring says what each
carries), the JSON schemas of its JSON channels, and the helpers that make their messages'
JSON: keys Foxglove's message paths can name, numbers JSON can hold."""

from __future__ import annotations

import json
import math

from ..telemetry import TICK_TOPIC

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

