"""Telemetry: one JSON Lines record per tick, written as the run goes; MCAP at the end.

The JSON Lines log is the record of truth. Each line is flushed to the operating
system when it is written, so after any exit (normal, fault, Ctrl-C, SIGTERM,
even kill -9) every tick that ran is in the file; `close()` also fsyncs it. The
first line describes the run (`{"run": ...}`), the last one, when the run ended
by itself, sums it up (`{"summary": ...}`); every other line is a tick.

The MCAP file (for Foxglove) is made from the JSON Lines log when the run ends,
so a crash can never leave a half-written MCAP as the only copy: `runtime/foxglove/`'s
`write_mcap` makes it (imported only then): the robot in 3D, its pose and path, every
sensor and joint plottable, the transitions and the thresholds, on Foxglove's own schemas,
the same channels as the live view (`FoxgloveLive`); the raw tick records stay on
`/seatedwalk/tick` (`TICK_SCHEMA`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from seatedwalk_dsl.paths import open_output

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
        "exit": {"type": "object", "description": "on a transition tick: the exit that fired",
                 "properties": {"by": {"enum": ["until", "on", "within", "at limit",
                                                       "arrive"]},
                                "index": {"type": ["integer", "null"]},
                                "to": {"type": "string"},
                                "dwell": {"type": ["integer", "null"]}}},
        "mark": {"const": True, "description": "a recording's (`sw record`) repetition "
                 "boundary, noted by its operator on this tick; absent on every other tick"},
    },
}


def state_of(record: dict) -> tuple:
    """Where a tick is: (item, motion, state, loop). A change of it is a state entered (the
    same state again, looped, counts: its exit led back to it); what is published across
    machines and shown in Foxglove judges transitions by it alike."""
    return (record.get("item"), record.get("motion"), record.get("state"), record.get("loop"))


def _clean(value):
    """JSON has no NaN: a missing reading is null."""
    if isinstance(value, float) and value != value:
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_clean(v) for v in value]
    return value


class LogWriteError(OSError):
    """The log could not be written (a full disk, a vanished device); the run must stop."""


# Freed when the disk fills, so that the fault and the summary still reach the log (a
# summary holds about 70 bytes a loop: this is room for thousands of loops).
RESERVE_BYTES = 256 * 1024


class JsonlLog:
    """Appends records to `path`, one line each, written to the OS as they come.

    Opening checks the path (a regular file, or a new one, in a folder that can be
    written) before anything moves; an existing file is only truncated by `start()`,
    so a run that stops before it starts leaves the file as it was (`discard()`
    removes only a file it made). Beside the log a small reserve file is kept: when a
    write fails (the disk is full) the log is cut back to its last whole line, the
    reserve is freed, and `close()` can still write the summary, which names the fault,
    there. After a failure every further record raises `LogWriteError`.
    """

    def __init__(self, path: Path, run: dict | None = None):
        self.path = Path(path)
        self.ticks = 0
        self.failed: str | None = None
        self._good = 0  # bytes of whole lines written
        self._fd, self._created = open_output(self.path, "log")
        self._reserve = self.path.with_name(f".{self.path.name}.reserve")
        try:
            flags = os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0)
            with os.fdopen(os.open(self._reserve, flags, 0o600), "wb") as handle:
                handle.write(b"\0" * RESERVE_BYTES)
                handle.flush()
                os.fsync(handle.fileno())
        except OSError as err:
            self._fd = self._drop(self._fd)
            raise LogWriteError(f"cannot write beside {self.path}: {err.strerror or err}") from None
        if run is not None:
            self.start(run)

    def start(self, run: dict) -> None:
        """The first line: what the run is. An existing file is emptied first."""
        try:
            os.ftruncate(self._fd, 0)
        except OSError as err:
            raise LogWriteError(f"{self.path}: {err.strerror or err}") from None
        self._write({"run": _clean(run)})

    def _write(self, record: dict) -> None:
        if self.failed:
            raise LogWriteError(f"the log is not being written: {self.failed}")
        data = (json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n").encode()
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view):]
        except OSError as err:
            self.failed = f"{self.path}: {err.strerror or err}"
            self._recover()
            raise LogWriteError(self.failed) from None
        self._good += len(data)

    def _recover(self) -> None:
        """Cut a torn line off and free the reserve for the last records."""
        try:
            os.ftruncate(self._fd, self._good)
            os.lseek(self._fd, self._good, os.SEEK_SET)
            self._reserve.unlink(missing_ok=True)
        except OSError:
            pass

    def __call__(self, record: dict) -> None:
        self._write(_clean(record))
        self.ticks += 1

    def close(self, summary: dict | None = None) -> None:
        """Write the summary (its faults name a failed write) and sync; never raises."""
        if self._fd < 0:
            return
        failed, self.failed = self.failed, None
        if summary is not None:
            try:
                self._write({"summary": _clean(summary)})
            except LogWriteError:
                # no room even in the reserve: the summary without its per-loop table
                self.failed = None
                try:
                    self._write({"summary": _clean({**summary, "per_loop": []})})
                except LogWriteError:
                    pass
        try:
            os.fsync(self._fd)
        except OSError:
            pass
        self._fd = self._drop(self._fd, keep=True)
        self.failed = failed or self.failed

    def discard(self) -> None:
        """Nothing ran: close, and remove the log if this run made it."""
        if self._fd >= 0:
            self._fd = self._drop(self._fd)

    def _drop(self, fd: int, keep: bool = False) -> int:
        """Close `fd` and the reserve; remove the log too unless `keep` or it was there."""
        os.close(fd)
        for path in [self._reserve] + ([] if keep or not self._created else [self.path]):
            try:
                path.unlink(missing_ok=True)
            except OSError:
                pass
        return -1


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
