"""Syntax tree -> IR: resolve names against the robot, check and convert units.

This is the scoping step: every joint, group, sensor, named point and unit a motion
names is looked up here, and a name that is not found becomes a diagnostic with a "did
you mean". A point target (`lfoot.x`) is given its range here: what IK reaches from the
motion's init. Checks that need resolved motions (limits, reachability) are in
`check`; a rate's bounds are `units.rate_problem` (which `--rate` shares);
sequences are resolved by `loader`, which knows what each file uses.
"""

from __future__ import annotations

import math
from typing import Callable

from . import exits, ir, kinematics, nodes, units
from .diagnostic import Diagnostic, Span, did_you_mean, make, number_text
from .ir import trusted
from .robot import RobotDescription, RobotError
from .units import RATE_HELP, format_value, rate_problem

DEFAULT_ROBOT = "musashi_olegs"
DEFAULT_RATE_HZ = 5.0
# `within` bounds a state; a bound beyond a day is no bound.
# immutable: one serves every `C` until thresholds are applied
_GOTO_MEANS = {"next": "the next state", "loop": "the loop's end", "stop": "the motion's end",
               "fail": "a fault"}
# the statements a motion gives at most once, by type
_KEYWORDS = {nodes.RobotStmt: "robot", nodes.RateStmt: "rate", nodes.BalanceStmt: "balance",
             nodes.InitStmt: "init"}

# (name, is_path) -> (key in Program.robots, description); raises LookupError
# (unknown built-in), RobotError (invalid) or OSError (unreadable path).
RobotResolver = Callable[[str, bool], tuple[str, RobotDescription]]


class Lowering:
    """Lowers the motions of one file; resolved names are shared between its motions."""

    def __init__(self, filename: str, sha256: str, groups: dict[str, nodes.GroupDecl],
                 diagnostics: list[Diagnostic], rate_hz: float | None = None):
        """`rate_hz` (`--rate`) replaces every motion's rate, checked as a `rate` line is."""
        self.filename = filename
        self.rate_override = rate_hz
        self.sha256 = sha256
        self.file_groups = groups
        self.diagnostics = diagnostics
        # Caches keyed by robot identity: a long file names the same joints and
        # sensors in every motion, and the IR is immutable, so one object serves all.
        self._groups: dict[int, dict] = {}
        self._targets: dict[tuple[int, str], ir.Target] = {}
        self._sensors: dict[tuple[int, str], ir.SensorRef] = {}
        # point targets: their range is IK's reach from the motion's init (tens of ms each)
        self._points: dict[tuple[int, str, tuple[float, ...]], ir.Target] = {}
        self.q_init: tuple[float, ...] = ()  # the motion's p_init, in the robot's joint order
        self._quantities: dict[tuple[float, str], ir.Quantity] = {}
        # the motion being lowered: its parameters (name -> (value, unit)) and readings
        self.params: dict[str, tuple[float, str]] = {}
        self._declared: dict[str, tuple[nodes.Param, bool]] = {}  # name -> (node, given)
        self.computed: dict[str, ir.SensorRef | None] = {}

    # -- helpers ---------------------------------------------------------------

    def error(self, code: str, message: str, span: Span, help: str | None = None) -> None:
        self.diagnostics.append(make(code, message, self.filename, span, help))

    def q(self, value: float, unit: str) -> ir.Quantity:
        key = (value, unit)
        found = self._quantities.get(key)
        if found is None:
            found = self._quantities[key] = trusted(ir.Quantity, value=float(value), unit=unit)
        return found

    def quantity(self, q: nodes.Quantity, to_unit: str, code: str, what: str,
                 finite_code: str = "SW208") -> float | None:
        """The value of `q` in `to_unit`, or None after a diagnostic.

        A number too large for a float (`1e309`, or `1e308 rad` in deg) is reported
        with `finite_code`. A parameter (`nodes.Ref`) stands for its value.
        """
        if type(q) is nodes.Ref:
            return self.parameter(q, to_unit, code, what)
        if q.unit is None:
            self.error("SW201", f"{what} has no unit: `{q.number.text}`", q.span,
                       f"write `{q.number.text} {to_unit}`")
            return None
        unit = q.unit.text
        if unit not in units.UNITS:
            self.error("SW105", f"unknown unit `{unit}`", q.unit.span,
                       did_you_mean(unit, units.UNITS) or f"units are {', '.join(units.UNITS)}")
            return None
        if not units.compatible(unit, to_unit):
            self.error(code, f"{what} is in `{unit}` but must be in `{to_unit}`"
                       + _OTHER_UNITS.get(units.dimension(to_unit), ""), q.span)
            return None
        value = units.convert(q.number.value, unit, to_unit)
        if not math.isfinite(value):
            self.error(finite_code, f"{what} `{number_text(q.number.text)} {unit}` is too "
                       "large to be a number", q.span,
                       "the largest number is about 1.8e308; is a digit too many?")
            return None
        return value

    def parameter(self, ref: nodes.Ref, to_unit: str, code: str, what: str) -> float | None:
        """A parameter's value in `to_unit`, or None after SW123 (unknown) or `code`."""
        name = ref.name.text
        found = self.params.get(name)
        if found is None:
            if nodes.looks_taught(name):
                help = f"a taught value stands only as a threshold: `until SENSOR >= {name}`"
            else:
                help = did_you_mean(name, self.params) or (
                    f"declare it: `motion NAME({name} = ...)`" if not self.params else
                    f"the parameters are {', '.join(f'`{p}`' for p in self.params)}")
            self.error("SW123", f"unknown parameter `{name}`", ref.span, help)
            return None
        value, unit = found
        if not units.compatible(unit, to_unit):
            self.error(code, f"{what} is parameter `{name}`, in `{unit}`, but must be in "
                       f"`{to_unit}`", ref.span)
            return None
        return units.convert(value, unit, to_unit)

    def within_limits(self, value: nodes.Value, angle: float, lower: float, upper: float,
                      what: str, use: Span) -> None:
        """SW409: a parameter's value (its default, or the one given) outside the limits of
        the joint angle it stands for; reported at the parameter."""
        if type(value) is not nodes.Ref or value.name.text not in self._declared or \
                lower <= angle <= upper:
            return
        param, given = self._declared[value.name.text]
        shown = f"{format_value(self.params[value.name.text][0])} " \
            f"{self.params[value.name.text][1]}"
        self.error("SW409", f"parameter `{param.name.text}` = {shown} "
                   f"({'as given' if given else 'its default'}) is outside the limits of "
                   f"{what} [{format_value(lower)}, {format_value(upper)}], where it stands on "
                   f"line {use.line}", param.span,
                   "give it a value within the limits")

    def declare(self, node: nodes.Motion, args: dict[str, float]) -> tuple[ir.Param, ...]:
        """The motion's parameters (`self.params`: name -> (value, unit)), each with the
        value of `args` (in the unit of its default) or its default."""
        self.params, self._declared = {}, {}
        declared = []
        for param in node.params:
            name = param.name.text
            if name in self.params:
                self.error("SW113", f"parameter `{name}` is declared twice", param.name.span)
                continue
            if nodes.looks_taught(name):
                self.error("SW113", f"a parameter cannot be named `{name}`: it is a taught "
                           "value's name", param.name.span, "choose another name")
                continue
            if param.default.unit is None:
                self.error("SW201", f"parameter `{name}` has no unit: "
                           f"`{param.default.number.text}`", param.default.span,
                           "a parameter's default says its unit: `knee = 60 deg`")
                continue
            unit = param.default.unit.text
            if unit not in units.UNITS:
                self.error("SW105", f"unknown unit `{unit}`", param.default.unit.span,
                           did_you_mean(unit, units.UNITS))
                continue
            default = param.default.number.value
            if not math.isfinite(default):
                self.error("SW208", f"parameter `{name}`'s default is too large to be a number",
                           param.default.span)
                continue
            value = args.get(name, default)
            self.params[name] = (value, unit)
            self._declared[name] = (param, name in args)
            declared.append(trusted(ir.Param, name=name, value=self.q(value, unit),
                                    default=self.q(default, unit),
                                    span=ir.loc(param.span)))
        return tuple(declared)

    def sensors(self, node: nodes.Motion, robot: RobotDescription, groups) -> None:
        """The motion's `sensor NAME = EXPR` readings, in order (one may use those before
        it), into `self.computed`."""
        self.computed = {}
        for stmt in node.body:
            if not isinstance(stmt, nodes.SensorStmt):
                continue
            name = stmt.name.text
            clash = ("a sensor" if name in robot.sensors or name in robot.derived else
                     "a joint" if name in robot.joints else "a group" if name in groups else
                     "a reading of this motion" if name in self.computed else
                     "a parameter of this motion" if name in self.params else
                     "a taught value" if nodes.looks_taught(name) else
                     "a function (`abs(...)`)" if name == "abs" else None)
            if clash:
                self.error("SW114", f"`sensor {name}` has the name of {clash}", stmt.name.span,
                           "choose another name")
                continue
            ref = exits.reading(self, stmt.expr, robot, groups)
            # a reading that did not lower is None: its uses say nothing more
            self.computed[name] = None if ref is None else \
                ref.model_copy(update={"name": name}) if ref.kind == "computed" else trusted(
                    ir.SensorRef, name=name, kind="computed", unit=ref.unit,
                    expr=trusted(ir.Expr, op="sum", coeffs=(1.0,), args=(ref,)))

    # -- names -----------------------------------------------------------------

    def groups(self, robot: RobotDescription) -> dict[str, tuple[tuple[str, int], ...]]:
        """The robot's groups with the file's own declarations added (reported once)."""
        if id(robot) not in self._groups:
            self._groups[id(robot)] = self._resolve_groups(robot)
        return self._groups[id(robot)]

    def _resolve_groups(self, robot: RobotDescription) -> dict[str, tuple[tuple[str, int], ...]]:
        groups = {name: robot.members(name) for name in robot.groups}
        for name, decl in self.file_groups.items():
            members = []
            for member in decl.members:
                if member.name.text not in robot.joints:
                    self.error("SW109", f"group `{name}`: unknown joint `{member.name.text}`",
                               member.name.span, did_you_mean(member.name.text, robot.joints))
                    break
                members.append((member.name.text, -1 if member.mirrored else 1))
            else:
                if len({j for j, _ in members}) != len(members):
                    self.error("SW109", f"group `{name}` names a joint twice", decl.span)
                elif name in robot.joints:
                    self.error("SW109", f"group `{name}` has the name of a joint of "
                               f"`{robot.name}`", decl.name.span, "choose another name")
                elif name in groups and groups[name] != tuple(members):
                    self.error("SW109", f"group `{name}` is already defined differently by "
                               f"`{robot.name}`", decl.name.span,
                               f"`{robot.name}` defines it as {_members_text(groups[name])}")
                else:
                    groups[name] = tuple(members)
        return groups

    def target(self, name: nodes.Target, robot: RobotDescription,
               groups: dict[str, tuple[tuple[str, int], ...]]) -> ir.Target | None:
        if type(name) is nodes.Point:
            return self.point_target(name, robot)
        text = name.text
        found = self._targets.get((id(robot), text))
        if found is not None:
            return found
        if text in robot.joints:
            members, kind = ((text, 1),), "joint"
        elif text in groups:
            members, kind = groups[text], "group"
        else:
            self.error("SW101", f"unknown joint or group `{text}`", name.span,
                       did_you_mean(text, [*robot.joints, *groups]))
            return None
        lower, upper = robot.u_range(members)
        target = trusted(ir.Target, name=text, kind=kind, members=_members(members),
                         unit=robot.angle_unit, lower=float(lower), upper=float(upper))
        self._targets[(id(robot), text)] = target
        return target

    def sensor(self, name: nodes.Name | nodes.Point, robot: RobotDescription,
               groups: dict[str, tuple[tuple[str, int], ...]]) -> ir.SensorRef | None:
        found = self._sensors.get((id(robot), name.text))  # a point's text has a `.`
        if found is None:
            found = self.point_sensor(name, robot) if type(name) is nodes.Point else \
                self._sensor(name, robot, groups)
            if found is not None:
                self._sensors[(id(robot), name.text)] = found
        return found

    def _sensor(self, name: nodes.Name, robot: RobotDescription,
                groups: dict[str, tuple[tuple[str, int], ...]]) -> ir.SensorRef | None:
        text = name.text
        if text in robot.sensors:
            return trusted(ir.SensorRef, name=text, kind="sensor", unit=robot.sensors[text].unit)
        if text in robot.derived:
            derived = robot.derived[text]
            return trusted(ir.SensorRef, name=text, kind="derived", unit=derived.unit,
                           parts=tuple(derived.sum))
        if text in robot.joints or text in groups:
            members = ((text, 1),) if text in robot.joints else groups[text]
            return trusted(ir.SensorRef, name=text,
                           kind="joint" if text in robot.joints else "group",
                           unit=robot.angle_unit, members=_members(members))
        self.error("SW102", f"unknown sensor `{text}`", name.span, did_you_mean(
            text, [*robot.sensors, *robot.derived, *robot.joints, *groups]))
        return None

    # -- points (task space) ----------------------------------------------------

    def point_of(self, node: nodes.Point, robot: RobotDescription) -> kinematics.Point | None:
        """The named point of `POINT.AXIS`, its axis one of x, y, z; None after SW124 (no
        such point) or SW125 (no such axis)."""
        points = robot.body.points if robot.body is not None else {}
        name = node.point.text
        if not points:
            self.error("SW124", f"robot `{robot.name}` has no named points: `{node.text}` "
                       "cannot be moved or read", node.point.span,
                       "name them under `body.points` in the robot description")
            return None
        if name not in points:
            self.error("SW124", f"unknown point `{name}` (the points of `{robot.name}`: "
                       f"{', '.join(points)})", node.point.span, did_you_mean(name, points))
            return None
        axis = node.axis.text
        if axis not in kinematics.AXES:
            self.error("SW125", f"unknown axis `{axis}` of point `{name}`", node.axis.span,
                       did_you_mean(axis, kinematics.AXES) or
                       "an axis is x (forward), y (left) or z (up), in the seat's frame")
            return None
        return kinematics.model(robot).points[name]

    def point_target(self, node: nodes.Point, robot: RobotDescription) -> ir.Target | None:
        """`lfoot.x` as a target: IK moves the point's chain (its members) along an axis the
        chain controls (SW126 otherwise); `u` ranges over what IK reaches from p_init."""
        point = self.point_of(node, robot)
        if point is None:
            return None
        axis = node.axis.text
        if axis not in point.axes:
            self.error("SW126", f"`{node.text}` cannot be a target: its chain "
                       f"{', '.join(point.chain)} controls {_listed(point.axes)}",
                       node.axis.span, f"move {_listed(point.axes, 'or', point.name + '.')}; "
                       f"`{node.text}` may still be read in a condition")
            return None
        key = (id(robot), node.text, self.q_init)
        found = self._points.get(key)
        if found is None:
            lower, upper = kinematics.model(robot).reach(point.name, axis, self.q_init)
            found = self._points[key] = trusted(
                ir.Target, name=node.text, kind="point",
                members=_members(tuple((joint, 1) for joint in point.chain)), unit="m",
                lower=float(lower), upper=float(upper), point=point.name, axis=axis)
        return found

    def point_sensor(self, node: nodes.Point, robot: RobotDescription) -> ir.SensorRef | None:
        """`lfoot.x` as a reading: forward kinematics of the commanded posture, in m (any
        axis: a point moves along the ones its chain does not control too)."""
        point = self.point_of(node, robot)
        if point is None:
            return None
        return trusted(ir.SensorRef, name=node.text, kind="point", unit="m", point=point.name,
                       axis=node.axis.text)

    def not_a_point(self, assign: nodes.Assignment, keyword: str, robot: RobotDescription
                    ) -> None:
        """SW127: `init` and `go` set joints and groups, never a point's coordinate."""
        target = assign.target
        points = robot.body.points if robot.body is not None else {}
        chain = points[target.point.text].chain if target.point.text in points else ()
        joints = f"the joints of its chain ({', '.join(chain)})" if chain else "joints"
        self.error("SW127", f"`{keyword}` sets joints and groups, not a point: "
                   f"`{target.text}`", target.span,
                   f"set {joints} here, or move the point in a state: "
                   f"`state NAME: {target.text} := u step ...`")

    # -- statements ------------------------------------------------------------

    def motion(self, node: nodes.Motion, resolve_robot: RobotResolver,
               args: dict[str, float] | None = None
               ) -> tuple[ir.Motion | None, bool, str | None, RobotDescription | None]:
        """The motion's IR, whether it lowered without errors, and its robot; `args` are
        parameter values (in the unit of each default) instead of the defaults.

        With errors the IR holds the parts that did lower, so that `check` still
        reports what is wrong with them; it is None only without a robot.
        """
        before = len(self.diagnostics)
        params = self.declare(node, args or {})
        once = self.statements(node)
        key, robot = self.robot(once.get(nodes.RobotStmt), resolve_robot)
        if robot is None:
            return None, False, None, None
        groups = self.groups(robot)
        for param in node.params:  # a name is one thing in a motion
            name = param.name.text
            if name in robot.sensors or name in robot.derived or name in robot.joints or \
                    name in groups:
                what = "a joint or a group" if name in robot.joints or name in groups \
                    else "a sensor"
                self.error("SW113", f"a parameter cannot be named `{name}`: it is {what} of "
                           f"`{robot.name}`", param.name.span, "choose another name")
        self.sensors(node, robot, groups)
        rate = self.rate(node, once.get(nodes.RateStmt))
        balancer = None
        if (balance := once.get(nodes.BalanceStmt)) is not None:
            balancer = self.balancer(balance, robot)
        init, p_init = self.init(once.get(nodes.InitStmt), robot, groups)
        self.q_init = tuple(p_init[joint].value for joint in robot.joints)
        names = self.state_names(node)
        states = self.states(node, robot, groups, rate, names)
        on_exits = tuple(e for e in (exits.exit_of(self, stmt, robot, groups, rate, names)
                                     for stmt in node.body if isinstance(stmt, nodes.OnStmt))
                         if e is not None)
        if not any(isinstance(s, nodes.StateStmt) for s in node.body):
            self.error("SW110", f"motion `{node.name.text}` has no states", node.name.span,
                       "add `state NAME: TARGET := u step Q until SENSOR OP THRESHOLD`")
        ok = not any(d.severity == "error" for d in self.diagnostics[before:])
        motion = trusted(
            ir.Motion, name=node.name.text, params=params, robot=key, rate_hz=float(rate),
            balancer=balancer, init=init, p_init=p_init, states=tuple(states),
            on_exits=on_exits, file=self.filename, source_sha256=self.sha256,
            span=ir.loc(node.name.span))
        return motion, ok, key, robot

    def statements(self, node: nodes.Motion) -> dict[type, nodes.MotionStmt]:
        """The motion's statements other than states, by kind: each is given at most once
        (SW111), and the first one counts."""
        once: dict[type, nodes.MotionStmt] = {}
        for stmt in node.body:
            if isinstance(stmt, (nodes.StateStmt, nodes.OnStmt, nodes.SensorStmt)):
                continue
            if type(stmt) in once:
                self.error("SW111", f"`{_KEYWORDS[type(stmt)]}` given twice in motion "
                           f"`{node.name.text}`", stmt.span,
                           f"the first is on line {once[type(stmt)].span.line}")
            else:
                once[type(stmt)] = stmt
        return once

    def rate(self, node: nodes.Motion, stmt: nodes.RateStmt | None) -> float:
        """The motion's rate in Hz: `--rate`'s, else its `rate` line's, else the default.
        An invalid one is reported (SW204) and passed over, so that the checks go on."""
        rate = DEFAULT_RATE_HZ
        if stmt is not None:
            value = self.quantity(stmt.rate, "Hz", "SW204", "rate", "SW204")
            problem = None if value is None else rate_problem(value)
            if problem is not None:
                self.error("SW204", f"rate `{number_text(stmt.rate.number.text)} Hz` {problem}"
                           if value > 0 else "rate must be positive", stmt.rate.span, RATE_HELP)
            elif value is not None:
                rate = value
        if self.rate_override is not None:
            problem = rate_problem(self.rate_override)
            if problem is None:
                rate = self.rate_override
            else:
                where = stmt.rate.span if stmt is not None else node.name.span
                self.error("SW204", f"--rate {format_value(self.rate_override)} Hz {problem} "
                           f"(for motion `{node.name.text}`)", where, RATE_HELP)
        return rate

    def robot(self, stmt: nodes.RobotStmt | None, resolve: RobotResolver
              ) -> tuple[str | None, RobotDescription | None]:
        name, is_path = (stmt.name.text, stmt.is_path) if stmt else (DEFAULT_ROBOT, False)
        span = stmt.name.span if stmt else Span(1, 1, 1, 1)
        try:
            return resolve(name, is_path)
        except LookupError as err:
            known = err.args[0] if err.args else ()
            self.error("SW104", f"unknown robot `{name}`", span, did_you_mean(name, known)
                       or 'give a built-in name or a path: robot "robots/x.yaml"')
        except RobotError as err:
            self.error("SW104", f"robot description {err.filename}:{err.line}:{err.column}: "
                       f"{err.message}", span)
        except OSError as err:
            self.error("SW104", f"cannot read robot description `{name}`: "
                       f"{err.strerror or err}", span)
        return None, None

    def balancer(self, stmt: nodes.BalanceStmt, robot: RobotDescription) -> ir.Balancer | None:
        if stmt.kind.text != "buttock":
            self.error("SW603", f"unknown balancer `{stmt.kind.text}`", stmt.kind.span,
                       did_you_mean(stmt.kind.text, ["buttock"]) or "the balancer is `buttock`")
            return None
        if robot.buttock is None:
            self.error("SW602", f"robot `{robot.name}` has no buttock sensors for the balancer",
                       stmt.kind.span, "add a `buttock:` section to the robot description")
            return None
        gains: dict[str, float] = {}
        for gain in stmt.gains:
            if gain.name.text not in ("p", "i"):
                self.error("SW207", f"unknown balancer gain `{gain.name.text}`", gain.name.span,
                           "the gains are `p` and `i`: balance buttock p 5.0 i 0.3")
            elif gain.name.text in gains:
                self.error("SW207", f"gain `{gain.name.text}` given twice", gain.name.span)
            elif not math.isfinite(gain.value.value):
                self.error("SW207", f"gain `{gain.name.text}` "
                           f"`{number_text(gain.value.text)}` is too large to be a number",
                           gain.value.span)
            elif gain.value.value < 0:
                self.error("SW207", f"gain `{gain.name.text}` is negative", gain.value.span,
                           "a negative gain pushes the torso further towards the loaded side")
            else:
                gains[gain.name.text] = gain.value.value
        missing = [g for g in ("p", "i") if g not in gains and
                   g not in (x.name.text for x in stmt.gains)]
        if missing:
            self.error("SW207", f"balancer gain{'s' if len(missing) > 1 else ''} "
                       f"{' and '.join(f'`{g}`' for g in missing)} missing", stmt.span,
                       "write both: balance buttock p 5.0 i 0.3")
            return None
        if len(gains) < 2:
            return None
        return trusted(ir.Balancer, joint=robot.buttock.joint, left=robot.buttock.left,
                       right=robot.buttock.right, p_gain=float(gains["p"]),
                       i_gain=float(gains["i"]), span=ir.loc(stmt.span))

    def init(self, stmt: nodes.InitStmt | None, robot: RobotDescription, groups
             ) -> tuple[tuple[ir.InitSetting, ...], dict[str, ir.Quantity]]:
        posture = {name: joint.default for name, joint in robot.joints.items()}
        settings = self.posture(stmt.assignments if stmt else (), "init", robot, groups)
        for setting in settings:
            for member in setting.target.members:
                posture[member.joint] = member.sign * setting.value
        unit = robot.angle_unit
        return settings, {j: self.q(v, unit) for j, v in posture.items()}

    def posture(self, assignments, keyword: str, robot: RobotDescription, groups
                ) -> tuple[ir.InitSetting, ...] | None:
        """`J = Q, ...` of `init` or `go`; None if one did not lower. A joint set twice
        (directly or through a group) is SW111 (`init`) or SW115 (`go`)."""
        settings, ok = [], True
        set_by: dict[str, nodes.Assignment] = {}
        what = "initial value" if keyword == "init" else "posture value"
        for assign in assignments:
            if type(assign.target) is nodes.Point:
                self.not_a_point(assign, keyword, robot)
                ok = False
                continue
            target = self.target(assign.target, robot, groups)
            value = self.quantity(assign.value, robot.angle_unit, "SW206",
                                  f"{what} of `{assign.target.text}`")
            if target is None or value is None:
                ok = False
                continue
            self.within_limits(assign.value, value, target.lower, target.upper,
                               f"`{target.name}`", assign.span)
            for member in target.members:
                if member.joint in set_by:
                    first = set_by[member.joint]
                    self.error("SW111" if keyword == "init" else "SW115",
                               f"`{keyword}` sets `{member.joint}` twice", assign.target.span,
                               f"`{first.target.text}` already sets it on line {first.span.line}")
                    ok = False
                    break
                set_by[member.joint] = assign
            settings.append(trusted(ir.InitSetting, target=target, value=float(value),
                                    span=ir.loc(assign.span)))
        return tuple(settings) if ok or keyword == "init" else None

    def states(self, node: nodes.Motion, robot: RobotDescription, groups, rate_hz: float,
               names: set[str]) -> list[ir.State]:
        states: list[ir.State] = []
        seen: dict[str, nodes.StateStmt] = {}
        index = 0
        for stmt in node.body:
            if not isinstance(stmt, nodes.StateStmt):
                continue
            if stmt.name.text in seen:
                self.error("SW107", f"state `{stmt.name.text}` is defined twice in motion "
                           f"`{node.name.text}`", stmt.name.span,
                           f"the first is on line {seen[stmt.name.text].span.line}")
                continue
            seen[stmt.name.text] = stmt
            state = self.state(stmt, index, robot, groups, rate_hz, names)
            index += 1
            if state is not None:
                states.append(state)
        return states

    def state_names(self, node: nodes.Motion) -> set[str]:
        """The names exits may lead to; a state may not take a word an exit means (SW122)."""
        names = set()
        for stmt in node.body:
            if isinstance(stmt, nodes.StateStmt):
                if stmt.name.text in ir.GOTO_WORDS:
                    self.error("SW122", f"a state cannot be named `{stmt.name.text}`: `-> "
                               f"{stmt.name.text}` means {_GOTO_MEANS[stmt.name.text]}",
                               stmt.name.span, "choose another name")
                names.add(stmt.name.text)
        return names

    def state(self, stmt: nodes.StateStmt, index: int, robot: RobotDescription, groups,
              rate_hz: float, names: set[str]) -> ir.State | None:
        drives = self.drives(stmt, robot, groups)
        go = self.go(stmt.go, robot, groups, names) if stmt.go is not None else None
        found = [exits.exit_of(self, e, robot, groups, rate_hz, names) for e in stmt.exits]
        timeout, timeout_from = robot.safety.state_timeout_s, "robot"
        timeout_goto, ok = None, True
        if stmt.within is not None:
            timeout = exits.duration(self, stmt.within.duration, "within", "SW205",
                                     "a state that needs longer is better split, or bounded by "
                                     "the robot's default timeout (omit `within`)")
            timeout_from = "within"
            if stmt.within.goto is not None:
                timeout_goto = exits.target(self, stmt.within.goto, names, None)
                ok = timeout_goto is not None
        at_limit = None
        if stmt.at_limit is not None:
            at_limit = exits.target(self, stmt.at_limit.goto, names, "fail")
            ok = ok and at_limit is not None
        if stmt.go is not None:
            drives = None if go is None else [
                trusted(ir.Drive, target=s.target, step=self.q(0.0, s.target.unit),
                        target_span=s.span, step_span=s.span) for s in go.posture]
        if not drives or timeout is None or None in found or not ok:
            return None
        first, *also = drives
        return trusted(
            ir.State, name=stmt.name.text, index=index, target=first.target, step=first.step,
            also=tuple(also), go=go, exits=tuple(found), timeout_s=float(timeout),
            timeout_from=timeout_from, timeout_goto=timeout_goto, at_limit_goto=at_limit,
            span=ir.loc(stmt.span), target_span=first.target_span, step_span=first.step_span)

    def drives(self, stmt: nodes.StateStmt, robot: RobotDescription, groups
               ) -> list[ir.Drive] | None:
        """`T := u step Q, ...`: each target with its step; a joint that two targets move
        is SW115."""
        drives, moved, ok = [], {}, True
        for drive in stmt.drives:
            target = self.target(drive.target, robot, groups)
            step = self.quantity(drive.step, target.unit, "SW202", "step") \
                if target else None
            if target is None or step is None:
                ok = False
                continue
            for member in target.members:
                if member.joint in moved:
                    self.error("SW115", f"state `{stmt.name.text}` moves `{member.joint}` twice",
                               drive.target.span, f"`{moved[member.joint]}` already moves it: "
                               "a joint takes one step a tick")
                    ok = False
                    break
                moved[member.joint] = drive.target.text
            drives.append(trusted(ir.Drive, target=target, step=self.q(step, target.unit),
                                  target_span=ir.loc(drive.target.span),
                                  step_span=ir.loc(drive.step.span)))
        return drives if ok else None

    def go(self, node: nodes.Go, robot: RobotDescription, groups, names: set[str]
           ) -> ir.Go | None:
        """A posture state's move. A group's setting becomes one per member joint: each
        joint moves from where it is, which for a group's members may differ (a group as a
        target would set them all to its first member's angle at once)."""
        posture = self.posture(node.assignments, "go", robot, groups)
        if posture is not None:
            posture = tuple(
                s if s.target.kind == "joint" else trusted(
                    ir.InitSetting, target=self.target(nodes.Name(m.joint, ir.span_of(s.span)),
                                                       robot, groups),
                    value=float(m.sign * s.value), span=s.span)
                for s in posture for m in s.target.members)
        duration = None
        if node.duration is not None:
            duration = exits.duration(self, node.duration, "in", "SW205",
                                      "a posture that takes longer is better reached in steps")
        goto = exits.target(self, node.goto, names, "next")
        if posture is None or goto is None or (node.duration is not None and duration is None):
            return None
        return trusted(ir.Go, posture=posture, duration_s=None if duration is None
                       else float(duration), goto=goto, span=ir.loc(node.span))


# what else a quantity of a dimension may be written in, for a unit error's message
_OTHER_UNITS = {"angle": " or another angle unit", "length": " or another length unit"}


def _listed(words, conjunction: str = "and", prefix: str = "") -> str:
    """`x and z`, `lfoot.x or lfoot.z`, `x, y and z` (code-quoted with a prefix)."""
    shown = [f"`{prefix}{w}`" if prefix else w for w in words]
    return shown[0] if len(shown) == 1 else \
        f"{', '.join(shown[:-1])} {conjunction} {shown[-1]}"


def _members(members: tuple[tuple[str, int], ...]) -> tuple[ir.Member, ...]:
    return tuple(trusted(ir.Member, joint=joint, sign=sign) for joint, sign in members)


def _members_text(members: tuple[tuple[str, int], ...]) -> str:
    return ", ".join(("-" if sign < 0 else "") + joint for joint, sign in members)
