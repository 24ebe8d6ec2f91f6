"""The second edition's workload for bench/engine.py: `paddle.sw` beside this file, and the
same logic hand-written in plain Python.

`paddle` is move_forward (its thresholds as the paper taught them, written fixed, the
balancer) with:

- a dwell: lean_back waits for `F_foot <= 0 N for 0.4 s` (two readings);
- a branch: extend also leaves for lean_back when the feet take weight again
  (`until F_foot >= 60 N -> lean_back`), which makes its loop one that can cycle (bounded);
- two targets in one state: extend leans the torso back by 0.5 deg a tick as it extends the
  knees (`K-p := u step -3 deg, T-p := u step -0.5 deg`), each clamped to its own limits;
- a compound condition: lean_fwd waits for `F_foot >= 75.8 N and T-p >= 0 deg`;
- a guard: `on F_lhip <= 0.05 raw and F_rhip <= 0.05 raw for 0.4 s -> fail` (the robot
  left the seat), checked in every state before its own exits.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from seatedwalk_dsl import ir
from seatedwalk_dsl.loader import Loader

PADDLE = Path(__file__).resolve().parent / "paddle.sw"
# paddle.sw's thresholds, as the hand-written loop has them: the paper's four, then those
# of the branch, the compound condition and the guard
C = (0.0, 51.3, 75.8, 90.0)
BRANCH_N, UPRIGHT_DEG, SEAT_RAW = 60.0, 0.0, 0.05


def load() -> ir.Program:
    program, found = Loader().program(PADDLE)
    assert program is not None, [str(d) for d in found]
    return program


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
    knee, torso = j["lK-p"], j["T-p"]
    exits = [
        [(lambda v, cmd: v[0] + v[1] <= C[0], 2, 1)],
        [(lambda v, cmd: cmd[knee] <= C[1], 1, 2), (lambda v, cmd: v[0] + v[1] >= BRANCH_N, 1, 0)],
        [(lambda v, cmd: v[0] + v[1] >= C[2] and cmd[torso] >= UPRIGHT_DEG, 1, 3)],
        [(lambda v, cmd: cmd[knee] >= C[3], 1, 4)],
    ]
    states = []
    for s, out in zip(motion.states, exits):
        drives = [([(j[m.joint], m.sign) for m in target.members], step.value, target.lower,
                   target.upper) for target, step in s.drives]
        states.append({"drives": drives, "exits": out,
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
    us = [members[0][1] * cmd[members[0][0]] for members, *_ in st["drives"]]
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
            us = [members[0][1] * cmd[members[0][0]] for members, *_ in st["drives"]]
        else:
            ticks += 1
            if ticks > st["T"]:
                raise RuntimeError("state timeout")
            for n, (members, step, lo, hi) in enumerate(st["drives"]):  # each target its u
                u = us[n] = min(hi, max(lo, us[n] + step))
                for jj, sign in members:
                    cmd[jj] = sign * u
        d = v[2] - v[3]
        out = p * d + i * (D + d)
        if blo < out < bhi:
            D += d
        cmd[bj] = min(bhi, max(blo, out))
    return (time.perf_counter() - t0) / len(snaps) * 1e6, moved
