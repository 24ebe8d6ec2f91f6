"""The extracted motion as data: recordings -> segments -> repetitions -> exits -> states.

`extract(recordings)` runs the steps; what it returns is what `write` prints and `report`
explains. Steps per tick: each repetition's pace (the speed at which half its travel was
made, in its own log's rate: not the slow last ticks an operator stops on), the
median of those over the repetitions, at the rate of the written motion (the logs' rate),
rounded to two significant digits and never faster than the joints allow. The balancer's
gains are the ones the headers give (`sw record` writes them), else fitted to the logged
torso roll (`T-r = p d + i D`, least squares).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import align as aligning
from .exits import StateExit, weigh
from .recording import Recording, pooled_noise
from .segment import Segment, segments


class ExtractionError(Exception):
    """Recordings that do not make a motion (exit status 1)."""


@dataclass
class State:
    name: str
    kind: str  # drive or go
    steps: list[tuple[str, float]] = field(default_factory=list)  # target, delta u per tick
    posture: list[tuple[str, float]] = field(default_factory=list)  # go: target, angle
    duration_s: float = 0.0  # go
    exit: StateExit | None = None


@dataclass
class Extraction:
    name: str
    recordings: list[Recording]
    rate: float
    balance: tuple[float, float] | None  # (p, i)
    balance_fit: str
    init: list[tuple[str, float]]
    states: list[State]
    alignment: aligning.Alignment
    noise: dict[str, tuple[float | None, int]]
    segments: list[list[Segment]]


def round_sig(x: float, digits: int = 2) -> float:
    if x == 0 or not math.isfinite(x):
        return 0.0
    return round(x, digits - 1 - int(math.floor(math.log10(abs(x)))))


def extract(recordings: list[Recording], name: str) -> Extraction:
    robots = {r.robot.name for r in recordings}
    if len(robots) > 1:
        which = ", ".join(f"{r.name}: {r.robot.name}" for r in recordings)
        raise ExtractionError(f"the logs are of different robots ({which}); extract from "
                              "recordings of one robot")
    groups = {g: recordings[0].robot.members(g) for g in recordings[0].robot.groups}
    per_rec = []
    for rec in recordings:
        index = {j: i for i, j in enumerate(rec.joint_names)}
        mine = {g: tuple((index[j], s) for j, s in m) for g, m in groups.items()
                if all(j in index for j, _ in m)}
        per_rec.append(segments(rec.cmd, rec.times, mine, rec.joint_names))
    if not any(per_rec):
        raise ExtractionError("nothing moved in the logs: no state to extract")
    alignment = aligning.align(per_rec, [r.marks for r in recordings])
    if not alignment.repetitions:
        raise ExtractionError("no repetition found in the logs")
    noise = pooled_noise(recordings)
    exits = weigh(recordings, alignment, noise)
    rate = _rate(recordings)
    states = _states(recordings, alignment, exits, rate)
    first = alignment.repetitions[0]
    init = _init(recordings[first.recording], first.segments[0].start - 1)
    balance, fit = _balance(recordings)
    return Extraction(name, recordings, rate, balance, fit, init, states, alignment, noise,
                      per_rec)


def _rate(recordings: list[Recording]) -> float:
    rates = [r.rate for r in recordings]
    return max(set(rates), key=lambda x: (rates.count(x), -x))


def _names(exits: list[StateExit], recs) -> list[str]:
    out, used = [], {}
    for e in exits:
        seg = e.segment
        if seg.kind == "go":
            base = "posture"
        else:
            way = "up" if seg.targets[0].ratio > 0 else "down"
            base = "_".join(t.name for t in seg.targets) + f"_{way}"
        used[base] = used.get(base, 0) + 1
        out.append(base if used[base] == 1 else f"{base}_{used[base]}")
    return out


def _states(recs, alignment, exits, rate) -> list[State]:
    robot = recs[0].robot
    out = []
    for name, e in zip(_names(exits, recs), exits):
        seg = e.segment
        if seg.kind == "go":
            out.append(_posture(name, recs, alignment, e))
            continue
        speeds = [s.speed for s in e.stops]
        speed = float(np.median(speeds)) if speeds else 0.0
        primary = seg.targets[0]
        limit = min(robot.joints[recs[0].joint_names[j]].max_speed
                    for t in seg.targets for j, _ in t.members)
        fastest = max(abs(t.ratio / primary.ratio) for t in seg.targets)
        speed = min(speed, limit / fastest)
        sign = 1 if primary.ratio > 0 else -1
        step = sign * _floor_round(speed / rate, limit / fastest / rate)
        steps = [(t.name, step if t is primary else round_sig(step * t.ratio / primary.ratio, 3))
                 for t in seg.targets]
        out.append(State(name, "drive", steps=steps, exit=e))
    return out


def _floor_round(x: float, most: float) -> float:
    """`x` to two significant digits, not above `most`, never zero."""
    value = round_sig(x)
    while value > most + 1e-12:
        value = round_sig(value * 0.95)
    return value if value > 0 else round_sig(max(x, 1e-3))


def _posture(name, recs, alignment, e) -> State:
    seg = e.segment
    i = e.index
    values = {}
    durations = []
    for rep in alignment.repetitions:
        s = rep.segments[i]
        rec = recs[rep.recording]
        durations.append((s.end - s.start + 1) / rec.rate)
        for j in seg.moved:
            values.setdefault(j, []).append(rec.cmd[s.end, j])
    rec = recs[0]
    angles = {rec.joint_names[j]: round(float(np.mean(v)), 3) for j, v in values.items()}
    # a posture state may be entered from anywhere: no faster than a joint's maximum speed
    # from the far end of its range
    joints = rec.robot.joints
    safe = max(max(a - joints[j].lower, joints[j].upper - a) / joints[j].max_speed
               for j, a in angles.items())
    duration = max(float(np.median(durations)), safe)
    return State(name, "go", posture=_grouped(angles, rec.robot),
                 duration_s=math.ceil(duration * 10 - 1e-9) / 10, exit=e)


def _grouped(values: dict[str, float], robot) -> list[tuple[str, float]]:
    """Joint values written with the robot's groups where every member agrees."""
    out, left = [], dict(values)
    for g in robot.groups:
        members = robot.members(g)
        if all(j in left for j, _ in members):
            u = left[members[0][0]] * members[0][1]
            if all(abs(left[j] * s - u) < 1e-6 for j, s in members):
                out.append((g, u))
                for j, _ in members:
                    del left[j]
    out += list(left.items())
    order = list(robot.joints)

    def first(item):
        name = item[0]
        return order.index(robot.members(name)[0][0] if name in robot.groups else name)

    return sorted(out, key=first)


def _init(rec: Recording, tick: int) -> list[tuple[str, float]]:
    """The posture the first repetition starts from: every joint the recording moved or
    that is not at the robot's seated posture."""
    from .segment import moving

    _, moved_ticks = moving(rec.cmd)
    delta = np.abs(np.diff(rec.cmd, axis=0)).max(axis=0) if len(rec.cmd) > 1 else \
        np.zeros(len(rec.joint_names))
    values = {}
    for j, name in enumerate(rec.joint_names):
        value = float(rec.cmd[tick, j])
        if delta[j] > 0 or abs(value - rec.robot.joints[name].default) > 1e-9:
            values[name] = round(value, 3)
    return _grouped(values, rec.robot)


def _balance(recordings: list[Recording]) -> tuple[tuple[float, float] | None, str]:
    """The balancer's gains fitted to the logs: T-r = p d + i D, D the running sum of d."""
    recs = [r for r in recordings if r.balance and r.robot.buttock]
    if not recs:
        return None, "the logs' headers say the balancer was off"
    given = {r.gains for r in recs}
    if len(given) == 1 and None not in given:
        p, i = given.pop()
        return (p, i), f"the gains the logs' headers give (p {p:g}, i {i:g})"
    b = recs[0].robot.buttock
    rows, outs = [], []
    for rec in recs:
        d = rec.readings[b.left] - rec.readings[b.right]
        ok = np.isfinite(d)
        D = np.cumsum(np.where(ok, d, 0.0))
        out = rec.all_joints[b.joint]
        j = rec.robot.joints[b.joint]
        inside = ok & (out > j.lower + 1e-6) & (out < j.upper - 1e-6)
        rows.append(np.stack([d[inside], D[inside]], axis=1))
        outs.append(out[inside])
    A, y = np.concatenate(rows), np.concatenate(outs)
    if len(y) < 3:
        return (5.0, 0.3), "too few ticks to fit the balancer's gains: p 5.0 i 0.3 assumed"
    (p, i), *_ = np.linalg.lstsq(A, y, rcond=None)
    residual = float(np.sqrt(np.mean((A @ np.array([p, i]) - y) ** 2)))
    p, i = max(0.0, round_sig(float(p))), max(0.0, round_sig(float(i)))
    return (p, i), (f"gains fitted to {len(y)} ticks of {b.joint} (p {p:g}, i {i:g}; "
                    f"rms residual {residual:.3g} {recs[0].robot.angle_unit})")
