"""`sw run`: compile, plan, pick a backend and a clock, tick, log, and say what happened."""

from __future__ import annotations

import json
import signal
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from . import units
from .compiler import Compiler, display_name
from .render import render
from .usage import UsageError

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


def load_program(file: str, thresholds: str | None, with_thresholds: bool = True):
    """Check `file` as `sw compile` and `sw run` do: (compiler, program or None, diagnostics)."""
    path = Path(file)
    if not path.is_file():
        raise UsageError(f"no such file: {file}")
    compiler = Compiler()
    try:
        program, diagnostics = compiler.program(path, Path(thresholds) if thresholds else None,
                                                with_thresholds=with_thresholds)
    except OSError as err:
        raise UsageError(f"cannot read {path}: {err.strerror or err}") from None
    return compiler, program, diagnostics


def default_target(program, file: str) -> str:
    """The file's only, or last, motion or sequence (of the file itself, not its `use`s)."""
    own = [(m.span[0], name) for name, m in program.motions.items() if m.file == file]
    own += [(s.span[0], name) for name, s in program.sequences.items() if s.file == file]
    if not own:
        raise UsageError(f"{file} defines no motion or sequence to run")
    return max(own)[1]


def overrides_for(program, target: str, sets: list[str]) -> dict[str, float]:
    """`--set STATE=QUANTITY` (or `MOTION.STATE=QUANTITY`) in each state's sensor unit."""
    found: dict[str, float] = {}
    for text in sets:
        name, sep, quantity = text.partition("=")
        if not sep:
            raise UsageError(f"--set {text}: write STATE=QUANTITY, e.g. lean_fwd=38N")
        motion_name, _, state_name = name.rpartition(".")
        try:
            value, unit = units.parse_quantity(quantity)
        except ValueError as err:
            raise UsageError(f"--set {text}: {err}") from None
        states = [s for m in program.motions.values() if motion_name in ("", m.name)
                  for s in m.states if s.name == state_name]
        if not states:
            raise UsageError(f"--set {text}: no state `{name}` in `{target}`")
        sensor_unit = states[0].condition.sensor.unit
        if not units.compatible(unit, sensor_unit):
            raise UsageError(f"--set {text}: `{states[0].condition.sensor.name}` is in "
                             f"{sensor_unit}, not {unit}")
        found[state_name] = units.convert(value, unit, sensor_unit)
    return found


def missing_thresholds(program, plan_items, overrides) -> list[str]:
    names = {m.name for m in plan_items}
    return [f"{m.name}.{s.name}" for m in program.motions.values() if m.name in names
            for s in m.states if s.condition.threshold.kind == "taught"
            and s.condition.threshold.value is None and s.name not in overrides]


def _teach_hint(program, missing: list[str], robot: str) -> str:
    """`sw teach FILE --motion NAME` for each motion with a missing threshold; in the
    simulator that writes the `sim/` profile folder, which `sw run` reads when told to."""
    motions = dict.fromkeys(name.split(".")[0] for name in missing)
    backend = {"mock": "", "sim": " --robot sim", "hardware": " --robot hardware --config FILE"}
    hint = "; ".join(f"`sw teach {program.motions[m].file} --motion {m}{backend[robot]}`"
                     for m in motions)
    if robot == "sim":
        folders = dict.fromkeys(str(Path(program.motions[m].file).parent / "sim") for m in motions)
        hint += f", then run with `--thresholds {next(iter(folders))}`"
    return hint


def _items(program, target):
    if target in program.motions:
        return [program.motions[target]]
    seen, stack, out = set(), [target], []
    while stack:
        name = stack.pop()
        for item in program.sequences[name].items:
            if item.kind == "motion" and item.name not in seen:
                seen.add(item.name)
                out.append(program.motions[item.name])
            elif item.kind == "sequence":
                stack.append(item.name)
    return out


class _Progress:
    """One live line on a terminal: state, loop, u, s; at most ten updates a second."""

    def __init__(self, stream):
        self.stream = stream
        self.last = 0.0

    def __call__(self, motion, state, loop, u, s):
        now = time.monotonic()
        if now - self.last >= 0.1:
            self.last = now
            self.stream.write(f"\r\x1b[K{motion} loop {loop} {state}: u={u:.2f} s={s:.2f}")
            self.stream.flush()

    def done(self):
        if self.last:
            self.stream.write("\r\x1b[K")
            self.stream.flush()


def summary(result, target: str, robot: str, log: str) -> dict:
    """The object `sw run --json` prints (SPEC section 9)."""
    pose = result.final_pose
    return {
        "motion": target,
        "robot": robot,
        "loops": result.loops,
        "ticks": result.ticks,
        "duration_s": round(result.duration_s, 3),
        "final_pose": None if pose is None else {
            "x": round(pose.x, 4), "y": round(pose.y, 4), "yaw_deg": round(pose.yaw_deg, 2)},
        "per_loop": [{"loop": i, "dx": round(lp.dx, 4), "dy": round(lp.dy, 4),
                      "dyaw_deg": round(lp.dyaw_deg, 2), "ticks": lp.ticks}
                     for i, lp in enumerate(result.per_loop, 1)],
        "faults": result.faults,
        "log": log,
    }


def cmd_run(args) -> int:
    from .runtime.backends import BackendUnavailable, make_backend
    from .runtime.clock import MonotonicClock, SimulatedClock
    from .runtime.engine import Engine, EStop
    from .runtime.program import ProgramError, plan as make_plan
    from .runtime.telemetry import JsonlLog, write_mcap

    path = Path(args.file)
    compiler, program, diagnostics = load_program(args.file, args.thresholds)
    if program is None:
        print(render(diagnostics, "full", compiler.sources, 1), file=sys.stderr)
        return EXIT_ERRORS
    target = args.motion or default_target(program, display_name(path))
    if target not in program.motions and target not in program.sequences:
        raise UsageError(f"no motion or sequence `{target}` in {args.file} "
                         f"(there are: {', '.join([*program.motions, *program.sequences])})")
    overrides = overrides_for(program, target, args.set or [])
    missing = missing_thresholds(program, _items(program, target), overrides)
    if missing:
        print(f"sw run: error: taught thresholds without a value: {', '.join(missing)}\n"
              f"  teach them ({_teach_hint(program, missing, args.robot)}), write them in "
              f"the motion's .thresholds.yaml, or give them with --set STATE=QUANTITY",
              file=sys.stderr)
        return EXIT_ERRORS
    warnings = [d for d in diagnostics if d.code != "SW701"]
    if warnings and not args.json:
        print(render(warnings, "concise", compiler.sources, 1), file=sys.stderr)

    robot_name = (program.motions[target].robot if target in program.motions
                  else next(iter(program.robots)))
    robot = program.robots[robot_name]
    realtime = args.realtime if args.realtime is not None else args.robot == "hardware"
    clock = MonotonicClock() if realtime else SimulatedClock()
    if args.frames and args.robot != "sim":
        raise UsageError("--frames renders the physics scene: use it with --robot sim")
    try:
        backend = make_backend(args.robot, robot, clock, seed=args.seed,
                               mock_params=Path(args.mock_params) if args.mock_params else None,
                               config=Path(args.config) if args.config else None)
    except BackendUnavailable as err:
        raise UsageError(str(err)) from None
    try:
        plan = make_plan(program, target, backend.sensors.names, args.loops, overrides)
    except ProgramError as err:
        raise UsageError(str(err)) from None
    if args.rate:
        for motion, _ in plan.items:
            motion.rate_hz = args.rate

    frames = _frames(backend, Path(args.frames)) if args.frames else None
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    log_path = Path(args.log) if args.log else Path("runs") / f"{target}-{stamp}.jsonl"
    log = JsonlLog(log_path, {
        "plan": target, "file": display_name(path), "robot": robot_name, "backend": args.robot,
        "clock": "wall" if realtime else "simulated", "balance": not args.no_balance,
        "rates_hz": [m.rate_hz for m, _ in plan.items],
        "items": [{"motion": m.name, "loops": n} for m, n in plan.items],
        "states": {m.name: [{"name": s.name, "threshold": s.threshold} for s in m.states]
                   for m, _ in plan.items},
        "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    })
    progress = _Progress(sys.stderr) if sys.stderr.isatty() and not args.json else None
    telemetry = log
    if frames:
        frames.forward, telemetry = log, frames
    engine = Engine(robot, backend, clock, telemetry=telemetry, balance=not args.no_balance,
                    progress=progress)

    def on_sigterm(signum, frame):
        raise EStop("SIGTERM")

    previous = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        result = engine.run(plan)
    finally:
        signal.signal(signal.SIGTERM, previous)
        if progress:
            progress.done()
    report = summary(result, target, robot_name, display_name(log_path))
    if frames:
        report["frames"] = [display_name(p) for p in frames.close()]
        if frames.failed:
            print(f"sw run: warning: key frames stopped: {frames.failed}", file=sys.stderr)
    log.close(report)
    backend.close()
    if not args.no_mcap:
        write_mcap(log_path, log_path.with_suffix(".mcap"))
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        _print_human(report, result)
    if result.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_ERRORS if result.faults else EXIT_OK


def _frames(backend, folder: Path):
    from .runtime.frames import FramesUnavailable, KeyFrames

    try:
        return KeyFrames(backend, folder)
    except FramesUnavailable as err:
        backend.close()
        raise UsageError(str(err)) from None


def _print_human(report: dict, result) -> None:
    pose = report["final_pose"]
    loops = report["loops"]
    print(f"{report['motion']} on {report['robot']}: {loops} loop{'s' if loops != 1 else ''}, "
          f"{report['ticks']} ticks, {report['duration_s']:.1f} s")
    for loop in report["per_loop"]:
        print(f"  loop {loop['loop']:>2}: dx {loop['dx']:+.3f} m  dy {loop['dy']:+.3f} m  "
              f"dyaw {loop['dyaw_deg']:+6.1f} deg  ({loop['ticks']} ticks)")
    if pose:
        print(f"  final pose: x {pose['x']:+.3f} m  y {pose['y']:+.3f} m  "
              f"yaw {pose['yaw_deg']:+.1f} deg")
    for fault in report["faults"]:
        print(f"  FAULT (safe stop): {fault}")
    if result.late_ticks:
        print(f"  late ticks: {result.late_ticks}")
    print(f"  log: {report['log']}")
