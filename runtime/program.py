"""The checked IR turned into what the engine executes: flat tables, no names, no pydantic.

Joints are indices into the robot's joint order, sensors indices into the
backend's sensor order, every quantity a float in the unit the engine works in
(the robot's angle unit, the sensor's own unit, ticks). A sequence becomes a
plan: the motions to run, in order, with their loop counts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from seatedwalk_dsl import ir

SENSOR, SUM, JOINT = 0, 1, 2  # how a condition reads its value
# Nested repeats multiply (x10000 at each of 64 levels is legal): a plan is unrolled, so
# bound it where days of running end, long before memory does.
MAX_PLAN_ITEMS = 100_000


class ProgramError(Exception):
    """The IR cannot run as it is (a taught threshold without a value, an unknown sensor)."""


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
    sensor: str
    kind: int  # SENSOR, SUM or JOINT
    sources: tuple[tuple[int, float], ...]  # SENSOR: ((i, 1),); SUM: parts; JOINT: ((joint, sign),)
    le: bool  # the condition is `<=`
    threshold: float
    timeout_ticks: int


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

    `overrides` replaces thresholds by state name (`sw run --set`), already in
    the sensor's unit. With `untaught_ok` (teaching) a state without a value
    gets NaN, which no condition ever meets.
    """
    joints = list(robot.joints)
    jindex = {name: i for i, name in enumerate(joints)}
    sindex = {name: i for i, name in enumerate(sensor_names)}
    overrides = overrides or {}
    states = []
    if motion.on_exits:
        raise ProgramError(f"`{motion.name}`: `on` exits are not run by this engine yet")
    for state in motion.states:
        _runnable(motion, state)
        cond = state.primary
        if state.name in overrides:
            threshold = overrides[state.name]
        elif cond.threshold.value is None and untaught_ok:
            threshold = math.nan
        elif cond.threshold.value is None:
            raise ProgramError(f"state `{state.name}` of `{motion.name}` has no taught threshold")
        else:
            threshold = cond.threshold.value.value
        sensor = cond.sensor
        if sensor.kind in ("joint", "group"):
            first = sensor.members[0]
            kind, sources = JOINT, ((jindex[first.joint], float(first.sign)),)
        else:
            names = sensor.parts if sensor.kind == "derived" else (sensor.name,)
            missing = [n for n in names if n not in sindex]
            if missing:
                raise ProgramError(f"the backend has no sensor {', '.join(missing)}")
            kind = SUM if sensor.kind == "derived" else SENSOR
            sources = tuple((sindex[n], 1.0) for n in names)
        members = tuple((jindex[m.joint], float(m.sign)) for m in state.target.members)
        states.append(StateCode(
            name=state.name, index=state.index, target=state.target.name, members=members,
            first=members[0][0], first_sign=members[0][1], step=state.step.value,
            lower=state.target.lower, upper=state.target.upper, sensor=sensor.name, kind=kind,
            sources=sources, le=cond.op == "<=", threshold=threshold,
            timeout_ticks=max(1, math.ceil(state.timeout_s * motion.rate_hz - 1e-9))))
    balancer = None
    if motion.balancer is not None:
        b = motion.balancer
        j = robot.joints[b.joint]
        balancer = BalancerCode(jindex[b.joint], sindex[b.left], sindex[b.right], b.p_gain,
                                b.i_gain, j.lower, j.upper)
    p_init = [motion.p_init[name].value for name in joints]
    return MotionCode(motion.name, motion.rate_hz, p_init, states, balancer)


def _runnable(motion: ir.Motion, state: ir.State) -> None:
    """The engine runs a state of one exit, one comparison, to the next state."""
    exit_ = state.exits[0]
    if len(state.exits) > 1 or exit_.condition.kind != "compare" or exit_.goto != "next" \
            or exit_.dwell_ticks != 1 or state.timeout_goto is not None \
            or state.at_limit_goto is not None:
        raise ProgramError(f"state `{state.name}` of `{motion.name}`: branches, dwell and "
                           f"compound conditions are not run by this engine yet")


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
