"""Free teaching (`sw record`): the operator moves any joint or group directly, and every
tick is logged as a run logs it, for `sw extract` to find the states in.

The recorder composes the engine's steps as the teacher does (`teacher.Teacher`): go to
p_init at the safe joint speed (as `Engine.ramp` does, the operator heard for *stop* and
*e-stop*), then every tick read a checked snapshot (stale data, a
board's fault, a fall: a safe stop), ask the operator, move each joint towards its target
(clamped to its limits, no faster than the robot's safe joint speed nor its own
`max_speed`), run the buttock balancer when it is on, write every joint once and record
the tick. *mark* notes a repetition boundary on the tick's record (`"mark": true`; the
record's `loop` is the number of marks so far), *stop* ends the recording, *e-stop* is a
safe stop.

Operators (the web panel, a demonstration script) implement `poll(view) -> commands`:

- `("set", NAME, VALUE)`: joint or group NAME's target, an absolute angle (a group's
  members follow it mirrored, as the description says: `sign x VALUE`);
- `("state", LABEL, TARGET, SENSOR, THRESHOLD)`: what the ticks are recorded as: the
  record's `state`, the target whose value is its `u`, the reading that is its `s`
  (or None) and `C` (or None);
- `("mark",)`, `("stop",)`, `("estop",)`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

from ..clock import Scheduler
from ..engine import Engine, EStop, SafeStop
from ..program import BalancerCode, MotionCode
from ..results import RunResult

KINDS = ("set", "state", "mark", "stop", "estop")


@dataclass
class RecordView:
    """What a recording panel shows; updated every tick."""

    name: str
    joints: dict[str, float] = field(default_factory=dict)  # the commanded angles
    targets: dict[str, float] = field(default_factory=dict)  # by joint or group, as set
    sensors: dict[str, float] = field(default_factory=dict)
    pose: dict | None = None
    time: float = 0.0
    tick: int = 0
    state: str = ""
    marks: int = 0
    repetition: int = 0  # the ticks' `loop`: the number of marks so far
    phase: str = "p_init"  # p_init, recording, done, fault, e-stop
    message: str = ""


@dataclass
class RecordResult:
    status: str  # "done", "e-stop", "fault"
    faults: list[str]
    ticks: int
    duration_s: float
    marks: int
    notes: list[str]  # what was clamped, once per kind

    @property
    def repetitions(self) -> int:
        """Repetitions recorded: the spans between two consecutive marks."""
        return max(self.marks - 1, 0)


class Targets:
    """The robot's joints and groups as an operator may move them: each name's members
    (joint index, sign), its range, and who may not be moved (the balancer's joint)."""

    def __init__(self, robot, held: str | None = None):
        self.index = {name: k for k, name in enumerate(robot.joints)}
        self.members = {name: ((self.index[name], 1),) for name in robot.joints}
        self.ranges = {name: (j.lower, j.upper) for name, j in robot.joints.items()}
        for group in robot.groups:
            pairs = robot.members(group)
            self.members[group] = tuple((self.index[j], sign) for j, sign in pairs)
            self.ranges[group] = robot.u_range(pairs)
        self.held = held  # the balancer's joint: the balancer moves it, not the operator
        self.steps_per_s = [min(robot.safety.safe_joint_speed, j.max_speed)
                            for j in robot.joints.values()]

    def problem(self, name: str) -> str | None:
        """Why the operator may not move `name`, or None."""
        if name not in self.members:
            return f"no joint or group `{name}`"
        if self.held is not None and any(j == self.index[self.held]
                                         for j, _ in self.members[name]):
            return (f"`{name}` moves {self.held}, which the buttock balancer drives while it "
                    f"is on")
        return None

    def value(self, name: str, cmd: list[float]) -> float:
        """A joint's command, or a group's (its first member's, times its sign)."""
        j, sign = self.members[name][0]
        return sign * cmd[j]


class Recorder:
    """Records one free-teaching session on an engine (its backend, clock and listeners)."""

    def __init__(self, engine: Engine, robot, operator, view: RecordView, rate_hz: float,
                 p_init: list[float], balancer: tuple[float, float] | None = None):
        self.engine, self.robot, self.operator, self.view = engine, robot, operator, view
        self.rate_hz = rate_hz
        code, held = None, None
        if balancer is not None:
            b = robot.buttock
            held = b.joint
            names = list(engine.sensor_names)
            j = robot.joints[b.joint]
            code = BalancerCode(list(robot.joints).index(b.joint), names.index(b.left),
                                names.index(b.right), balancer[0], balancer[1], j.lower, j.upper)
        self.motion = MotionCode(view.name, rate_hz, list(p_init), [], code)
        self.targets = Targets(robot, held)
        self.max_step = [speed / rate_hz for speed in self.targets.steps_per_s]
        self.notes: list[str] = []
        self.marks = 0
        self.label = ("", None, None, None)  # state, target, sensor, threshold

    def record(self) -> RecordResult:
        engine, view = self.engine, self.view
        result = RunResult(view.name)
        cmd = engine.begin()
        start = engine.clock.now()
        scheduler = Scheduler(engine.clock, self.rate_hz)
        status = "done"
        try:
            view.phase = "p_init"
            if self._ticks(cmd, scheduler, list(self.motion.p_init)):
                view.phase = "recording"
                self._ticks(cmd, scheduler, list(cmd))
        except SafeStop as stop:
            status = "fault"
            result.faults.append(stop.reason)
            engine.hold(cmd, result)
        except (KeyboardInterrupt, EStop) as stop:
            status = "e-stop"
            result.faults.append(f"e-stop{': ' + str(stop) if str(stop) else ''}")
            engine.hold(cmd, result)
        view.phase = status
        view.message = "; ".join(result.faults)
        return RecordResult(status, result.faults, engine.tick, engine.clock.now() - start,
                            self.marks, self.notes)

    def _ticks(self, cmd: list[float], scheduler: Scheduler, goal: list[float]) -> bool:
        """Ticks until the operator says *stop* (False) or, while going to p_init (the view's
        phase), until every joint is at `goal` (True). Going to p_init is logged as a run
        logs it (`p_init`, loop 0) and the operator is heard for *stop* and *e-stop* alone."""
        engine, approach = self.engine, self.view.phase == "p_init"
        balancer = self.motion.balancer
        while True:
            now = scheduler.wait()
            state = "p_init" if approach else self.label[0] or "free"
            try:
                snap = engine.read(now)
            except SafeStop as stop:
                engine.fault_record(self.view.name, state, self.marks, None, None, cmd,
                                    stop.reason)
                raise
            self._show(snap.values, cmd, now)
            mark, stop = self._poll(goal if not approach else list(goal), cmd)
            state = "p_init" if approach else self.label[0] or "free"  # as the operator says
            mark = mark and not approach
            if mark:
                self.marks += 1
            arrived = True
            for j, target in enumerate(goal):  # towards the goal, at the safe speed
                if balancer is not None and j == balancer.joint:
                    continue
                delta = target - cmd[j]
                step = self.max_step[j]
                if -step <= delta <= step:
                    cmd[j] = target
                else:
                    cmd[j] += math.copysign(step, delta)
                    arrived = False
            if balancer is not None:  # the PI's output, followed at the safe speed too
                was = cmd[balancer.joint]
                bal = engine.balance_step(self.motion, snap.values, cmd)
                step = self.max_step[balancer.joint]
                cmd[balancer.joint] = was + max(-step, min(step, cmd[balancer.joint] - was))
            else:
                bal = None
            try:
                engine.backend.actuators.write(cmd)
            except Exception as err:
                reason = f"actuator write failed: {err}"
                engine.fault_record(self.view.name, state, self.marks, None, None, cmd, reason)
                raise SafeStop(reason) from err
            if approach:
                engine.record(self.view.name, state, 0, None, None, None, snap.values, cmd, bal)
            else:
                _, target, sensor, threshold = self.label
                u = self.targets.value(target, cmd) if target is not None else None
                s = self.reading(sensor, snap.values, cmd) if sensor is not None else None
                engine.record(self.view.name, state, self.marks, u, s, threshold, snap.values,
                              cmd, bal, mark=mark)
            engine.tick += 1
            if stop:
                return False
            if approach and arrived:
                return True

    def reading(self, name: str, values: list[float], cmd: list[float]) -> float:
        """A sensor's value, a derived sensor's sum, a joint's or a group's command."""
        names = self.engine.sensor_names
        if name in names:
            return values[names.index(name)]
        derived = self.robot.derived.get(name)
        if derived is not None:
            return sum(values[names.index(part)] for part in derived.sum)
        return self.targets.value(name, cmd)

    def _poll(self, goal: list[float], cmd: list[float]) -> tuple[bool, bool]:
        """The operator's commands this tick, applied to `goal`: (mark, stop). A command
        that is not one is a fault: the operator is broken, not the robot."""
        try:
            polled = self.operator.poll(self.view)
        except Exception as err:  # an operator that fails is a fault, never a crash
            raise SafeStop(f"operator: {err}") from err
        mark = stop = False
        for item in polled:
            kind = item[0] if isinstance(item, tuple) and item else None
            if kind == "estop":
                raise EStop("operator")
            if kind == "set" and len(item) == 3:
                self._set(item[1], item[2], goal)
            elif kind == "state" and len(item) == 5:
                self.label = item[1:]
            elif kind == "mark":
                mark = True
            elif kind == "stop":
                stop = True
            else:
                raise SafeStop(f"operator: unknown command {_shown(item)}; stopped with the "
                               f"robot held")
        return mark, stop

    def _set(self, name, value, goal: list[float]) -> None:
        """`name`'s target, clamped to its range (noted once per name and end)."""
        problem = self.targets.problem(name) if isinstance(name, str) else \
            f"{_shown(name)} is not a joint's name"
        if problem is None and (isinstance(value, bool) or not isinstance(value, numbers.Real)
                                or not math.isfinite(value)):
            problem = f"{name} = {_shown(value)} is not a finite number"
        if problem:
            raise SafeStop(f"operator: {problem}; stopped with the robot held")
        lower, upper = self.targets.ranges[name]
        clamped = min(upper, max(lower, float(value)))
        if clamped != value:
            side = "upper" if clamped == upper else "lower"
            note = f"{name} clamped to its {side} limit, {clamped:g} deg"
            if note not in self.notes:
                self.notes.append(note)
            self.view.message = note
        self.view.targets[name] = clamped
        for j, sign in self.targets.members[name]:
            goal[j] = sign * clamped

    def _show(self, values, cmd, now) -> None:
        view, engine = self.view, self.engine
        view.sensors = dict(zip(engine.sensor_names, values))
        view.joints = dict(zip(engine.joints, cmd))
        pose = engine.pose()
        view.pose = None if pose is None else {"x": pose.x, "y": pose.y, "yaw_deg": pose.yaw_deg}
        view.time, view.tick = now, engine.tick
        view.state, view.marks, view.repetition = self.label[0], self.marks, self.marks


def _shown(value) -> str:
    """An operator's value in a message, cut short."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
