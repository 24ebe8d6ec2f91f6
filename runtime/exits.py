"""The general path of the engine, and where an exit leads (docs/language.md, "A tick").

`Engine._until` runs the states of the paper's kind (one comparison to the next state)
fast; `until` here runs every other one: several exits, compound conditions, dwell, exits
to a named state, `loop`, `stop` or `fail`, `within ... -> T`, `at limit`, the motion's `on`
exits, and every state of a motion whose exits can lead back (its loop is bounded). A
tick, after the snapshot and the safety checks: the loop's bound; the `on` exits, then the
state's, in order, each counting the readings in a row its condition held (the first that
reaches its dwell fires); a posture state's arrival; the time bound; `at limit`; else the
step of every target. `Progress` takes the exit that fired where it leads.
"""

from __future__ import annotations

import math
from dataclasses import replace
from itertools import count
from sys import maxsize

from .program import FAIL, LOOP, NEXT, STOP, WORDS, ExitCode, MotionCode, primary_test
from .results import LoopResult, RunResult, SafeStop, Transition


def until(engine, motion, state, loop, u, cmd, wait, gains, progress):
    """A state's ticks until an exit fires: (time, values, s, u, the exit). The `on` exits'
    counts go on from state to state (a guard's dwell is the motion's, not a state's).
    A state of one target steps `u` alone; one of several targets, or a posture state,
    steps every target's own u (`Moves`); `u` stays the first one's."""
    read, write = engine.backend.sensors.read, engine.backend.actuators.write
    stale, inf, listeners, bal, s = engine.stale_after, math.inf, engine.listeners, None, None
    tests, checks, on_counts = state.tests, state.checks, progress.on_counts
    counts = on_counts + [0] * (len(tests) - len(on_counts))
    lower, upper, step, members, timeout = (state.lower, state.upper, state.step,
                                            state.members, state.timeout_ticks)
    moves = Moves(state, cmd) if len(state.drives) > 1 or state.go or state.drives[0].ik \
        else None
    at_limit, loop_left = state.at_limit_exit, maxsize
    limit = _at_limit(state) if moves is None else moves.at_limit
    arrive = maxsize if moves is None or state.go is None else moves.ticks
    bound = min(timeout, arrive)  # past it: the arrival, or the time bound
    if motion.loop_ticks is not None:  # the loop's bound in this state's ticks
        loop_left = motion.loop_ticks - (engine.tick - progress.start)
    if gains:
        b_left, b_right, b_joint, b_p, b_i, b_lo, b_hi = gains
    for in_state in count(1):  # the ticks that step are counted, for the time bound
        now = wait()
        try:
            snap = read()
        except Exception as err:  # a driver that fails is a fault, never a crash
            raise engine._fault(motion, state, loop, u, cmd, "sensor read", err) from err
        values, engine._health = snap.values, snap.health
        if not -inf < sum(values) < inf or snap.fault is not None or now - snap.time > stale:
            engine._refuse(snap, now, motion, state, loop, u, cmd)
        if in_state > loop_left:
            _too_long(engine, motion, state, loop, u, values, cmd)
        for k, test, dwell in tests:  # each exit's readings in a row; the first to dwell fires
            if not test(values, cmd):
                counts[k] = 0
            elif dwell == 1 or counts[k] + 1 == dwell:
                counts[k] = 0
                on_counts[:] = counts[:len(on_counts)]
                return now, values, engine.sensor_value(state, values, cmd), u, checks[k]
            else:
                counts[k] += 1
        if in_state > bound or at_limit is not None and limit(u):
            on_counts[:] = counts[:len(on_counts)]
            return _bounded(engine, motion, state, loop, u, values, cmd, now, in_state,
                            arrive, limit)
        if listeners:
            s = engine.sensor_value(state, values, cmd)  # before the step moves a joint's s
        was = u  # the record shows the u the tick started from
        if moves is None:
            u += step
            u = upper if u > upper else lower if u < lower else u
            for j, sign in members:
                cmd[j] = sign * u
        else:
            u = moves.step(cmd, in_state == arrive)
            if u is None:  # a point IK cannot reach: `at limit` fires next tick, or a fault
                u = was
                if at_limit is None:
                    _out_of_reach(engine, motion, state, loop, was, values, cmd, moves.blocked)
        if gains:  # `balance_step`, inlined
            d = values[b_left] - values[b_right]
            integral = engine.integral + d
            out = b_p * d + b_i * integral
            if out > b_hi:
                out = b_hi
            elif out < b_lo:
                out = b_lo
            else:
                engine.integral = integral  # anti-windup: D only grows while out is free
            cmd[b_joint] = out
            bal = (d, out)
        try:
            write(cmd)
        except Exception as err:
            raise engine._fault(motion, state, loop, was, cmd, "actuator write", err) from err
        if listeners:
            engine.record(motion.name, state.name, loop, was, s, state.threshold, values, cmd,
                          bal)
        engine.tick += 1


class Moves:
    """The targets of a state of several, a posture state, or a point's (task space),
    from its entry: each target's u (its joint's command, its point's coordinate), its Δu
    and range. A posture state's Δu is (goal - start) / n for its n ticks (`GoCode`), and
    its n-th step lands on the goal. A point's u is solved for by IK each step, with the
    point's other axes held where they were on entry, no joint faster than its speed."""

    __slots__ = ("us", "rows", "goals", "ticks", "holds", "blocked", "points")

    def __init__(self, state, cmd: list[float]):
        drives, go = state.drives, state.go
        self.us = [d.u(cmd) for d in drives]
        self.holds = [d.ik.hold(cmd) if d.ik else None
                      for d in drives]
        self.blocked = None  # (point target, u) IK could not reach
        self.points = any(d.ik for d in drives)
        steps = [d.step for d in drives]
        self.goals, self.ticks = None, 0
        if go is not None:
            self.goals = go.goals
            far = max(abs(g - x) for g, x in zip(go.goals, self.us))
            self.ticks = go.ticks or max(1, math.ceil(far / go.per_tick))
            steps = [(g - x) / self.ticks for g, x in zip(go.goals, self.us)]
        self.rows = tuple((k, dstep, d.lower, d.upper, d.members, d.ik)
                          for k, (d, dstep) in enumerate(zip(drives, steps)))

    def step(self, cmd: list[float], last: bool) -> float | None:
        """Every target one step (onto its goal if `last`), clamped: the first one's u. A
        point IK cannot take a whole step goes as far as it can (half, a quarter, ... of
        it, as a joint stops at its limit); None, with `cmd` and every target as they
        were, when it cannot move at all (`blocked`)."""
        us, goals, rows = self.us, self.goals, self.rows
        before = (list(cmd), list(us)) if self.points else None
        for k, dstep, lower, upper, members, ik in rows:
            u = goals[k] if last else us[k] + dstep
            if ik is not None:
                if not _solve_towards(ik, cmd, us[k], u, self.holds[k]):
                    cmd[:], us[:] = before
                    self.blocked = (ik.name, u)
                    return None
                us[k] = ik.solver.reached
                continue
            u = upper if u > upper else lower if u < lower else u
            us[k] = u
            for j, sign in members:
                cmd[j] = sign * u
        return us[0]

    def at_limit(self, _u: float = 0.0) -> bool:
        """Every target at the limit its step runs into (a target that does not move runs
        into none), or a point IK cannot take further. `_u`, the first target's u, is known
        here already: the call is the one state of one target makes."""
        if self.blocked is not None:
            return True
        us = self.us
        return all(ik is None and (dstep > 0 and us[k] >= upper or dstep < 0 and us[k] <= lower)
                   for k, dstep, lower, upper, _, ik in self.rows)


# a point's step IK cannot take is tried again at half its length, this often
SHORTER = 4


def _solve_towards(ik, cmd: list[float], u: float, goal: float, hold) -> bool:
    """Move `ik`'s point from `u` towards `goal`, as far as IK reaches of the way (the
    whole step, else its half, quarter, ...): whether its joints moved. (A solve that
    moves no joint has not moved the point: IK's tolerance would call a step it cannot
    take done; a joint's speed may hold a move to part of the way, in joint space.)"""
    chain = ik.solver.chain
    before = [cmd[j] for j in chain]
    for _ in range(SHORTER + 1):
        if ik.solver.solve(cmd, goal, hold, ik.max_step) is None and \
                max(abs(cmd[j] - q) for j, q in zip(chain, before)) > 1e-9:
            return True
        goal = u + (goal - u) / 2
    return False


def _at_limit(state):
    """Whether `u` is at the limit the state's step runs into (the step is clamped)."""
    if state.step > 0:
        return lambda u, upper=state.upper: u >= upper
    return lambda u, lower=state.lower: u <= lower


def _bounded(engine, motion, state, loop, u, values, cmd, now, in_state, arrive, limit):
    """A posture state has arrived (after the `until` exits, before the time bound), the
    time bound is over, or every target is at its limit: the exit that leads on, or the
    fault of a time bound without a target (`Engine._timeout`)."""
    s = engine.sensor_value(state, values, cmd)
    if in_state > arrive:
        return now, values, s, u, state.go.exit
    if in_state <= state.timeout_ticks:
        return now, values, s, u, state.at_limit_exit
    if state.timeout_exit is None:
        engine._timeout(motion, state, loop, u, s, values, cmd, limit(u))
    return now, values, s, u, state.timeout_exit


def _out_of_reach(engine, motion, state, loop, u, values, cmd, blocked) -> None:
    """IK cannot take a point where the state steps it: a safe stop naming it."""
    name, value = blocked
    reason = (f"IK: out of reach: {name} = {value:.4g} m in state `{state.name}` of "
              f"`{motion.name}` (its chain cannot get there within its joint limits)")
    _fault_tick(engine, motion, state, loop, u, values, cmd, reason)
    raise SafeStop(reason)


def _too_long(engine, motion, state, loop, u, values, cmd) -> None:
    reason = (f"loop of `{motion.name}` longer than its states' time bounds: "
              f"{motion.loop_ticks} ticks")
    _fault_tick(engine, motion, state, loop, u, values, cmd, reason)
    raise SafeStop(reason)


def _fault_tick(engine, motion, state, loop, u, values, cmd, reason, exit_=None) -> None:
    """A fault found on a tick whose snapshot is known: the tick is logged with it."""
    if engine.listeners:
        try:
            engine.record(motion.name, state.name, loop, u,
                          engine.sensor_value(state, values, cmd), state.threshold, values,
                          cmd, None, reason, exit_)
        except SafeStop:
            pass  # the fault being reported is the one that matters


def fail(engine, motion, state, loop, u, values, cmd, fired: ExitCode, taken: Transition):
    """An exit to `fail`: a safe stop naming the state and the exit; the tick is logged."""
    if fired.by == "on":
        reason = f"exit `{fired.text}` of `{motion.name}` leads to fail in state `{state.name}`"
    else:
        reason = f"exit `{fired.text}` of state `{state.name}` of `{motion.name}` leads to fail"
    _fault_tick(engine, motion, state, loop, u, values, cmd, reason, taken.exit())
    raise SafeStop(reason)


def replay_state(state, by: ExitCode | None = None):
    """The state as teaching runs it by itself (a posture state, a state with nothing to
    teach, one replayed to reach the state to teach): by `by` (default: its primary
    comparison) to the next state, a posture state's arrival to the next state too; its
    safety kept — the motion's `on ... -> fail` guards and the state's own `-> fail` exits,
    checked first with their dwell — but no branch, no `within` or `at limit` target (its
    time bound is a fault)."""
    guards = tuple(e for e in state.checks if e.goto == FAIL)
    if by is None and state.primary_exit is not None:
        by = ExitCode("until", state.primary_exit, NEXT, "", test=primary_test(state), dwell=1)
    checks = guards + (() if by is None else (by,))
    go = state.go
    if go is not None:
        go = replace(go, exit=replace(go.exit, goto=NEXT))
    return replace(state, checks=checks,
                   tests=tuple((k, e.test, e.dwell if e.goto == FAIL else 1)
                               for k, e in enumerate(checks)),
                   timeout_exit=None, at_limit_exit=None, go=go, fast=False)


class Progress:
    """Where `Engine.states` is in a motion: the state's place, the loop, and the chair's
    pose and the tick the loop started at (for its `LoopResult`)."""

    __slots__ = ("engine", "motion", "loops", "result", "index", "loop", "pose0", "start",
                 "on_counts")

    def __init__(self, engine, motion: MotionCode, loops: int, result: RunResult):
        self.engine, self.motion, self.loops, self.result = engine, motion, loops, result
        self.index, self.loop = 0, 1
        self.pose0, self.start = engine.pose(), engine.tick
        self.on_counts = [0] * len(motion.on_exits)  # the `on` exits' readings in a row

    def take(self, state, fired: ExitCode, s: float, u: float, now: float):
        """`fired` fired in `state` on this tick: the transition is noted, and where it leads
        taken (a state; the loop's end; the motion's end). (the state now, its loop, whether
        this tick is the motion's last, the transition)."""
        motion, tick, goto = self.motion, self.engine.tick, fired.goto
        if goto == NEXT:
            goto = self.index + 1 if self.index + 1 < len(motion.states) else LOOP
        to = motion.states[goto].name if goto >= 0 else WORDS[goto]
        taken = Transition(motion.name, self.loop, state.name, tick, now, s, u, fired.by,
                           fired.index, to, fired.dwell)
        self.result.transitions.append(taken)
        finished = goto == STOP
        if goto >= 0:
            self.index = goto
        elif goto == LOOP:
            finished = self._loop_done(tick)
        return motion.states[self.index], self.loop, finished, taken

    def _loop_done(self, tick: int) -> bool:
        """The loop's result, read before this tick's write moves the chair; whether it was
        the last loop."""
        pose0, pose1 = self.pose0, self.engine.pose()
        moved = (pose1.x - pose0.x, pose1.y - pose0.y, pose1.yaw_deg - pose0.yaw_deg) \
            if pose1 is not None and pose0 is not None else (None, None, None)
        self.result.per_loop.append(LoopResult(self.motion.name, self.loop, *moved,
                                               tick + 1 - self.start))
        self.pose0, self.start = pose1, tick + 1
        finished = self.loop == self.loops
        self.index, self.loop = 0, self.loop + 1
        return finished
