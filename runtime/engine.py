"""The reproduction engine: ticks a plan against a backend (docs/language.md, "A tick").

Everything it depends on is passed in: the robot description, the backend
(sensors, actuators, chair pose), the clock; listeners are attached. One tick:
one snapshot; safety; the exits, of which at most one fires (a transition: no
step), in the order `exits` gives; else the step with clamping; the buttock
balancer; one write of every joint; one record to the listeners. A fault is a
safe stop: stepping stops, the last commanded posture is written again and held,
the fault is recorded, and the result says so.
"""

from __future__ import annotations

import math
from itertools import count

from . import exits
from .clock import Scheduler
from .protocols import Backend, Pose
from .program import MotionCode, Plan
from .readings import JOINT, NOTHING, SUM
from .results import RunResult, SafeStop

__all__ = ["Engine", "EStop", "SafeStop"]


class EStop(BaseException):
    """Raised (by a signal handler, a panel) to stop the robot at once.

    A BaseException, like KeyboardInterrupt, so that no handler for driver errors
    can swallow it.
    """


class Engine:
    """Runs plans on one backend, on the clock it is given (sismic's interpreter is the
    model: the engine is passive, its dependencies passed in).

    Listeners (`attach`) get one record, a dict, per tick: the telemetry log, the live
    line, key frames, panels. A listener that fails is a fault (a safe stop). `run`
    composes the public steps: `ramp` to p_init, `states` (the ticks), `read` (a checked
    snapshot), `sensor_value`, `balance_step`, `record`, `hold`; teaching composes the
    same steps with an operator in charge.
    """

    def __init__(self, robot, backend: Backend, clock, balance: bool = True,
                 keep_lateness: bool = False):
        self.robot = robot
        self.backend = backend
        self.clock = clock
        self.listeners: list = []
        self.balance = balance
        self.keep_lateness = keep_lateness
        self.joints = tuple(robot.joints)
        self.sensor_names = backend.sensors.names
        self.stale_after = robot.safety.stale_after_s
        self.safe_speed = robot.safety.safe_joint_speed
        self.integral = 0.0  # the balancer's D, kept across the items of a sequence
        self._i_gain = 0.0  # the integral gain D was summed for
        self.tick = 0
        self.item = 0  # which item of the plan is running
        self._origin: Pose | None = None
        self._health: dict = {}  # the latest snapshot's board health, for the log

    def attach(self, listener):
        """`listener(record)` is called with every tick's record, in the order attached."""
        self.listeners.append(listener)
        return listener

    # -- frame -----------------------------------------------------------------------

    def pose(self) -> Pose | None:
        """The chair's pose in the run's frame (the chair's pose at the start)."""
        pose = self.backend.pose()
        if pose is None or self._origin is None:
            return pose
        o = self._origin
        c, s = math.cos(math.radians(o.yaw_deg)), math.sin(math.radians(o.yaw_deg))
        dx, dy = pose.x - o.x, pose.y - o.y
        return Pose(c * dx + s * dy, -s * dx + c * dy, pose.yaw_deg - o.yaw_deg)

    # -- run -------------------------------------------------------------------------

    def begin(self, resume: bool = False) -> list[float]:
        """A run starts here: the chair's pose now is the run's frame (`resume`: the frame of
        the run before, if there was one); the joints' commands now are where stepping
        starts (returned, to be stepped in place)."""
        if not resume or self._origin is None:
            self._origin = self.backend.pose()
        return list(self.backend.commanded())

    def run(self, plan: Plan, resume: bool = False) -> RunResult:
        """Run `plan`. `resume`: it goes on from the run before on this engine (`sw go`
        runs one loop at a time): the same frame for the pose, the items numbered on."""
        result = RunResult(plan.name)
        first = self.item + 1 if resume and self.tick else 0
        cmd = self.begin(resume)
        start = self.clock.now()
        scheduler = Scheduler(self.clock, plan.items[0][0].rate_hz if plan.items else 5.0,
                              self.keep_lateness)
        try:
            for self.item, (motion, loops) in enumerate(plan.items, first):
                scheduler.set_rate(motion.rate_hz)
                self._carry_integral(motion)
                self.ramp(motion, cmd, scheduler)
                self.states(motion, loops, cmd, scheduler, result)
        except SafeStop as stop:
            result.faults.append(stop.reason)
            self.hold(cmd, result)
        except (KeyboardInterrupt, EStop) as stop:
            result.faults.append(f"e-stop{': ' + str(stop) if str(stop) else ''}")
            result.interrupted = True
            self.hold(cmd, result)
        result.ticks = self.tick
        result.duration_s = self.clock.now() - start
        result.late_ticks = scheduler.late
        result.lateness = scheduler.lateness
        result.final_pose = self.pose()
        return result

    def _carry_integral(self, motion: MotionCode) -> None:
        """An item whose balancer has another integral gain takes over the integral term,
        not the sum: D is rescaled so that `i * D` is what it was (a rotation's small gain
        sums a large D, which a walking motion's gain ten times larger would otherwise
        turn into a jump of T-r to its limit)."""
        b = motion.balancer if self.balance else None
        if b is None or b.i_gain <= 0:
            return
        if self._i_gain > 0 and b.i_gain != self._i_gain:
            self.integral *= self._i_gain / b.i_gain
        self._i_gain = b.i_gain

    def hold(self, cmd: list[float], result: RunResult) -> None:
        """Safe stop: the last commanded posture, written once more and held."""
        try:
            self.backend.actuators.write(cmd)
        except Exception as err:  # the link may be what failed: say so, after the cause
            result.faults.append(f"could not write the hold posture: {err}")

    def read(self, now: float):
        """A snapshot that passed the safety checks (docs/language.md, "A tick", point 2)."""
        try:
            snap = self.backend.sensors.read()
        except Exception as err:  # a driver that fails is a fault, never a crash
            raise SafeStop(f"sensor read failed: {err}") from err
        self._check(snap, now)
        return snap

    def _check(self, snap, now: float) -> None:
        if snap.fault is not None:
            raise SafeStop(snap.fault)
        if now - snap.time > self.stale_after:
            raise SafeStop(f"stale sensor data: last snapshot {now - snap.time:.3f} s old "
                            f"(stale_after {self.stale_after} s)")
        total = sum(snap.values)
        if not -math.inf < total < math.inf:
            bad = [n for n, v in zip(self.sensor_names, snap.values) if not math.isfinite(v)]
            raise SafeStop(f"sensor value not finite: {', '.join(bad)}")

    def sensor_value(self, state, values: list[float], cmd: list[float]) -> float:
        """The state's `s`: a sensor, a sum of sensors, or a joint's (group's) command;
        a computed reading's value, a point's coordinate; NaN for a state that compares
        nothing (a posture state without `until`). `states` inlines the first three; a test
        pins them together."""
        if state.kind > JOINT:  # COMPUTED, NOTHING, POINT
            return state.read(values, cmd)
        if state.kind == JOINT:
            j, sign = state.sources[0]
            return sign * cmd[j]
        if state.kind == SUM:
            return sum(values[i] for i, _ in state.sources)
        return values[state.sources[0][0]]

    def balance_step(self, motion: MotionCode, values: list[float], cmd: list[float]):
        """The buttock PI on T-r, clamped, with the integral held while clamped: (d, out).
        `states` inlines this; a test pins the two together."""
        b = motion.balancer
        d = values[b.left] - values[b.right]
        integral = self.integral + d
        out = b.p_gain * d + b.i_gain * integral
        if out > b.upper:
            out = b.upper
        elif out < b.lower:
            out = b.lower
        else:
            self.integral = integral  # anti-windup: D only grows while the output is free
        cmd[b.joint] = out
        return d, out

    def record(self, motion, state, loop, u, s, c, values, cmd, bal, fault=None,
               exit_=None, mark: bool = False) -> None:
        """Tell the listeners what this tick did (`exit_`: the exit a transition tick took;
        `mark`: a recording's repetition boundary, noted by its operator on this tick)."""
        if not self.listeners:
            return
        pose = self.pose()
        try:
            record = {
                "time": round(self.clock.now(), 6), "tick": self.tick, "item": self.item,
                "motion": motion,
                "state": state, "loop": loop, "u": u, "s": s, "C": c,
                "joints": dict(zip(self.joints, cmd)),
                "sensors": dict(zip(self.sensor_names, values)),
                "balancer": None if bal is None else {"d": bal[0], "D": self.integral,
                                                      "out": bal[1]},
                "pose": None if pose is None else {"x": pose.x, "y": pose.y,
                                                   "yaw_deg": pose.yaw_deg},
                "fault": fault,
                **({"health": self._health} if self._health else {}),
            }
            if exit_ is not None:
                record["exit"] = exit_
            if mark:
                record["mark"] = True
            for listener in self.listeners:
                listener(record)
        except SafeStop as stop:  # a listener that watches the robot (sw go: the map) stops it
            if fault is None:  # the tick is logged again with the fault, as a driver's is
                self.fault_record(motion, state, loop, u, c, cmd, stop.reason)
            raise
        except Exception as err:  # a full disk: stop while the posture can still be held
            what = "log write failed" if isinstance(err, OSError) else "telemetry failed"
            raise SafeStop(f"{what}: {err}") from err

    def fault_record(self, motion, state, loop, u, c, cmd, reason) -> None:
        """The tick on which a fault was found is logged too, with what is known."""
        if self.listeners:
            try:
                self.record(motion, state, loop, u, None, c, [math.nan] * len(self.sensor_names),
                             cmd, None, reason)
            except SafeStop:
                pass  # the fault being reported is the one that matters

    def ramp(self, motion: MotionCode, cmd: list[float], scheduler: Scheduler) -> None:
        """Go to p_init at the robot's safe joint speed before the first state."""
        step = self.safe_speed / motion.rate_hz
        balancer = motion.balancer if self.balance else None
        skip = balancer.joint if balancer else -1
        write = self.backend.actuators.write
        while True:
            done = True
            for j, target in enumerate(motion.p_init):
                if j == skip:
                    continue
                delta = target - cmd[j]
                if delta > step:
                    cmd[j] += step
                    done = False
                elif delta < -step:
                    cmd[j] -= step
                    done = False
                else:
                    cmd[j] = target
            now = scheduler.wait()
            try:
                snap = self.read(now)
            except SafeStop as stop:
                self.fault_record(motion.name, "p_init", 0, None, None, cmd, stop.reason)
                raise
            bal = self.balance_step(motion, snap.values, cmd) if balancer else None
            try:
                write(cmd)
            except Exception as err:
                self.fault_record(motion.name, "p_init", 0, None, None, cmd,
                                   f"actuator write failed: {err}")
                raise SafeStop(f"actuator write failed: {err}") from err
            self.record(motion.name, "p_init", 0, None, None, None, snap.values, cmd, bal)
            self.tick += 1
            if done:
                return

    def gains(self, motion: MotionCode) -> tuple | None:
        """The balancer as the ticks' loops take it (`balance_step` inlined), or None when
        it is off: (left, right, joint, p, i, lower, upper)."""
        b = motion.balancer if self.balance else None
        return None if b is None else (b.left, b.right, b.joint, b.p_gain, b.i_gain, b.lower,
                                       b.upper)

    def states(self, motion: MotionCode, loops: int, cmd: list[float], scheduler: Scheduler,
               result: RunResult):
        """The states, looped.

        Written for speed: `_until` runs a state of the paper's kind (`StateCode.fast`) with
        what its ticks need in local variables and `sensor_value` and `balance_step`
        inlined (a test pins them together), `exits.until` every other state; the tick on
        which an exit fires ends here with the reference steps. Returns the last snapshot's
        values.
        """
        gains = self.gains(motion)
        progress = exits.Progress(self, motion, loops, result)
        state, loop, wait = motion.states[0], 1, scheduler.wait
        u = state.drives[0].u(cmd)
        while True:
            if state.fast:
                now, values, s, u = self._until(motion, state, loop, u, cmd, wait, gains)
                fired = state.exits[0]
            else:
                now, values, s, u, fired = exits.until(self, motion, state, loop, u, cmd, wait,
                                                       gains, progress)
            # an exit fired: a transition, no step; the record shows the state it ran
            ran, ran_loop, ran_u = state, loop, u
            state, loop, finished, taken = progress.take(state, fired, s, u, now)
            if taken.to == "fail":
                exits.fail(self, motion, ran, ran_loop, u, values, cmd, fired, taken)
            u = state.drives[0].u(cmd)  # u starts at the target's command
            bal = self.balance_step(motion, values, cmd) if gains else None
            try:
                self.backend.actuators.write(cmd)
            except Exception as err:
                raise self._fault(motion, ran, ran_loop, ran_u, cmd, "actuator write",
                                  err) from err
            if self.listeners:
                self.record(motion.name, ran.name, ran_loop, ran_u, s, ran.threshold, values,
                            cmd, bal, None, taken.exit())
            self.tick += 1
            if finished:
                return values

    def _until(self, motion, state, loop, u, cmd, wait, gains):
        """A state's ticks, until one finds its condition holds: that one's (time, values, s, u)."""
        read, write = self.backend.sensors.read, self.backend.actuators.write
        stale, inf, listeners, bal = self.stale_after, math.inf, self.listeners, None
        if gains:
            b_left, b_right, b_joint, b_p, b_i, b_lo, b_hi = gains
        for in_state in count(1):  # the ticks that step are counted, for the timeout
            now = wait()
            try:
                snap = read()
            except Exception as err:  # a driver that fails is a fault, never a crash
                raise self._fault(motion, state, loop, u, cmd, "sensor read", err) from err
            values, self._health = snap.values, snap.health
            if not -inf < sum(values) < inf or snap.fault is not None or now - snap.time > stale:
                self._refuse(snap, now, motion, state, loop, u, cmd)
            if state.kind == JOINT:  # `sensor_value`, inlined
                s = state.sources[0][1] * cmd[state.sources[0][0]]
            elif state.kind == SUM:
                s = 0.0
                for i, _ in state.sources:
                    s += values[i]
            else:
                s = values[state.sources[0][0]]
            if (s <= state.threshold) if state.le else (s >= state.threshold):
                return now, values, s, u
            if in_state > state.timeout_ticks:
                self._timeout(motion, state, loop, u, s, values, cmd)
            was, u = u, u + state.step  # the record shows the u the tick started from
            u = state.upper if u > state.upper else state.lower if u < state.lower else u
            for j, sign in state.members:
                cmd[j] = sign * u
            if gains:  # `balance_step`, inlined
                d = values[b_left] - values[b_right]
                integral = self.integral + d
                out = b_p * d + b_i * integral
                if out > b_hi:
                    out = b_hi
                elif out < b_lo:
                    out = b_lo
                else:
                    self.integral = integral  # anti-windup: D only grows while out is free
                cmd[b_joint] = out
                bal = (d, out)
            try:
                write(cmd)
            except Exception as err:
                raise self._fault(motion, state, loop, was, cmd, "actuator write", err) from err
            if listeners:
                self.record(motion.name, state.name, loop, was, s, state.threshold, values,
                            cmd, bal)
            self.tick += 1

    def _fault(self, motion, state, loop, u, cmd, what, err) -> SafeStop:
        """A driver that failed: the tick is logged with the fault; the stop to raise."""
        reason = f"{what} failed: {err}"
        self.fault_record(motion.name, state.name, loop, u, state.threshold, cmd, reason)
        return SafeStop(reason)

    def _refuse(self, snap, now, motion, state, loop, u, cmd) -> None:
        """A snapshot the fast check doubts: the full check says why, and the tick is logged."""
        try:
            self._check(snap, now)
        except SafeStop as stop:
            self.fault_record(motion.name, state.name, loop, u, state.threshold, cmd,
                              stop.reason)
            raise

    def _timeout(self, motion, state, loop, u, s, values, cmd, at_limit=None) -> None:
        """A time bound without a target ran out: the fault. `at_limit`: every target at
        its limit (for one target, `u` at either end of its range when not given)."""
        if at_limit is None:
            at_limit = u <= state.lower or u >= state.upper
        if state.kind == NOTHING:  # a posture state without `until`
            waiting = f"not yet at its posture, `{state.go.exit.text}`"
        else:
            waiting = f"{state.sensor} = {s:g}, waiting for {'<=' if state.le else '>='} " \
                      f"{state.threshold:g}"
        if len(state.exits) > 1:  # every exit it waited for, not only the reported one
            waiting += "; exits " + ", ".join(f"`{e.text}`" for e in state.exits)
        reason = (f"{'limit reached before condition' if at_limit else 'state timeout'}: state "
                  f"`{state.name}` of `{motion.name}` (u = {u:g}, {waiting})")
        if self.listeners:
            try:
                self.record(motion.name, state.name, loop, u, s, state.threshold, values, cmd,
                             None, reason)
            except SafeStop:
                pass  # the timeout is the fault to report
        raise SafeStop(reason)
