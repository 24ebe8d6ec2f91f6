"""`sw record`: free teaching. The operator moves any joint or group directly, from the
web panel or a demonstration script, and every tick is logged like a run (the header
says it is a recording), with *mark* noting repetition boundaries for `sw extract`."""

from __future__ import annotations

import re
import sys
from datetime import datetime, timezone
from pathlib import Path

from ..paths import display_name, input_path
from ..render import printable
from ..usage import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, UsageError
from . import live, moving, options


def arguments(parser) -> None:
    parser.description = (
        "Free teaching: go to the initial posture (the robot's seated posture, or a script's "
        "init) at the safe joint speed, then move any joint or group directly: from the web "
        "panel (a slider per joint and group, live sensors and chair pose, mark, stop, "
        "e-stop) or a demonstration script (moves at a rate until a sensor condition holds "
        "or for a time, postures reached in a time, repeated). Every command is clamped to "
        "the joint's limits and followed no faster than the robot's safe joint speed; stale "
        "sensor data, a board's fault or a fall is a safe stop, and so are e-stop, Ctrl-C "
        "and SIGTERM (exit 130). Every tick is logged like a run, with `\"mark\": true` on "
        "each tick where a repetition boundary was marked (the panel's mark button; a script "
        "marks where each repetition starts and where the last ends); `sw report` reads the "
        "log.")
    parser.epilog = (
        "demonstration script (YAML): robot: NAME (optional); init: {JOINT: ANGLE, ...} "
        "(optional; joints or groups); moves: a list of {move: JOINT|GROUP, rate: -2 deg/s, "
        "until: READING <=|>= QUANTITY | for: DURATION, pause: DURATION} and {go: {JOINT: "
        "ANGLE, ...}, in: DURATION, pause: DURATION}; repeat: N (optional, default 1). "
        "READING is a sensor, a derived sensor (F_foot), a joint or a group. A rate above "
        "the safe joint speed is slowed to it, a `go` too fast for it takes longer, a `for` "
        "move stops at a joint limit (each with a note); an `until` move that reaches a limit "
        "first is a safe stop. exit status: 0 done, 1 a fault, 2 a usage problem (a bad "
        "script: FILE:LINE), 130 e-stop.")
    moving.backend_arguments(parser, fast="simulated clock (default with --panel script, "
                             "but for --robot hardware)",
                             realtime="wall clock (default with a person at the panel)",
                             balance=False)
    parser.add_argument("--robot-description", default="musashi_olegs", metavar="NAME|FILE",
                        help="the robot (default: musashi_olegs)")
    parser.add_argument("--panel", choices=("web", "script", "zenoh"), default="web",
                        help="operator input (default: web; zenoh: the web panel on another "
                        "machine, served there by `sw panel`)")
    parser.add_argument("--script", metavar="FILE", help="demonstration script (--panel script)")
    parser.add_argument("--rate", type=options.control_rate, default=5.0, metavar="HZ",
                        help="control rate: ticks a second (default 5, as a motion's)")
    parser.add_argument("--balance", metavar="P,I", type=_gains,
                        help="run the buttock balancer on T-r with these gains, as a motion's "
                        "`balance buttock p P i I` (default: off; while it is on, T-r is "
                        "the balancer's and the operator cannot move it)")
    options.add_panel_server(parser)
    parser.add_argument("--log", metavar="FILE",
                        help="the recording's log (default: runs/record-<name>-<UTC time>.jsonl, "
                        "<name> the script's stem, or `free`; x.mcap: also that MCAP for "
                        "Foxglove, the log x.jsonl beside it)")
    parser.add_argument("--ros2", action="store_true", help=moving.ROS2_HELP)


def _gains(text: str) -> tuple[float, float]:
    import argparse
    import math

    match = re.fullmatch(r"\s*([^,]+),([^,]+)\s*", text)
    try:
        p, i = (float(match.group(1)), float(match.group(2))) if match else (None, None)
    except ValueError:
        p = i = None
    if p is None or not (math.isfinite(p) and math.isfinite(i) and p >= 0 and i >= 0):
        raise argparse.ArgumentTypeError(f"not two finite gains of at least 0, like 5.0,0.3: "
                                         f"{text!r}")
    return p, i


def run(args) -> int:
    from ..runtime.session import SessionError
    from ..runtime.teaching.recorder import Recorder, RecordView, Targets

    config = input_path("--config", args.config)
    script = input_path("--script", args.script)
    moving.check_backend_args(args)
    if args.panel == "script" and not args.script:
        raise UsageError("--panel script needs --script FILE")
    if args.panel != "script" and args.script:
        raise UsageError("--script is for --panel script")
    robot = options.robot_description(args.robot_description)
    if args.balance is not None and robot.buttock is None:
        raise UsageError("--balance: the robot has no buttock sensors")
    args.no_balance = args.balance is None
    held = robot.buttock.joint if args.balance is not None else None
    demo = _demo(script, robot, held) if script else None
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", script.stem) if script else "free"
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    log = moving.open_log(args.log, Path("runs") / f"record-{name}-{stamp}.jsonl")
    bag = moving.ros2_bag(args, log)
    try:
        # a script's demonstration goes as fast as the mock or the simulator can, unless
        # --realtime; the hardware's boards keep the wall clock's time
        with moving.session_for(args, robot, config=config, realtime=args.panel != "script"
                                or args.robot == "hardware") as session:
            view = RecordView(name)
            targets = Targets(robot, held)
            p_init = _p_init(robot, demo)
            operator, closer = _operator(args, demo, view, robot, targets, session)
            session.on_exit(closer)
            header = _header(args, robot, name, demo, p_init, session)
            try:
                log.start(header)
            except OSError as err:
                raise SessionError(f"--log: {err}") from None
            session.attach(log)
            shown = live.go_live(args, session, header, operator)
            recorder = Recorder(session.engine, robot, operator, view, args.rate, p_init,
                                args.balance)
            result = session.drive(recorder.record)
            notes = (demo.notes if demo else []) + result.notes
            summary = {"loops": result.repetitions, "faults": result.faults,
                       "duration_s": round(result.duration_s, 3), "ticks": result.ticks,
                       "recording": {"status": result.status, "marks": result.marks,
                                     "repetitions": result.repetitions, "notes": notes}}
            log.close(summary)
            shown.finish(summary)
            moving.write_outputs("record", args, log, bag, robot.angle_unit)
            return _finish(result, notes, log.path)
    except SessionError as err:
        log.discard()
        raise UsageError(str(err)) from None
    except UsageError:
        log.discard()
        raise


def _demo(script: Path, robot, held):
    from ..panel.demo import Demo, DemoError

    units = {n: s.unit for n, s in robot.sensors.items()}
    try:
        return Demo(script, robot, units, held)
    except DemoError as err:
        raise UsageError(str(err)) from None


def _p_init(robot, demo) -> list[float]:
    """The initial posture: the robot's seated one (every joint's default), a script's
    `init` over it (a group's members mirrored)."""
    posture = {name: j.default for name, j in robot.joints.items()}
    for name, value in (demo.init.items() if demo else ()):
        members = robot.members(name) if name in robot.groups else ((name, 1),)
        for joint, sign in members:
            posture[joint] = sign * value
    return [posture[name] for name in robot.joints]


def _header(args, robot, name, demo, p_init, session) -> dict:
    """The recording log's first line: a run's header, saying it is a recording."""
    angle = robot.angle_unit
    states = demo.states() if demo else [{"name": "free", "u_unit": angle}]
    return {"record": name, "plan": name, "robot": robot.name, "backend": args.robot,
            "panel": args.panel, "script": display_name(Path(args.script)) if args.script
            else None, "repeat": demo.repeat if demo else None,
            "clock": "simulated" if session.clock.simulated else "wall",
            "balance": args.balance is not None,
            "balancer": None if args.balance is None else
            {"kind": "buttock", "p": args.balance[0], "i": args.balance[1]},
            "rates_hz": [args.rate], "angle_unit": angle,
            "p_init": dict(zip(robot.joints, p_init)),
            "joints": {n: {"lower": j.lower, "upper": j.upper, "max_speed": j.max_speed}
                       for n, j in robot.joints.items()},
            "groups": {n: list(m) for n, m in robot.groups.items()},
            "safe_joint_speed": robot.safety.safe_joint_speed,
            "states": {name: states},
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}


def _finish(result, notes: list[str], log_path: Path) -> int:
    for note in notes:
        print(printable(f"note: {note}"), file=sys.stderr)
    reps = result.repetitions
    line = (f"recorded {reps} repetition{'s' if reps != 1 else ''} ({result.marks} "
            f"mark{'s' if result.marks != 1 else ''}) in {result.duration_s:.1f} s, "
            f"{result.ticks} ticks -> {display_name(log_path)}")
    if result.status == "done":
        print(printable(line))
        return EXIT_OK
    print(printable(f"recording {result.status}: {line}"), file=sys.stderr)
    for fault in result.faults:
        print(printable(f"  {fault}"), file=sys.stderr)
    return EXIT_INTERRUPTED if result.status == "e-stop" else EXIT_ERRORS


def _operator(args, demo, view, robot, targets, session):
    """The operator for --panel, and what to call when the session ends."""
    if demo is not None:
        from ..panel.demo import DemoOperator

        return DemoOperator(demo, targets.ranges, robot.safety.safe_joint_speed,
                            1 / args.rate), lambda: None
    from ..panel.free import FreeOperator
    from ..panel.web import new_token, serve

    operator = FreeOperator(view, robot, targets)
    if args.panel == "zenoh":
        return live.zenoh_operator(operator, session, "record.html"), lambda: None
    token = args.token if args.token is not None else new_token()
    close = serve(operator, view, token, args.host, args.port, "recording", "record.html")
    return operator, close
