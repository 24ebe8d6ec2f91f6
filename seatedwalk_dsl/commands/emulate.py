"""`sw emulate`: the three boards on pseudo-terminals and the odometry, driven by the mock
robot."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from ..paths import display_name
from ..paths import check_output
from ..usage import EXIT_OK, UsageError
from . import options


def arguments(parser) -> None:
    parser.description = ("Start emulated FSR, loadcell and muscle boards on "
                          "pseudo-terminals, driven by the mock robot model (the sensors "
                          "respond to the commanded muscle lengths), and an emulated "
                          "tracking camera sending the mock chair's pose, write a hardware "
                          "config pointing at them, and serve until stopped.")
    parser.add_argument("--config", metavar="FILE", required=True, help="hardware config to write")
    parser.add_argument("--robot-description", default="musashi_olegs", metavar="NAME|FILE",
                        help="robot description (default: musashi_olegs)")
    parser.add_argument("--rate", type=options.rate, default=100.0, metavar="HZ",
                        help="frames per second of each board (default 100)")
    parser.add_argument("--seed", type=options.seed, metavar="N", help="seeded sensor noise")
    parser.add_argument("--odometry", choices=("pty", "tcp", "none"), default="pty",
                        help="the chair's pose stream: on a pseudo-terminal (default), on a "
                             "loopback TCP port, or none (the pose unknown)")


def run(args) -> int:
    """Start the boards and the odometry, write the config, serve until stopped."""
    from ..runtime.clock import MonotonicClock
    from ..runtime.backends.emulated import EmulatedRobot

    try:
        config = check_output(args.config, "hardware config")
    except OSError as err:
        raise UsageError(f"--config: {err}") from None
    _replaceable(config)
    folder = config.with_name(config.stem + ".ports")
    robot = options.robot_description(args.robot_description)
    emulated = EmulatedRobot(robot, folder, MonotonicClock(), rate_hz=args.rate,
                             seed=args.seed, odometry=args.odometry).start()
    emulated.write_config(config)
    link = emulated.odometry
    odometry = ("none (the chair pose unknown)" if link is None else
                f"tcp {link.port} (loopback)" if args.odometry == "tcp" else link.port)
    print(f"emulated boards (driven by the mock robot) on pseudo-terminals:\n"
          f"  FSR       {emulated.fsr.port}\n  loadcells {emulated.loadcells.port}\n"
          f"  muscles   {emulated.muscles.port}\n  odometry  {odometry}\n"
          f"config: {display_name(config)}  (sw run FILE --robot hardware --config "
          f"{display_name(config)})\nCtrl-C to stop", flush=True)
    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *a: stop.update(now=True))
    try:
        while not stop["now"]:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    emulated.stop()
    return EXIT_OK


def _replaceable(config: Path) -> None:
    """`sw emulate` rewrites its config: never over a file that is something else (a
    motion, taught thresholds), only a new one or an earlier config."""
    from ..runtime.backends.hardware import load_config

    if config.suffix.lower() not in (".yaml", ".yml"):
        raise UsageError(f"--config {config}: a hardware config is a .yaml file")
    if config.exists():
        try:
            load_config(config)
        except ValueError:
            raise UsageError(f"--config {config}: exists and is not a hardware config; "
                             f"give a new file") from None
