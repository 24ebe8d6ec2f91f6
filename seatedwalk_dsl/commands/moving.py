"""What the commands that move a robot share (`sw run`, `sw go`, `sw teach`, `sw record`):
the backend flags, the session they ask for (with its Zenoh session, `live`), the log and
the ROS 2 bag beside it, and the units u and s are reported in."""

from __future__ import annotations

import sys
from pathlib import Path

from ..paths import check_output
from ..usage import UsageError
from . import live, options

ROS2_HELP = ("also write the log as a ROS 2 bag, the folder <log stem>.ros2/ beside it "
             "(metadata.yaml + MCAP; sensor_msgs/JointState, geometry_msgs/PoseStamped, "
             "std_msgs: for ros2 bag, rosbags, PlotJuggler); with --log x.mcap, x.mcap itself "
             "in those ROS 2 types")


def backend_arguments(parser, fast: str, realtime: str, balance: bool = True,
                      across: bool = True) -> None:
    """What `sw run`, `sw go`, `sw teach` and `sw record` share: the backend, the balancer
    (`balance`: `--no-balance`, for the commands whose motions say whether it runs), the
    clock; `across`: Zenoh and Foxglove (`live.arguments`)."""
    from ..runtime.backends import KINDS

    parser.add_argument("--robot", choices=KINDS, default="mock",
                        help="backend (default: mock)")
    parser.add_argument("--config", metavar="FILE",
                        help="hardware configuration (--robot hardware)")
    if balance:
        parser.add_argument("--no-balance", action="store_true",
                            help="turn the buttock balancer off")
    speed = parser.add_mutually_exclusive_group()
    speed.add_argument("--fast", dest="realtime", action="store_false", default=None, help=fast)
    speed.add_argument("--realtime", dest="realtime", action="store_true", help=realtime)
    parser.add_argument("--seed", type=options.seed, metavar="N", help="mock: seeded sensor noise")
    if across:
        live.arguments(parser)


def log_arguments(parser, default: str) -> None:
    """--log, --no-mcap, --ros2: what `sw run` and `sw go` write."""
    parser.add_argument("--log", metavar="FILE",
                        help=f"telemetry log (default: {default}; the MCAP file goes beside it; "
                        "x.mcap: the MCAP, the JSON Lines log x.jsonl beside it)")
    parser.add_argument("--no-mcap", action="store_true",
                        help="write no MCAP for Foxglove beside the log")
    parser.add_argument("--ros2", action="store_true", help=ROS2_HELP)


def check_backend_args(args) -> None:
    """What the backend flags must agree on, found before anything is opened."""
    if args.robot != "mock" and (args.seed is not None or getattr(args, "mock_params", None)):
        raise UsageError(f"--seed and --mock-params are for the mock, not --robot {args.robot}")
    if args.robot == "hardware" and getattr(args, "realtime", None) is False:
        raise UsageError("--fast is a simulated clock: the robot's joints move in real time, "
                         "so --robot hardware always runs on the wall clock")


def session_for(args, robot, mock_params=None, config=None, realtime: bool | None = None):
    """The session `--robot`, `--realtime`/`--fast`, `--seed` and `--no-balance` ask for;
    without `--realtime`/`--fast` the wall clock is `realtime`'s choice. The hardware is
    always on the wall clock: a simulated one would tick as fast as the machine allows, and
    each tick's step, sized for a control period, would reach the joints at once."""
    from ..runtime.session import Session

    if args.robot == "hardware":
        realtime = True
    elif args.realtime is not None:
        realtime = args.realtime
    elif realtime is None:
        realtime = False  # the mock and the simulator: as fast as the machine allows
    return Session(robot, args.robot, realtime=realtime, seed=args.seed,
                   mock_params=mock_params, config=config, balance=not args.no_balance,
                   network=_network(args, robot))


def _network(args, robot):
    """The Zenoh session of `--zenoh-listen`/`--zenoh-connect`, or None; its problem is the
    session's (nothing has moved)."""
    from ..runtime.network import NetworkError
    from ..runtime.session import SessionError

    if not hasattr(args, "zenoh_listen"):
        return None
    try:
        live.check_panel(args)
        return live.network_for(args, robot, make_secret=not _bridged(args))
    except (NetworkError, UsageError) as err:  # the log this run made is discarded
        raise SessionError(str(err)) from None


def _bridged(args) -> bool:
    """The hardware config names bridged boards: then the secret must be the bridge's,
    given, never one made here (its frames would all be refused, looking stale)."""
    if args.robot != "hardware" or not getattr(args, "config", None):
        return False
    from ..runtime.backends.hardware import load_config

    try:
        return bool(load_config(Path(args.config)).bridged())
    except (OSError, ValueError):
        return False  # the backend says what is wrong with it


def open_log(text: str | None, default: Path):
    """The telemetry log, opened before anything moves (a bad path is a usage error).
    `--log x.mcap` names the MCAP: the JSON Lines log, the record of truth, is `x.jsonl`
    beside it."""
    from ..runtime.telemetry import JsonlLog

    if text and Path(text).suffix.lower() in (".sw", ".yaml", ".yml"):
        raise UsageError(f"--log {text}: a log is a JSON Lines file (name it .jsonl, or .mcap "
                         f"for the MCAP beside it); this name is for a motion or a thresholds "
                         f"file")
    try:
        if text:
            check_output(text, "log")  # before a Path drops a trailing slash
            if Path(text).suffix.lower() == ".mcap":
                text = str(Path(text).with_suffix(".jsonl"))
                check_output(text, "log")
        return JsonlLog(Path(text) if text else default)
    except OSError as err:
        raise UsageError(f"--log: {err}") from None


def ros2_bag(args, log) -> Path | None:
    """`--ros2`: where the ROS 2 bag goes, checked (rosbags installed, the place new or an
    earlier bag) before anything moves; None without the flag. With `--log x.mcap` it is
    that MCAP file itself, in ROS 2 types; else the folder beside the log, `<stem>.ros2/`.
    A usage error discards the log this run made."""
    if not getattr(args, "ros2", False):
        return None
    from ..paths import display_name
    from ..runtime.ros2 import Ros2Unavailable, check_bag_folder, require_rosbags

    try:
        require_rosbags()
        if args.log and Path(args.log).suffix.lower() == ".mcap":
            return check_output(log.path.with_suffix(".mcap"), "ROS 2 MCAP")
        bag = log.path.with_suffix(".ros2")
        if bag == log.path:
            raise OSError(f"{display_name(bag)}: the ROS 2 bag goes to <log stem>.ros2/: "
                          "name the log .jsonl")
        return check_bag_folder(bag)
    except (Ros2Unavailable, OSError) as err:
        log.discard()
        raise UsageError(f"--ros2: {err}") from None


def foxglove_mcap(args, log, bag: Path | None) -> Path | None:
    """Where the MCAP in Foxglove's schemas goes, beside the log: `sw run` and `sw go` write
    it unless `--no-mcap`, `sw teach` and `sw record` when `--log x.mcap` names it; None when
    `--log x.mcap --ros2` makes that file the ROS 2 one."""
    mcap = log.path.with_suffix(".mcap")
    if bag == mcap:
        return None
    if not hasattr(args, "no_mcap"):
        return mcap if args.log and Path(args.log).suffix.lower() == ".mcap" else None
    return None if args.no_mcap else mcap


def write_outputs(command: str, args, log, bag: Path | None, angle_unit: str) -> None:
    """What is made from the finished log: the Foxglove MCAP, the ROS 2 bag."""
    mcap = foxglove_mcap(args, log, bag)
    if mcap is not None:
        write_mcap(command, log.path, mcap)
    write_ros2(command, log.path, bag, angle_unit)


def write_mcap(command: str, log: Path, out: Path) -> None:
    """The MCAP from the finished log; a warning, not a failure, when it cannot be made:
    the JSON Lines log is complete."""
    from ..paths import display_name
    from ..render import printable
    from ..runtime.foxglove import write_mcap as write

    try:
        write(log, out)
    except (OSError, ValueError) as err:
        print(printable(f"sw {command}: warning: {display_name(out)} not written: {err}; the "
                        f"JSON Lines log is complete"), file=sys.stderr)


def write_ros2(command: str, log: Path, bag: Path | None, angle_unit: str) -> None:
    """The bag from the finished log; a warning, not a failure, when it cannot be made:
    the JSON Lines log is complete."""
    if bag is None:
        return
    from ..paths import display_name
    from ..render import printable
    from ..runtime.ros2 import write_ros2_mcap, write_rosbag

    try:
        if bag.suffix == ".mcap":
            write_ros2_mcap(log, bag, angle_unit)
        else:
            write_rosbag(log, bag, angle_unit)
    except (OSError, ValueError) as err:
        print(printable(f"sw {command}: warning: {display_name(bag)} not written: {err}; the "
                        "JSON Lines log is complete"), file=sys.stderr)


def units_of(program) -> dict[tuple[str, str], tuple[str, str | None]]:
    """(motion, state) -> the units the engine reports u and s in; s has none in a state
    that compares nothing (a posture state without `until`: its s is null)."""
    out = {}
    for key, motion in program.motions.items():  # a motion given arguments by its own key
        angle = program.robots[motion.robot].angle_unit
        for state in motion.states:
            primary = state.primary
            unit = None if primary is None else angle \
                if primary.sensor.kind in ("joint", "group") else primary.sensor.unit
            # u is the first target's: an angle, or a point's coordinate in m
            out[key, state.name] = ("m" if state.target.kind == "point" else angle, unit)
    return out


def states_of(items, units) -> dict[str, list[dict]]:
    """What the log's first line says of each motion's states: the condition, in units
    (the threshold as compared), and the unit of u; a state that compares nothing, its
    name and the unit of u."""
    return {m.name: [{"name": s.name, "u_unit": units[m.name, s.name][0]} if not s.sensor else
                     {"name": s.name, "sensor": s.sensor, "op": "<=" if s.le else ">=",
                      "threshold": s.threshold, "unit": units[m.name, s.name][1],
                      "u_unit": units[m.name, s.name][0]}
                     for s in m.states] for m, _ in items}
