"""`sw run`: compile, plan, pick a backend and a clock, tick, log, and say what happened."""

from __future__ import annotations

import json
import math
import os
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

from .. import ir, units
from ..diagnostic import did_you_mean
from ..paths import display_name
from ..paths import check_folder, check_output, input_path
from ..render import printable, render
from ..usage import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, UsageError
from . import live, moving, options


def arguments(parser) -> None:
    parser.description = ("Reproduce a motion or a sequence: go to p_init, step each "
                          "state until its condition holds, loop, with the buttock balancer "
                          "alongside. Logs every tick (JSON Lines, and MCAP for Foxglove).")
    parser.add_argument("file", metavar="FILE", help="a .sw file")
    parser.add_argument("--motion", metavar="NAME",
                        help="motion or sequence to run (default: the file's only or last one)")
    parser.add_argument("--thresholds", metavar="FILE|DIR",
                        help="a thresholds file: for FILE's motions, and every used motion it has "
                        "an entry for; or a profile folder (e.g. motions/sim) holding each "
                        "motion's <stem>.thresholds.yaml (default: beside each motion)")
    moving.backend_arguments(
        parser, fast="simulated clock, as fast as possible (default on mock and sim)",
        realtime="wall clock (always on hardware)")
    parser.add_argument("--loops", type=options.positive_int, metavar="N",
                        help="loops of a motion, runs of a sequence (default 1)")
    parser.add_argument("--set", action="append", metavar="STATE=QUANTITY",
                        help="give one taught value, e.g. --set lean_fwd=38N, or another "
                        "taught name of a state, --set plant.C_load=12N (repeatable; "
                        "MOTION.STATE=... for one motion of a sequence)")
    options.add_param(parser)
    parser.add_argument("--rate", type=options.control_rate, metavar="HZ",
                        help="control rate instead of the motion's (checked like `rate`: every "
                        "`within` stays a duration, step x rate against the joints' speeds)")
    moving.log_arguments(parser, "runs/<name>-<UTC time>.jsonl")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")
    parser.add_argument("--mock-params", metavar="FILE", help="mock: model parameters file")
    parser.add_argument("--frames", metavar="DIR",
                        help="sim: render key frames to PNGs in DIR (start, each state of the "
                        "first loop, end); offscreen, MUJOCO_GL=egl (default) or osmesa")


def overrides_for(program, target: str, sets: list[str]) -> dict:
    """`--set KEY=QUANTITY`, in the unit of the sensor the key's comparison reads. KEY is a
    state (its `C`, or in a state without one its first comparison's threshold), or
    `STATE.C_name` for another taught value; `MOTION.` before either sets it in that
    motion only. What `plan` takes: {key: value} for every motion, {motion: {key: value}}."""
    found: dict = {}
    motions = motions_of(program, target)
    for text in sets:
        name, sep, quantity = text.partition("=")
        if not sep:
            raise UsageError(f"--set {text}: write STATE=QUANTITY, e.g. lean_fwd=38N")
        try:
            value, unit = units.parse_quantity(quantity)
        except ValueError as err:
            raise UsageError(f"--set {text}: {err}") from None
        if not math.isfinite(value):
            raise UsageError(f"--set {text}: not a finite quantity")
        motion_name, key, comparisons = _setting(text, name, motions, target)
        converted = None
        for comparison in comparisons:
            sensor = comparison.sensor
            if not units.compatible(unit, sensor.unit):
                raise UsageError(f"--set {text}: `{sensor.name}` is in {sensor.unit}, not {unit}")
            converted = units.convert(value, unit, sensor.unit)
            if not math.isfinite(converted):
                raise UsageError(f"--set {text}: not a finite quantity in {sensor.unit}")
            t = comparison.threshold
            compared = t.effective(converted) if t.kind == "taught" else converted
            _within_limits(program, sensor, compared, text)
            _within_reach(motions, key, sensor, compared, text)
        if motion_name is None:
            found[key] = converted
        else:
            found.setdefault(motion_name, {})[key] = converted
    return found


def _setting(text: str, name: str, motions, target: str):
    """What `--set NAME=...` names: (its motion, None for every one; its key; the
    comparisons it sets, one in each motion that has the state)."""
    parts = name.split(".")
    if len(parts) == 2 and ir.is_taught_name(parts[1]) and (
            any(s.name == parts[0] for m in motions for s in m.states)
            or all(m.name != parts[0] for m in motions)):
        parts = [None, *parts]  # STATE.C_name
    elif len(parts) < 3:
        parts = [*([None] * (2 - len(parts))), *parts, None]  # [MOTION.]STATE
    if len(parts) != 3 or "" in parts:
        raise UsageError(f"--set {text}: write STATE=QUANTITY, STATE.C_name=QUANTITY or "
                         "MOTION. before either")
    motion_name, state_name, taught = parts
    if motion_name is not None:
        mine = [m for m in motions if m.name == motion_name]
        if not mine:
            raise UsageError(_unknown(text, f"motion `{motion_name}` in `{target}`",
                                      motion_name, {m.name for m in motions}))
        motions = mine
    found = [s for m in motions for s in m.states if s.name == state_name]
    if not found:
        raise UsageError(_unknown(text, f"state `{state_name}` in `{motion_name or target}`",
                                  state_name, {s.name for m in motions for s in m.states}))
    key = state_name if taught in (None, "C") else f"{state_name}.{taught}"
    return motion_name, key, [_comparison(text, state, key, taught) for state in found]


def _comparison(text: str, state, key: str, taught: str | None):
    """The comparison `--set` sets in `state`: the one with the taught value `key`, or in a
    state without a `C`, for `STATE=`, its primary comparison's fixed threshold."""
    named = state.taught()
    if key in named:
        return named[key]
    names = ["C" if k == state.name else k.partition(".")[2] for k in named]
    if taught is not None:
        raise UsageError(_unknown(text, f"taught `{taught}` in state `{state.name}`", taught,
                                  names, f" (it has {', '.join(names) or 'none'})"))
    if state.primary is None:
        raise UsageError(f"--set {text}: state `{state.name}` compares nothing: it has no "
                         "threshold to set")
    if named:  # C_name alone: which would STATE= be?
        raise UsageError(f"--set {text}: state `{state.name}` has no `C`; set "
                         + " or ".join(f"`{k}`" for k in named))
    return state.primary


def _unknown(text: str, what: str, name: str, candidates, more: str = "") -> str:
    hint = did_you_mean(name, sorted(candidates))
    return f"--set {text}: no {what}{more}" + (f"; {hint}" if hint else "")


def _within_limits(program, sensor, value: float, text: str) -> None:
    """A threshold on a joint (or a group) must be an angle the joint can reach (SW302)."""
    if sensor.kind not in ("joint", "group") or not sensor.members:
        return
    member = sensor.members[0]
    robot = next(r for r in program.robots.values() if member.joint in r.joints)
    joint = robot.joints[member.joint]
    lo, hi = sorted((member.sign * joint.lower, member.sign * joint.upper))
    if not lo <= value <= hi:
        raise UsageError(f"--set {text}: `{sensor.name}` reaches {lo:g} to {hi:g} "
                         f"{sensor.unit} (SW302): the condition could never hold")


def _within_reach(motions, key: str, sensor, value: float, text: str) -> None:
    """A threshold on the first state's own point target must be a coordinate IK reaches
    from the motion's init (SW302), as the checker holds a written one to it."""
    if sensor.kind != "point":
        return
    name = key.partition(".")[0]
    for motion in motions:  # it binds the first state alone (check/taskspace.py)
        state = next((s for s in motion.states[:1] if s.name == name), None)
        own = state.own_point(sensor) if state is not None else None
        if own and not own[0].lower <= value <= own[0].upper:
            raise UsageError(f"--set {text}: `{sensor.name}` reaches {own[0].lower:.3g} to "
                             f"{own[0].upper:.3g} m from the init of `{motion.name}` (SW302): "
                             "the condition could never hold")


def missing_thresholds(program, plan_items, overrides) -> list[str]:
    """`MOTION.KEY` of every taught value the plan's motions need and have not."""
    missing = []
    for m in plan_items:
        own = overrides.get(m.name)
        given = {**overrides, **own} if isinstance(own, dict) else overrides
        missing += [f"{m.name}.{key}" for s in m.states for key, c in s.taught().items()
                    if c.threshold.value is None and key not in given]
    return list(dict.fromkeys(missing))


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


def motions_of(program, target):
    """The motions `target` runs: itself, or those of the sequence and of the sequences it
    runs, once each."""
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
    """One live line on a terminal: state, loop, u and s with their units; at most ten
    updates a second, cut to the terminal's width so that it never wraps."""

    def __init__(self, stream, units: dict[tuple[str, str], tuple[str, str]]):
        self.stream = stream
        self.units = units  # (motion, state) -> (unit of u, unit of s)
        self.last = 0.0

    def __call__(self, record: dict) -> None:
        now = time.monotonic()
        if record["u"] is not None and now - self.last >= 0.1:  # not while going to p_init
            self.last = now
            motion, state, loop, u, s = (record[k] for k in ("motion", "state", "loop", "u", "s"))
            u_unit, s_unit = self.units.get((motion, state), ("", ""))
            line = f"{motion} loop {loop} {state}: u={fixed(u, 2)} {u_unit}"
            if s_unit is not None:  # a posture state without `until` compares nothing
                line += f" s={fixed(s, 2)} {s_unit}"
            try:  # 0: a terminal that does not say
                width = os.get_terminal_size(self.stream.fileno()).columns or 80
            except (OSError, ValueError):
                width = 80
            self.stream.write(f"\r\x1b[K{line[:width - 1]}")
            self.stream.flush()

    def done(self):
        if self.last:  # once: the line is cleared
            self.last = 0.0
            self.stream.write("\r\x1b[K")
            self.stream.flush()


def fixed(value: float | None, digits: int, sign: bool = False) -> str:
    """`value` to `digits` decimals, never `-0.000`; `?` for none (None, NaN)."""
    if value is None or value != value:
        return "?"
    value = round(value, digits) + 0.0  # -0.0 + 0.0 is 0.0
    return f"{value:+.{digits}f}" if sign else f"{value:.{digits}f}"


def _rounded(value: float | None, digits: int) -> float | None:
    return None if value is None else round(value, digits) + 0.0


def summary(result, target: str, robot: str, log: str) -> dict:
    """The object `sw run --json` prints. Without a chair pose (no odometry) the pose
    and every loop's displacement are null, not zeros."""
    pose = result.final_pose
    return {
        "motion": target,
        "robot": robot,
        "loops": result.loops,
        "ticks": result.ticks,
        "duration_s": round(result.duration_s, 3),
        "final_pose": None if pose is None else {
            "x": _rounded(pose.x, 4), "y": _rounded(pose.y, 4),
            "yaw_deg": _rounded(pose.yaw_deg, 2)},
        "per_loop": [{"loop": i, "dx": _rounded(lp.dx, 4), "dy": _rounded(lp.dy, 4),
                      "dyaw_deg": _rounded(lp.dyaw_deg, 2), "ticks": lp.ticks}
                     for i, lp in enumerate(result.per_loop, 1)],
        "faults": result.faults,
        "log": log,
    }


def run(args) -> int:
    from ..runtime.session import SessionError

    path = Path(args.file)
    input_path("--thresholds", args.thresholds, folder_ok=True)
    mock_params = input_path("--mock-params", args.mock_params)
    config = input_path("--config", args.config)
    moving.check_backend_args(args)
    if args.frames and args.robot != "sim":
        raise UsageError("--frames renders the physics scene: use it with --robot sim")
    loader, program, diagnostics = options.load_program(args.file, args.thresholds,
                                                        rate_hz=args.rate, params=args.param)
    if program is None:
        print(render(diagnostics, "full", loader.sources, 1), file=sys.stderr)
        return EXIT_ERRORS
    target = args.motion or options.default_target(program, display_name(path))
    named = options.motions_by_name(program)
    if target not in named and target not in program.sequences:
        raise UsageError(f"no motion or sequence `{target}` in {args.file} "
                         f"(there are: {', '.join([*named, *program.sequences])})")
    overrides = overrides_for(program, target, args.set or [])
    missing = missing_thresholds(program, motions_of(program, target), overrides)
    if missing:
        print(f"sw run: error: taught thresholds without a value: {', '.join(missing)}\n"
              f"  teach them ({_teach_hint(program, missing, args.robot)}), write them in "
              f"the motion's .thresholds.yaml, or give them with --set "
              f"{missing[0].split('.', 1)[-1] if '.' in missing[0] else 'STATE'}=QUANTITY",
              file=sys.stderr)
        return EXIT_ERRORS
    too_fast = [d for d in diagnostics if d.code == "SW303"]
    if too_fast and args.robot == "hardware":  # a warning for a model, never for real joints
        print(render(too_fast, "concise", loader.sources, 1), file=sys.stderr)
        print("sw run: error: on the hardware no step may be faster than its joint's maximum "
              "speed (SW303): use a smaller step or a lower rate", file=sys.stderr)
        return EXIT_ERRORS
    warnings = [d for d in diagnostics if d.code != "SW701"]
    if warnings and not args.json:
        print(render(warnings, "concise", loader.sources, 1), file=sys.stderr)

    robot_name = (program.motions[target].robot if target in program.motions
                  else next(iter(program.robots)))
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    log = moving.open_log(args.log, Path("runs") / f"{target}-{stamp}.jsonl")
    bag = moving.ros2_bag(args, log)
    try:
        with moving.session_for(args, program.robots[robot_name], mock_params, config) as session:
            plan, frames, header = prepare(args, session, program, target, overrides, log,
                                            {"plan": target, "file": display_name(path),
                                             "robot": robot_name})
            return _run(args, session, plan, frames, log, moving.units_of(program), bag, header)
    except SessionError as err:
        log.discard()
        raise UsageError(str(err)) from None


def prepare(args, session, program, target, overrides, log, header):
    """Everything checked and opened before the run moves: (plan, key frames or None, the
    log's first line)."""
    from ..runtime.session import SessionError

    plan = session.plan(program, target, args.loops, overrides)
    try:
        if not args.no_mcap:
            check_output(log.path.with_suffix(".mcap"), "MCAP file")
        frames = None
        if args.frames:
            check_folder(Path(args.frames), "key frames")
            frames = _frames(session.backend, Path(args.frames))
            session.on_exit(frames.release)
        header = {
            **header, "backend": args.robot,
            "clock": "simulated" if session.clock.simulated else "wall",
            "balance": not args.no_balance, "rates_hz": [m.rate_hz for m, _ in plan.items],
            "items": [{"motion": m.name, "loops": n, **_params(program, m.name)}
                      for m, n in plan.items],
            "states": moving.states_of(plan.items, moving.units_of(program)),
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        }
        log.start(header)
    except OSError as err:
        raise SessionError(str(err)) from None
    return plan, frames, header


def _params(program, key: str) -> dict:
    """A motion's parameters as it runs (a sequence's arguments, `--param`, the defaults),
    for the log: `{"params": {"knee": [55.0, "deg"]}}`, or nothing without any."""
    motion = program.motions[key]
    return {"params": {p.name: [p.value.value, p.value.unit] for p in motion.params}} \
        if motion.params else {}


def _run(args, session, plan, frames, log, units, bag, header) -> int:
    """Run, then say what happened: the summary in the log (and on the network), the MCAP,
    the ROS 2 bag, the output."""
    progress = _Progress(sys.stderr, units) if sys.stderr.isatty() and not args.json else None
    session.attach(log)  # the log first: a frame or a live line never comes before it
    shown = live.go_live(args, session, header)
    if frames:
        session.attach(frames)
    if progress:
        session.attach(progress, close=progress.done)
    result = session.run(plan)
    report = summary(result, plan.name, plan.robot, display_name(log.path))
    if frames:
        report["frames"] = [display_name(p) for p in frames.close()]
        if frames.failed:
            print(printable(f"sw run: warning: key frames stopped: {frames.failed}"),
                  file=sys.stderr)
    log.close(report)
    shown.finish(report)
    moving.write_outputs("run", args, log, bag, session.robot.angle_unit)
    if progress:
        progress.done()
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        _print_human(report, result)
    if result.interrupted:
        return EXIT_INTERRUPTED
    return EXIT_ERRORS if result.faults else EXIT_OK


def _frames(backend, folder: Path):
    from ..runtime.backends.frames import FramesUnavailable, KeyFrames

    try:
        return KeyFrames(backend, folder)
    except FramesUnavailable as err:
        raise UsageError(str(err)) from None


def _print_human(report: dict, result) -> None:
    """The run for a person; numbers from the result itself, rounded once (as `sw report`
    rounds them)."""
    loops = report["loops"]
    print(f"{report['motion']} on {report['robot']}: {loops} loop{'s' if loops != 1 else ''}, "
          f"{report['ticks']} ticks, {report['duration_s']:.1f} s")
    for number, loop in enumerate(result.per_loop, 1):
        moved = ("pose unknown (no odometry)" if loop.dx is None else
                 f"dx {fixed(loop.dx, 3, True)} m  dy {fixed(loop.dy, 3, True)} m  "
                 f"dyaw {fixed(loop.dyaw_deg, 1, True):>6} deg")
        print(f"  loop {number:>2}: {moved}  ({loop.ticks} ticks)")
    pose = result.final_pose
    if pose:
        print(f"  final pose: x {fixed(pose.x, 3, True)} m  y {fixed(pose.y, 3, True)} m"
              f"  yaw {fixed(pose.yaw_deg, 1, True)} deg")
    else:
        print("  final pose: unknown (no odometry)")
    for fault in report["faults"]:
        print(printable(f"  FAULT (safe stop): {fault}"))
    if result.late_ticks:
        print(f"  late ticks: {result.late_ticks}")
    print(printable(f"  log: {report['log']}"))
