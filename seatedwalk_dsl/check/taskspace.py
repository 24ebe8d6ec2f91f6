"""Checks of task space: a named point's coordinate (`lfoot.x`) as a target or a reading.

A point target's `u` is the coordinate itself; its range is what IK reaches from the
motion's init (`ir.Target.lower`/`upper`, `kinematics.Model.reach` at p_init, with the
point's other axes held). From there the checks mirror the joints': its first step must
fit in that range (SW304); its joints' speeds at init, one step solved by IK, within
theirs (SW303); a fixed threshold on it within the range (SW302); a comparison on it ahead
of its step (SW402); a point no joint of the state moves, or one whose axis IK holds, read
as true on entry or never (SW403). A threshold on another point beyond what its own chain
reaches from init is a warning (SW305): other joints may take it further.

What needs the kinematic model (p_init as a posture, each point's position there, what
moves it, a reading's reach) is computed once per motion, and reach once per point, axis
and posture: it solves IK a few hundred times.
"""

from __future__ import annotations

from functools import lru_cache

from .. import ir, kinematics
from ..robot import RobotDescription
from ..units import format_value

# a reach is found in steps of kinematics' resolution: sums of them are this close
_SLACK = 1e-9


class Facts:
    """The kinematics of one motion for its checks, each computed when first asked."""

    def __init__(self, motion: ir.Motion, robot: RobotDescription):
        self.motion, self.robot = motion, robot
        self._q: tuple[float, ...] | None = None
        self._positions: dict[str, tuple[float, float, float]] = {}

    @property
    def model(self) -> kinematics.Model:
        return kinematics.model(self.robot)

    @property
    def q(self) -> tuple[float, ...]:
        """p_init as a posture, in the robot's joint order."""
        if self._q is None:
            self._q = tuple(self.motion.p_init[j].value for j in self.robot.joints)
        return self._q

    def value(self, point: str, axis: str) -> float:
        """The coordinate at p_init, in m."""
        if point not in self._positions:
            self._positions[point] = self.model.solver(point, "x").position(self.q)
        return float(self._positions[point][kinematics.AXES.index(axis)])

    def reach(self, point: str, axis: str) -> tuple[float, float]:
        return _point_reach(self.model, point, axis, self.q)

    def movers(self, point: str) -> frozenset[str]:
        """The joints whose turning moves the point (every joint, for the centre of mass)."""
        return _movers(self.model, point)


@lru_cache(maxsize=256)
def _point_reach(model: kinematics.Model, point: str, axis: str, q: tuple[float, ...]
                 ) -> tuple[float, float]:
    return model.reach(point, axis, q)


@lru_cache(maxsize=64)
def _movers(model: kinematics.Model, point: str) -> frozenset[str]:
    needed = model.solver(point, kinematics.AXES[0]).needed
    return frozenset(model.links[i].joint for i in needed if model.links[i].joint)


def _m(value: float) -> str:
    """A coordinate to the millimetre: what IK's reach is known to (5 mm)."""
    return f"{format_value(round(value, 3) + 0.0)} m"


def _range(lower: float, upper: float) -> str:
    return f"[{_m(lower)[:-2]}, {_m(upper)[:-2]}] m"


def severity(first: bool) -> str:
    """A range from init binds the first state (entered at init, in the first loop at
    least): an error there; any other begins where the states before it leave the robot,
    so it is a warning (IK stops the robot safely if it cannot get there)."""
    return "error" if first else "warning"


def check_point_drive(target: ir.Target, step: ir.Quantity, facts: Facts, report,
                      rate_flag: bool, first: bool, target_span: ir.Loc, step_span: ir.Loc
                      ) -> None:
    """A point target's first step from init: within its reach (SW304), its joints no
    faster than theirs (SW303). `first`: the motion's first state (`severity`)."""
    if step.value == 0:
        return  # SW401 says so
    start = facts.value(target.point, target.axis)
    room = target.upper - start if step.value > 0 else start - target.lower
    if room < abs(step.value) - _SLACK:
        report("SW304", f"`{target.name}` cannot take one step ({step.value:+g} m) from init: "
               f"it is {_m(start)} there, and IK reaches {_range(target.lower, target.upper)} "
               "from init", target_span,
               "step the other way, or start from an init where its chain "
               f"({', '.join(m.joint for m in target.members)}) has room"
               + ("" if first else " (the state begins where the states before it leave "
                  "the robot: this is the reach from init)"), severity(first))
    _check_point_speed(target, step, facts, report, rate_flag, step_span)


def _check_point_speed(target: ir.Target, step: ir.Quantity, facts: Facts, report,
                       rate_flag: bool, step_span: ir.Loc) -> None:
    """SW303: the chain's joints' moves for one step from init, solved as a run solves it
    (the point's other axes held), times the rate, against each joint's maximum speed."""
    model, robot, rate = facts.model, facts.robot, facts.motion.rate_hz
    solver = model.solver(target.point, target.axis)
    q = list(facts.q)
    start = solver.position(q)
    if solver.solve(q, start[kinematics.AXES.index(target.axis)] + step.value,
                    solver.held(start)) is not None:
        return  # beyond reach in one step: SW304 says so
    for joint, j in zip(model.points[target.point].chain, solver.chain):
        speed, limit = abs(q[j] - facts.q[j]) * rate, robot.joints[joint].max_speed
        if speed > limit:
            at = "--rate" if rate_flag else "rate"
            unit = robot.angle_unit
            report("SW303", f"step {step.value:+g} m of `{target.name}` at {at} "
                   f"{format_value(rate)} Hz moves `{joint}` at about {speed:.3g} "
                   f"{unit}/s from init, above its maximum speed {format_value(limit)} {unit}/s",
                   step_span, f"use a smaller step or a lower {at}")
            return


def check_point_limits(cmp: ir.Comparison, state: ir.State, facts: Facts, report) -> None:
    """A fixed threshold on the state's own point target within its range, what IK reaches
    from init (SW302, as a joint's limits); on another point's controlled axis within what
    its chain reaches from init (SW305, a warning: other joints move it too)."""
    sensor, threshold = cmp.sensor, cmp.threshold
    if not isinstance(threshold, ir.FixedThreshold):
        return
    value = threshold.value.value
    own = state.own_point(sensor)
    if own is not None:
        target = own[0]
        if not target.lower - _SLACK <= value <= target.upper + _SLACK:
            report("SW302", f"threshold {_m(value)} for `{sensor.name}` is outside what IK "
                   f"reaches from init {_range(target.lower, target.upper)}", cmp.span,
                   "that is its range from the motion's init, its other axes held there"
                   + ("" if state.index == 0 else "; the state begins where the states "
                      "before it leave the robot"), severity(state.index == 0))
        return
    point = facts.model.points[sensor.point]
    if sensor.axis not in point.axes:
        return  # its chain does not move it along that axis: no range to hold it to
    lower, upper = facts.reach(sensor.point, sensor.axis)
    if not lower - _SLACK <= value <= upper + _SLACK:
        report("SW305", f"threshold {_m(value)} for `{sensor.name}` is beyond what it "
               f"reaches from init {_range(lower, upper)} (its chain "
               f"{', '.join(point.chain)}, its other axes held)", cmp.span,
               "other joints may take it further; is the value right?")


def point_direction(cmp: ir.Comparison, state: ir.State, motion: ir.Motion, facts: Facts
                     ) -> tuple | None:
    """The diagnostic (as `report`'s arguments) of a comparison on a point's coordinate
    that can only hold on entry, or None."""
    sensor, name = cmp.sensor, cmp.sensor.name
    own = state.own_point(sensor)
    if own is not None:  # the reading is the target's u: it moves as the step does
        target, step = own
        if (cmp.op == "<=" and step.value > 0) or (cmp.op == ">=" and step.value < 0):
            how = "rises" if step.value > 0 else "falls"
            return ("SW402", f"`{name}` {how} with every step of `{target.name}` "
                    f"({step.value:+g} m), so `{name} {cmp.op} ...` can only hold on entry",
                    cmp.span, f"flip the sign of the step, or the condition to "
                    f"`{'>=' if cmp.op == '<=' else '<='}`")
        return None
    movers = facts.movers(sensor.point)
    if motion.balancer and motion.balancer.joint in movers:
        return None  # the balancer moves it
    axes = facts.model.points[sensor.point].axes
    held, moved = None, set()
    for target, _ in state.drives:
        if target.kind == "point" and target.point == sensor.point and sensor.axis in axes:
            held = target  # IK holds the axis read where it was on entry
        else:
            moved.update(m.joint for m in target.members)
    if moved & movers:
        return None  # it moves, which way is not known before it runs
    if held is not None:
        return ("SW403", f"condition on `{name}`, which IK holds where it is on entry while "
                f"`{held.name}` moves: it is true on entry or never", cmp.span,
                f"move `{name}` itself, or compare a reading that `{held.name}` changes")
    targets = " or ".join(f"`{t.name}`" for t, _ in state.drives)
    return ("SW403", f"condition on `{name}`, which state `{state.name}` does not move: it "
            f"is true on entry or never", cmp.span,
            f"move `{name}` itself, or use a sensor that {targets} changes")
