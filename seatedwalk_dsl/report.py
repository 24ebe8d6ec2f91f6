"""`sw report LOG`: what a run did, from its telemetry log (read and checked by
seatedwalk_dsl.logs); `--plots DIR` draws it (seatedwalk_dsl.plots).

Works from the ticks alone, so the log of a run that was killed reports too. Loops are
counted the way the engine counts them: a loop is complete on the tick where its last
state's condition holds; a loop cut short (a fault, an e-stop, a kill) is not a loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .logs import Log, is_number, shown, teaching_summary


def num(value: float, spec: str) -> str:
    """`format(value, spec)`, never `-0.000`: a value that rounds to zero has no sign."""
    text = format(value, spec)
    if text.lstrip().startswith("-") and float(text) == 0:
        text = format(0.0, spec)
    return text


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
    """(index of the tick before, ticks) of every run of state ticks of one (item, loop);
    loop 0 is no loop (p_init; a recording's ticks before its first mark)."""
    out, current = [], None
    for i, tick in enumerate(ticks):
        if tick["state"] == "p_init" or tick["loop"] == 0:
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
        if "exit" in last:  # the log says where the last exit led: only `loop` ends a loop
            complete = last["exit"]["to"] == "loop"
        out.append(Loop(first["item"], first["motion"], first["loop"], *moved, len(group),
                        first["time"], last["time"], complete, last["state"], end))
    if out and not out[-1].complete and "exit" not in groups[-1][1][-1]:
        done = sum(r.complete for r in out)
        counted = log.summary.get("loops") if log.summary else None
        if isinstance(counted, int) and not isinstance(counted, bool):
            out[-1].complete = counted > done
        else:
            out[-1].complete = _holds(log, groups[-1][1])
    return out


# -- text --------------------------------------------------------------------------------

def unit_of(log: Log, motion: str, state: str) -> str:
    """The unit of `state`'s sensor, as printed; `(unit unknown)` when the log cannot say."""
    return shown(log.units.get((motion, state), "(unit unknown)"))


def _why_no_pose(log: Log) -> str:
    return "the hardware has no odometry" if log.run.get("backend") == "hardware" else \
        "the log has no chair pose"


def no_pose(log: Log) -> str:
    """Why the log has no displacement, as printed."""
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
    t = teaching_summary(log)
    taught = t.get("taught") if isinstance(t.get("taught"), dict) else {}
    units = t.get("units") if isinstance(t.get("units"), dict) else {}
    for state, count in spans.items():
        text = _taught(log, motion, state, taught, units) or "not taught"
        lines.append(f" {shown(state):<16} {num(count / log.rate(0), '6.1f')} s  {text}")
    if t:
        lines += ["", f" {shown(t.get('status', '?'))} in "
                  f"{num(t.get('duration_s', math.nan), '.1f')} s ({t.get('ticks', '?')} ticks)"]
        lines += [f" FAULT: {shown(fault)}" for fault in t.get("faults") or []]
    else:
        lines += ["", " (the session did not end by itself: no summary in the log)"]
    return "\n".join(lines + _torn(log))



def _taught(log: Log, motion, state: str, taught: dict, units: dict) -> str:
    """What a session taught a state, as printed: `C = 45.2 N, C_load = 12 N` (`C` is kept
    under the state's name, `C_name` under `STATE.C_name`; a unit the summary does not
    give is the state's sensor's)."""
    parts = []
    for key, value in taught.items():
        if (key == state or key.startswith(f"{state}.")) and is_number(value):
            unit = units.get(key)
            unit = shown(unit) if isinstance(unit, str) else unit_of(log, motion, state)
            parts.append(f"{shown(key.partition('.')[2] or 'C')} = {num(value, '.4g')} {unit}")
    return ", ".join(parts)


def _torn(log: Log) -> list[str]:
    return [f" (line {log.torn} is cut off, as a kill mid-write leaves it: the ticks "
            "before it are reported)"] if log.torn else []


def _seconds(log: Log, r: Loop) -> float:
    return r.ticks / log.rate(r.item)


def compare(teach_log: Log, run_log: Log) -> str:
    """Teaching time next to reproduction time (the paper's E6: 47 s -> 17 s)."""
    taught_s = teaching_summary(teach_log).get("duration_s")
    per_loop = [_seconds(run_log, r) for r in loops(run_log) if r.complete]
    if not per_loop:
        return " reproduction: no complete loop"
    loop_s = sum(per_loop) / len(per_loop)
    if not is_number(taught_s) or taught_s <= 0:
        return (f" reproduction {num(loop_s, '.1f')} s per loop (the teaching time is unknown: "
                "the session has no summary)")
    return (f" teaching {num(taught_s, '.1f')} s -> reproduction {num(loop_s, '.1f')} s per loop "
            f"({num(loop_s / taught_s, '.2f')} of the teaching time)")


def _branches(log: Log) -> list[str]:
    """The exits taken other than a state's first `until` (or a posture state's arrival) to
    the next state: where the run branched, a time bound or a limit led on, or a guard
    (`on`) fired."""
    order = {m: [e.get("name") for e in entries if isinstance(e, dict)]
             for m, entries in (log.run.get("states") or {}).items() if isinstance(entries, list)}
    taken: dict[tuple, int] = {}
    for tick in log.ticks:
        exit_ = tick.get("exit")
        if exit_ is None:
            continue
        names = order.get(tick["motion"], [])
        i = names.index(tick["state"]) if tick["state"] in names else len(names)
        plain = names[i + 1] if i + 1 < len(names) else "loop"
        first = exit_["by"] == "arrive" or exit_["by"] == "until" and exit_["index"] == 0
        if first and exit_["to"] == plain:
            continue
        what = exit_["by"] + (f" #{exit_['index'] + 1}" if exit_["index"] is not None else "")
        key = (tick["motion"], tick["state"], what, exit_["to"])
        taken[key] = taken.get(key, 0) + 1
    if not taken:
        return []
    lines = ["", " exits taken besides each state's first `until` (or arrival) to the next "
             "state:"]
    for (motion, state, what, to), n in sorted(taken.items()):
        lines.append(f"   {shown(motion)}.{shown(state)}: {shown(what)} -> {shown(to)}"
                     f"  x{n}")
    return lines


def table(log: Log) -> str:
    """The per-loop table of a run: displacement (when the pose is known), ticks, time."""
    everything = loops(log)
    rows = [r for r in everything if r.complete]
    pose = log.pose_known
    width = max([16] + [len(shown(r.motion)) for r in rows])
    lines = [f"{log.text('plan')} on {log.text('robot')} ({log.text('backend')}, "
             f"{log.text('clock')} clock, balancer {'on' if log.run.get('balance') else 'off'})"]
    if log.recording:
        lines = [_recorded(log)]
    if not pose and log.ticks:
        lines.append(f"{no_pose(log)}: loops and times only, no displacement")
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
    lines += _per_motion(log, rows) + _branches(log)
    cut = everything[-1] if everything and not everything[-1].complete else None
    if log.recording:  # a loop is a repetition: the ticks from one mark to the next
        marks = sum(1 for t in log.ticks if t.get("mark"))
        lines.append(f" {marks} mark{'s' if marks != 1 else ''}: each loop above is a "
                     "repetition, from one mark to the next")
        if cut:
            lines.append(f" after the last mark: {cut.ticks} tick{'s' if cut.ticks != 1 else ''}"
                         f" ({num(_seconds(log, cut), '.1f')} s), not a repetition")
        cut = None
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


def _recorded(log: Log) -> str:
    """A recording's first line: what, where, how."""
    script = log.run.get("script")
    how = f"script {shown(script)}" if isinstance(script, str) else \
        f"{log.text('panel')} panel"
    return (f"recording {log.text('record')} on {log.text('robot')} ({log.text('backend')}, "
            f"{how}, {log.text('clock')} clock, balancer "
            f"{'on' if log.run.get('balance') else 'off'})")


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
