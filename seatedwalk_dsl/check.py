"""Checks on resolved motions: limits, speeds, reachability, the balancer.

Each check appends coded diagnostics and carries on. Name and
unit errors were reported while lowering; sequence structure is checked in
`loader`, where all files are known.
"""

from __future__ import annotations

from . import ir
from .diagnostic import Diagnostic, make
from .robot import RobotDescription
from .units import format_value



def _range_text(lower: float, upper: float, unit: str) -> str:
    return f"[{format_value(lower)}, {format_value(upper)}] {unit}"


def check_motion(motion: ir.Motion, robot: RobotDescription, out: list[Diagnostic],
                 rate_flag: bool = False) -> None:
    """Append the motion's problems to `out`. `rate_flag`: its rate is `--rate`'s, and
    the messages the rate causes say so."""
    def report(code: str, message: str, where: ir.Loc, help: str | None = None) -> None:
        out.append(make(code, message, motion.file, ir.span_of(where), help))

    unit = robot.angle_unit
    for setting in motion.init:
        target = setting.target
        if not target.lower <= setting.value <= target.upper:
            report("SW301", f"`{target.name} = {format_value(setting.value)} {unit}` is outside "
                   f"the joint limits {_range_text(target.lower, target.upper, unit)}",
                   setting.span)

    for state in motion.states:
        _check_state(state, motion, robot, report, rate_flag)


def _check_state(state: ir.State, motion: ir.Motion, robot: RobotDescription, report,
                 rate_flag: bool) -> None:
    target, step, cond = state.target, state.step.value, state.condition
    unit = target.unit
    if target.lower > target.upper:
        report("SW109", f"the joints of group `{target.name}` have no common range",
               state.target_span)
    if step == 0:
        report("SW401", f"state `{state.name}` has a zero step: `u` never moves", state.step_span,
               "give `step` a non-zero value")
    speed = abs(step) * motion.rate_hz
    for member in target.members:
        joint = robot.joints[member.joint]
        if speed > joint.max_speed:
            at = "--rate " if rate_flag else ""
            report("SW303", f"step {format_value(step)} {unit} at "
                   f"{at}{format_value(motion.rate_hz)} "
                   f"Hz is {format_value(speed)} {unit}/s, above `{member.joint}`'s maximum speed "
                   f"{format_value(joint.max_speed)} {unit}/s", state.step_span,
                   f"use a smaller step or a lower {at.strip() or 'rate'}")
            break

    balancer = motion.balancer
    if balancer and any(m.joint == balancer.joint for m in target.members):
        report("SW601", f"state `{state.name}` drives `{balancer.joint}`, which the buttock "
               "balancer controls", state.target_span,
               "remove the `balance` line, or drive another joint in this state")

    sensor = cond.sensor
    threshold = cond.threshold
    if sensor.kind in ("joint", "group") and isinstance(threshold, ir.FixedThreshold):
        lower, upper = robot.u_range((m.joint, m.sign) for m in sensor.members)
        value = threshold.value.value
        if not lower <= value <= upper:
            report("SW302", f"threshold {format_value(value)} {unit} for `{sensor.name}` is "
                   f"outside its joint limits {_range_text(lower, upper, unit)}", cond.span,
                   "the commanded angle can never reach it")
    if sensor.kind in ("joint", "group") and step != 0:
        _check_direction(state, motion, report)


def _check_direction(state: ir.State, motion: ir.Motion, report) -> None:
    """Joint sensors read the commanded angle: only this state's target moves it."""
    cond = state.condition
    first = cond.sensor.members[0]  # a group reads as its first member
    moved = {m.joint: m.sign for m in state.target.members}
    if first.joint not in moved:
        if motion.balancer and first.joint == motion.balancer.joint:
            return  # the balancer moves it
        report("SW403", f"condition on `{cond.sensor.name}`, which state `{state.name}` does "
               f"not move: it is true on entry or never", cond.span,
               f"step `{cond.sensor.name}` itself, or use a sensor that `{state.target.name}` "
               "changes")
        return
    rate = first.sign * moved[first.joint] * state.step.value  # sensor change per tick
    away = (cond.op == "<=" and rate > 0) or (cond.op == ">=" and rate < 0)
    if away:
        direction = "rises" if rate > 0 else "falls"
        report("SW402", f"`{cond.sensor.name}` {direction} with every step of "
               f"`{state.target.name}` ({state.step.value:+g} {state.step.unit}), so "
               f"`{cond.sensor.name} {cond.op} ...` can only hold on entry", cond.span,
               f"flip the sign of the step, or the condition to "
               f"`{'>=' if cond.op == '<=' else '<='}`")

