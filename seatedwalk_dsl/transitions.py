"""Premature transitions: the exits of a run that the robot did not bear out.

A *transition* is a tick on which an exit fired (the `exit` field of a telemetry log,
docs/formats.md). A tick that makes a transition does not step (docs/language.md, "A
tick"), so the joints written on it are the ones its readings were taken at, the
balancer's joint aside; the next tick's snapshot is therefore a **second reading of the
posture the exit fired at**, taken before the next state's first step.

A transition fired by an `until` or an `on` exit is

- **premature** when its condition, evaluated on that second reading, does not hold: the
  reading that fired it (sensor noise, a landing foot's impact) is not what the robot
  shows once it has been held still for one tick;
- **confirmed** when the condition holds on the second reading;
- **unjudged** when there is no second reading (the run ended on that tick: its last
  loop, `stop`, `fail`, a fault; or a reading is missing), and for `within` and
  `at limit`, which fire on time and on a joint limit, not on a reading.

Why this measure:

- It is read from the log alone, so it means the same on the mock, in the simulator and
  on the robot: no model of what the reading "should" have been is needed.
- It judges the exit, not the state after it. Later ticks belong to the next state,
  which moves the robot: in move_forward, bend_knees pulls the chair and (in physics)
  the feet unload as it comes, so a window of several ticks would call nearly every
  `lean_fwd` premature. The tick after the transition reads the robot before that state
  has moved it.
- It is what a dwell (`for D`) is for: a condition that holds on consecutive readings
  is one the robot bears out; a transient holds on one.

Its limit: a second reading is itself noisy. A posture whose true reading sits right at
the threshold is confirmed about half the time, whichever way the exit was written: the
mock's loadcells, their noise clamped at 0 N, satisfy `F_foot <= 0 N` on one reading in
four with the feet in the air, so move_forward's lean_back counts as premature in most
loops although the feet are off. On the mock, whose readings without noise are known,
`noise_free` gives a second opinion: whether the noise-free reading of the posture the
exit fired at holds the condition (see `judge`).

Condition values are read the way the engine reads them: a sensor from the tick's
snapshot, a derived sensor as the sum of its parts, a joint or group as the command of
the tick before (a group as its first member times that member's sign), a computed
reading from its expression. A taught threshold is the one the log's header says was in
force (`--set` included) for the state's primary comparison, else the program's value.

`python -m seatedwalk_dsl.transitions LOG...` prints, per log, each state's verdicts and
the chair's travel per loop, and their sums over the logs (run it from the folder the
runs were started in: a log names its motion file as it was given).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from . import ir, kinematics
from .logs import Log, LogError, load
from .usage import UsageError

PREMATURE, CONFIRMED, UNJUDGED = "premature", "confirmed", "unjudged"


@dataclass(frozen=True)
class Judged:
    """One transition of a run and its verdict (`PREMATURE`, `CONFIRMED`, `UNJUDGED`)."""

    tick: int  # its place in the log: the tick number, from 0
    item: int
    motion: str
    state: str
    loop: int
    by: str  # until, on, within, at limit, arrive
    index: int | None
    to: str
    dwell: int | None
    verdict: str
    fired: float | None = None  # the primary reading of the condition on the tick it fired
    again: float | None = None  # the same on the second reading
    noise_free: bool | None = None  # the condition on the noise-free reading (when given)

    @property
    def premature(self) -> bool:
        return self.verdict == PREMATURE


NoiseFree = Callable[[dict[str, float]], dict[str, float]]


def judge(log: Log, program: ir.Program, noise_free: NoiseFree | None = None
          ) -> list[Judged]:
    """Every transition of `log` (a run of `program`), judged as the module says.

    `noise_free`, when given, maps a tick's commanded joints to the backend's readings
    without noise at that posture (the mock can say; `MockRobot.noise_free`): each
    judged transition then also says whether that reading holds the condition."""
    ticks, out = log.ticks, []
    header = log.run.get("states") or {}
    for k, tick in enumerate(ticks):
        fired = tick.get("exit")
        if fired is None:
            continue
        motion = program.motions.get(tick["motion"])
        exit_ = _exit(motion, tick["state"], fired) if motion is not None else None
        base = dict(tick=tick.get("tick", k), item=tick["item"], motion=tick["motion"],
                    state=tick["state"], loop=tick["loop"], by=fired["by"],
                    index=fired["index"], to=fired["to"], dwell=fired["dwell"])
        if exit_ is None or k == 0:
            out.append(Judged(**base, verdict=UNJUDGED))
            continue
        state = next((s for s in motion.states if s.name == tick["state"]), None)
        limits = _thresholds(motion, state, header.get(tick["motion"]))
        robot = program.robots.get(motion.robot)
        now = _reading(tick, ticks[k - 1], robot)
        holds_now, s_now = _holds(exit_.condition, now, limits)
        then = _reading(ticks[k + 1], tick, robot) if k + 1 < len(ticks) else None
        holds_then, s_then = _holds(exit_.condition, then, limits) if then else (None, None)
        verdict = UNJUDGED if holds_then is None else CONFIRMED if holds_then else PREMATURE
        clean = None
        if noise_free is not None and holds_now is not None:
            clean = _holds(exit_.condition, {**noise_free(ticks[k - 1]["joints"]),
                                             **_joints(ticks[k - 1], robot)}, limits)[0]
        out.append(Judged(**base, verdict=verdict, fired=s_now, again=s_then, noise_free=clean))
    return out


def premature(judged: list[Judged]) -> list[Judged]:
    return [j for j in judged if j.premature]


def tally(judged: list[Judged]) -> dict[str, dict[str, int]]:
    """Per state (`on` exits as `on[i]`): how many transitions had each verdict."""
    out: dict[str, dict[str, int]] = {}
    for j in judged:
        key = f"on[{j.index}]" if j.by == "on" else j.state
        counts = out.setdefault(key, {PREMATURE: 0, CONFIRMED: 0, UNJUDGED: 0})
        counts[j.verdict] += 1
    return out


# -- reading a condition off the log -----------------------------------------------------

def _exit(motion: ir.Motion, state_name: str, fired: dict) -> ir.Exit | None:
    """The exit the log says fired, when it reads sensors (`until`, `on`)."""
    if fired["by"] == "on":
        exits = motion.on_exits
    elif fired["by"] == "until":
        state = next((s for s in motion.states if s.name == state_name), None)
        exits = state.exits if state is not None else ()
    else:
        return None
    index = fired["index"]
    return exits[index] if isinstance(index, int) and 0 <= index < len(exits) else None


def _joints(before: dict, robot=None) -> dict[str, float]:
    """A condition reads a joint's command as of the tick before, and a point's coordinate
    (`point:lfoot.x`) in that posture (the robot's kinematic model, when it has points)."""
    joints = before.get("joints") or {}
    out = {f"joint:{name}": value for name, value in joints.items()}
    points = robot.body.points if robot is not None and robot.body is not None else {}
    if points and all(isinstance(joints.get(j), (int, float)) for j in robot.joints):
        model = kinematics.model(robot)
        q = model.vector(joints)
        for point in points:
            for axis, value in zip(kinematics.AXES, model.position(point, q)):
                out[f"point:{point}.{axis}"] = float(value)
    return out


def _reading(tick: dict, before: dict, robot=None) -> dict[str, float] | None:
    """What a condition reads on `tick`: its snapshot, and the joints of `before`; None
    for a tick whose snapshot could not be read (a fault's: null or NaN readings)."""
    sensors = tick.get("sensors")
    if not isinstance(sensors, dict) or tick.get("fault") is not None:
        return None
    known = {name: v for name, v in sensors.items()
             if isinstance(v, (int, float)) and math.isfinite(v)}
    return {**known, **_joints(before, robot)}


def _thresholds(motion: ir.Motion, state: ir.State | None, header) -> dict[int, float]:
    """id(comparison) -> the threshold in force for each taught one that the header
    states (the state's primary comparison, as the log reports `s` and `C` by it)."""
    if state is None or state.primary is None or not isinstance(header, list):
        return {}
    entry = next((e for e in header if isinstance(e, dict) and e.get("name") == state.name),
                 None)
    value = entry.get("threshold") if entry else None
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return {}
    return {id(state.primary): float(value)}


def _holds(cond, values: dict | None, limits: dict[int, float]
           ) -> tuple[bool | None, float | None]:
    """(whether `cond` holds on `values`, the reading of its first comparison); None
    where a reading or a threshold is missing."""
    if values is None:
        return None, None
    first = ir.comparisons(cond)[0]
    return _eval(cond, values, limits), _value(first.sensor, values)


def _eval(cond, values: dict, limits: dict[int, float]) -> bool | None:
    if cond.kind == "compare":
        s = _value(cond.sensor, values)
        c = limits.get(id(cond), _threshold(cond.threshold))
        if s is None or c is None:
            return None
        return s <= c if cond.op == "<=" else s >= c
    parts = [_eval(p, values, limits) for p in cond.parts]
    if None in parts:
        return None
    return all(parts) if cond.kind == "and" else any(parts)


def _threshold(t) -> float | None:
    if t.kind == "fixed":
        return t.value.value
    return t.effective(t.value.value) if t.value is not None else None


def _value(sensor: ir.SensorRef, values: dict) -> float | None:
    kind = sensor.kind
    if kind in ("joint", "group"):
        first = sensor.members[0]
        v = values.get(f"joint:{first.joint}")
        return None if v is None else first.sign * v
    if kind == "derived":
        parts = [values.get(p) for p in sensor.parts]
        return None if None in parts else math.fsum(parts)
    if kind == "computed":
        return _expr(sensor.expr, values)
    if kind == "point":
        return values.get(f"point:{sensor.point}.{sensor.axis}")
    return values.get(sensor.name)


def _expr(expr, values: dict) -> float | None:
    if isinstance(expr, ir.SensorRef):
        return _value(expr, values)
    args = [_expr(a, values) for a in expr.args]
    if None in args:
        return None
    if expr.op == "abs":
        return abs(args[0])
    return math.fsum(c * a for c, a in zip(expr.coeffs, args))


# -- python -m seatedwalk_dsl.transitions LOG... -----------------------------------------

def program_of(log: Log) -> ir.Program | None:
    """The program the log's header names, checked (None if it no longer checks)."""
    from .loader import Loader

    file = log.run.get("file")
    if not isinstance(file, str) or not Path(file).is_file():
        return None
    program, _ = Loader().program(Path(file))
    return program


def summary(names: list[str]) -> str:
    """Each log's verdicts per state and travel per loop, then the totals."""
    lines, total, travel = [], {}, []
    for name in names:
        log = load(name)
        program = program_of(log)
        if program is None:
            raise UsageError(f"{name}: its motion file {log.run.get('file')!r} does not "
                             "check (or is gone): the exits cannot be read")
        counts = tally(judge(log, program))
        dx = [lp["dx"] for lp in (log.summary or {}).get("per_loop", []) if lp["dx"] is not None]
        travel += dx
        cells = ", ".join(f"{state} {c[PREMATURE]}/{c[PREMATURE] + c[CONFIRMED]}"
                          for state, c in counts.items())
        mean = f"{sum(dx) / len(dx):+.4f} m a loop over {len(dx)}" if dx else "no loops"
        lines.append(f"{name}: premature/judged {cells}; {mean}")
        for state, c in counts.items():
            into = total.setdefault(state, {PREMATURE: 0, CONFIRMED: 0, UNJUDGED: 0})
            for verdict, n in c.items():
                into[verdict] += n
    premature_n = sum(c[PREMATURE] for c in total.values())
    judged_n = premature_n + sum(c[CONFIRMED] for c in total.values())
    mean = f"{sum(travel) / len(travel):+.4f} m a loop over {len(travel)}, least " \
           f"{min(travel):+.4f}" if travel else "no loops"
    lines.append(f"total: {premature_n} premature of {judged_n} judged "
                 f"({', '.join(f'{s} {c[PREMATURE]}' for s, c in total.items())}); {mean}")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    if not argv or argv[0].startswith("-"):
        print("usage: python -m seatedwalk_dsl.transitions LOG...", file=sys.stderr)
        return 2
    try:
        print(summary(argv))
    except (UsageError, LogError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2 if isinstance(err, UsageError) else 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
