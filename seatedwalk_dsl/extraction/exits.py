"""The exit of each state: the reading and direction that explain where the operator
stopped, and its threshold.

Candidates are every sensor and derived sensor of the robot, and each of the state's own
targets (a joint's or a group's commanded angle; a joint the state does not move could
only be true on entry or never). For each, over the repetitions of the state:

- the *stop* value is the reading of the posture the operator stopped at (the tick after
  the last move reads it); the *entry* value the reading of the posture the state began
  at; the direction is `<=` if the reading fell from entry to stop, else `>=`;
- the threshold C lies between the readings before the stops and the stops (the operator
  stops at the first reading that meets the condition): the middle of that bracket, or
  the mean of the stops when there is none; a sensor stopped at the bottom of its range
  (most of its stops read 0 N, and their mean is within two noise widths of it) keeps
  exactly that value, and is judged with it;
- **consistency**: the spread of the stop values, translated into the control `u` by the
  reading's change per unit of `u` over the state — how far apart, in the target's own
  unit, the postures are at which this candidate says "stop". A command has no noise:
  its spread is its own;
- **noise margin**: how far the reading travelled from entry to C, in its measured noise
  (at least 2 to be clear of it; a command is noise-free); an entry that reads the bottom
  of its range within the noise starts there (a lifted foot reads its noise clipped at 0);
- **early firing**: whether any reading before the stop already satisfied `reading OP C`
  (the state would have fired early).

The winner: among the candidates clear of noise that never fire early, those whose
consistency is within one tick's travel (and, for a sensor, its noise as a change of u)
of the best are tied, and of them a sensor wins
over a commanded angle (the method's exits compare a sensor the control moves; an angle is
the exit where no sensor explains the stop); of the tied sensors, one that makes or breaks
a contact first (it starts at the bottom of its range and leaves it, or stops there: a
foot put down or lifted, what an operator waits for), then a derived sensor over its parts
(the feet's sum does not depend on how the load splits between them), then the one
travelling most noise widths. Without such a candidate, the one with the fewest faults is
taken, and the report says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .align import Alignment
from .recording import Recording, lower_bound, unit
from .segment import Segment, Target

CLEAR_SIGMA = 2.0  # a reading must travel this many noise widths to be clear of noise
ZERO_SIGMA = 2.0  # a stop this close to the bottom of a sensor's range is at the bottom


@dataclass
class Stop:
    """One repetition of a state in one recording."""

    recording: int
    segment: Segment
    approach_end: int  # the first tick at which u reached where it stopped
    du: float  # u's travel, entry to stop
    step: float  # |change of u| per moving tick at which half the travel was made
    speed: float  # the same per second
    stop_tick: int  # the tick whose reading is the stop's (as logged)


@dataclass
class Candidate:
    reading: str
    kind: str  # "sensor" or "joint"
    unit: str
    op: str = ">="
    threshold: float = math.nan
    stops: list[float] = field(default_factory=list)
    entries: list[float] = field(default_factory=list)
    noise: float | None = None
    travel_sigma: float = math.inf  # |C - entry| / noise
    sensitivity: float = math.nan  # |change| per unit of u
    u_spread: float = math.inf  # spread of the stops, in u
    early: int = 0  # readings before a stop that satisfy the condition
    zero_kept: bool = False
    contact: bool = False  # it left the bottom of its range (>=) or reached it (<=)
    derived: bool = False  # a derived sensor (a sum of measured ones)
    verdict: str = ""

    @property
    def clear(self) -> bool:
        return self.kind == "joint" or self.travel_sigma >= CLEAR_SIGMA

    @property
    def noise_u(self) -> float:
        """The reading's noise as a change of u (0 for a command)."""
        if self.kind == "joint" or not self.noise or not self.sensitivity:
            return 0.0
        return self.noise / self.sensitivity if math.isfinite(self.sensitivity) else 0.0

    @property
    def spread(self) -> float:
        return max(self.stops) - min(self.stops) if self.stops else math.nan

    @property
    def good(self) -> bool:
        return self.clear and self.early == 0 and math.isfinite(self.u_spread)


@dataclass
class StateExit:
    index: int
    segment: Segment  # the first repetition's
    stops: list[Stop]
    candidates: list[Candidate]
    winner: Candidate | None
    why: str
    step_per_tick: float  # median over the repetitions, in each log's own rate


def _primary(seg: Segment) -> Target:
    return seg.targets[0]


def reading_of(target: Target, rec: Recording) -> tuple[str, int, int]:
    """The name a condition reads a target by (its first member if not mirrored), the
    joint's column in `rec.cmd`, and the sign."""
    j, sign = target.members[0]
    name = rec.joint_names[j] if (sign > 0 or len(target.members) == 1) else target.name
    return name, j, sign


def stop_of(r: int, rec: Recording, seg: Segment) -> Stop:
    target = _primary(seg)
    j, sign = target.members[0]
    u = rec.cmd[:, j] * sign
    final, entry = u[seg.end], u[seg.start - 1]
    du = final - entry
    ticks = np.arange(seg.start, seg.end + 1)
    reached = ticks[(u[ticks] - final) * np.sign(du) >= -1e-9] if du != 0 else ticks[-1:]
    approach_end = int(reached[0]) if len(reached) else seg.end
    moves = np.abs(np.diff(u[seg.start - 1:approach_end + 1]))
    step = _pace(moves[moves > 0])
    stop_tick = min(seg.end + 1, len(u) - 1)
    return Stop(r, seg, approach_end, float(du), step, step * rec.rate,
                int(rec.ticks[stop_tick]))


def _pace(moves: np.ndarray) -> float:
    """A repetition's step: the change per tick at which half its travel was made (the
    median weighted by travel). An operator slows down near the wanted value to stop on
    it, for a few ticks of little travel; the program stops on the tick its condition
    holds, so the step is the pace of the travel, not of those last ticks."""
    if not len(moves):
        return 0.0
    ordered = np.sort(moves)
    half = np.searchsorted(np.cumsum(ordered), ordered.sum() / 2)
    return float(ordered[min(half, len(ordered) - 1)])


def _values(values: np.ndarray, seg: Segment, stop: Stop, sensor: bool):
    """(entry, stop, approach) of a reading: a sensor reads the posture of the tick
    before (tick k reads the command of tick k - 1); a command is its own posture."""
    k0, k1, a = seg.start, seg.end, stop.approach_end
    if sensor:
        return values[k0], values[min(k1 + 1, len(values) - 1)], values[k0:a + 1]
    return values[k0 - 1], values[k1], values[k0 - 1:a]


def weigh(recs: list[Recording], alignment: Alignment, noise: dict[str, tuple]) -> list[StateExit]:
    out = []
    for i in range(len(alignment.cycle)):
        reps = [(rep.recording, rep.segments[i]) for rep in alignment.repetitions]
        seg = reps[0][1]
        if seg.kind == "go":
            stops = [Stop(r, s, s.end, 0.0, 0.0, 0.0,
                          int(recs[r].ticks[min(s.end + 1, len(recs[r].ticks) - 1)]))
                     for r, s in reps]
            out.append(StateExit(i, seg, stops, [], None, "a posture: it ends on arrival", 0.0))
            continue
        out.append(_weigh_state(i, recs, reps, noise))
    return out


def _weigh_state(i, recs, reps, noise) -> StateExit:
    stops = [stop_of(r, recs[r], s) for r, s in reps]
    robot = recs[0].robot
    tick_travel = max(s.step for s in stops)
    du = float(np.mean([s.du for s in stops]))
    cands = []
    for name in list(robot.sensors) + list(robot.derived):
        cands.append(_candidate(name, "sensor", unit(robot, name),
                                [recs[r].readings[name] for r, _ in reps], reps, stops, du,
                                noise.get(name, (None, 0))[0], lower_bound(robot, name)))
        cands[-1].derived = name in robot.derived
    primary = _primary(reps[0][1])
    for target in reps[0][1].targets:
        name, column, sign = reading_of(target, recs[0])
        s = sign if name == target.name else 1
        cands.append(_candidate(name, "joint", robot.angle_unit,
                                [recs[r].cmd[:, column] * s for r, _ in reps], reps, stops,
                                du * target.ratio / primary.ratio, 0.0, None))
    winner, why = choose(cands, tick_travel)
    step = float(np.median([s.step for s in stops])) * (1 if du >= 0 else -1)
    return StateExit(i, reps[0][1], stops, cands, winner, why, step)


def _candidate(name, kind, unit_, series, reps, stops, du, sigma, floor) -> Candidate:
    c = Candidate(name, kind, unit_, noise=sigma)
    approaches = []
    for values, (_, seg), stop in zip(series, reps, stops):
        e, v, a = _values(values, seg, stop, kind == "sensor")
        c.entries.append(float(e))
        c.stops.append(float(v))
        approaches.append(np.asarray(a, dtype=float))
    stops_ = np.array(c.stops)
    entries = np.array(c.entries)
    if not np.isfinite(stops_).all() or not np.isfinite(entries).all():
        c.verdict = "missing readings at a stop"
        c.u_spread = math.inf
        c.travel_sigma = 0.0
        return c
    change = float(np.mean(stops_ - entries))
    c.op = "<=" if change < 0 else ">="
    c.threshold = _bracketed(c.op, stops_, approaches)
    if kind == "sensor":
        if sigma is None or sigma <= 0:
            c.travel_sigma = 0.0
            c.verdict = "noise not measured"
        else:
            at_floor = np.count_nonzero(stops_ <= floor) * 2 > len(stops_)
            mean = float(np.mean(stops_))
            if floor is not None and at_floor and abs(mean - floor) <= ZERO_SIGMA * sigma:
                c.threshold, c.zero_kept = float(floor), mean != floor
            start = _entry(entries, floor, sigma)
            c.travel_sigma = abs(c.threshold - start) / sigma
            c.contact = floor is not None and (
                c.threshold == floor if c.op == "<=" else start == floor)
    c.sensitivity = abs(change) / abs(du) if du else math.nan
    if c.sensitivity and math.isfinite(c.sensitivity) and c.sensitivity > 0:
        c.u_spread = (float(stops_.max() - stops_.min())) / c.sensitivity
    holds = (lambda x: x <= c.threshold) if c.op == "<=" else (lambda x: x >= c.threshold)
    c.early = int(sum(int(np.count_nonzero(holds(a[np.isfinite(a)]))) for a in approaches))
    return c


def _entry(entries: np.ndarray, floor: float | None, sigma: float) -> float:
    """Where a reading started from: the mean of its entries, or the bottom of its range
    when they read it within the noise (a foot in the air reads its noise clipped at 0 N,
    whose mean is above 0 though the load is none), as a stop at the bottom is kept."""
    mean = float(np.mean(entries))
    if floor is not None and np.count_nonzero(entries <= floor + ZERO_SIGMA * sigma) * 2 > \
            len(entries) and abs(mean - floor) <= ZERO_SIGMA * sigma:
        return float(floor)
    return mean


def _bracketed(op: str, stops: np.ndarray, approaches: list[np.ndarray]) -> float:
    """The threshold that stops every repetition where the operator stopped it: the
    operator stops at the first reading that meets the condition, so for `>=` every stop
    reads at least C and every reading before it less (for `<=` the other way round).
    C lies between the readings before the stops and the stops; the middle of that
    bracket, when there is one. The mean of the stops would be above C for `>=` by the
    last tick's change and by the noise (a first reading past a level is past it), which
    is most of a small threshold such as 1.92 N; without a bracket (a reading the
    operator did not stop by), the mean of the stops."""
    before = np.concatenate([a for a in approaches if len(a)] or [np.array([])])
    before = before[np.isfinite(before)]
    if op == ">=":
        low, high = (before.max() if len(before) else -math.inf), stops.min()
    else:
        low, high = stops.max(), (before.min() if len(before) else math.inf)
    if len(before) and low < high:
        return float((low + high) / 2)
    return float(np.mean(stops))


def choose(cands: list[Candidate], tick_travel: float) -> tuple[Candidate | None, str]:
    good = [c for c in cands if c.good]
    for c in cands:
        problems = []
        if not c.clear:
            problems.append(f"travels {c.travel_sigma:.1f} noise widths (< {CLEAR_SIGMA:g})")
        if c.early:
            problems.append(f"fires early ({c.early} readings before a stop hold)")
        if not math.isfinite(c.u_spread):
            problems.append(c.verdict or "does not change with u")
        c.verdict = "; ".join(problems) if problems else "good"
    pool = good or [c for c in cands if math.isfinite(c.u_spread)]
    if not pool:
        return None, "no reading changes with the control"
    best = min(c.u_spread for c in pool)
    tied = [c for c in pool if c.u_spread <= best + tick_travel + c.noise_u + 1e-9]
    sensors = sorted((c for c in tied if c.kind == "sensor"),
                     key=lambda c: (not c.contact, not c.derived, -c.travel_sigma))
    joints = [c for c in tied if c.kind == "joint"]
    winner = (sensors or joints)[0]
    if not good:
        why = (f"no candidate is good; {winner.reading} {winner.op} C has the most "
               "consistent stops of those that change")
    elif sensors:
        why = (f"its stops agree within {winner.u_spread:.2f} of u (best {best:.2f}, one tick "
               f"travels {tick_travel:.2f}); a sensor the control moves, "
               + ("making or breaking a contact (it leaves or reaches the bottom of its "
                  "range), " if winner.contact else "") +
               f"travelling {winner.travel_sigma:.0f} noise widths" + (
                   f", ahead of {', '.join(c.reading for c in sensors[1:] + joints)}"
                   if len(tied) > 1 else ""))
    else:
        sensed = [c.u_spread for c in pool if c.kind == "sensor"]
        others = (f"the best sensor's agree within {min(sensed):.2f}" if sensed else
                  "no sensor is clear of its noise and never early")
        why = (f"no sensor explains the stop as well: its stops agree within "
               f"{winner.u_spread:.2f} of u (one tick travels {tick_travel:.2f}); {others}")
    return winner, why
