"""The teaching engine: the constrained teaching method's *teaching* phase (the README, "Teaching").

On the same backends, clock and telemetry as reproduction: go to p_init; then, state by
state, the operator moves `u` (absolute, clamped to the target's limits and
rate-limited to the robot's safe joint speed) and presses *next*, which records the
state's sensor value `s_i` from the latest snapshot as its threshold `C_i`, with where
it came from. *back* re-teaches the previous state, *stop* ends without a complete
file, *e-stop* is a safe stop. The balancer runs as in reproduction; the safety checks
stay on, but a state has no timeout: the operator is in charge.

States before the first one to teach (re-teaching one state, resuming) are replayed
automatically with the thresholds they already have, so the robot is in the posture
that state starts from.

Operators (web panel, keyboard, script) implement `poll(view) -> commands`, called
once a tick; `on_taught(index, value)` is called after every *next* so the caller can
save what was taught at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..clock import Scheduler
from ..engine import Engine, EStop, SafeStop
from ..results import RunResult
from ..program import MotionCode

# Commands an operator can give: ("u", value), ("next",), ("back",), ("stop",), ("estop",)


@dataclass(slots=True)
class Taught:
    """One state's threshold as captured on *next*."""

    value: float
    u: float
    tick: int
    time_s: float
    sensors: dict[str, float]


@dataclass
class View:
    """What a panel shows; updated every tick."""

    motion: str
    states: list[dict]  # name, target, sensor, op, unit, lower, upper, step, taught
    index: int = 0
    u: float = 0.0
    target_u: float = 0.0
    s: float = math.nan
    sensors: dict[str, float] = field(default_factory=dict)
    pose: dict | None = None
    time: float = 0.0
    tick: int = 0
    phase: str = "p_init"  # p_init, replay, teaching, done, stopped, fault
    message: str = ""


@dataclass
class TeachResult:
    status: str  # "complete", "stopped", "e-stop", "fault"
    taught: dict[int, Taught]
    faults: list[str]
    ticks: int
    duration_s: float


class Teacher:
    """Teaches one motion on an engine (its backend, clock, listeners and balancer), by
    composing the engine's steps with an operator in charge of `u`.
    `view.states[i]["taught"]` may hold earlier values (resume, re-teach)."""

    def __init__(self, engine: Engine, motion: MotionCode, operator, view: View,
                 on_taught=None):
        self.engine = engine
        self.motion = motion
        self.operator = operator
        self.view = view
        self.on_taught = on_taught or (lambda index, taught: None)

    def teach(self, first: int = 0, only: int | None = None) -> TeachResult:
        """Teach from state `first` to the last one, or just state `only`."""
        engine = self.engine
        start_index = only if only is not None else first
        taught: dict[int, Taught] = {}
        result = RunResult(self.motion.name)
        cmd = engine.begin()
        start = engine.clock.now()
        scheduler = Scheduler(engine.clock, self.motion.rate_hz)
        status = "complete"
        try:
            self.view.phase = "p_init"
            engine.ramp(self.motion, cmd, scheduler)
            if start_index > 0:
                self.view.phase = "replay"
                engine.states(self.motion, 1, cmd, scheduler, result, stop_before=start_index)
            status = self._teach(cmd, scheduler, start_index, only, taught)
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
        """The operator's ticks, from state `index` on: the status they end with."""
        motion, view, engine = self.motion, self.view, self.engine
        states = motion.states
        max_step = engine.safe_speed / motion.rate_hz
        balancer = motion.balancer if engine.balance else None
        write = engine.backend.actuators.write
        state = states[index]
        u = target = state.first_sign * cmd[state.first]
        view.phase = "teaching"
        while True:
            now, values, s = self._sense(state, u, cmd, scheduler)
            self._show(index, u, target, s, values, now)
            ran, ran_u = index, u  # the state (and u) this tick's reading belongs to
            target, command = self._poll(state, target)
            if command == "estop":
                raise EStop("operator")
            if command == "stop":
                engine.record(motion.name, state.name, 1, u, s, None, values, cmd, None)
                engine.tick += 1
                return "stopped"
            if command == "next":
                self._capture(index, state, u, s, values, now, taught)
                if only is not None or index == len(states) - 1:
                    engine.record(motion.name, state.name, 1, u, s, s, values, cmd, None)
                    engine.tick += 1
                    self._show(index, u, target, s, values, now)
                    return "complete"
                index += 1
            elif command == "back" and index > 0 and only is None:
                index -= 1
            if command in ("next", "back"):
                state = states[index]
                u = target = state.first_sign * cmd[state.first]  # from the target's command
            else:
                # move u towards the operator's value, no faster than the safe joint speed
                u += max(-max_step, min(max_step, target - u))
                for j, sign in state.members:
                    cmd[j] = sign * u
            bal = engine.balance_step(motion, values, cmd) if balancer else None
            try:
                write(cmd)
            except Exception as err:
                raise SafeStop(f"actuator write failed: {err}") from err
            engine.record(motion.name, states[ran].name, 1, u if ran == index else ran_u, s,
                          view.states[ran]["taught"], values, cmd, bal)
            engine.tick += 1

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

    def _poll(self, state, target):
        """What the operator says this tick: (u's target, clamped to `state`'s limits; the
        first of next/back/stop/estop, or None: at most one a tick)."""
        try:
            polled = self.operator.poll(self.view)
        except Exception as err:  # an operator that fails is a fault, never a crash
            raise SafeStop(f"operator: {err}") from err
        command = None
        for item in polled:
            if item[0] == "u":
                target = min(state.upper, max(state.lower, float(item[1])))
            elif command is None:
                command = item[0]
        return target, command

    def _capture(self, index, state, u, s, values, now, taught) -> None:
        """*next*: `state`'s s is its threshold, kept with where it came from and handed to
        `on_taught` at once."""
        engine = self.engine
        value = Taught(round(s, 6), round(u, 6), engine.tick, round(now, 6),
                       {n: round(v, 6) for n, v in zip(engine.sensor_names, values)})
        taught[index] = value
        self.view.states[index]["taught"] = s
        try:
            self.on_taught(index, value)
        except Exception as err:  # e.g. a full disk: the value is still in the result
            raise SafeStop(f"could not save the taught state `{state.name}`: {err}") from err

    def _show(self, index, u, target, s, values, now) -> None:
        view, engine = self.view, self.engine
        view.index, view.u, view.target_u, view.s = index, u, target, s
        view.sensors = dict(zip(engine.sensor_names, values))
        pose = engine.pose()
        view.pose = None if pose is None else {"x": pose.x, "y": pose.y, "yaw_deg": pose.yaw_deg}
        view.time, view.tick = now, engine.tick


def view_for(motion: MotionCode, ir_motion, taught: dict[str, float]) -> View:
    """The panel's description of a motion's states (from the IR: names, units, limits)."""
    states = []
    for code, state in zip(motion.states, ir_motion.states):
        states.append({
            "name": state.name, "target": state.target.name, "sensor": state.primary.sensor.name,
            "op": state.primary.op, "unit": state.primary.sensor.unit,
            "target_unit": state.target.unit, "lower": state.target.lower,
            "upper": state.target.upper, "step": state.step.value,
            "taught": taught.get(state.name)})
    return View(motion.name, states)


