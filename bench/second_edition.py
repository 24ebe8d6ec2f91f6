"""The second edition's workload for bench/engine.py: the paper's move_forward with what the
general path runs, and the same logic hand-written in plain Python.

`paddle` is move_forward (its taught thresholds, the balancer) with:

- a dwell: lean_back holds `F_foot <= C for 0.4 s` (two readings);
- a branch: extend also leaves for lean_back when the feet take weight again
  (`until F_foot >= 60 N -> lean_back`), which makes the loop one that can cycle (bounded);
- a compound condition: lean_fwd waits for `F_foot >= C and lK-p <= 60 deg`;
- a guard: `on F_lhip <= 0.05 raw and F_rhip <= 0.05 raw for 0.4 s -> fail` (the robot
  left the seat), checked in every state before its own exits.

Until the grammar reads these forms the motion is built in the IR from move_forward's.
"""

from __future__ import annotations

import math
import time

from seatedwalk_dsl import ir

SPAN = (1, 1, 1, 2)
BRANCH_N, KNEE_DEG, SEAT_RAW = 60.0, 60.0, 0.05


def _cmp(sensor: ir.SensorRef, op: str, value: float) -> ir.Comparison:
    return ir.Comparison(sensor=sensor, op=op, span=SPAN, threshold=ir.FixedThreshold(
        value=ir.Quantity(value=value, unit=sensor.unit)))


def _exit(cond, rate_hz: float, goto: str = "next", dwell: int = 1) -> ir.Exit:
    return ir.Exit(condition=cond, dwell_s=0.0 if dwell == 1 else dwell / rate_hz,
                   dwell_ticks=dwell, goto=goto, span=SPAN)


def _and(*parts) -> ir.Junction:
    return ir.Junction(kind="and", parts=parts, span=SPAN)


def paddle(program: ir.Program) -> ir.Program:
    """`program` with the motion `paddle` beside move_forward."""
    m = program.motions["move_forward"]
    rate = m.rate_hz
    lean_back, extend, lean_fwd, bend_knees = m.states
    foot, knee = lean_back.primary.sensor, extend.primary.sensor
    hips = [ir.SensorRef(name=n, kind="sensor", unit="raw") for n in ("F_lhip", "F_rhip")]
    states = (
        lean_back.model_copy(update={"exits": (_exit(lean_back.primary, rate, dwell=2),)}),
        extend.model_copy(update={"exits": (
            extend.exits[0], _exit(_cmp(foot, ">=", BRANCH_N), rate, "lean_back"))}),
        lean_fwd.model_copy(update={"exits": (
            _exit(_and(lean_fwd.primary, _cmp(knee, "<=", KNEE_DEG)), rate),)}),
        bend_knees)
    guard = _exit(_and(*(_cmp(h, "<=", SEAT_RAW) for h in hips)), rate, "fail", dwell=2)
    motion = m.model_copy(update={"name": "paddle", "states": states, "on_exits": (guard,)})
    return program.model_copy(update={"motions": {**program.motions, "paddle": motion}})


def _safety(snap, now, stale):
    if snap.fault is not None or now - snap.time > stale:
        raise RuntimeError("fault")
    total = sum(snap.values)
    if not -math.inf < total < math.inf:
        raise RuntimeError("nan")


def tables(robot, motion: ir.Motion):
    """What the hand-written loop reads: one dict a state, its exits as (condition, dwell,
    where to) with the conditions written as Python expressions."""
    j = {n: i for i, n in enumerate(robot.joints)}
    knee = j["lK-p"]
    c = [s.primary.threshold.value.value for s in motion.states]
    exits = [
        [(lambda v, cmd, c0=c[0]: v[0] + v[1] <= c0, 2, 1)],
        [(lambda v, cmd, c1=c[1]: cmd[knee] <= c1, 1, 2),
         (lambda v, cmd: v[0] + v[1] >= BRANCH_N, 1, 0)],
        [(lambda v, cmd, c2=c[2]: v[0] + v[1] >= c2 and cmd[knee] <= KNEE_DEG, 1, 3)],
        [(lambda v, cmd, c3=c[3]: cmd[knee] >= c3, 1, 4)],
    ]
    states = []
    for s, out in zip(motion.states, exits):
        members = [(j[m.joint], m.sign) for m in s.target.members]
        states.append({"members": members, "step": s.step.value, "lo": s.target.lower,
                       "hi": s.target.upper, "exits": out,
                       "T": max(1, math.ceil(s.timeout_s * motion.rate_hz - 1e-9))})
    tr = robot.joints["T-r"]
    return states, (j["T-r"], motion.balancer.p_gain, motion.balancer.i_gain, tr.lower, tr.upper)


def plain(robot, motion: ir.Motion, snaps, start) -> tuple[float, int]:
    """The workload's logic as a hand-written loop: (µs per tick, transitions)."""
    states, (bj, p, i, blo, bhi) = tables(robot, motion)
    cmd, stale, D = list(start), robot.safety.stale_after_s, 0.0
    bound = sum(s["T"] + 1 for s in states)
    st, ticks, loop_start, guard, moved = states[0], 0, 0, 0, 0
    counts = [0] * len(st["exits"])
    u = st["members"][0][1] * cmd[st["members"][0][0]]
    t0 = time.perf_counter()
    for k, snap in enumerate(snaps):
        now = k * 0.2
        snap.time = now
        _safety(snap, now, stale)
        v = snap.values
        if k - loop_start >= bound:
            raise RuntimeError("loop too long")
        guard = guard + 1 if v[2] <= SEAT_RAW and v[3] <= SEAT_RAW else 0
        if guard == 2:
            raise RuntimeError("left the seat")
        to = None
        for n, (holds, dwell, goto) in enumerate(st["exits"]):
            if not holds(v, cmd):
                counts[n] = 0
            elif counts[n] + 1 == dwell:
                to = goto
                break
            else:
                counts[n] += 1
        if to is not None:
            moved += 1
            if to == len(states):
                to, loop_start = 0, k + 1
            st, ticks, guard = states[to], 0, 0  # every count starts again
            counts = [0] * len(st["exits"])
            u = st["members"][0][1] * cmd[st["members"][0][0]]
        else:
            ticks += 1
            if ticks > st["T"]:
                raise RuntimeError("state timeout")
            u = min(st["hi"], max(st["lo"], u + st["step"]))
            for jj, sign in st["members"]:
                cmd[jj] = sign * u
        d = v[2] - v[3]
        out = p * d + i * (D + d)
        if blo < out < bhi:
            D += d
        cmd[bj] = min(bhi, max(blo, out))
    return (time.perf_counter() - t0) / len(snaps) * 1e6, moved
