"""Checks on a resolved motion: its initial posture, its states' steps and speeds, their
conditions' limits and directions, the balancer, and where its exits lead; a named point's
coordinate (`lfoot.x`) as a target or a reading is checked by `taskspace`."""

from __future__ import annotations

from .. import ir
from ..diagnostic import Diagnostic, make
from ..robot import RobotDescription
from ..units import format_value
from .taskspace import Facts, check_point_drive, check_point_limits, point_direction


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

    facts = Facts(motion, robot)  # the kinematics, computed if a point needs them
    for state in motion.states:
        _check_state(state, motion, robot, report, rate_flag, facts)


def _check_state(state: ir.State, motion: ir.Motion, robot: RobotDescription, report,
                 rate_flag: bool, facts: Facts) -> None:
    unit = state.target.unit
    spans = [(state.target_span, state.step_span),
             *((d.target_span, d.step_span) for d in state.also)]
    for (target, step), (target_span, step_span) in zip(state.drives, spans):
        if target.lower > target.upper:
            report("SW109", f"the joints of group `{target.name}` have no common range",
                   target_span)
        if state.go is None:
            if step.value == 0:
                report("SW401", f"state `{state.name}` has a zero step: `{target.name}` never "
                       "moves", step_span, "give `step` a non-zero value")
            if target.kind == "point":
                check_point_drive(target, step, facts, report, rate_flag, state.index == 0,
                                  target_span, step_span)
                continue
            _check_speed(target, abs(step.value) * motion.rate_hz, motion, robot, report,
                         rate_flag, step_span, f"step {format_value(step.value)} {unit} at "
                         f"{'--rate ' if rate_flag else ''}{format_value(motion.rate_hz)} Hz")
        balancer = motion.balancer
        if balancer and any(m.joint == balancer.joint for m in target.members):
            report("SW601", f"state `{state.name}` drives `{balancer.joint}`, which the buttock "
                   "balancer controls", target_span,
                   "remove the `balance` line, or drive another joint in this state")
    if state.go is not None:
        _check_go(state, motion, robot, report, rate_flag)

    for exit_ in state.exits:
        for cmp in ir.comparisons(exit_.condition):
            if cmp.sensor.kind == "point":
                check_point_limits(cmp, state, facts, report)
            else:
                _check_limits(cmp, robot, report)
        if state.go is None and all(step.value != 0 for _, step in state.drives):
            _check_reachable(exit_.condition, state, motion, report, facts)
    _check_exits(state, report)


def _check_speed(target: ir.Target, speed: float, motion: ir.Motion, robot: RobotDescription,
                 report, rate_flag: bool, where: ir.Loc, what: str) -> None:
    """SW303: `speed` (the target's u per second) above a member joint's maximum speed."""
    unit = target.unit
    for member in target.members:
        joint = robot.joints[member.joint]
        if speed > joint.max_speed:
            at = "--rate" if rate_flag else "rate"
            help = (f"use a smaller step or a lower {at}" if what.startswith("step") else
                    "give `in` a longer duration, or leave it out: the robot's safe speed")
            report("SW303", f"{what} is {format_value(speed)} {unit}/s, above "
                   f"`{member.joint}`'s maximum speed {format_value(joint.max_speed)} {unit}/s",
                   where, help)
            return


def _check_go(state: ir.State, motion: ir.Motion, robot: RobotDescription, report,
              rate_flag: bool) -> None:
    """A posture within the joint limits (SW301); `in D` no faster than the joints allow
    from anywhere within their limits (SW303: where the state is entered is not known)."""
    go = state.go
    for setting in go.posture:
        target, unit = setting.target, setting.target.unit
        if not target.lower <= setting.value <= target.upper:
            report("SW301", f"`go {target.name} = {format_value(setting.value)} {unit}` is "
                   f"outside the joint limits {_range_text(target.lower, target.upper, unit)}",
                   setting.span)
            continue
        if go.duration_s is not None:
            distance = max(setting.value - target.lower, target.upper - setting.value)
            _check_speed(target, distance / go.duration_s, motion, robot, report, rate_flag,
                         setting.span, f"`go {target.name} = {format_value(setting.value)} "
                         f"{unit} in {format_value(go.duration_s)} s` from its limit "
                         f"({format_value(distance)} {unit} away)")


def _check_limits(cmp: ir.Comparison, robot: RobotDescription, report) -> None:
    """A fixed threshold on a joint or group must lie within its limits (SW302)."""
    sensor, threshold = cmp.sensor, cmp.threshold
    if sensor.kind in ("joint", "group") and isinstance(threshold, ir.FixedThreshold):
        lower, upper = robot.u_range((m.joint, m.sign) for m in sensor.members)
        value = threshold.value.value
        unit = sensor.unit  # the joint's (the state's first target may be a point, in m)
        if not lower <= value <= upper:
            report("SW302", f"threshold {format_value(value)} {unit} for `{sensor.name}` is "
                   f"outside its joint limits {_range_text(lower, upper, unit)}", cmp.span,
                   "the commanded angle can never reach it")


def _check_reachable(cond, state: ir.State, motion: ir.Motion, report,
                     facts: Facts) -> None:
    """The direction check over a condition: an `and` is unreachable if one part is, an
    `or` only if every part is; each unreachable comparison is reported."""
    found: list[tuple] = []
    if _unreachable(cond, state, motion, found, facts):
        for args in found:
            report(*args)


def _unreachable(cond, state: ir.State, motion: ir.Motion, found: list,
                 facts: Facts) -> bool:
    if cond.kind == "compare":
        problem = _direction(cond, state, motion, facts)
        if problem:
            found.append(problem)
        return problem is not None
    mine: list[tuple] = []
    verdicts = [_unreachable(part, state, motion, mine, facts) for part in cond.parts]
    if any(verdicts) if cond.kind == "and" else all(verdicts):
        found.extend(mine)
        return True
    return False


def _direction(cmp: ir.Comparison, state: ir.State, motion: ir.Motion,
               facts: Facts) -> tuple | None:
    """Joint sensors read the commanded angle: only this state's target moves it. The
    diagnostic (as `report`'s arguments) of a comparison that can only hold on entry."""
    # each moved joint: (the target that moves it, its change per tick); IK moves a point
    # target's joints (`solved`) either way, which the step does not tell
    moved = {m.joint: (target, m.sign * step.value) for target, step in state.drives
             if target.kind != "point" for m in target.members}
    solved = {m.joint for target, _ in state.drives if target.kind == "point"
              for m in target.members}
    if cmp.sensor.kind == "point":
        return point_direction(cmp, state, motion, facts)
    if cmp.sensor.kind == "computed":
        return _computed_direction(cmp, state, motion, moved, solved)
    if cmp.sensor.kind not in ("joint", "group"):
        return None  # a force: the step cannot tell
    first = cmp.sensor.members[0]  # a group reads as its first member
    name = cmp.sensor.name
    if first.joint in solved:
        return None
    if first.joint not in moved:
        if motion.balancer and first.joint == motion.balancer.joint:
            return None  # the balancer moves it
        targets = " or ".join(f"`{t.name}`" for t, _ in state.drives)
        return ("SW403", f"condition on `{name}`, which state `{state.name}` does not move: "
                f"it is true on entry or never", cmp.span,
                f"step `{name}` itself, or use a sensor that {targets} changes")
    target, per_tick = moved[first.joint]
    rate = first.sign * per_tick  # sensor change per tick
    if (cmp.op == "<=" and rate > 0) or (cmp.op == ">=" and rate < 0):
        direction = "rises" if rate > 0 else "falls"
        step = next(step for t, step in state.drives if t is target)
        return ("SW402", f"`{name}` {direction} with every step of `{target.name}` "
                f"({step.value:+g} {step.unit}), so `{name} {cmp.op} ...` can only "
                f"hold on entry", cmp.span, f"flip the sign of the step, or the condition to "
                f"`{'>=' if cmp.op == '<=' else '<='}`")
    return None


def _computed_direction(cmp: ir.Comparison, state: ir.State, motion: ir.Motion, moved: dict,
                        solved: set) -> tuple | None:
    """A computed reading of joints alone, added and scaled (no `abs`): it changes by the
    sum of its parts' changes each tick, so its direction is known as a joint's is."""
    terms = _linear_joints(cmp.sensor.expr, 1.0)
    if terms is None or any(j in solved for j, _ in terms):
        return None  # a force or a point, `abs`, or a joint IK moves: the step cannot tell
    balanced = motion.balancer.joint if motion.balancer else None
    if any(j == balanced for j, _ in terms):
        return None  # the balancer moves it
    rate = sum(k * moved[j][1] for j, k in terms if j in moved)
    name = cmp.sensor.name
    if not any(j in moved for j, _ in terms):
        return ("SW403", f"condition on `{name}`, which state `{state.name}` does not move: "
                f"it is true on entry or never", cmp.span)
    if (cmp.op == "<=" and rate > 0) or (cmp.op == ">=" and rate < 0) or rate == 0:
        how = "does not change as state `{}` steps" if rate == 0 else \
            "rises with every step of state `{}`" if rate > 0 else \
            "falls with every step of state `{}`"
        return ("SW402", f"`{name}` {how.format(state.name)} ({rate:+g} {cmp.sensor.unit} a "
                f"tick), so `{name} {cmp.op} ...` can only hold on entry", cmp.span)
    return None


def _linear_joints(expr, scale: float) -> list[tuple[str, float]] | None:
    """A sum of joints and groups (each as its first member times its sign), as (joint,
    coefficient) terms; None if it reads anything else or takes `abs`."""
    if expr.op == "abs":
        return None
    terms = []
    for k, arg in zip(expr.coeffs, expr.args):
        if isinstance(arg, ir.Expr):
            inner = _linear_joints(arg, scale * k)
            if inner is None:
                return None
            terms += inner
        elif arg.kind in ("joint", "group"):
            first = arg.members[0]
            terms.append((first.joint, scale * k * first.sign))
        else:
            return None
    return terms


def _check_exits(state: ir.State, report) -> None:
    """A dwell, or a posture's `in`, that the time bound cuts short (SW406); one taught
    value compared with two readings (SW407)."""
    bound = "`within`" if state.timeout_from == "within" else "the robot's state timeout"
    if state.go is not None and state.go.duration_s is not None and \
            state.go.duration_s >= state.timeout_s:
        report("SW406", f"`in {format_value(state.go.duration_s)} s` is not shorter than "
               f"state `{state.name}`'s time bound ({bound}, {format_value(state.timeout_s)} "
               f"s): the time runs out before the posture is reached", state.go.span,
               "shorten `in`, or give the state a longer `within`")
    for exit_ in state.exits:
        if exit_.dwell_s >= state.timeout_s:
            report("SW406", f"`for {format_value(exit_.dwell_s)} s` is not shorter than "
                   f"state `{state.name}`'s time bound ({bound}, {format_value(state.timeout_s)} "
                   f"s): the time runs out first", exit_.span,
                   "shorten `for`, or give the state a longer `within`")
    first = state.taught()
    for e in state.exits:
        for c in ir.comparisons(e.condition):
            if c.threshold.kind != "taught":
                continue
            name, one = c.threshold.name, first[c.threshold.key(state.name)]
            if c.sensor.name != one.sensor.name:
                report("SW407", f"state `{state.name}` compares `{one.sensor.name}` and "
                       f"`{c.sensor.name}` with the same taught `{name}`: one taught value "
                       "is one reading's", c.span,
                       "name another taught value here (`C_reach`), or compare with a "
                       "fixed quantity")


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
                report("SW408", f"an `on` exit cannot compare with the taught "
                       f"`{cmp.threshold.name}`: no state teaches it", cmp.span,
                       "compare with a fixed quantity or a parameter")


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
        arrive = [state.go.goto] if state.go is not None else []
        for goto in [e.goto for e in state.exits] + [state.timeout_goto, state.at_limit_goto,
                                                     *arrive]:
            if goto in ("loop", "stop") or (goto == "next" and i == last):
                ends = True
            elif goto == "next":
                stack.append(i + 1)
            elif goto in index:
                stack.append(index[goto])
    return reached, ends
