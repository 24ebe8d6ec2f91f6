"""The checked IR turned into what the engine executes: flat tables, no names, no pydantic.

Joints are indices into the robot's joint order, sensors indices into the
backend's sensor order, every quantity a float in the unit the engine works in
(the robot's angle unit, the sensor's own unit, ticks). A condition is a tuple,
`(kind, sources, le, threshold)` for a comparison and `(AND or OR, parts)` for a
junction, compiled once into a test the tick calls (`test(values, cmd) -> bool`).
An exit leads to a state's place in the motion or to NEXT, LOOP, STOP, FAIL. A
sequence becomes a plan: the motions to run, in order, with their loop counts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from seatedwalk_dsl import ir
from seatedwalk_dsl.units import format_value

SENSOR, SUM, JOINT = 0, 1, 2  # how a comparison reads its value
AND, OR = 3, 4  # a junction of conditions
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
    """One way out of a state: an `until` or `on` exit, the time bound (`within`) or
    `at limit`."""

    by: str  # "until", "on", "within", "at limit"
    index: int | None  # its place among the state's `until` or the motion's `on` exits
    goto: int  # a state's place in the motion, or NEXT, LOOP, STOP, FAIL
    text: str  # as written, for a fault: "until F_lfoot >= 30 N for 0.4 s"
    condition: tuple | None = None  # until, on: the condition's table
    test: Callable[[list[float], list[float]], bool] | None = None  # the condition compiled
    dwell: int | None = None  # until, on: readings in a row the condition must hold


@dataclass(slots=True)
class StateCode:
    name: str
    index: int
    target: str
    members: tuple[tuple[int, float], ...]  # (joint index, sign)
    first: int  # u is read from this joint ...
    first_sign: float  # ... times this sign
    step: float
    lower: float
    upper: float
    # the primary comparison (`ir.State.primary`): the state's `s` and `C`, what the fast
    # path and teaching run
    sensor: str
    kind: int  # SENSOR, SUM or JOINT
    sources: tuple[tuple[int, float], ...]  # SENSOR: ((i, 1),); SUM: parts; JOINT: ((joint, sign),)
    le: bool  # the condition is `<=`
    threshold: float
    timeout_ticks: int
    exits: tuple[ExitCode, ...] = ()  # the state's `until` exits, in order
    checks: tuple[ExitCode, ...] = ()  # the motion's `on` exits, then `exits`: a tick's order
    tests: tuple[tuple[int, Callable, int], ...] = ()  # (place in checks, test, dwell)
    timeout_exit: ExitCode | None = None  # `within ... -> T`; None: a timeout is a fault
    at_limit_exit: ExitCode | None = None  # `at limit [-> T]`
    primary_exit: int = 0  # the exit that holds the primary comparison
    fast: bool = True  # one comparison to the next state and nothing else: `Engine._until`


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

    `overrides` replaces a state's taught `C` by state name (`sw run --set`), already in
    the sensor's unit (in a state without one, its primary comparison's threshold). With
    `untaught_ok` (teaching) a `C` without a value is NaN, which no condition ever meets.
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


def _cycles(motion: ir.Motion) -> bool:
    """Whether an exit can lead back to a state already run in the loop: an `on` exit to a
    state, or a state's exit to itself or one before it."""
    place = {state.name: i for i, state in enumerate(motion.states)}
    if any(e.goto in place for e in motion.on_exits):
        return True
    return any(place.get(goto, math.inf) <= i for i, state in enumerate(motion.states)
               for goto in (*(e.goto for e in state.exits), state.timeout_goto,
                            state.at_limit_goto))


def _fast(state: ir.State, motion: ir.Motion, cycles: bool) -> bool:
    """What the fast path runs: one comparison to the next state, at once, in a motion
    without `on` exits that cannot cycle."""
    (only, *more) = state.exits
    return not (more or cycles or motion.on_exits) and only.condition.kind == "compare" \
        and only.goto == "next" and only.dwell_ticks == 1 and state.timeout_goto is None \
        and state.at_limit_goto is None


class _Binding:
    """A motion bound to a robot's joints and a backend's sensors: the parts of its tables."""

    def __init__(self, motion, robot, sensor_names, overrides, untaught_ok):
        self.motion, self.overrides, self.untaught_ok = motion, overrides, untaught_ok
        self.jindex = {name: i for i, name in enumerate(robot.joints)}
        self.sindex = {name: i for i, name in enumerate(sensor_names)}
        self.place = {state.name: i for i, state in enumerate(motion.states)}

    def state(self, state: ir.State, on_exits, cycles: bool) -> StateCode:
        primary = state.primary
        kind, sources, le, threshold = self.condition(primary, state)
        exits = tuple(self.exit(e, "until", k, state) for k, e in enumerate(state.exits))
        checks = on_exits + exits
        members = tuple((self.jindex[m.joint], float(m.sign)) for m in state.target.members)
        return StateCode(
            name=state.name, index=state.index, target=state.target.name, members=members,
            first=members[0][0], first_sign=members[0][1], step=state.step.value,
            lower=state.target.lower, upper=state.target.upper, sensor=primary.sensor.name,
            kind=kind, sources=sources, le=le, threshold=threshold,
            timeout_ticks=max(1, math.ceil(state.timeout_s * self.motion.rate_hz - 1e-9)),
            exits=exits, checks=checks,
            tests=tuple((k, e.test, e.dwell) for k, e in enumerate(checks)),
            timeout_exit=self._bound(state, "within", state.timeout_goto),
            at_limit_exit=self._bound(state, "at limit", state.at_limit_goto),
            primary_exit=next(k for k, e in enumerate(state.exits)
                              if any(c is primary for c in ir.comparisons(e.condition))),
            fast=_fast(state, self.motion, cycles))

    def exit(self, exit_: ir.Exit, by: str, index: int, state: ir.State | None) -> ExitCode:
        """An `until` exit of `state`, or an `on` exit of the motion (`state` None)."""
        condition = self.condition(exit_.condition, state)
        dwell = f" for {format_value(exit_.dwell_s)} s" if exit_.dwell_s else ""
        return ExitCode(by, index, self.goto(exit_.goto),
                        f"{by} {_text(exit_.condition)}{dwell}", condition, _test(condition),
                        exit_.dwell_ticks)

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

    def reading(self, sensor: ir.SensorRef) -> tuple[int, tuple[tuple[int, float], ...]]:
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
        """A comparison's threshold: `--set` for the state's taught `C` (or, in a state
        without one, its primary comparison), else the value it has."""
        taught = cond.threshold.kind == "taught"
        if state is not None and state.name in self.overrides and (
                taught or cond is state.primary):
            return self.overrides[state.name]
        if cond.threshold.value is not None:
            return cond.threshold.value.value
        if self.untaught_ok:
            return math.nan
        where = f"state `{state.name}`" if state is not None else "an `on` exit"
        raise ProgramError(f"{where} of `{self.motion.name}` has no taught threshold")


def _text(cond, nested: bool = False) -> str:
    """A condition as written: `F_lfoot >= 30 N`, `C` for a taught threshold."""
    if cond.kind == "compare":
        t = cond.threshold
        value = "C" if t.kind == "taught" else f"{format_value(t.value.value)} {t.value.unit}"
        return f"{cond.sensor.name} {cond.op} {value}"
    text = f" {cond.kind} ".join(_text(part, True) for part in cond.parts)
    return f"({text})" if nested else text


def _test(node: tuple) -> Callable[[list[float], list[float]], bool]:
    """A condition's table compiled into one function, `test(values, cmd)`: the tick calls
    it for every exit, so a compound condition is one call too, not one a part. Its source
    is made of the table's indices and operators alone (never a file's text), with the
    thresholds bound by name (a NaN has no literal)."""
    thresholds: dict[str, float] = {}
    source = _source(node, thresholds)
    return eval(f"lambda v, c: {source}", {"__builtins__": {}, **thresholds})


def _source(node: tuple, thresholds: dict[str, float]) -> str:
    if node[0] in (AND, OR):
        word = " and " if node[0] == AND else " or "
        return f"({word.join(_source(part, thresholds) for part in node[1])})"
    kind, sources, le, threshold = node
    name = f"t{len(thresholds)}"
    thresholds[name] = threshold
    if kind == JOINT:  # a joint's command times its sign, as `Engine.sensor_value` reads it
        ((j, sign),) = sources
        value = f"{'-' if sign < 0 else ''}c[{int(j)}]"
    else:  # one sensor, or a derived sensor's parts added in order
        value = " + ".join(f"v[{int(i)}]" for i, _ in sources)
    return f"({value} {'<=' if le else '>='} {name})"


def plan(program: ir.Program, name: str, sensor_names: tuple[str, ...], loops: int | None = None,
         overrides: dict[str, float] | None = None) -> Plan:
    """The plan for motion or sequence `name`: a motion runs `loops` loops (default 1)."""
    compiled: dict[str, MotionCode] = {}

    def motion_code(motion_name: str) -> MotionCode:
        if motion_name not in compiled:
            motion = program.motions[motion_name]
            robot = program.robots[motion.robot]
            compiled[motion_name] = compile_motion(motion, robot, sensor_names, overrides)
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
