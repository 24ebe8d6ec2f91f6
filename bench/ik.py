"""IK cost per tick, beside the engine's own tick (target: a solve under 50 µs).

Prints one JSON object. The IK workload is the 2-joint leg chain of `lfoot.x` on the
built-in robot (`lH-p`, `lK-p`; the sole's x moved, its z held), solved as a motion runs
a state `lfoot.x := u step +1 cm` (runtime/exits.py's `Moves.step`): each joint at most
its maximum speed over the rate per tick (`--rate`, the paper's 5 Hz), the other axis held
where it was when the state began.

- `stream`: 1 cm steps forward from the seated posture, each solve warm-started from the
  posture the last one left, as many as stay within `Model.reach` (a pass), passes
  repeated until `--seconds` of work; µs per solve; and the slowest step of a pass (the
  last, by the straight leg, where the solver runs out of iterations and the joints'
  speed caps the move);
- `cold`: one 1 cm step from the seated posture, every solve from a fresh copy of it (the
  first tick of the state); µs per solve (the copy of the 13 angles included, ~0.1 µs);
- `engine`: the engine's cost per tick as bench/engine.py measures it (the paper's
  move_forward, balancer and safety checks on, its mock snapshots replayed through the
  engine), imported from there and timed in turn with the two above;
- `ratios`: each solve over the engine's tick, from the same moments.

Each figure is the median over `--repeats` rounds (min and max beside it), each round
timing the three in turn: machines are noisy, and ratios of figures measured together
compare where absolute times do not. The machine's Python and CPU count are reported.

Usage: python bench/ik.py [--repeats N] [--seconds S] [--loops N] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
if str(BENCH) not in sys.path:  # bench/engine.py, as `python bench/ik.py` finds it
    sys.path.insert(0, str(BENCH))

import engine as engine_bench  # noqa: E402  bench/engine.py: its tick measurement

from seatedwalk_dsl import kinematics  # noqa: E402

TARGET_US = 50.0
STEP_M = 0.01


def leg(robot, rate_hz: float):
    """The `lfoot.x` solver, the seated posture, the target's hold and the joints' steps."""
    model = kinematics.model(robot)
    solver = model.solver("lfoot", "x")
    seated = [j.default for j in robot.joints.values()]
    hold = solver.held(solver.position(seated))
    max_step = tuple(robot.joints[model.joints[j]].max_speed / rate_hz for j in solver.chain)
    return model, solver, seated, hold, max_step


def stream_steps(model, solver, seated) -> int:
    """How many 1 cm steps forward stay within the reach from the seated posture."""
    _, upper = model.reach("lfoot", "x", seated)
    return int((upper - solver.value(seated)) / STEP_M)


def time_stream(solver, seated, hold, max_step, steps: int, seconds: float):
    """µs per solve of warm-started 1 cm passes, where the last pass got to, and the
    slowest step of one more pass timed solve by solve: (its number from 1, µs)."""
    start = solver.value(seated)
    goals = [start + STEP_M * (k + 1) for k in range(steps)]
    solve, solves, spent = solver.solve, 0, 0.0
    cmd, each = list(seated), []
    for goal in goals:
        t0 = time.perf_counter()
        solve(cmd, goal, hold, max_step)
        each.append(time.perf_counter() - t0)
    slowest = max(range(steps), key=each.__getitem__)
    while spent < seconds:
        cmd = list(seated)
        t0 = time.perf_counter()
        for goal in goals:
            if solve(cmd, goal, hold, max_step) is not None:
                raise RuntimeError(f"lfoot.x: {goal:.3f} m out of reach in the stream")
        spent += time.perf_counter() - t0
        solves += steps
    return spent / solves * 1e6, solver.value(cmd), (slowest + 1, each[slowest] * 1e6)


def time_cold(solver, seated, hold, max_step, seconds: float) -> float:
    """µs per solve of one 1 cm step from a fresh copy of the seated posture."""
    goal = solver.value(seated) + STEP_M
    solve, solves, spent, batch = solver.solve, 0, 0.0, 200
    while spent < seconds:
        t0 = time.perf_counter()
        for _ in range(batch):
            if solve(list(seated), goal, hold, max_step) is not None:
                raise RuntimeError("lfoot.x: a 1 cm step from the seated posture is out of reach")
        spent += time.perf_counter() - t0
        solves += batch
    return spent / solves * 1e6


def machine() -> dict:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {"python": platform.python_version(),
            "implementation": platform.python_implementation(),
            "cpu_count": os.cpu_count(), "cpu": cpu, "system": platform.platform()}
    if hasattr(os, "getloadavg"):
        info["load_1min"] = round(os.getloadavg()[0], 2)
    return info


def summary(values: list[float]) -> dict:
    return {"median": round(statistics.median(values), 3), "min": round(min(values), 3),
            "max": round(max(values), 3)}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9, help="rounds; figures are medians")
    parser.add_argument("--seconds", type=float, default=0.2,
                        help="timed work per IK figure per round")
    parser.add_argument("--loops", type=int, default=40,
                        help="move_forward loops replayed for the engine's tick")
    parser.add_argument("--rate", type=float, default=5.0, help="Hz: each joint's step per tick")
    parser.add_argument("--quick", action="store_true",
                        help="3 rounds of little work (checks the bench runs, not a figure)")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats, args.seconds, args.loops = 3, 0.01, 2

    program, robot = engine_bench.load()
    snaps, ticks, plan = engine_bench.record(program, robot, args.loops)
    model, solver, seated, hold, max_step = leg(robot, args.rate)
    steps = stream_steps(model, solver, seated)
    stream, cold, tick, slowest, reached = [], [], [], [], None
    for _ in range(args.repeats):  # the three in turn, each round
        us, reached, worst = time_stream(solver, seated, hold, max_step, steps, args.seconds)
        stream.append(us)
        slowest.append(worst)
        cold.append(time_cold(solver, seated, hold, max_step, args.seconds))
        tick.append(engine_bench.time_engine(program, robot, snaps, plan, runs=1))
    ratios_stream = [s / t for s, t in zip(stream, tick)]
    ratios_cold = [c / t for c, t in zip(cold, tick)]
    stream_us, cold_us = statistics.median(stream), statistics.median(cold)
    chain = [model.joints[j] for j in solver.chain]
    result = {
        "bench": "ik",
        "machine": machine(),
        "repeats": args.repeats,
        "ik": {
            "target": "lfoot.x", "chain": chain,
            "held": [kinematics.AXES[a] for a in solver.task[1:]],
            "max_step": dict(zip(chain, max_step)), "rate_hz": args.rate,
            "stream": {"workload": (f"{steps} steps of +1 cm from the seated posture "
                                    "(warm-started), repeated"),
                       "steps": steps, "from_m": round(solver.value(seated), 4),
                       "reached_m": round(reached, 4),
                       "us_per_solve": summary(stream),
                       "slowest_step": {"step": statistics.mode(k for k, _ in slowest),
                                        "us": summary([us for _, us in slowest])}},
            "cold": {"workload": "one +1 cm step from the seated posture, each from a copy",
                     "us_per_solve": summary(cold)},
        },
        "engine": {"workload": (f"bench/engine.py: move_forward x{args.loops}, balancer and "
                                f"safety checks, {ticks} replayed ticks"),
                   "us_per_tick": summary(tick)},
        "ratios": {"stream_solve_vs_engine_tick": summary(ratios_stream),
                   "cold_solve_vs_engine_tick": summary(ratios_cold)},
        "targets": {"us_per_solve": TARGET_US},
        "meets": {"stream_us_per_solve": stream_us < TARGET_US,
                  "cold_us_per_solve": cold_us < TARGET_US},
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
