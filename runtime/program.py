"""The checked IR turned into what the engine executes: flat tables, no names, no pydantic.

Joints are indices into the robot's joint order, sensors indices into the
backend's sensor order, every quantity a float in the unit the engine works in
(the robot's angle unit, the sensor's own unit, ticks). Readings and conditions are
tables compiled into the functions the tick calls (`readings`). An exit leads to a state's
place in the motion or to NEXT, LOOP, STOP, FAIL. A sequence becomes a plan: the motions to
run, in order, with their loop counts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from seatedwalk_dsl import ir, kinematics
from seatedwalk_dsl.units import format_value

from .readings import AND, COMPUTED, JOINT, NOTHING, OR, POINT, SENSOR, SUM, read, test

NEXT, LOOP, STOP, FAIL = -1, -2, -3, -4  # where an exit leads, beside a state's place
WORDS = {NEXT: "next", LOOP: "loop", STOP: "stop", FAIL: "fail"}
_GOTO = {word: code for code, word in WORDS.items()}
# Nested repeats multiply (x10000 at each of 64 levels is legal): a plan is unrolled, so
# bound it where days of running end, long before memory does.
MAX_PLAN_ITEMS = 100_000


class ProgramError(Exception):
    """The IR cannot run as it is (a taught threshold without a value, an unknown sensor)."""


@dataclass(slots=True)
class ExitCode:
    """One way out of a state: an `until` or `on` exit, the time bound (`within`),
    `at limit`, or a posture state's arrival."""

    by: str  # "until", "on", "within", "at limit", "arrive" (a posture state's arrival)
    index: int | None  # its place among the state's `until` or the motion's `on` exits
    goto: int  # a state's place in the motion, or NEXT, LOOP, STOP, FAIL
    text: str  # as written, for a fault: "until F_lfoot >= 30 N for 0.4 s"
    condition: tuple | None = None  # until, on: the condition's table
    test: Callable[[list[float], list[float]], bool] | None = None  # the condition compiled
    dwell: int | None = None  # until, on: readings in a row the condition must hold
    # For teaching: each taught comparison of the exit, once a key (`STATE`,
    # `STATE.C_load`, as `ir.TaughtThreshold.key` gives it), with `read(values, cmd)`, the
    # reading that comparison compares, raw (before the threshold's scale and offset):
    # what *next* records as that key's value from one snapshot.
    taught: tuple[tuple[str, Callable[[list[float], list[float]], float]], ...] = ()


@dataclass(slots=True)
class PointCode:
    """A task-space target's IK (`lfoot.x`): its solver, and how far each joint of its
    chain may move in one tick (its maximum speed over the rate)."""

    name: str
    solver: kinematics.Solver
    max_step: tuple[float, ...]

    def hold(self, cmd: list[float]) -> tuple[float, ...]:
        """The point's other controlled axes in posture `cmd`: what its state holds."""
        return self.solver.held(self.solver.position(cmd))


@dataclass(slots=True)
class DriveCode:
    """One target of a state, stepped by its own Δu on each tick the state steps."""

    members: tuple[tuple[int, float], ...]  # (joint index, sign); a point's: its chain
    first: int  # its u is read from this joint ...
    first_sign: float  # ... times this sign
    step: float  # Δu per tick (0 for a posture state's: `GoCode` moves it)
    lower: float  # u is kept within [lower, upper]; a point's: what IK reaches from init,
    upper: float  # the teaching slider's range (a tick leaves its reach to IK)
    ik: PointCode | None = None  # a point target: u is the point's coordinate, in m

    def u(self, cmd: list[float]) -> float:
        """The target's u in posture `cmd`."""
        if self.ik is not None:
            return self.ik.solver.value(cmd)
        return self.first_sign * cmd[self.first]


@dataclass(slots=True)
class GoCode:
    """A posture state's move (`go J = Q, ... [in D]`): from where each target is on entry
    to its goal, in `ticks` equal steps, the last landing on the goal; the arrival exit
    fires on the tick after."""

    goals: tuple[float, ...]  # each drive's goal u, in `StateCode.drives`' order
    ticks: int | None  # `in D`: ceil(D x rate), at least 1; None: at the safe speed
    per_tick: float  # the safe speed's Δu per tick (robot.safety.safe_joint_speed / rate)
    exit: ExitCode  # by "arrive", to `go.goto`


@dataclass(slots=True)
class StateCode:
    name: str
    index: int
    target: str
    # the first target (`drives[0]`): the one `u` (in the records too) and teaching follow;
    # its u is `drives[0].u(cmd)`
    members: tuple[tuple[int, float], ...]  # (joint index, sign)
    step: float
    lower: float
    upper: float
    # the primary comparison (`ir.State.primary`): the state's `s` and `C`, what the fast
    # path and teaching run; a state without one (a posture state without `until`) has
    # kind NOTHING, sensor "", threshold NaN
    sensor: str
    kind: int  # SENSOR, SUM, JOINT, COMPUTED, POINT or NOTHING
    sources: tuple  # SENSOR: ((i, 1),); SUM: parts; JOINT: ((joint, sign),); COMPUTED: expr;
    # POINT: (its coordinate of a posture,)
    le: bool  # the condition is `<=`
    threshold: float  # as compared: a taught one's scale and offset applied
    timeout_ticks: int
    exits: tuple[ExitCode, ...] = ()  # the state's `until` exits, in order
    checks: tuple[ExitCode, ...] = ()  # the motion's `on` exits, then `exits`: a tick's order
    tests: tuple[tuple[int, Callable, int], ...] = ()  # (place in checks, test, dwell)
    timeout_exit: ExitCode | None = None  # `within ... -> T`; None: a timeout is a fault
    at_limit_exit: ExitCode | None = None  # `at limit [-> T]`
    primary_exit: int | None = 0  # the exit that holds the primary comparison (None: none)
    fast: bool = True  # one comparison to the next state and nothing else: `Engine._until`
    drives: tuple[DriveCode, ...] = ()  # every target, the first first
    go: GoCode | None = None  # a posture state
    read: Callable[[list[float], list[float]], float] | None = None  # the primary's reading


@dataclass(slots=True)
class BalancerCode:
    joint: int
    left: int
    right: int
    p_gain: float
    i_gain: float
    lower: float
    upper: float


@dataclass(slots=True)
class MotionCode:
    name: str
    rate_hz: float
    p_init: list[float]  # every joint, robot order
    states: list[StateCode]
    balancer: BalancerCode | None
    on_exits: tuple[ExitCode, ...] = ()
    # a motion whose exits can lead back: its loop's bound in ticks (every state's longest
    # stay, its time bound and the tick that leaves it); None: it cannot cycle
    loop_ticks: int | None = None


@dataclass(slots=True)
class Plan:
    """What `sw run` executes: motions with loop counts, and the robot they run on."""

    name: str
    robot: str
    items: list[tuple[MotionCode, int]]


def compile_motion(motion: ir.Motion, robot, sensor_names: tuple[str, ...],
                   overrides: dict[str, float] | None = None,
                   untaught_ok: bool = False) -> MotionCode:
    """Bind a motion to a robot's joints and a backend's sensor order.

    `overrides` (`sw run --set`) gives taught values by key (`STATE`, `STATE.C_load`), raw
    readings in the sensor's unit: each comparison still applies its scale and offset.
    `STATE` in a state without a taught `C` replaces its primary comparison's threshold, as
    compared. With `untaught_ok` (teaching) a taught value missing is NaN, which no
    condition ever meets.
    """
    binding = _Binding(motion, robot, sensor_names, overrides or {}, untaught_ok)
    on_exits = tuple(binding.exit(e, "on", k, None) for k, e in enumerate(motion.on_exits))
    cycles = _cycles(motion)
    states = [binding.state(state, on_exits, cycles) for state in motion.states]
    balancer = None
    if motion.balancer is not None:
        b = motion.balancer
        j = robot.joints[b.joint]
        balancer = BalancerCode(binding.jindex[b.joint], binding.sindex[b.left],
                                binding.sindex[b.right], b.p_gain, b.i_gain, j.lower, j.upper)
    p_init = [motion.p_init[name].value for name in robot.joints]
    loop_ticks = sum(s.timeout_ticks + 1 for s in states) if cycles else None
    return MotionCode(motion.name, motion.rate_hz, p_init, states, balancer, on_exits,
                      loop_ticks)


def _gotos(state: ir.State) -> tuple[str | None, ...]:
    """Everywhere a state's exits may lead."""
    return (*(e.goto for e in state.exits), state.timeout_goto, state.at_limit_goto,
            state.go.goto if state.go is not None else None)


def _cycles(motion: ir.Motion) -> bool:
    """Whether an exit can lead back to a state already run in the loop: an `on` exit to a
    state, or a state's exit to itself or one before it."""
    place = {state.name: i for i, state in enumerate(motion.states)}
    if any(e.goto in place for e in motion.on_exits):
        return True
    return any(place.get(goto, math.inf) <= i for i, state in enumerate(motion.states)
               for goto in _gotos(state))


def _fast(state: ir.State, motion: ir.Motion, cycles: bool) -> bool:
    """What the fast path runs: one target, one comparison of a plain reading to the next
    state, at once, in a motion without `on` exits that cannot cycle."""
    if len(state.exits) != 1 or state.also or state.go is not None or \
            state.target.kind == "point":
        return False
    (only,) = state.exits
    return not (cycles or motion.on_exits) and only.condition.kind == "compare" \
        and only.condition.sensor.kind not in ("computed", "point") and only.goto == "next" \
        and only.dwell_ticks == 1 and state.timeout_goto is None \
        and state.at_limit_goto is None


class _Binding:
    """A motion bound to a robot's joints and a backend's sensors: the parts of its tables."""

    def __init__(self, motion, robot, sensor_names, overrides, untaught_ok):
        self.motion, self.robot = motion, robot
        self.overrides, self.untaught_ok = overrides, untaught_ok
        self.jindex = {name: i for i, name in enumerate(robot.joints)}
        self.sindex = {name: i for i, name in enumerate(sensor_names)}
        self.place = {state.name: i for i, state in enumerate(motion.states)}
        self.primary: ir.Comparison | None = None  # the state being bound's

    def state(self, state: ir.State, on_exits, cycles: bool) -> StateCode:
        self.primary = primary = state.primary
        if primary is None:  # a posture state without `until`: nothing is compared
            sensor, kind, sources, le, threshold = "", NOTHING, (), False, math.nan
        else:
            sensor = primary.sensor.name
            (kind, sources, le, threshold) = self.condition(primary, state)
        exits = tuple(self.exit(e, "until", k, state) for k, e in enumerate(state.exits))
        checks = on_exits + exits
        drives = tuple(self.drive(target, step) for target, step in state.drives)
        first = drives[0]
        return StateCode(
            name=state.name, index=state.index, target=state.target.name,
            members=first.members,
            step=first.step, lower=first.lower, upper=first.upper, sensor=sensor,
            kind=kind, sources=sources, le=le, threshold=threshold,
            timeout_ticks=max(1, math.ceil(state.timeout_s * self.motion.rate_hz - 1e-9)),
            exits=exits, checks=checks,
            tests=tuple((k, e.test, e.dwell) for k, e in enumerate(checks)),
            timeout_exit=self._bound(state, "within", state.timeout_goto),
            at_limit_exit=self._bound(state, "at limit", state.at_limit_goto),
            primary_exit=next((k for k, e in enumerate(state.exits)
                               if any(c is primary for c in ir.comparisons(e.condition))),
                              None),
            fast=_fast(state, self.motion, cycles), drives=drives, go=self.go(state, drives),
            read=read((kind, sources)))

    def drive(self, target: ir.Target, step: ir.Quantity) -> DriveCode:
        members = tuple((self.jindex[m.joint], float(m.sign)) for m in target.members)
        ik = None
        if target.kind == "point":
            joints, rate = self.robot.joints, self.motion.rate_hz
            ik = PointCode(target.name, self._solver(target.point, target.axis),
                           tuple(joints[m.joint].max_speed / rate for m in target.members))
        return DriveCode(members, members[0][0], members[0][1], step.value, target.lower,
                         target.upper, ik)

    def _solver(self, point: str, axis: str) -> kinematics.Solver:
        try:
            return kinematics.model(self.robot).solver(point, axis)
        except kinematics.KinematicsError as err:
            raise ProgramError(str(err)) from None

    def go(self, state: ir.State, drives: tuple[DriveCode, ...]) -> GoCode | None:
        go = state.go
        if go is None:
            return None
        goal = {s.target.name: s.value for s in go.posture}
        rate = self.motion.rate_hz
        ticks = None if go.duration_s is None else max(1, math.ceil(go.duration_s * rate - 1e-9))
        posture = ", ".join(f"{s.target.name} = {format_value(s.value)} {s.target.unit}"
                            for s in go.posture)
        text = f"go {posture}" + ("" if ticks is None else f" in {format_value(go.duration_s)} s")
        return GoCode(tuple(goal[target.name] for target, _ in state.drives), ticks,
                      self.robot.safety.safe_joint_speed / rate,
                      ExitCode("arrive", None, self.goto(go.goto), text))

    def exit(self, exit_: ir.Exit, by: str, index: int, state: ir.State | None) -> ExitCode:
        """An `until` exit of `state`, or an `on` exit of the motion (`state` None)."""
        condition = self.condition(exit_.condition, state)
        dwell = f" for {format_value(exit_.dwell_s)} s" if exit_.dwell_s else ""
        taught: dict[str, Callable] = {}
        for c in ir.comparisons(exit_.condition):
            if c.threshold.kind == "taught" and state is not None:
                key = c.threshold.key(state.name)
                if key not in taught:
                    taught[key] = read(self.reading(c.sensor))
        return ExitCode(by, index, self.goto(exit_.goto),
                        f"{by} {_text(exit_.condition)}{dwell}", condition, test(condition),
                        exit_.dwell_ticks, tuple(taught.items()))

    def _bound(self, state: ir.State, by: str, goto: str | None) -> ExitCode | None:
        if goto is None:
            return None
        text = f"within {format_value(state.timeout_s)} s" if by == "within" else by
        return ExitCode(by, None, self.goto(goto), text)

    def goto(self, name: str) -> int:
        code = self.place.get(name, _GOTO.get(name))
        if code is None:
            raise ProgramError(f"`{self.motion.name}` has no state `{name}` to go to")
        return code

    def condition(self, cond, state: ir.State | None) -> tuple:
        """A condition's table: `(kind, sources, le, threshold)` or `(AND|OR, parts)`."""
        if cond.kind != "compare":
            return (AND if cond.kind == "and" else OR,
                    tuple(self.condition(part, state) for part in cond.parts))
        kind, sources = self.reading(cond.sensor)
        return kind, sources, cond.op == "<=", self.threshold(cond, state)

    def reading(self, sensor) -> tuple[int, tuple]:
        """A reading's table `(kind, sources)`, of a SensorRef or an `ir.Expr`."""
        if isinstance(sensor, ir.Expr) or sensor.kind == "computed":
            expr = sensor if isinstance(sensor, ir.Expr) else sensor.expr
            if expr.op == "abs":
                return COMPUTED, ("abs", self.reading(expr.args[0]))
            return COMPUTED, ("sum", tuple((float(k), self.reading(arg))
                                           for k, arg in zip(expr.coeffs, expr.args)))
        if sensor.kind == "point":  # its coordinate in the commanded posture
            return POINT, (self._solver(sensor.point, sensor.axis).value,)
        if sensor.kind in ("joint", "group"):
            first = sensor.members[0]  # a group reads as its first member, times its sign
            return JOINT, ((self.jindex[first.joint], float(first.sign)),)
        names = sensor.parts if sensor.kind == "derived" else (sensor.name,)
        missing = [n for n in names if n not in self.sindex]
        if missing:
            raise ProgramError(f"the backend has no sensor {', '.join(missing)}")
        return SUM if sensor.kind == "derived" else SENSOR, \
            tuple((self.sindex[n], 1.0) for n in names)

    def threshold(self, cond: ir.Comparison, state: ir.State | None) -> float:
        """A comparison's threshold as compared: a taught one's value (`--set` by its key,
        else the thresholds file's) scaled and offset; `--set STATE` in a state without a
        taught `C`, for its primary comparison; else the fixed value."""
        t = cond.threshold
        if state is not None:
            if t.kind == "taught" and t.key(state.name) in self.overrides:
                return t.effective(self.overrides[t.key(state.name)])
            if cond is self.primary and state.name in self.overrides and \
                    state.name not in state.taught():
                return self.overrides[state.name]
        if t.value is not None:
            return t.effective(t.value.value) if t.kind == "taught" else t.value.value
        if self.untaught_ok:
            return math.nan
        if state is None:
            raise ProgramError(f"an `on` exit of `{self.motion.name}` has no taught threshold")
        raise ProgramError(f"state `{state.name}` of `{self.motion.name}` has no taught "
                           f"threshold `{t.key(state.name)}`")


def _text(cond, nested: bool = False) -> str:
    """A condition as written: `F_lfoot >= 30 N`, `C`, `0.8 * C_load + 2 N` for a taught
    threshold."""
    if cond.kind == "compare":
        t = cond.threshold
        if t.kind == "taught":
            value = t.name if t.scale == 1 else f"{format_value(t.scale)} * {t.name}"
            if t.offset:
                value += f" {'-' if t.offset < 0 else '+'} {format_value(abs(t.offset))} " \
                         f"{cond.sensor.unit}"
        else:
            value = f"{format_value(t.value.value)} {t.value.unit}"
        return f"{cond.sensor.name} {cond.op} {value}"
    text = f" {cond.kind} ".join(_text(part, True) for part in cond.parts)
    return f"({text})" if nested else text


def primary_test(state: StateCode) -> Callable[[list[float], list[float]], bool]:
    """The state's primary comparison alone, compiled (teaching replays a state by it)."""
    return test((state.kind, state.sources, state.le, state.threshold))


def plan(program: ir.Program, name: str, sensor_names: tuple[str, ...], loops: int | None = None,
         overrides: dict[str, float | dict[str, float]] | None = None) -> Plan:
    """The plan for motion or sequence `name`: a motion runs `loops` loops (default 1).

    `overrides`: taught values by key for every motion of the plan (`compile_motion`'s),
    and under a motion's name (a motion run with arguments answers to its own) a dict of
    that motion's own, which come first (`--set MOTION.KEY`)."""
    compiled: dict[str, MotionCode] = {}
    shared = {k: v for k, v in (overrides or {}).items() if not isinstance(v, dict)}

    def motion_code(motion_name: str) -> MotionCode:
        if motion_name not in compiled:
            motion = program.motions[motion_name]
            robot = program.robots[motion.robot]
            own = (overrides or {}).get(motion_name, (overrides or {}).get(motion.name))
            given = {**shared, **own} if isinstance(own, dict) else shared
            code = compile_motion(motion, robot, sensor_names, given)
            code.name = motion_name  # one run with arguments is logged as `NAME(P = Q)`
            compiled[motion_name] = code
        return compiled[motion_name]

    if name in program.motions:
        robot = program.motions[name].robot
        return Plan(name, robot, [(motion_code(name), loops or 1)])
    items: list[tuple[MotionCode, int]] = []
    # expand nested sequences with an explicit stack (the checker bounds the depth)
    stack = [(program.sequences[name], 0, loops or 1)]
    while stack:
        sequence, i, runs = stack.pop()
        if i == len(sequence.items):
            if runs > 1:
                stack.append((sequence, 0, runs - 1))
            continue
        stack.append((sequence, i + 1, runs))
        item = sequence.items[i]
        if item.kind == "motion":
            if len(items) == MAX_PLAN_ITEMS:
                raise ProgramError(f"sequence `{name}` runs more than {MAX_PLAN_ITEMS:,} motions "
                                   f"in a row (nested repeats multiply): run fewer")
            items.append((motion_code(item.name), item.repeat))
        else:
            stack.append((program.sequences[item.name], 0, item.repeat))
    robots = {program.motions[m.name].robot for m, _ in items}
    if len(robots) > 1:
        raise ProgramError(f"sequence `{name}` mixes robots: {', '.join(sorted(robots))}")
    return Plan(name, robots.pop(), items)
