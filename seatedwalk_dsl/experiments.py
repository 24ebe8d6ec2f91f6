"""`sw experiments`: the paper's experiments (SPEC section 10) next to the paper's figures.

Runs each experiment in this process on the chosen backend, with the motions, thresholds
and teaching scripts of a motions folder (default `motions/`), and checks each against
SPEC section 10's tolerance.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .compiler import Compiler
from .usage import UsageError


class _Lab:
    """Runs and teaches the motions of a folder on the mock, in this process."""

    def __init__(self, folder: Path, backend: str):
        if backend != "mock":
            raise UsageError(f"--robot {backend}: only the mock robot is part of this version")
        self.folder = folder
        self.compiler = Compiler()

    def program(self, name: str):
        path = self.folder / f"{name}.sw"
        if not path.is_file():
            raise UsageError(f"no {path}: give the folder of the paper's motions with --motions")
        program, diagnostics = self.compiler.program(path, missing_is_error=True)
        if program is None:
            raise UsageError(f"{path}: {diagnostics[0].message}")
        return program

    def run(self, name: str, loops: int | None = None, balance: bool = True, overrides=None,
            thresholds: Path | None = None):
        """(result, buttock imbalance per tick) of a mock run."""
        from .runtime.clock import SimulatedClock
        from .runtime.engine import Engine
        from .runtime.mock import MockRobot
        from .runtime.program import plan

        program = self.program(name) if thresholds is None else \
            self.compiler.program(self.folder / f"{name}.sw", thresholds)[0]
        robot = next(iter(program.robots.values()))
        clock = SimulatedClock()
        mock = MockRobot(robot, clock)
        imbalance = []
        names = mock.sensors.names

        def record(tick):
            sensors = tick["sensors"]
            if not math.isnan(sensors["F_lhip"]):
                imbalance.append(sensors["F_lhip"] - sensors["F_rhip"])

        result = Engine(robot, mock, clock, telemetry=record, balance=balance).run(
            plan(program, name, names, loops, overrides))
        return result, imbalance

    def teach(self, name: str, script: Path, out: Path):
        from .runtime.clock import SimulatedClock
        from .runtime.mock import MockRobot
        from .runtime.program import compile_motion
        from .runtime.teach import Teacher, view_for
        from .runtime.teach_script import ScriptOperator
        from . import thresholds

        program = self.program(name)
        motion = program.motions[name]
        robot = program.robots[motion.robot]
        clock = SimulatedClock()
        mock = MockRobot(robot, clock)
        code = compile_motion(motion, robot, mock.sensors.names, untaught_ok=True)
        view = view_for(code, motion, {})
        operator = ScriptOperator(script, view, robot, {n: s.unit for n, s in robot.sensors.items()})
        result = Teacher(robot, mock, clock, code, operator, view).teach()
        values = {motion.states[i].name: thresholds.Value(value=t.value,
                                                          unit=motion.states[i].condition.sensor.unit)
                  for i, t in result.taught.items()}
        thresholds.write(out, name, thresholds.MotionThresholds(robot=motion.robot,
                                                                thresholds=values))
        return result


def _mean(values):
    return sum(values) / len(values)


def run_all(folder: Path, backend: str, scratch: Path) -> list[dict]:
    lab = _Lab(folder, backend)
    rows = []

    def row(eid, what, paper, measured, ok):
        rows.append({"id": eid, "what": what, "paper": paper, "measured": measured, "ok": bool(ok)})

    r, _ = lab.run("move_forward", 3)
    dx = _mean([lp.dx for lp in r.per_loop])
    row("E1", "move_forward, per loop", "+0.20 m", f"{dx:+.3f} m", not r.faults and 0.16 <= dx <= 0.24)
    r, _ = lab.run("move_backward", 3)
    dx = _mean([lp.dx for lp in r.per_loop])
    row("E2", "move_backward, per loop", "-0.15 m", f"{dx:+.3f} m", not r.faults and -0.18 <= dx <= -0.12)
    left, _ = lab.run("rotate_left", 3)
    right, _ = lab.run("rotate_right", 3)
    yl, yr = _mean([lp.dyaw_deg for lp in left.per_loop]), _mean([lp.dyaw_deg for lp in right.per_loop])
    row("E3", "rotate_left / rotate_right, per loop", "+23 deg / symmetric",
        f"{yl:+.1f} / {yr:+.1f} deg", 18.4 <= yl <= 27.6 and -27.6 <= yr <= -18.4)
    r, _ = lab.run("move_forward", 3, overrides={"lean_fwd": 38.0})
    dx = max(abs(lp.dx) for lp in r.per_loop)
    row("E4", "move_forward with C_3 = 38 N", "feet slip, no progress", f"|dx| <= {dx:.3f} m",
        not r.faults and dx < 0.02)
    off, grows = lab.run("move_forward", 3, balance=False)
    on, steady = lab.run("move_forward", 3)
    fell = bool(off.faults) and off.faults[0].startswith("fall") and off.loops == 2
    bounded = max(abs(d) for d in steady)
    row("E5", "3 forward loops, balancer off / on", "falls in loop 3 / roughly constant",
        f"{'falls in loop 3' if fell else 'no fall in loop 3'} / |d| <= {bounded:.2f} raw",
        fell and not on.faults and bounded < 0.5)
    script = folder / "teach" / "move_forward.yaml"
    if script.is_file():
        profile = scratch / "e6.thresholds.yaml"
        taught = lab.teach("move_forward", script, profile)
        replay, _ = lab.run("move_forward", 2, thresholds=profile)
        loop_s = replay.per_loop[-1].ticks / 5.0
        row("E6", "teaching vs reproduction (move_forward)", "47 s -> 17 s",
            f"{taught.duration_s:.1f} s -> {loop_s:.1f} s",
            taught.status == "complete" and taught.duration_s >= 40 and loop_s < taught.duration_s / 2)
    r, _ = lab.run("carry_bag")
    pose = r.final_pose
    row("E7", "carry_bag: forward x4, rotate_right x1, forward x2", "x 1.14 m, y -0.18 m, 145 s",
        f"x {pose.x:.2f} m, y {pose.y:.2f} m, {r.duration_s:.0f} s",
        not r.faults and abs(pose.x - 1.14) <= 0.15 and abs(pose.y + 0.18) <= 0.15)
    return rows


def cmd_experiments(args) -> int:
    import tempfile

    with tempfile.TemporaryDirectory() as scratch:
        rows = run_all(Path(args.motions), args.robot, Path(scratch))
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        width = max(len(r["what"]) for r in rows)
        print(f"experiments on the {args.robot} robot (SPEC section 10 tolerances)\n")
        print(f" id  {'experiment':<{width}}  {'paper':<34}  {args.robot:<32}  ok")
        for r in rows:
            print(f" {r['id']}  {r['what']:<{width}}  {r['paper']:<34}  {r['measured']:<32}  "
                  f"{'yes' if r['ok'] else 'NO'}")
    return 0 if all(r["ok"] for r in rows) else 1
