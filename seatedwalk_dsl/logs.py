"""A telemetry log as data: read from the JSON Lines `sw run`, `sw teach` and `sw record`
write, each record checked (`seatedwalk_dsl.report` computes what a run did from it).

A log is read as a regular file only, line by line, each line checked; what is not a
log written by `sw run` or `sw teach` is one error line naming the file and the line.
"""

from __future__ import annotations

import json
import math
import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

from .render import printable
from .usage import UsageError

MAX_BYTES = 1 << 30  # a day of ticks at 5 Hz with every board's health is well under this
MAX_LINE = 16 << 20
NOT_A_LOG = "not a log written by sw run or sw teach"


class LogError(Exception):
    """A file that is not a telemetry log: `FILE:LINE: what` (exit status 1)."""


# What a log holds is shown, never obeyed: a terminal control sequence in a name, a fault or
# a file name is printed as `\xNN` / `\u....`, not sent to the terminal.
_LINE_BREAKS = {ord("\t"): "\\x09", ord("\n"): "\\x0a"}


def shown(text) -> str:
    """`text` safe to print on one line: every control character escaped (tab and newline too)."""
    return printable(str(text)).translate(_LINE_BREAKS)


# -- a log -------------------------------------------------------------------------------

@dataclass
class Log:
    name: str  # as the user gave it
    run: dict
    ticks: list[dict]
    summary: dict | None
    torn: int | None = None  # the number of a last line cut off mid-write
    units: dict[tuple[str, str], str] = field(default_factory=dict)  # (motion, state) -> s unit
    u_units: dict[tuple[str, str], str] = field(default_factory=dict)  # -> u's (deg, m)

    @property
    def teaching(self) -> bool:
        return "teach" in self.run

    @property
    def recording(self) -> bool:
        """A free-teaching recording (`sw record`): its ticks may carry `mark`."""
        return "record" in self.run

    @property
    def pose_known(self) -> bool:
        return any(t["pose"] is not None for t in self.ticks)

    def text(self, key: str) -> str:
        value = self.run.get(key)
        return shown(value) if isinstance(value, str) else "?"

    def rate(self, item: int) -> float:
        rates = self.run.get("rates_hz") or [5.0]
        return rates[min(item, len(rates) - 1)]


# -- reading -----------------------------------------------------------------------------

def _not_regular(name: str, mode: int) -> UsageError:
    kind = "a directory" if stat.S_ISDIR(mode) else "not a regular file (a FIFO, socket or device)"
    return UsageError(f"{shown(name)}: {kind}; give a .jsonl log written by sw run or sw teach")


def _open(name: str):
    """The file `name` as a binary stream, if it is a regular file of a sane size. It is
    looked at before it is opened: opening a FIFO or a device can block, or act."""
    try:
        mode = os.stat(name).st_mode
        if not stat.S_ISREG(mode):
            raise _not_regular(name, mode)
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0)
                     | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise UsageError(f"{shown(name)}: no such file") from None
    except (OSError, ValueError) as err:  # ValueError: a NUL in the name
        raise UsageError(f"{shown(name)}: cannot read: "
                         f"{getattr(err, 'strerror', None) or err}") from None
    info = os.fstat(fd)  # the file opened, which may have been swapped since the stat
    mode, size = info.st_mode, info.st_size
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise _not_regular(name, mode)
    if size > MAX_BYTES:
        os.close(fd)
        raise UsageError(f"{shown(name)}: {size / 2**30:.1f} GiB, larger than the "
                         f"{MAX_BYTES >> 30} GiB sw report reads")
    return os.fdopen(fd, "rb")


class _BadNumber(ValueError):
    """A number in a log that is not a finite float: a line that is JSON, but not a log's."""


MAX_DIGITS = 309  # more digits than any float has (1.8e308 is the largest)


def _short(text: str) -> str:
    return text if len(text) <= 24 else f"{text[:12]}...{text[-6:]} ({len(text)} characters)"


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _BadNumber(f"{_short(text)} is not a finite number")
    return value


def _integer(text: str) -> int:
    """An integer that is also a float: one that does not fit a float is no telemetry's."""
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise _BadNumber(f"the number {_short(text)} is too large for a float")
    value = int(text)
    try:
        float(value)
    except OverflowError:
        raise _BadNumber(f"the number {_short(text)} is too large for a float") from None
    return value


def _nonfinite(text: str):
    raise ValueError(f"{text} is not a number JSON allows")


def _decode(raw: bytes):
    return json.loads(raw.decode("utf-8"), parse_float=_finite, parse_int=_integer,
                      parse_constant=_nonfinite)


def read(name: str) -> Log:
    """The log `name`; `LogError` if it is not one, `UsageError` if it cannot be read."""
    run, ticks, summary, torn = None, [], None, None
    where = shown(name)
    with _open(name) as handle:
        number = 0
        while True:
            try:
                raw = handle.readline(MAX_LINE + 1)
            except OSError as err:
                raise UsageError(f"{where}:{number + 1}: cannot read: {err.strerror or err}") \
                    from None
            if not raw:
                break
            number += 1
            if len(raw) > MAX_LINE:
                raise LogError(f"{where}:{number}: {NOT_A_LOG}: a line longer than "
                               f"{MAX_LINE >> 20} MiB")
            if not raw.strip():
                continue
            try:
                record = _decode(raw)
            except _BadNumber as err:
                raise LogError(f"{where}:{number}: {NOT_A_LOG}: {err}") from None
            except (ValueError, RecursionError) as err:
                if not raw.endswith(b"\n") and run is not None:
                    torn = number  # the last line, cut by a kill: nothing before it is lost
                    break
                what = "UTF-8 text" if isinstance(err, UnicodeDecodeError) else "JSON"
                raise LogError(f"{where}:{number}: {NOT_A_LOG}: the line is not {what}") from None
            if run is None:
                run = _header(record, where, number)
            elif summary is not None:
                raise LogError(f"{where}:{number}: {NOT_A_LOG}: a record after the summary")
            else:
                kind = _kind(record, where, number)
                if kind == "summary":
                    summary = _summary(record["summary"], where, number)
                else:
                    ticks.append(_tick(record, where, number))
    if run is None:
        raise LogError(f"{where}:1: {NOT_A_LOG}: the file is empty"
                       f"{'' if number == 0 else ' (blank lines only)'}")
    return Log(name, run, ticks, summary, torn)


# -- checking ----------------------------------------------------------------------------

def _type(value) -> str:
    return {list: "a JSON array", dict: "a JSON object", str: "a JSON string",
            bool: "a JSON boolean", type(None): "JSON null"}.get(type(value), "a JSON number")


def _header(record, name: str, number: int) -> dict:
    run = record.get("run") if isinstance(record, dict) else None
    if not isinstance(run, dict):
        what = "the first record is not a run header" if isinstance(record, dict) else \
            f"the line is {_type(record)}, not an object"
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: {what}")
    rates = run.get("rates_hz", [5.0])
    if not (isinstance(rates, list) and all(is_number(r) and r > 0 for r in rates)):
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: the header's rates_hz is not a list "
                       "of rates above 0")
    if "teach" in run and not isinstance(run["teach"], str):
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: the header's teach is "
                       f"{_type(run['teach'])}, not a motion's name")
    if "record" in run and not isinstance(run["record"], str):
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: the header's record is "
                       f"{_type(run['record'])}, not a recording's name")
    states = run.get("states")
    if states is not None and not isinstance(states, dict):
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: the header's states is "
                       f"{_type(states)}, not an object")
    for motion, entries in (states or {}).items():
        if not isinstance(entries, list):
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: the header's states of "
                           f"{shown(motion)} are {_type(entries)}, not a list")
        for entry in entries:
            if not isinstance(entry, dict):
                raise LogError(f"{name}:{number}: {NOT_A_LOG}: a state in the header's states "
                               f"of {shown(motion)} is {_type(entry)}, not an object")
            for key, (ok, meant) in STATE_FIELDS.items():
                if (key == "name" or key in entry) and not ok(entry.get(key)):
                    raise LogError(f"{name}:{number}: {NOT_A_LOG}: a state of {shown(motion)} in "
                                   f"the header whose `{key}` is not {meant} "
                                   f"({_type(entry.get(key))})")
    return run


def _summary(summary: dict, name: str, number: int) -> dict:
    """The summary's fields a report reads, checked when they are there."""
    for where, fields, record in (("summary", SUMMARY_FIELDS, summary),
                                  ("teaching summary", TEACHING_FIELDS,
                                   summary.get("teaching"))):
        if record is None and where == "teaching summary":
            continue
        if not isinstance(record, dict):
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: the {where} is {_type(record)}, "
                           "not an object")
        for key, (ok, meant) in fields.items():
            if key in record and not ok(record[key]):
                raise LogError(f"{name}:{number}: {NOT_A_LOG}: the {where}'s `{key}` is not "
                               f"{meant} ({_type(record[key])})")
    return summary


def _kind(record, name: str, number: int) -> str:
    if not isinstance(record, dict):
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: the line is {_type(record)}, "
                       "not an object")
    if "run" in record:
        raise LogError(f"{name}:{number}: a second run header (two logs in one file?)")
    if "summary" in record:
        if not isinstance(record["summary"], dict):
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: the summary is not an object")
        return "summary"
    return "tick"


MAX_VALUE = 1e100  # far beyond any reading, any time, any pose; and within what a plot can draw


def is_number(value) -> bool:
    """A number of the kind telemetry writes: not a boolean, not past +-`MAX_VALUE` (the
    differences of two floats near the largest one are infinite, and cannot be drawn)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and \
        abs(value) <= MAX_VALUE


STATE_FIELDS = {"name": (lambda v: isinstance(v, str), "a name"),
                "unit": (lambda v: isinstance(v, str), "a unit"),
                "op": (lambda v: v in ("<=", ">="), "<= or >="),
                "threshold": (lambda v: v is None or is_number(v), "a number or null")}


def _strings(value) -> bool:
    return isinstance(value, list) and all(isinstance(v, str) for v in value)


def _count(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _or_null(ok):
    return lambda v: v is None or ok(v)


# A run's summary may leave a field null (what it does not know); a teaching summary's
# fields are all printed, so each is what the session writes.
SUMMARY_FIELDS = {"loops": (_or_null(_count), "a count"),
                  "faults": (_or_null(_strings), "a list of strings"),
                  "duration_s": (_or_null(is_number), "a number"),
                  "ticks": (_or_null(_count), "a count")}
TEACHING_FIELDS = {"status": (lambda v: isinstance(v, str), "a string"),
                   "duration_s": (lambda v: is_number(v), "a number"),
                   "ticks": (_count, "a count"), "faults": (_strings, "a list of strings"),
                   "taught": (lambda v: isinstance(v, dict) and all(
                       x is None or is_number(x) for x in v.values()),
                       "an object of numbers")}


TICK_FIELDS = {"time": is_number, "item": lambda v: isinstance(v, int) and v >= 0,
               "motion": lambda v: isinstance(v, str), "state": lambda v: isinstance(v, str),
               "loop": lambda v: isinstance(v, int) and not isinstance(v, bool),
               "u": lambda v: v is None or is_number(v),
               "s": lambda v: v is None or is_number(v),
               "C": lambda v: v is None or is_number(v),
               "joints": lambda v: isinstance(v, dict) and all(map(is_number, v.values())),
               "sensors": lambda v: isinstance(v, dict) and all(
                   x is None or is_number(x) for x in v.values()),
               "pose": lambda v: v is None or (isinstance(v, dict) and all(
                   is_number(v.get(k)) for k in ("x", "y", "yaw_deg"))),
               "fault": lambda v: v is None or isinstance(v, str)}


# On a transition tick: which exit fired, where it led, its readings in a row (a log of the
# first edition has none); "arrive" is a posture state's arrival.
EXIT_BY = ("until", "on", "within", "at limit", "arrive")


def _exit(v) -> bool:
    return isinstance(v, dict) and set(v) == {"by", "index", "to", "dwell"} \
        and v["by"] in EXIT_BY and isinstance(v["to"], str) \
        and all(v[k] is None or (isinstance(v[k], int) and not isinstance(v[k], bool)
                                 and v[k] >= 0) for k in ("index", "dwell"))


def _tick(record: dict, name: str, number: int) -> dict:
    """The fields a report reads, checked (a board's health is left out: it is large)."""
    for key, ok in TICK_FIELDS.items():
        if key not in record:
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: a tick without `{key}`")
        if not ok(record[key]):
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: a tick whose `{key}` is not what "
                           f"the telemetry writes ({_type(record[key])})")
    tick = {key: record[key] for key in TICK_FIELDS}
    if "exit" in record:
        if not _exit(record["exit"]):
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: a tick whose `exit` is not what "
                           f"the telemetry writes ({_type(record['exit'])})")
        tick["exit"] = record["exit"]
    if "mark" in record:  # a recording's repetition boundary
        if record["mark"] is not True:
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: a tick whose `mark` is not true "
                           f"({_type(record['mark'])})")
        tick["mark"] = True
    return tick


# -- loading -----------------------------------------------------------------------------

def load(name: str) -> Log:
    """The log `name` as `read` gives it, with each state's unit."""
    log = read(name)
    log.units = _units(log)
    log.u_units = {(motion, entry.get("name")): entry["u_unit"]
                   for motion, states in (log.run.get("states") or {}).items()
                   for entry in states if isinstance(entry, dict)
                   and isinstance(entry.get("u_unit"), str)}
    return log


def _units(log: Log) -> dict[tuple[str, str], str]:
    """Each state's sensor unit: from the header if it names them, else from the motion
    file the header names (when it can still be read); unknown otherwise."""
    units = {}
    for motion, states in (log.run.get("states") or {}).items():
        for entry in states if isinstance(states, list) else []:
            if isinstance(entry, dict) and isinstance(entry.get("unit"), str):
                units[(motion, entry.get("name"))] = entry["unit"]
    seen = {(t["motion"], t["state"]) for t in log.ticks if t["state"] != "p_init"}
    file = log.run.get("file")
    if seen - set(units) and isinstance(file, str) and Path(file).is_file():
        from .loader import Loader

        try:
            program, _ = Loader().program(Path(file), with_thresholds=False)
        except Exception:  # the units are a courtesy: a motion that changed or broke since
            program = None
        for motion in (program.motions.values() if program else []):
            for state in motion.states:
                if state.primary is not None:  # a posture state without `until`: no s
                    units.setdefault((motion.name, state.name), state.primary.sensor.unit)
    return units


def teaching_summary(log: Log) -> dict:
    """The teaching session's summary, empty when the log has none."""
    t = (log.summary or {}).get("teaching")
    return t if isinstance(t, dict) else {}
