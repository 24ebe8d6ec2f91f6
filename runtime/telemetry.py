"""Telemetry: one JSON Lines record per tick, written as the run goes; MCAP at the end.

The JSON Lines log is the record of truth. Each line is flushed to the operating
system when it is written, so after any exit (normal, fault, Ctrl-C, SIGTERM,
even kill -9) every tick that ran is in the file; `close()` also fsyncs it. The
first line describes the run (`{"run": ...}`), the last one, when the run ended
by itself, sums it up (`{"summary": ...}`); every other line is a tick.

The MCAP file (for Foxglove) is made from the JSON Lines log when the run ends,
so a crash can never leave a half-written MCAP as the only copy.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

TICK_TOPIC = "/seatedwalk/tick"

# JSON Schema of a tick message, for Foxglove's panels
TICK_SCHEMA = {
    "type": "object",
    "properties": {
        "time": {"type": "number"}, "tick": {"type": "integer"}, "item": {"type": "integer"},
        "motion": {"type": "string"}, "state": {"type": "string"}, "loop": {"type": "integer"},
        "u": {"type": ["number", "null"]}, "s": {"type": ["number", "null"]},
        "C": {"type": ["number", "null"]},
        "joints": {"type": "object", "additionalProperties": {"type": "number"}},
        "sensors": {"type": "object", "additionalProperties": {"type": ["number", "null"]}},
        "balancer": {"type": ["object", "null"]}, "pose": {"type": ["object", "null"]},
        "fault": {"type": ["string", "null"]},
    },
}


def _clean(value):
    """JSON has no NaN: a missing reading is null."""
    if isinstance(value, float) and value != value:
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    return value


class JsonlLog:
    """Appends records to `path`, one line each, flushed as written."""

    def __init__(self, path: Path, run: dict):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w", encoding="utf-8", buffering=1)  # line-buffered
        self.ticks = 0
        self._write({"run": run})

    def _write(self, record: dict) -> None:
        self._file.write(json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n")

    def __call__(self, record: dict) -> None:
        self._write(_clean(record))
        self.ticks += 1

    def close(self, summary: dict | None = None) -> None:
        if self._file.closed:
            return
        if summary is not None:
            self._write({"summary": summary})
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()


def read_log(path: Path) -> tuple[dict, list[dict], dict | None]:
    """(run, ticks, summary) of a JSON Lines log; a torn last line is ignored."""
    run, ticks, summary = {}, [], None
    lines = Path(path).read_text(encoding="utf-8").split("\n")
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            if number >= len(lines) - 1:  # the last line, cut by a kill: nothing before it is lost
                break
            raise ValueError(f"{path}:{number}: not a JSON record") from None
        if "run" in record:
            run = record["run"]
        elif "summary" in record:
            summary = record["summary"]
        else:
            ticks.append(record)
    return run, ticks, summary


def write_mcap(log: Path, out: Path) -> Path:
    """The run as an MCAP file: one JSON message per tick on `/seatedwalk/tick`."""
    from mcap.writer import Writer

    run, ticks, summary = read_log(log)
    with open(out, "wb") as handle:
        writer = Writer(handle)
        writer.start(profile="", library="seatedwalk_dsl")
        schema = writer.register_schema("seatedwalk.Tick", "jsonschema",
                                        json.dumps(TICK_SCHEMA).encode())
        channel = writer.register_channel(TICK_TOPIC, "json", schema,
                                          metadata={"plan": str(run.get("plan", ""))})
        for sequence, record in enumerate(ticks):
            stamp = int(record["time"] * 1e9)
            writer.add_message(channel, log_time=stamp, publish_time=stamp, sequence=sequence,
                               data=json.dumps(record).encode())
        writer.finish()
    return out
