"""Engine cost per tick, side by side with peers, and loop timing (targets: the README,
"Engine performance").

Prints one JSON object. The workload is the paper's move_forward (four states,
buttock balancer, safety checks) with its sensor snapshots recorded from the mock
in advance and replayed, so only the control logic is timed. The same replayed
ticks run through:

- `engine_us_per_tick`: this project's engine;
- `plain_us_per_tick`: the same logic as a hand-written Python loop;
- `transitions_us_per_tick`: a `transitions` state machine (conditions, internal
  transitions for the step);
- `py_trees_us_per_tick`: a `py_trees` memory sequence of one behaviour per state,
  sharing sensor values and commands through the blackboard as py_trees programs do.

The second edition's workload (`paddle.sw`: move_forward with a dwell, a branch, two
targets in one state, a compound condition and a guard `on` exit, which the engine's
general path runs) is
timed the same way, beside the same logic as a hand-written loop: `vs_paper` is its
engine cost per tick over the paper workload's (target at most 1.5), `vs_plain` over
the hand-written loop's (target at most 1.2), the three timed in turn in this run.

Also: the engine time of a whole mock `carry_bag` run (mock physics included), and
the lateness of ticks on the wall clock at 5, 100 and 1000 Hz (p50, p99, missed).

Usage: python bench/engine.py [--loops N] [--seconds S]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def load():
    from seatedwalk_dsl.loader import Loader

    cwd = os.getcwd()
    os.chdir(REPO)
    try:
        program, _ = Loader().program(Path("motions/carry_bag.sw"))
    finally:
        os.chdir(cwd)
    return program, program.robots["musashi_olegs"]


class Replay:
    """A backend that replays recorded snapshots; writes go nowhere."""

    name = "replay"

    def __init__(self, snapshots, names, joints, start, clock):
        self.snaps, self.i, self.start, self.clock = snapshots, 0, list(start), clock

        class S:
            pass

        class A:
            pass

        self.sensors, self.actuators = S(), A()
        self.sensors.names = names
        self.sensors.read = self._read
        self.actuators.joints = joints
        self.actuators.write = lambda angles: None

    def _read(self):
        snap = self.snaps[self.i]
        self.i += 1
        snap.time = self.clock.now()  # fresh, as a live source would stamp it
        return snap

    def pose(self):
        return None

    def commanded(self):
        return list(self.start)

    def close(self):
        pass


def record(program, robot, loops, name="move_forward"):
    """Snapshots of a mock run of `name`, its tick count and its plan."""
    from seatedwalk_dsl.runtime.session import Session

    with Session(robot, "mock") as session:
        snaps = []
        read = session.backend.sensors.read
        session.backend.sensors.read = lambda: snaps.append(read()) or snaps[-1]
        p = session.plan(program, name, loops)
        result = session.run(p)
    assert not result.faults, result.faults
    return snaps, result.ticks, p


def time_engine(program, robot, snaps, p, runs=5):
    from seatedwalk_dsl.runtime.clock import SimulatedClock
    from seatedwalk_dsl.runtime.session import Session

    best = math.inf
    for _ in range(runs):
        clock = SimulatedClock()
        backend = Replay(snaps, tuple(robot.sensors), tuple(robot.joints),
                         [j.default for j in robot.joints.values()], clock)
        with Session(robot, backend, clock=clock) as session:
            start = time.perf_counter()
            result = session.engine.run(p)  # the engine alone: no signal handlers timed
            best = min(best, time.perf_counter() - start)
        assert result.ticks == len(snaps) and not result.faults
    return best / len(snaps) * 1e6


# -- the peers: the same tick, written three other ways ------------------------------

def workload(robot, motion):
    """The move_forward tables the peers share: (states, balancer, joint order)."""
    joints = list(robot.joints)
    j = {n: i for i, n in enumerate(joints)}
    states = []
    for s in motion.states:
        members = [(j[m.joint], m.sign) for m in s.target.members]
        sensor = s.primary.sensor
        states.append({
            "members": members, "step": s.step.value, "lo": s.target.lower, "hi": s.target.upper,
            "joint": j[sensor.members[0].joint] if sensor.kind == "joint" else None,
            "sum": sensor.kind == "derived", "le": s.primary.op == "<=",
            "C": s.primary.threshold.value.value})
    tr = robot.joints["T-r"]
    return states, (j["T-r"], motion.balancer.p_gain, motion.balancer.i_gain, tr.lower, tr.upper)


def _safety(snap, now, stale):
    if snap.fault is not None or now - snap.time > stale:
        raise RuntimeError("fault")
    total = sum(snap.values)
    if not -math.inf < total < math.inf:
        raise RuntimeError("nan")


def plain(robot, motion, snaps, start):
    states, (bj, p, i, blo, bhi) = workload(robot, motion)
    cmd, stale, D = list(start), robot.safety.stale_after_s, 0.0
    index, st = 0, states[0]
    u = st["members"][0][1] * cmd[st["members"][0][0]]
    t0 = time.perf_counter()
    for k, snap in enumerate(snaps):
        now = k * 0.2
        snap.time = now
        _safety(snap, now, stale)
        v = snap.values
        s = cmd[st["joint"]] if st["joint"] is not None else (v[0] + v[1] if st["sum"] else v[0])
        if (s <= st["C"]) if st["le"] else (s >= st["C"]):
            index = (index + 1) % 4
            st = states[index]
            u = st["members"][0][1] * cmd[st["members"][0][0]]
        else:
            u = min(st["hi"], max(st["lo"], u + st["step"]))
            for jj, sign in st["members"]:
                cmd[jj] = sign * u
        d = v[2] - v[3]
        out = p * d + i * (D + d)
        if blo < out < bhi:
            D += d
        cmd[bj] = min(bhi, max(blo, out))
    return (time.perf_counter() - t0) / len(snaps) * 1e6


def with_transitions(robot, motion, snaps, start):
    from transitions import Machine

    states, (bj, p, i, blo, bhi) = workload(robot, motion)
    names = [f"s{k}" for k in range(4)]

    class Model:
        def __init__(self):
            self.cmd, self.values, self.D = list(start), None, 0.0
            self.index = 0
            self.u = states[0]["members"][0][1] * self.cmd[states[0]["members"][0][0]]

        def met(self):
            st = states[self.index]
            v = self.values
            s = self.cmd[st["joint"]] if st["joint"] is not None else (
                v[0] + v[1] if st["sum"] else v[0])
            return (s <= st["C"]) if st["le"] else (s >= st["C"])

        def enter(self):
            self.index = (self.index + 1) % 4
            st = states[self.index]
            self.u = st["members"][0][1] * self.cmd[st["members"][0][0]]

        def step(self):
            st = states[self.index]
            self.u = min(st["hi"], max(st["lo"], self.u + st["step"]))
            for jj, sign in st["members"]:
                self.cmd[jj] = sign * self.u

    model = Model()
    machine = Machine(model=model, states=names, initial=names[0], auto_transitions=False)
    for k in range(4):
        machine.add_transition("tick", names[k], names[(k + 1) % 4], conditions="met",
                               after="enter")
        machine.add_transition("tick", names[k], None, unless="met", after="step")
    stale = robot.safety.stale_after_s
    t0 = time.perf_counter()
    for k, snap in enumerate(snaps):
        now = k * 0.2
        snap.time = now
        _safety(snap, now, stale)
        model.values = v = snap.values
        model.tick()
        d = v[2] - v[3]
        out = p * d + i * (model.D + d)
        if blo < out < bhi:
            model.D += d
        model.cmd[bj] = min(bhi, max(blo, out))
    return (time.perf_counter() - t0) / len(snaps) * 1e6


def with_py_trees(robot, motion, snaps, start):
    """As py_trees programs are written: sensor data and commands on the blackboard."""
    states, (bj, p, i, blo, bhi) = workload(robot, motion)
    tree, writer = _py_trees_tree(states, start)
    stale, D = robot.safety.stale_after_s, 0.0
    t0 = time.perf_counter()
    for k, snap in enumerate(snaps):
        now = k * 0.2
        snap.time = now
        _safety(snap, now, stale)
        writer.values = v = snap.values
        tree.tick()
        d = v[2] - v[3]
        out = p * d + i * (D + d)
        if blo < out < bhi:
            D += d
        writer.cmd[bj] = min(bhi, max(blo, out))
    return (time.perf_counter() - t0) / len(snaps) * 1e6


def _py_trees_tree(states, start):
    """A memory sequence of one behaviour per state, on a fresh blackboard: (the tree, the
    driver's blackboard client, which writes the values and holds the commands)."""
    import py_trees
    from py_trees.common import Access, Status

    py_trees.blackboard.Blackboard.clear()
    writer = py_trees.blackboard.Client(name="driver")
    writer.register_key("values", access=Access.WRITE)
    writer.register_key("cmd", access=Access.WRITE)
    writer.cmd = list(start)

    class State(py_trees.behaviour.Behaviour):
        def __init__(self, k):
            super().__init__(name=f"s{k}")
            self.st = states[k]
            self.bb = self.attach_blackboard_client(name=f"s{k}")
            self.bb.register_key("values", access=Access.READ)
            self.bb.register_key("cmd", access=Access.WRITE)

        def initialise(self):
            cmd = self.bb.cmd
            self.u = self.st["members"][0][1] * cmd[self.st["members"][0][0]]

        def update(self):
            st, cmd, v = self.st, self.bb.cmd, self.bb.values
            s = (cmd[st["joint"]] if st["joint"] is not None
                 else (v[0] + v[1] if st["sum"] else v[0]))
            if (s <= st["C"]) if st["le"] else (s >= st["C"]):
                return Status.SUCCESS
            self.u = min(st["hi"], max(st["lo"], self.u + st["step"]))
            for jj, sign in st["members"]:
                cmd[jj] = sign * self.u
            return Status.RUNNING

    root = py_trees.composites.Sequence("move_forward", memory=True,
                                        children=[State(k) for k in range(4)])
    return py_trees.trees.BehaviourTree(root), writer


def second_edition_bench(program, robot, loops, paper, rounds=7):
    """The second edition's workload through the engine and by hand (see the docstring).
    `paper` is the paper workload's (snapshots, plan): its engine time is taken again in
    turn with the other two, so that the ratios compare times of the same moments."""
    import second_edition

    second = second_edition.load()
    snaps, ticks, p = record(second, robot, loops, "paddle")
    motion, start = second.motions["paddle"], [j.default for j in robot.joints.values()]
    paper_us = engine_us = plain_us = math.inf
    for _ in range(rounds):
        paper_us = min(paper_us, time_engine(program, robot, *paper, runs=1))
        engine_us = min(engine_us, time_engine(second, robot, snaps, p, runs=1))
        plain_us = min(plain_us, second_edition.plain(robot, motion, snaps, start)[0])
    return {
        "workload": (f"paddle x{loops} (move_forward with a dwell, a branch, two targets in "
                     f"one state, an and, a guard on exit), balancer and safety checks, "
                     f"{ticks} replayed ticks"),
        "engine_us_per_tick": round(engine_us, 3), "plain_us_per_tick": round(plain_us, 3),
        "paper_engine_us_per_tick": round(paper_us, 3),
        "vs_paper": round(engine_us / paper_us, 2), "vs_plain": round(engine_us / plain_us, 2),
        "targets": {"vs_paper": 1.5, "vs_plain": 1.2},
        "meets": {"vs_paper": engine_us / paper_us <= 1.5,
                  "vs_plain": engine_us / plain_us <= 1.2},
    }


def carry_bag_ms(program, robot, runs=5):
    from seatedwalk_dsl.runtime.session import Session

    best, ticks = math.inf, 0
    for _ in range(runs):
        with Session(robot, "mock") as session:
            p = session.plan(program, "carry_bag")
            start = time.perf_counter()
            result = session.run(p)
            best = min(best, time.perf_counter() - start)
        ticks = result.ticks
    return best * 1000, ticks


def lateness(program, robot, snaps, rate, seconds):
    """Ticks on the wall clock at `rate`: how late each started (p50, p99) and how many missed."""
    from seatedwalk_dsl.loader import Loader
    from seatedwalk_dsl.runtime.clock import MonotonicClock
    from seatedwalk_dsl.runtime.session import Session

    clock = MonotonicClock()
    loops = max(1, math.ceil(rate * seconds / 84))  # a move_forward loop is about 84 ticks
    backend = Replay(snaps, tuple(robot.sensors), tuple(robot.joints),
                     [j.default for j in robot.joints.values()], clock)
    # the rate is a compile input (as `sw run --rate`): the tables are never edited after
    at_rate, _ = Loader(rate_hz=rate).program(Path("motions/carry_bag.sw"))
    with Session(robot, backend, clock=clock, keep_lateness=True) as session:
        result = session.run(session.plan(at_rate, "move_forward", loops))
    assert not result.faults, result.faults
    late = sorted(result.lateness)
    return {"ticks": len(late), "p50_ms": round(statistics.median(late) * 1000, 3),
            "p99_ms": round(late[int(0.99 * (len(late) - 1))] * 1000, 3),
            "missed": result.late_ticks}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=40, help="move_forward loops replayed")
    parser.add_argument("--seconds", type=float, default=2.0, help="wall time per timing rate")
    args = parser.parse_args()
    program, robot = load()
    snaps, ticks, p = record(program, robot, args.loops)
    start = [j.default for j in robot.joints.values()]
    motion = program.motions["move_forward"]
    engine_us = time_engine(program, robot, snaps, p)
    plain_us = min(plain(robot, motion, snaps, start) for _ in range(5))
    transitions_us = min(with_transitions(robot, motion, snaps, start) for _ in range(3))
    py_trees_us = min(with_py_trees(robot, motion, snaps, start) for _ in range(3))
    second = second_edition_bench(program, robot, args.loops, (snaps, p))
    carry_ms, carry_ticks = carry_bag_ms(program, robot)
    result = {
        "bench": "engine",
        "workload": (f"move_forward x{args.loops}, balancer and safety checks, "
                     f"{ticks} replayed ticks"),
        "engine_us_per_tick": round(engine_us, 3),
        "plain_us_per_tick": round(plain_us, 3),
        "transitions_us_per_tick": round(transitions_us, 3),
        "py_trees_us_per_tick": round(py_trees_us, 3),
        "engine_vs_plain": round(engine_us / plain_us, 2),
        "transitions_vs_engine": round(transitions_us / engine_us, 1),
        "py_trees_vs_engine": round(py_trees_us / engine_us, 1),
        "second_edition": second,
        "carry_bag_mock_ms": round(carry_ms, 2),
        "carry_bag_ticks": carry_ticks,
        "lateness": {f"{rate}_hz": lateness(program, robot, snaps, rate, args.seconds)
                     for rate in (5, 100, 1000)},
    }
    result["targets"] = {"engine_us_per_tick": 1.0, "transitions_vs_engine": 6,
                         "py_trees_vs_engine": 45, "engine_vs_plain": 6, "carry_bag_mock_ms": 50}
    result["meets"] = {
        "engine_us_per_tick": engine_us <= 1.0,
        "transitions_vs_engine": transitions_us / engine_us >= 6,
        "py_trees_vs_engine": py_trees_us / engine_us >= 45,
        "engine_vs_plain": engine_us / plain_us <= 6,
        "carry_bag_mock_ms": carry_ms < 50,
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
