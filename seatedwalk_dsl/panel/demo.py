"""Demonstration scripts (`sw record --panel script --script FILE`): free teaching written
down, an operator moving joints and groups one move after another:

    robot: musashi_olegs                               # optional
    init: {T-p: 0 deg, K-p: 90 deg, H-p: -90 deg}      # optional; like a motion's init
    moves:                                             # in order
      - {move: T-p, rate: -2 deg/s, until: F_foot <= 0 N, pause: 2 s}
      - {move: K-p, rate: -3 deg/s, until: lK-p <= 51 deg}
      - {move: T-p, rate: +2 deg/s, for: 4 s}
      - {go: {T-p: 10 deg, lK-p: 60 deg}, in: 3 s}
    repeat: 3                                          # optional: the moves this many times

`move` names a joint or a group and `rate` its speed (an angle a second; faster than the
robot's safe joint speed is slowed to it, with a note); it goes on `until` a condition on
a sensor, a derived sensor, a joint or a group holds, or `for` a duration; `pause` waits
after. `go` reaches a posture linearly `in` a duration (or at the safe speed). A move
whose `until` still does not hold when its target reaches a limit is a safe stop; a `for`
move stops at the limit (clamped, with a note). Every repetition's start, and the end of
the last, is marked. Everything is checked before anything moves; a mistake is
`FILE:LINE: what`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, StrictInt, ValidationError

from .. import units
from ..source import shows_content
from ..runtime.params import DataFileError, read_yaml_nodes
from .script import CONDITION, MAX_SECONDS

MAX_REPEAT = 10_000
MAX_MOVES = 10_000


class DemoError(Exception):
    pass


class _Move(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)

    move: str | None = None
    rate: str | None = None
    until: str | None = None
    for_: str | None = Field(None, alias="for")
    pause: str = "0 s"
    go: dict[str, str] | None = None
    in_: str | None = Field(None, alias="in")


class _Demo(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    robot: str | None = None
    init: dict[str, str] = {}
    moves: list[_Move] = Field(min_length=1, max_length=MAX_MOVES)
    repeat: StrictInt = Field(1, ge=1, le=MAX_REPEAT)


@dataclass(frozen=True)
class Drive:
    """Move `target` at `rate` (angle unit a second) until `until` holds, or for `for_s`."""

    label: str
    line: int
    target: str
    rate: float
    until: tuple[str, bool, float, str] | None  # (reading, le, threshold, its text)
    for_s: float | None
    pause_s: float


@dataclass(frozen=True)
class Go:
    """Reach `posture` (joint or group -> angle) linearly in `in_s` (None: the safe speed)."""

    label: str
    line: int
    posture: dict[str, float]
    in_s: float | None
    pause_s: float


class _Lines:
    """The line of a key's value in the YAML file (its root node), 1-based."""

    def __init__(self, root):
        self.root = root

    def __call__(self, *path) -> int:
        node, line = self.root, 1
        for key in path:
            if node is None:
                break
            line = node.start_mark.line + 1
            if isinstance(node.value, list) and isinstance(key, int):
                node = node.value[key] if 0 <= key < len(node.value) and \
                    not isinstance(node.value[key], tuple) else None
            elif isinstance(node.value, list):
                node = next((v for k, v in node.value if isinstance(node.value[0], tuple)
                             and getattr(k, "value", None) == key), None)
            else:
                node = None
        return node.start_mark.line + 1 if node is not None else line


class Demo:
    """A checked demonstration script for `robot`: its `init`, moves and repetitions."""

    def __init__(self, path: Path, robot, sensor_units: dict[str, str], held: str | None):
        try:
            self._check(path, robot, sensor_units, held)
        except DemoError as err:
            if shows_content(path) or str(err).startswith(f"demonstration script {path}: "):
                raise
            where = re.match(r"demonstration script .*?:(\d+)(:\d+)?: ", str(err))
            line = f":{where.group(1)}" if where else ""
            raise DemoError(f"demonstration script {path}{line}: not a valid demonstration "
                            f"script (its content is not shown: its name is not `.yaml`)") \
                from None

    def _check(self, path: Path, robot, sensor_units: dict[str, str], held: str | None):
        self.path, self.robot, self.held = path, robot, held
        self.units = dict(sensor_units)
        self.units.update({name: d.unit for name, d in robot.derived.items()})
        self.notes: list[str] = []
        try:
            data, root = read_yaml_nodes(path, "demonstration script")
        except DataFileError as err:
            raise DemoError(str(err)) from None
        self.line = _Lines(root)
        if not isinstance(data, dict):
            raise DemoError(f"{self._where(1)}: a demonstration script is a mapping with "
                            f"`moves` (and optionally `robot`, `init`, `repeat`)")
        try:
            demo = _Demo.model_validate(data)
        except ValidationError as err:
            first = err.errors()[0]
            loc = tuple(first["loc"])
            loc = tuple("for" if k == "for_" else "in" if k == "in_" else k for k in loc)
            where = ".".join(map(str, loc)) or "(top level)"
            raise DemoError(f"{self._where(self.line(*loc))}: `{where}`: "
                            f"{first['msg']}") from None
        if demo.robot is not None and demo.robot != robot.name:
            raise DemoError(f"{self._where(self.line('robot'))}: the script is for "
                            f"`{demo.robot}`, not `{robot.name}` (--robot-description)")
        self.repeat = demo.repeat
        self.init = {name: self._angle(text, name, self.line("init", name), "init")
                     for name, text in demo.init.items()}
        self.moves = [self._move(k, move) for k, move in enumerate(demo.moves)]

    def _where(self, line: int) -> str:
        return f"demonstration script {self.path}:{line}"

    # -- checks ----------------------------------------------------------------------------

    def _target(self, name: str, line: int, what: str) -> None:
        robot = self.robot
        if name not in robot.joints and name not in robot.groups:
            known = ", ".join(list(robot.joints) + list(robot.groups))
            raise DemoError(f"{self._where(line)}: {what}: unknown joint or group `{name}` "
                            f"(the robot's: {known})")
        members = robot.members(name) if name in robot.groups else ((name, 1),)
        if self.held is not None and any(j == self.held for j, _ in members):
            raise DemoError(f"{self._where(line)}: {what}: `{name}` moves {self.held}, which "
                            f"the buttock balancer drives (--balance): leave it out")

    def _range(self, name: str) -> tuple[float, float]:
        robot = self.robot
        if name in robot.groups:
            return robot.u_range(robot.members(name))
        j = robot.joints[name]
        return j.lower, j.upper

    def _angle(self, text: str, name: str, line: int, what: str) -> float:
        """An angle `text` for joint or group `name` (of `init` or a `go`), in the robot's
        angle unit, within its limits."""
        self._target(name, line, what)
        value = self._quantity(text, line)
        if units.dimension(value[1]) != "angle":
            raise DemoError(f"{self._where(line)}: `{name}: {text}` is not an angle (deg, rad)")
        angle = units.convert(value[0], value[1], self.robot.angle_unit)
        lower, upper = self._range(name)
        if not lower <= angle <= upper:
            raise DemoError(f"{self._where(line)}: `{name}: {text}` is outside its limits "
                            f"[{lower:g}, {upper:g}] {self.robot.angle_unit}")
        return angle

    def _quantity(self, text: str, line: int) -> tuple[float, str]:
        try:
            value, unit = units.parse_quantity(text)
        except ValueError as err:
            raise DemoError(f"{self._where(line)}: {err}") from None
        if not math.isfinite(value):
            raise DemoError(f"{self._where(line)}: `{text}` is not a finite quantity")
        return value, unit

    def _seconds(self, text: str, line: int, what: str, zero: bool = True) -> float:
        value, unit = self._quantity(text, line)
        if unit != "s" or not (0 <= value if zero else 0 < value) or value > MAX_SECONDS:
            raise DemoError(f"{self._where(line)}: {what} `{text}` is not a duration like "
                            f"`2 s` ({'0' if zero else 'above 0'} to {MAX_SECONDS:g} s)")
        return value

    def _move(self, k: int, move: _Move):
        line = self.line("moves", k)
        pause = self._seconds(move.pause, self.line("moves", k, "pause"), "pause")
        if (move.move is None) == (move.go is None):
            raise DemoError(f"{self._where(line)}: a move is `move: JOINT` (with `rate`) or "
                            f"`go: {{JOINT: ANGLE, ...}}`")
        if move.go is not None:
            if move.rate is not None or move.until is not None or move.for_ is not None:
                raise DemoError(f"{self._where(line)}: `go` takes `in` and `pause`, not "
                                f"`rate`, `until` or `for`")
            if not move.go:
                raise DemoError(f"{self._where(line)}: `go` names no joint")
            posture = {name: self._angle(text, name, self.line("moves", k, "go", name), "go")
                       for name, text in move.go.items()}
            named: dict[str, str] = {}  # joint -> the name in the `go` that moves it
            for name in posture:
                members = self.robot.members(name) if name in self.robot.groups \
                    else ((name, 1),)
                for joint, _ in members:
                    if joint in named:  # two targets for one joint: it could never arrive
                        raise DemoError(f"{self._where(self.line('moves', k, 'go', name))}: "
                                        f"`go` moves {joint} twice (by {named[joint]} and by "
                                        f"{name}): name each joint once")
                    named[joint] = name
            in_s = None if move.in_ is None else \
                self._seconds(move.in_, self.line("moves", k, "in"), "in", zero=False)
            return Go(f"{k + 1}:go", line, posture, in_s, pause)
        if move.in_ is not None:
            raise DemoError(f"{self._where(line)}: `in` is for `go`; a `move` takes `rate` "
                            f"and `until` or `for`")
        self._target(move.move, self.line("moves", k, "move"), "move")
        if move.rate is None:
            raise DemoError(f"{self._where(line)}: `move: {move.move}` needs a `rate`, like "
                            f"`-2 deg/s`")
        rate = self._rate(move.rate, move.move, self.line("moves", k, "rate"))
        if (move.until is None) == (move.for_ is None):
            raise DemoError(f"{self._where(line)}: give `until: SENSOR OP QUANTITY` or "
                            f"`for: DURATION`")
        until = None if move.until is None else \
            self._until(move.until, self.line("moves", k, "until"))
        for_s = None if move.for_ is None else \
            self._seconds(move.for_, self.line("moves", k, "for"), "for", zero=False)
        return Drive(f"{k + 1}:{move.move}", line, move.move, rate, until, for_s, pause)

    def _rate(self, text: str, name: str, line: int) -> float:
        number, _, per = text.partition("/")
        if per.strip() != "s":
            raise DemoError(f"{self._where(line)}: rate `{text}` is not like `-2 deg/s`")
        value, unit = self._quantity(number, line)
        if units.dimension(unit) != "angle":
            raise DemoError(f"{self._where(line)}: rate `{text}`: `{name}` moves by an angle: "
                            f"give deg/s or rad/s")
        rate = units.convert(value, unit, self.robot.angle_unit)
        if rate == 0:
            raise DemoError(f"{self._where(line)}: rate `{text}` must not be zero")
        members = self.robot.members(name) if name in self.robot.groups else ((name, 1),)
        safe = min([self.robot.safety.safe_joint_speed] +
                   [self.robot.joints[j].max_speed for j, _ in members])
        if abs(rate) > safe:
            self.notes.append(f"{self._where(line)}: rate `{text}` is faster than the safe "
                              f"joint speed: {name} moves at {safe:g} "
                              f"{self.robot.angle_unit}/s")
            rate = math.copysign(safe, rate)
        return rate

    def _until(self, text: str, line: int) -> tuple[str, bool, float, str]:
        match = CONDITION.fullmatch(text)
        if not match or "." in match.group(1):
            raise DemoError(f"{self._where(line)}: `{text}` is not like `F_foot <= 0 N`")
        name, op, number, unit = match.groups()
        robot = self.robot
        if name in self.units:
            want = self.units[name]
        elif name in robot.joints or name in robot.groups:
            want = robot.angle_unit
        else:
            known = ", ".join(list(self.units) + list(robot.joints) + list(robot.groups))
            raise DemoError(f"{self._where(line)}: unknown sensor, joint or group `{name}` "
                            f"(the robot's: {known})")
        value, unit = self._quantity(f"{number} {unit}", line)
        if not units.compatible(unit, want):
            raise DemoError(f"{self._where(line)}: `{text}`: `{name}` reads in {want}, not "
                            f"{unit}")
        return name, op == "<=", units.convert(value, unit, want), " ".join(text.split())

    # -- what the log says of it -----------------------------------------------------------

    def states(self) -> list[dict]:
        """The moves as the log's header lists a run's states (each with its condition)."""
        angle = self.robot.angle_unit
        out = []
        for move in self.moves:
            entry = {"name": move.label, "u_unit": angle}
            if isinstance(move, Drive) and move.until is not None:
                name, le, threshold, _ = move.until
                entry.update(sensor=name, op="<=" if le else ">=", threshold=threshold,
                             unit=self.units.get(name, angle))
            out.append(entry)
        return out


class DemoOperator:
    """Plays a demonstration script: `poll(view)` for `recorder.Recorder`."""

    def __init__(self, demo: Demo, ranges: dict[str, tuple[float, float]], safe_speed: float,
                 period_s: float):
        self.demo, self.ranges, self.safe_speed = demo, ranges, safe_speed
        self.period_s = period_s  # a tick's: the first tick drives as far as any other
        self.robot = demo.robot
        self.repetition, self.index = 0, -1
        self.started = self.met_at = self.last = None
        self.origin: dict[str, float] = {}
        self.span = 0.0

    def value(self, name: str, view) -> float:
        """A joint's or group's command, a sensor's or derived sensor's reading."""
        robot = self.robot
        if name in robot.groups:
            joint, sign = robot.members(name)[0]
            return sign * view.joints[joint]
        if name in robot.joints:
            return view.joints[name]
        if name in robot.derived:
            return sum(view.sensors[p] for p in robot.derived[name].sum)
        return view.sensors[name]

    def poll(self, view) -> list[tuple]:
        if view.phase != "recording":  # going to p_init: the script starts at init
            return []
        dt = self.period_s if self.last is None else view.time - self.last  # since the last
        self.last = view.time
        out: list[tuple] = []
        if self.index < 0:  # the first tick: the first repetition starts
            self.repetition = 1
            out += [("mark",)] + self._start(0, view)
        while True:  # a move that ends starts the next one on the same tick
            move = self.demo.moves[self.index]
            if self.met_at is None:
                done = self._drive(move, view, dt, out) if isinstance(move, Drive) else \
                    self._go(move, view, out)
                if not done:
                    return out
                self.met_at = view.time
            if view.time - self.met_at < move.pause_s - 1e-9:
                return out
            if self.index + 1 < len(self.demo.moves):
                out += self._start(self.index + 1, view)
            elif self.repetition < self.demo.repeat:  # a mark: the next tick goes on
                self.repetition += 1
                return out + [("mark",)] + self._start(0, view)
            else:
                return out + [("mark",), ("stop",)]

    def _start(self, index: int, view) -> list[tuple]:
        self.index, self.started, self.met_at = index, view.time, None
        move = self.demo.moves[index]
        if isinstance(move, Go):
            self.origin = {name: self.value(name, view) for name in move.posture}
            need = max(abs(v - self.origin[n]) for n, v in move.posture.items()) / \
                self.safe_speed
            self.span = max(move.in_s or 0.0, need)
            if move.in_s is not None and need > move.in_s:
                note = (f"{self.demo._where(move.line)}: `go` in {move.in_s:g} s would be "
                        f"faster than the safe joint speed: it takes {need:.3g} s")
                if note not in self.demo.notes:
                    self.demo.notes.append(note)
            return [("state", move.label, None, None, None)]
        sensor, threshold = (move.until[0], move.until[2]) if move.until else (None, None)
        return [("state", move.label, move.target, sensor, threshold)]

    def _drive(self, move: Drive, view, dt: float, out: list) -> bool:
        """One tick of a `move`: whether it is over (its condition holds, its time is up)."""
        if move.until is not None:
            name, le, threshold, text = move.until
            reading = self.value(name, view)
            if reading <= threshold if le else reading >= threshold:
                return True
        elif view.time - self.started >= move.for_s - 1e-9:
            return True
        now = self.value(move.target, view)
        lower, upper = self.ranges[move.target]
        at_limit = now >= upper if move.rate > 0 else now <= lower
        if at_limit and move.until is not None:
            side = "upper" if move.rate > 0 else "lower"
            raise RuntimeError(f"{self.demo._where(move.line)}: {move.target} reached its "
                               f"{side} limit, {now:g} {self.robot.angle_unit}, before "
                               f"`{move.until[3]}` held (repetition {self.repetition})")
        out.append(("set", move.target, now + move.rate * dt))
        return False

    def _go(self, move: Go, view, out: list) -> bool:
        f = 1.0 if self.span <= 0 else min(1.0, (view.time - self.started) / self.span)
        for name, target in move.posture.items():
            out.append(("set", name, self.origin[name] + f * (target - self.origin[name])))
        return f >= 1.0 and all(abs(self.value(n, view) - v) <= 1e-9
                                for n, v in move.posture.items())
