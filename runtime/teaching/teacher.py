"""The teaching engine: the constrained teaching method's *teaching* phase (the README, "Teaching").

On the same backends, clock and telemetry as reproduction: go to p_init; then, state by
state, the operator moves `u` (absolute, clamped to the target's limits and
rate-limited to the robot's safe joint speed) and presses *next*, which records the
taught values of the exit being demonstrated from the latest snapshot, each with where
it came from. A state of several targets is driven by the one slider: the first target
follows `u`, every other one moves in the ratio of its step to the first's. A state may
have several exits with taught values: the operator says which one is demonstrated
(by default the one holding the state's primary comparison). *back* re-teaches the
previous state, *stop* ends without a complete file, *e-stop* is a safe stop. The
balancer runs as in reproduction; the safety checks stay on, but a state that is taught
has no timeout: the operator is in charge.

States with nothing to teach — a posture state (`go`), a state whose thresholds are all
fixed — run by themselves, as replay runs them (the engine's general path: the primary
comparison to the next state, a posture to its arrival, within their time bound), with
the operator heard for *stop* and *e-stop*. States before the first one to teach
(re-teaching one state, resuming) are replayed so too, a taught one by the first of its
exits whose values are all known (the one demonstrated), so the robot is in the posture
the state to teach starts from.

Operators (web panel, keyboard, script) implement `poll(view) -> commands`, called
once a tick; `on_taught(index, values)` is called after every *next* with the values
taught (by key) so the caller can save them at once.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from .. import exits
from ..clock import Scheduler
from ..engine import Engine, EStop, SafeStop
from ..results import RunResult
from ..program import NEXT, ExitCode, MotionCode, StateCode
from ..readings import AND, OR
from .view import View, alone, exit_problem

# Commands an operator can give: ("u", value), ("exit", k) (the state's k-th `until` exit,
# from 0), ("next",), ("back",), ("stop",), ("estop",)
BUTTONS = ("next", "back", "stop", "estop")


@dataclass(slots=True)
class Taught:
    """One taught value as captured on *next*: the reading, and where it came from."""

    value: float
    u: float
    tick: int
    time_s: float
    sensors: dict[str, float]
    key: str = ""  # its key in the thresholds file: `STATE` or `STATE.C_name`
    exit: int = 0  # the exit demonstrated (its place among the state's `until` exits)


@dataclass
class TeachResult:
    status: str  # "complete", "stopped", "e-stop", "fault"
    taught: dict[str, Taught]  # by key, in the order taught (a key taught twice: the last)
    faults: list[str]
    ticks: int
    duration_s: float


class _Stopped(BaseException):
    """The operator pressed *stop* while a state ran by itself (raised from its ticks)."""


class Teacher:
    """Teaches one motion on an engine (its backend, clock, listeners and balancer), by
    composing the engine's steps with an operator in charge of `u`.
    `view.states[i]["values"]` may hold earlier values (resume, re-teach)."""

    def __init__(self, engine: Engine, motion: MotionCode, operator, view: View,
                 on_taught=None):
        self.engine = engine
        self.motion = motion
        self.operator = operator
        self.view = view
        self.on_taught = on_taught or (lambda index, values: None)

    def teach(self, first: int = 0, only: int | None = None) -> TeachResult:
        """Teach from state `first` to the last one, or just state `only`."""
        engine = self.engine
        start_index = only if only is not None else first
        taught: dict[str, Taught] = {}
        result = RunResult(self.motion.name)
        cmd = engine.begin()
        start = engine.clock.now()
        scheduler = Scheduler(engine.clock, self.motion.rate_hz)
        status = "complete"
        try:
            self.view.phase = "p_init"
            engine.ramp(self.motion, cmd, scheduler)
            replayed = all(self._alone(i, cmd, scheduler, False, replay=True) == "next"
                           for i in range(start_index))
            status = self._teach(cmd, scheduler, start_index, only, taught) if replayed \
                else "stopped"
        except SafeStop as stop:
            status = "fault"
            result.faults.append(stop.reason)
            engine.hold(cmd, result)
        except (KeyboardInterrupt, EStop) as stop:
            status = "e-stop"
            result.faults.append(f"e-stop{': ' + str(stop) if str(stop) else ''}")
            engine.hold(cmd, result)
        self.view.phase = {"complete": "done", "stopped": "stopped"}.get(status, "fault")
        self.view.message = "; ".join(result.faults)
        return TeachResult(status, taught, result.faults, engine.tick,
                           engine.clock.now() - start)

    def _teach(self, cmd, scheduler, index, only, taught) -> str:
        """The states from `index` on (or `only`): the status they end with."""
        states, last = self.motion.states, len(self.motion.states) - 1
        while True:
            final = only is not None or index == last
            if alone(states[index]):
                outcome = self._alone(index, cmd, scheduler, final)
            else:
                outcome = self._state(index, cmd, scheduler, taught, final,
                                      back=only is None and self._before(index) is not None)
            if outcome == "stopped":
                return "stopped"
            if outcome == "back":
                index = self._before(index)
            elif final:
                return "complete"
            else:
                index += 1

    def _before(self, index: int) -> int | None:
        """The state *back* goes to: the nearest before `index` that is taught."""
        return next((i for i in range(index - 1, -1, -1) if not alone(self.motion.states[i])),
                    None)

    # -- a state the operator teaches ------------------------------------------------------

    def _state(self, index, cmd, scheduler, taught, final: bool, back: bool) -> str:
        """The operator's ticks in state `index`, until *next*, *back* or *stop* (returned)."""
        motion, view, engine = self.motion, self.view, self.engine
        state = motion.states[index]
        balancer = motion.balancer if engine.balance else None
        move = _Move(state, cmd, engine.safe_speed / motion.rate_hz, motion.name)
        view.lower, view.upper = move.bounds
        u = target = move.u0
        chosen = view.states[index]["exit"]
        view.phase, view.message = "teaching", ""
        while True:
            now, values, s = self._sense(state, u, cmd, scheduler)
            readings = {key: read(values, cmd) for e in state.exits for key, read in e.taught}
            self._show(index, chosen, u, target, readings, move.positions(u), values, cmd, now)
            target, command, chosen = self._poll(state, target, chosen)
            if command == "estop":
                raise EStop("operator")
            c = self._c(index)
            if command == "stop":
                engine.record(motion.name, state.name, 1, u, s, c, values, cmd, None)
                engine.tick += 1
                return "stopped"
            if command == "back" and not back:
                view.message = f"`{state.name}` is the first state to teach: nothing to go back to"
                command = None
            exit_ = None
            if command == "next":
                self._capture(index, state, chosen, u, values, cmd, now, taught)
                c = self._c(index)
                nxt = index + 1 if not final else None
                exit_ = {"by": "until", "index": chosen, "dwell": None,
                         "to": motion.states[nxt].name if nxt is not None else "stop"}
                if final:
                    engine.record(motion.name, state.name, 1, u, s, c, values, cmd, None,
                                  exit_=exit_)
                    engine.tick += 1
                    self._show(index, chosen, u, target, readings, move.positions(u), values,
                               cmd, now)
                    return "next"
            elif command is None:
                # move u towards the operator's value, no joint faster than the safe speed
                u, problem = move.apply(u + max(-move.max_du, min(move.max_du, target - u)),
                                        cmd)
                if problem:  # the slider asks a point for more than IK reaches: it stays
                    view.message = problem
                    target = u
            bal = engine.balance_step(motion, values, cmd) if balancer else None
            self._write(cmd)
            engine.record(motion.name, state.name, 1, u, s, c, values, cmd, bal, exit_=exit_)
            engine.tick += 1
            if command in ("next", "back"):
                return command

    def _c(self, index: int) -> float | None:
        """The state's `C` for its records: its primary value as compared, once taught."""
        info = self.view.states[index]
        value = info["taught"]
        return None if value is None else info["scale"] * value + info["offset"]

    def _write(self, cmd) -> None:
        try:
            self.engine.backend.actuators.write(cmd)
        except Exception as err:
            raise SafeStop(f"actuator write failed: {err}") from err

    def _sense(self, state, u, cmd, scheduler):
        """The tick's checked snapshot: (its time, its values, `state`'s s)."""
        engine = self.engine
        now = scheduler.wait()
        try:
            snap = engine.read(now)
        except SafeStop as stop:
            engine.fault_record(self.motion.name, state.name, 1, u, None, cmd, stop.reason)
            raise
        return now, snap.values, engine.sensor_value(state, snap.values, cmd)

    def _poll(self, state, target, chosen):
        """What the operator says this tick: (u's target, clamped to `state`'s limits; the
        first of next/back/stop/estop, or None: at most one a tick; the exit demonstrated).
        A command that is not one is a fault: the operator is broken, not the robot."""
        try:
            polled = self.operator.poll(self.view)
        except Exception as err:  # an operator that fails is a fault, never a crash
            raise SafeStop(f"operator: {err}") from err
        command = None
        for item in polled:
            kind = item[0] if isinstance(item, tuple) and item else None
            if kind == "u":
                value = _number(item[1] if len(item) == 2 else None)
                if value is None:
                    raise SafeStop(f"operator: state `{state.name}`: u = {_shown(item[1:])} is "
                                   f"not a number; stopped with the robot held")
                target = min(self.view.upper, max(self.view.lower, value))
            elif kind == "exit":
                k = item[1] if len(item) == 2 else None
                if not isinstance(k, numbers.Integral) or isinstance(k, bool):
                    raise SafeStop(f"operator: state `{state.name}`: exit {_shown(item[1:])} is "
                                   f"not an exit's number; stopped with the robot held")
                problem = exit_problem(self.view.states[state.index], int(k))
                self.view.message = problem or ""
                chosen = chosen if problem else int(k)
            elif kind in BUTTONS:
                command = command or kind
            else:
                raise SafeStop(f"operator: state `{state.name}`: unknown command "
                               f"{_shown(item)}; stopped with the robot held")
        return target, command, chosen

    def _capture(self, index, state, chosen, u, values, cmd, now, taught) -> None:
        """*next*: the taught values of the exit demonstrated, read from this one snapshot,
        kept with where they came from and handed to `on_taught` at once."""
        engine, info = self.engine, self.view.states[index]
        sensors = {n: round(v, 6) for n, v in zip(engine.sensor_names, values)}
        found = {key: Taught(round(read(values, cmd), 6), round(u, 6), engine.tick, round(now, 6),
                             dict(sensors), key, chosen)
                 for key, read in state.exits[chosen].taught}
        for key, value in found.items():
            taught.pop(key, None)
            taught[key] = value
            info["values"][key] = value.value
        info["taught"] = info["values"].get(info["key"])
        try:
            self.on_taught(index, found)
        except Exception as err:  # e.g. a full disk: the value is still in the result
            raise SafeStop(f"could not save the taught state `{state.name}`: {err}") from err

    def _show(self, index, chosen, u, target, readings, drives, values, cmd, now) -> None:
        view, engine = self.view, self.engine
        view.index, view.exit, view.u, view.target_u = index, chosen, u, target
        view.readings, view.drives = readings, drives
        keys = view.states[index]["exits"][chosen]["keys"] if chosen is not None else []
        view.s = readings[keys[0]] if keys else math.nan
        view.sensors = dict(zip(engine.sensor_names, values))
        view.joints = dict(zip(engine.joints, cmd))
        pose = engine.pose()
        view.pose = None if pose is None else {"x": pose.x, "y": pose.y, "yaw_deg": pose.yaw_deg}
        view.time, view.tick = now, engine.tick

    # -- a state that runs by itself -------------------------------------------------------

    def _alone(self, index, cmd, scheduler, final: bool, replay: bool = False) -> str:
        """State `index` run by itself, the operator heard for *stop* and *e-stop* before
        every tick: "next" when it has exited, or "stopped". A state is run as replay runs
        it (`exits.replay_state`: a posture to its arrival, else its primary comparison, to
        the next state, within its time bound, its `-> fail` guards kept); a taught state
        replayed (`replay`), by the first of its exits whose taught values are all known,
        the primary's first."""
        motion, view, engine = self.motion, self.view, self.engine
        state = motion.states[index]
        by = None
        if replay and not alone(state):
            k, found = _replayed_by(state)
            by = ExitCode("until", k, NEXT, found.text, test=found.test, dwell=1)
        runs = exits.replay_state(state, by)
        balancer, gains = motion.balancer if engine.balance else None, engine.gains(motion)
        view.phase, view.exit = ("replay" if replay else "running"), None
        view.message = (f"replaying `{state.name}` to reach the state to teach" if replay else
                        f"`{state.name}` is a posture state: it runs by itself"
                        if state.go is not None else
                        f"`{state.name}` has nothing to teach: it runs by itself")
        progress = exits.Progress(engine, motion, 1, RunResult(motion.name))
        progress.index, progress.on_counts = index, []

        def wait():
            now = scheduler.wait()
            self._heard(state)
            return now

        def seen(record):
            if record.get("state") == state.name:
                view.u, view.s = record["u"] if record["u"] is not None else view.u, record["s"]
                view.sensors, view.joints = record["sensors"], record["joints"]
                view.pose, view.time, view.tick = record["pose"], record["time"], record["tick"]
                view.drives = [d.u(cmd) for d in state.drives]

        u = state.drives[0].u(cmd)
        view.index, view.u, view.target_u = index, u, u
        engine.attach(seen)
        try:
            now, values, s, u, fired = exits.until(engine, motion, runs, 1, u, cmd, wait, gains,
                                                   progress)
        except _Stopped:
            return "stopped"
        finally:
            engine.listeners.remove(seen)
        taken = progress.take(state, fired, s, u, now)[3]
        if taken.to == "fail":  # a guard, or the state's own `-> fail`: a safe stop
            exits.fail(engine, motion, state, 1, u, values, cmd, fired, taken)
        exit_ = taken.exit()
        if final:
            exit_["to"] = "stop"
        bal = engine.balance_step(motion, values, cmd) if balancer else None
        self._write(cmd)
        engine.record(motion.name, state.name, 1, u, s, state.threshold, values, cmd, bal,
                      exit_=exit_)
        engine.tick += 1
        view.message = ""
        return "next"

    def _heard(self, state) -> None:
        """The operator, while a state runs by itself: *stop* and *e-stop* are obeyed, the
        rest is answered in the view and dropped."""
        try:
            polled = self.operator.poll(self.view)
        except Exception as err:
            raise SafeStop(f"operator: {err}") from err
        kinds = [item[0] if isinstance(item, tuple) and item else None for item in polled]
        if "estop" in kinds:
            raise EStop("operator")
        if "stop" in kinds:
            raise _Stopped()
        if kinds:
            self.view.message = (f"replaying `{state.name}` to reach the state to teach: wait"
                                 if self.view.phase == "replay" else
                                 f"`{state.name}` runs by itself: wait for it to finish")


def _replayed_by(state: StateCode):
    """The exit a taught state is replayed by: (its place, its code), the first, the
    primary's first, whose taught values are all known (no NaN threshold)."""
    order = sorted(range(len(state.exits)), key=lambda k: k != state.primary_exit)
    known = [k for k in order if state.exits[k].taught and not _unknown(state.exits[k].condition)]
    k = known[0] if known else state.primary_exit
    return k, state.exits[k]


def _unknown(node: tuple) -> bool:
    """Whether a condition's table has a threshold without a value (NaN)."""
    if node[0] in (AND, OR):
        return any(_unknown(part) for part in node[1])
    return math.isnan(node[3])


class _Move:
    """A state's targets driven by one slider: the first follows `u`; each other one moves
    by Δu x (its step / the first's) from where it was when the state began; each is clamped
    to its own range: a joint's limits, a point's reach from where the state began (IK,
    its other axes held there). `max_du` bounds u's change a tick so that no joint target
    moves faster than the safe joint speed, and a point at most its own step (IK follows a
    stream of small steps, as a run does); a point's chain is held to the safe speed by
    IK, the point then getting part of the way (and the slider's u following)."""

    def __init__(self, state: StateCode, cmd: list[float], max_step: float, motion: str):
        self.drives, self.state, self.motion = state.drives, state.name, motion
        first = self.drives[0]
        self.starts = [d.u(cmd) for d in self.drives]
        self.holds = [d.ik.hold(cmd) if d.ik else None
                      for d in self.drives]
        self.ranges = [d.ik.solver.model.reach(d.ik.solver.point, d.ik.solver.axis, cmd)
                       if d.ik else (d.lower, d.upper) for d in self.drives]
        self.bounds = self.ranges[0]  # the slider's
        self.max_step = max_step
        self.u0 = self.positions_u = self.starts[0]  # the first's u, as last applied
        self.ratios = [d.step / first.step if first.step else float(k == 0)
                       for k, d in enumerate(self.drives)]
        self.max_du = min([abs(first.step) if first.ik else max_step] +
                          [max_step / abs(r) for d, r in zip(self.drives[1:], self.ratios[1:])
                           if d.ik is None and r])

    def positions(self, u: float) -> list[float]:
        """Every target's value for the first's `u`."""
        out = []
        for start, ratio, (lower, upper) in zip(self.starts, self.ratios, self.ranges):
            value = start + (u - self.u0) * ratio
            out.append(upper if value > upper else lower if value < lower else value)
        return out

    def apply(self, u: float, cmd: list[float]) -> tuple[float, str | None]:
        """Every target to its value for the first's `u`: (the first's u then, None), or,
        when IK cannot take a point there, every target left where it was: (the first's u
        before, what the operator is told). Nothing moves, so it is no fault: the
        operator's slider stops at what the chain reaches."""
        before, was = list(cmd), self.positions_u
        for k, (d, value, hold) in enumerate(zip(self.drives, self.positions(u), self.holds)):
            if d.ik is None:
                for j, sign in d.members:
                    cmd[j] = sign * value
            elif d.ik.solver.solve(cmd, value, hold, (self.max_step,) * len(d.members)):
                cmd[:] = before
                return was, (f"IK: out of reach: {d.ik.name} = {value:.4g} m in state "
                             f"`{self.state}`: its chain cannot get there within its joint "
                             "limits (the slider stops here)")
            elif k == 0:
                value = d.ik.solver.reached
            if k == 0:
                u = value
        self.positions_u = u
        return u, None


def _number(value) -> float | None:
    """An operator's `u`, if it is a finite number (not a string, not a boolean)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _shown(value) -> str:
    """An operator's value in a message, cut short."""
    text = repr(value[0] if isinstance(value, tuple) and len(value) == 1 else value)
    return text if len(text) <= 40 else text[:37] + "..."
