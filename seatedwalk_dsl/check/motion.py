"""Checks on a resolved motion: its initial posture, its states' steps and speeds, their
conditions' limits and directions, the balancer, and where its exits lead."""

from __future__ import annotations

from .. import ir
from ..diagnostic import Diagnostic, make
from ..robot import RobotDescription
from ..units import format_value


def _range_text(lower: float, upper: float, unit: str) -> str:
    return f"[{format_value(lower)}, {format_value(upper)}] {unit}"


def check_motion(motion: ir.Motion, robot: RobotDescription, out: list[Diagnostic],
                 rate_flag: bool = False) -> None:
    """Append the motion's problems to `out`. `rate_flag`: its rate is `--rate`'s, and
    the messages the rate causes say so."""
    def report(code: str, message: str, where: ir.Loc, help: str | None = None,
               severity: str | None = None) -> None:
        out.append(make(code, message, motion.file, ir.span_of(where), help, severity))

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
    target, step = state.target, state.step.value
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

    for exit_ in state.exits:
        for cmp in ir.comparisons(exit_.condition):
            _check_limits(cmp, robot, unit, report)
        if step != 0:
            _check_reachable(exit_.condition, state, motion, report)
    _check_exits(state, report)


def _check_limits(cmp: ir.Comparison, robot: RobotDescription, unit: str, report) -> None:
    """A fixed threshold on a joint or group must lie within its limits (SW302)."""
    sensor, threshold = cmp.sensor, cmp.threshold
    if sensor.kind in ("joint", "group") and isinstance(threshold, ir.FixedThreshold):
        lower, upper = robot.u_range((m.joint, m.sign) for m in sensor.members)
        value = threshold.value.value
        if not lower <= value <= upper:
            report("SW302", f"threshold {format_value(value)} {unit} for `{sensor.name}` is "
                   f"outside its joint limits {_range_text(lower, upper, unit)}", cmp.span,
                   "the commanded angle can never reach it")


def _check_reachable(cond, state: ir.State, motion: ir.Motion, report) -> None:
    """The direction check over a condition: an `and` is unreachable if one part is, an
    `or` only if every part is; each unreachable comparison is reported."""
    found: list[tuple] = []
    if _unreachable(cond, state, motion, found):
        for args in found:
            report(*args)


def _unreachable(cond, state: ir.State, motion: ir.Motion, found: list) -> bool:
    if cond.kind == "compare":
        problem = _direction(cond, state, motion)
        if problem:
            found.append(problem)
        return problem is not None
    mine: list[tuple] = []
    verdicts = [_unreachable(part, state, motion, mine) for part in cond.parts]
    if any(verdicts) if cond.kind == "and" else all(verdicts):
        found.extend(mine)
        return True
    return False


def _direction(cmp: ir.Comparison, state: ir.State, motion: ir.Motion) -> tuple | None:
    """Joint sensors read the commanded angle: only this state's target moves it. The
    diagnostic (as `report`'s arguments) of a comparison that can only hold on entry."""
    if cmp.sensor.kind not in ("joint", "group"):
        return None  # a force: the step cannot tell
    first = cmp.sensor.members[0]  # a group reads as its first member
    moved = {m.joint: m.sign for m in state.target.members}
    name = cmp.sensor.name
    if first.joint not in moved:
        if motion.balancer and first.joint == motion.balancer.joint:
            return None  # the balancer moves it
        return ("SW403", f"condition on `{name}`, which state `{state.name}` does not move: "
                f"it is true on entry or never", cmp.span,
                f"step `{name}` itself, or use a sensor that `{state.target.name}` changes")
    rate = first.sign * moved[first.joint] * state.step.value  # sensor change per tick
    if (cmp.op == "<=" and rate > 0) or (cmp.op == ">=" and rate < 0):
        direction = "rises" if rate > 0 else "falls"
        return ("SW402", f"`{name}` {direction} with every step of `{state.target.name}` "
                f"({state.step.value:+g} {state.step.unit}), so `{name} {cmp.op} ...` can only "
                f"hold on entry", cmp.span, f"flip the sign of the step, or the condition to "
                f"`{'>=' if cmp.op == '<=' else '<='}`")
    return None


def _check_exits(state: ir.State, report) -> None:
    """A dwell the time bound cuts short (SW406); more than one taught `C` (SW407)."""
    for exit_ in state.exits:
        if exit_.dwell_s >= state.timeout_s:
            bound = "`within`" if state.timeout_from == "within" else "the robot's state timeout"
            report("SW406", f"`for {format_value(exit_.dwell_s)} s` is not shorter than "
                   f"state `{state.name}`'s time bound ({bound}, {format_value(state.timeout_s)} "
                   f"s): the time runs out first", exit_.span,
                   "shorten `for`, or give the state a longer `within`")
    taught = [c for e in state.exits for c in ir.comparisons(e.condition)
              if c.threshold.kind == "taught"]
    for extra in taught[1:]:
        report("SW407", f"state `{state.name}` compares with the taught `C` more than once: "
               f"one value is taught per state", extra.span,
               "compare with a fixed quantity here, or split the state in two")


def check_flow(motion: ir.Motion, out: list[Diagnostic]) -> None:
    """Where the exits lead: states never entered (SW404, a warning), a loop that can never
    end (SW405), `C` in an `on` exit, which no state teaches (SW408). Only for a motion
    whose every state lowered (a missing one would cut the paths)."""
    def report(code: str, message: str, where: ir.Loc, help: str | None = None,
               severity: str | None = None) -> None:
        out.append(make(code, message, motion.file, ir.span_of(where), help, severity))

    if not motion.states:
        return
    reached, ends = _reach(motion)
    for state in motion.states:
        if state.index not in reached:
            report("SW404", f"state `{state.name}` is never entered: no exit leads to it",
                   state.span, f"lead an exit to it (`-> {state.name}`), or remove it",
                   "warning")
    if not ends:
        report("SW405", f"motion `{motion.name}` can never end a loop: no exit leads to "
               f"`loop`, `stop` or past its last state", motion.span,
               "lead one exit to `loop` or `stop`")
    for exit_ in motion.on_exits:
        for cmp in ir.comparisons(exit_.condition):
            if cmp.threshold.kind == "taught":
                report("SW408", "an `on` exit cannot compare with the taught `C`: no state "
                       "teaches it", cmp.span, "compare with a fixed quantity")


def _reach(motion: ir.Motion) -> tuple[set[int], bool]:
    """The states entered from the first (and from `on` exits), and whether a loop can end."""
    index = {s.name: s.index for s in motion.states}
    by_index = {s.index: s for s in motion.states}
    last = max(by_index)
    reached, ends, stack = set(), False, [0]
    for exit_ in motion.on_exits:
        stack.append(index.get(exit_.goto, 0))
        ends = ends or exit_.goto in ("loop", "stop")
    while stack:
        i = stack.pop()
        if i in reached or i not in by_index:
            continue
        reached.add(i)
        state = by_index[i]
        for goto in [e.goto for e in state.exits] + [state.timeout_goto, state.at_limit_goto]:
            if goto in ("loop", "stop") or (goto == "next" and i == last):
                ends = True
            elif goto == "next":
                stack.append(i + 1)
            elif goto in index:
                stack.append(index[goto])
    return reached, ends
