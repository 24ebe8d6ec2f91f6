"""`sw report LOG`: what a run did, from its telemetry log; `--plots DIR` draws it
(seatedwalk_dsl.plots).

Works from the ticks alone, so the log of a run that was killed reports too. Loops are
counted the way the engine counts them: a loop is complete on the tick where its last
state's condition holds; a loop cut short (a fault, an e-stop, a kill) is not a loop.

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

from .usage import UsageError

MAX_BYTES = 1 << 30  # a day of ticks at 5 Hz with every board's health is well under this
MAX_LINE = 16 << 20
NOT_A_LOG = "not a log written by sw run or sw teach"


class LogError(Exception):
    """A file that is not a telemetry log: `FILE:LINE: what` (exit status 1)."""


# What a log holds is shown, never obeyed: a terminal control sequence in a name, a fault or
# a file name is printed as `\xNN` / `\u....`, not sent to the terminal.
_CONTROL = {c: f"\\x{c:02x}" for c in [*range(0x20), *range(0x7F, 0xA0)]}
_CONTROL.update({c: f"\\u{c:04x}" for c in [*range(0x202A, 0x202F), *range(0x2066, 0x206A),
                                             *range(0xD800, 0xE000)]})  # and lone surrogates
_LAYOUT = {ord("\t"): "\t", ord("\n"): "\n"}


def shown(text) -> str:
    """`text` safe to print on one line: every control character escaped (tab and newline too)."""
    return str(text).translate(_CONTROL)


def printable(text: str) -> str:
    """Output safe to print: control characters escaped, but for the tab and the newline."""
    return text.translate({**_CONTROL, **_LAYOUT})


def num(value: float, spec: str) -> str:
    """`format(value, spec)`, never `-0.000`: a value that rounds to zero has no sign."""
    text = format(value, spec)
    if text.lstrip().startswith("-") and float(text) == 0:
        text = format(0.0, spec)
    return text


# -- reading -----------------------------------------------------------------------------

@dataclass
class Log:
    name: str  # as the user gave it
    run: dict
    ticks: list[dict]
    summary: dict | None
    torn: int | None = None  # the number of a last line cut off mid-write
    units: dict[tuple[str, str], str] = field(default_factory=dict)  # (motion, state) -> s unit

    @property
    def teaching(self) -> bool:
        return "teach" in self.run

    @property
    def pose_known(self) -> bool:
        return any(t["pose"] is not None for t in self.ticks)

    def text(self, key: str) -> str:
        value = self.run.get(key)
        return shown(value) if isinstance(value, str) else "?"

    def rate(self, item: int) -> float:
        rates = self.run.get("rates_hz") or [5.0]
        return rates[min(item, len(rates) - 1)]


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
    if not (isinstance(rates, list) and all(_number(r) and r > 0 for r in rates)):
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: the header's rates_hz is not a list "
                       "of rates above 0")
    if "teach" in run and not isinstance(run["teach"], str):
        raise LogError(f"{name}:{number}: {NOT_A_LOG}: the header's teach is "
                       f"{_type(run['teach'])}, not a motion's name")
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


def _number(value) -> bool:
    """A number of the kind telemetry writes: not a boolean, not past +-`MAX_VALUE` (the
    differences of two floats near the largest one are infinite, and cannot be drawn)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and \
        abs(value) <= MAX_VALUE


STATE_FIELDS = {"name": (lambda v: isinstance(v, str), "a name"),
                "unit": (lambda v: isinstance(v, str), "a unit"),
                "op": (lambda v: v in ("<=", ">="), "<= or >="),
                "threshold": (lambda v: v is None or _number(v), "a number or null")}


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
                  "duration_s": (_or_null(_number), "a number"),
                  "ticks": (_or_null(_count), "a count")}
TEACHING_FIELDS = {"status": (lambda v: isinstance(v, str), "a string"),
                   "duration_s": (lambda v: _number(v), "a number"),
                   "ticks": (_count, "a count"), "faults": (_strings, "a list of strings"),
                   "taught": (lambda v: isinstance(v, dict) and all(
                       x is None or _number(x) for x in v.values()),
                       "an object of numbers")}


TICK_FIELDS = {"time": _number, "item": lambda v: isinstance(v, int) and v >= 0,
               "motion": lambda v: isinstance(v, str), "state": lambda v: isinstance(v, str),
               "loop": lambda v: isinstance(v, int) and not isinstance(v, bool),
               "u": lambda v: v is None or _number(v), "s": lambda v: v is None or _number(v),
               "C": lambda v: v is None or _number(v),
               "joints": lambda v: isinstance(v, dict) and all(map(_number, v.values())),
               "sensors": lambda v: isinstance(v, dict) and all(
                   x is None or _number(x) for x in v.values()),
               "pose": lambda v: v is None or (isinstance(v, dict) and all(
                   _number(v.get(k)) for k in ("x", "y", "yaw_deg"))),
               "fault": lambda v: v is None or isinstance(v, str)}


def _tick(record: dict, name: str, number: int) -> dict:
    """The fields a report reads, checked (a board's health is left out: it is large)."""
    for key, ok in TICK_FIELDS.items():
        if key not in record:
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: a tick without `{key}`")
        if not ok(record[key]):
            raise LogError(f"{name}:{number}: {NOT_A_LOG}: a tick whose `{key}` is not what "
                           f"the telemetry writes ({_type(record[key])})")
    return {key: record[key] for key in TICK_FIELDS}


def load(name: str) -> Log:
    log = read(name)
    log.units = _units(log)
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
                units.setdefault((motion.name, state.name), state.condition.sensor.unit)
    return units


# -- loops -------------------------------------------------------------------------------

@dataclass
class Loop:
    item: int
    motion: str
    loop: int
    dx: float | None  # None without a chair pose
    dy: float | None
    dyaw_deg: float | None
    ticks: int
    start: float
    end: float
    complete: bool = True
    state: str = ""  # where an incomplete loop stopped
    pose: dict | None = None  # the pose at its last tick


def _groups(ticks: list[dict]) -> list[tuple[int, list[dict]]]:
    """(index of the tick before, ticks) of every run of state ticks of one (item, loop)."""
    out, current = [], None
    for i, tick in enumerate(ticks):
        if tick["state"] == "p_init":
            current = None
            continue
        key = (tick["item"], tick["loop"])
        if current is None or (current[0]["item"], current[0]["loop"]) != key:
            current = [tick]
            out.append((i - 1, current))
        else:
            current.append(tick)
    return out


def _holds(log: Log, group: list[dict]) -> bool:
    """Whether the last tick of the log's last loop is the one that completed it: its
    state is the motion's last and its condition holds (the direction from the header,
    else from the ticks of that state on which it did not hold)."""
    last = group[-1]
    if last["fault"] or last["s"] is None or last["C"] is None:
        return False
    states = [e.get("name") for e in (log.run.get("states") or {}).get(last["motion"], [])
              if isinstance(e, dict)]
    if states and last["state"] != states[-1]:
        return False
    entry = next((e for e in (log.run.get("states") or {}).get(last["motion"], [])
                  if isinstance(e, dict) and e.get("name") == last["state"]), {})
    op = entry.get("op")
    if op not in ("<=", ">="):
        same = [t for t in log.ticks
                if (t["motion"], t["state"]) == (last["motion"], last["state"])]
        waiting = [a for a, b in zip(same, same[1:]) if a["loop"] == b["loop"]
                   and a["item"] == b["item"] and a["s"] is not None and a["C"] is not None
                   and a["s"] != a["C"]]
        if not waiting:
            return False
        op = "<=" if waiting[-1]["s"] > waiting[-1]["C"] else ">="
    return last["s"] <= last["C"] if op == "<=" else last["s"] >= last["C"]


def loops(log: Log) -> list[Loop]:
    """Every loop of the run, complete or not, with its displacement in the run's frame."""
    ticks = log.ticks
    groups = _groups(ticks)
    out = []
    for n, (before, group) in enumerate(groups):
        first, last = group[0], group[-1]
        start = ticks[before]["pose"] if before >= 0 else first["pose"]
        end = last["pose"]
        moved = (end["x"] - start["x"], end["y"] - start["y"], end["yaw_deg"] - start["yaw_deg"]) \
            if start is not None and end is not None else (None, None, None)
        # The loop count grows only when a loop completes, and the plan's next item
        # starts only after the last loop of this one: anything after this loop proves it.
        later = next((t for t in ticks[before + len(group) + 1:]), None)
        complete = (later is not None
                    and (later["item"], later["loop"]) > (first["item"], first["loop"]))
        out.append(Loop(first["item"], first["motion"], first["loop"], *moved, len(group),
                        first["time"], last["time"], complete, last["state"], end))
    if out and not out[-1].complete:
        done = sum(r.complete for r in out)
        counted = log.summary.get("loops") if log.summary else None
        if isinstance(counted, int) and not isinstance(counted, bool):
            out[-1].complete = counted > done
        else:
            out[-1].complete = _holds(log, groups[-1][1])
    return out


# -- text --------------------------------------------------------------------------------

def _unit(log: Log, motion: str, state: str) -> str:
    return shown(log.units.get((motion, state), "(unit unknown)"))


def _why_no_pose(log: Log) -> str:
    return "the hardware has no odometry" if log.run.get("backend") == "hardware" else \
        "the log has no chair pose"


def _no_pose(log: Log) -> str:
    return f"pose unknown ({_why_no_pose(log)})"


def teaching(log: Log) -> str:
    """A teaching session: how long it took, state by state, and what it taught."""
    lines = [f"teaching {log.text('teach')} on {log.text('robot')} ({log.text('backend')}, "
             f"{log.text('panel')} panel, {log.text('clock')} clock)", ""]
    spans: dict[str, int] = {}
    motion = log.run.get("teach")
    for tick in log.ticks:
        if tick["state"] != "p_init":
            spans[tick["state"]] = spans.get(tick["state"], 0) + 1
    t = _teaching_summary(log)
    taught = t.get("taught") if isinstance(t.get("taught"), dict) else {}
    for state, count in spans.items():
        value = taught.get(state)
        text = f"C = {num(value, '.4g')} {_unit(log, motion, state)}" if _number(value) \
            else "not taught"
        lines.append(f" {shown(state):<16} {num(count / log.rate(0), '6.1f')} s  {text}")
    if t:
        lines += ["", f" {shown(t.get('status', '?'))} in "
                  f"{num(t.get('duration_s', math.nan), '.1f')} s ({t.get('ticks', '?')} ticks)"]
        lines += [f" FAULT: {shown(fault)}" for fault in t.get("faults") or []]
    else:
        lines += ["", " (the session did not end by itself: no summary in the log)"]
    return "\n".join(lines + _torn(log))


def _teaching_summary(log: Log) -> dict:
    t = (log.summary or {}).get("teaching")
    return t if isinstance(t, dict) else {}


def _torn(log: Log) -> list[str]:
    return [f" (line {log.torn} is cut off, as a kill mid-write leaves it: the ticks "
            "before it are reported)"] if log.torn else []


def _seconds(log: Log, r: Loop) -> float:
    return r.ticks / log.rate(r.item)


def compare(teach_log: Log, run_log: Log) -> str:
    """Teaching time next to reproduction time (the paper's E6: 47 s -> 17 s)."""
    taught_s = _teaching_summary(teach_log).get("duration_s")
    per_loop = [_seconds(run_log, r) for r in loops(run_log) if r.complete]
    if not per_loop:
        return " reproduction: no complete loop"
    loop_s = sum(per_loop) / len(per_loop)
    if not _number(taught_s) or taught_s <= 0:
        return (f" reproduction {num(loop_s, '.1f')} s per loop (the teaching time is unknown: "
                "the session has no summary)")
    return (f" teaching {num(taught_s, '.1f')} s -> reproduction {num(loop_s, '.1f')} s per loop "
            f"({num(loop_s / taught_s, '.2f')} of the teaching time)")


def table(log: Log) -> str:
    """The per-loop table of a run: displacement (when the pose is known), ticks, time."""
    everything = loops(log)
    rows = [r for r in everything if r.complete]
    pose = log.pose_known
    width = max([16] + [len(shown(r.motion)) for r in rows])
    lines = [f"{log.text('plan')} on {log.text('robot')} ({log.text('backend')}, "
             f"{log.text('clock')} clock, balancer {'on' if log.run.get('balance') else 'off'})"]
    if not pose and log.ticks:
        lines.append(f"{_no_pose(log)}: loops and times only, no displacement")
    lines.append("")
    head = ["loop", "motion".ljust(width)] + \
        (["dx [m]".rjust(7), "dy [m]".rjust(7), "dyaw [deg]"] if pose else []) + \
        ["ticks", "time [s]"]
    lines += [" " + "  ".join(head), " " + "  ".join("-" * len(h) for h in head)]
    for i, r in enumerate(rows, 1):
        cells = [str(i).rjust(4), shown(r.motion).ljust(width)]
        if pose:
            cells += [_cell(r.dx, "+7.3f", 7), _cell(r.dy, "+7.3f", 7),
                      _cell(r.dyaw_deg, "+10.1f", 10)]
        cells += [str(r.ticks).rjust(5), num(_seconds(log, r), "8.1f")]
        lines.append(" " + "  ".join(cells))
    if not rows:
        lines.append(" (no complete loop)")
    lines += _per_motion(log, rows)
    cut = everything[-1] if everything and not everything[-1].complete else None
    if cut:
        lines.append(f" not a loop: {shown(cut.motion)} loop {cut.loop} stopped in "
                     f"`{shown(cut.state)}` after "
                     f"{cut.ticks} ticks ({num(_seconds(log, cut), '.1f')} s)")
    if log.ticks:
        last = log.ticks[-1]
        seconds = num(last["time"] - log.ticks[0]["time"], ".1f")
        lines += ["", f" {len(log.ticks)} ticks, {seconds} s"]
        p = last["pose"]
        lines.append(f" final pose: x {num(p['x'], '+.3f')} m, y {num(p['y'], '+.3f')} m, "
                     f"yaw {num(p['yaw_deg'], '+.1f')} deg" if p else
                     f" final pose: unknown ({_why_no_pose(log)})")
    else:
        lines += ["", " no ticks: the run stopped before its first tick"]
    counted = (log.summary or {}).get("loops")
    if isinstance(counted, int) and counted != len(rows):
        lines.append(f" (the run's summary counts {counted} loops)")
    faults = (log.summary or {}).get("faults")
    if not isinstance(faults, list):
        faults = [t["fault"] for t in log.ticks if t["fault"]]
    lines += [f" FAULT: {shown(fault)}" for fault in faults]
    if log.summary is None:
        lines.append(" (the run did not end by itself: no summary in the log)")
    return "\n".join(lines + _torn(log))


def _cell(value: float | None, spec: str, width: int) -> str:
    return "unknown".rjust(width) if value is None else num(value, spec)


def _per_motion(log: Log, rows: list[Loop]) -> list[str]:
    by_motion: dict[str, list[Loop]] = {}
    for r in rows:
        by_motion.setdefault(r.motion, []).append(r)
    lines = [""] if by_motion else []
    for motion, rs in by_motion.items():
        n = len(rs)
        text = f" {shown(motion)}: {n} loop{'s' if n != 1 else ''}, per loop "
        moved = [r for r in rs if r.dx is not None]
        if len(moved) == n:
            travel = sum(math.copysign(math.hypot(r.dx, r.dy), r.dx) for r in rs) / n
            text += (f"{num(travel, '+.3f')} m of travel, "
                     f"{num(sum(r.dyaw_deg for r in rs) / n, '+.1f')} deg of yaw, ")
        lines.append(text + f"{num(sum(_seconds(log, r) for r in rs) / n, '.1f')} s")
    return lines
