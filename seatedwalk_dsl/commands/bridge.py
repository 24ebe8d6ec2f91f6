"""`sw bridge`: serve the serial boards of this machine to a robot's command on another,
over Zenoh (the robot's hardware config names them `zenoh:KEY`)."""

from __future__ import annotations

import signal
import sys
import threading

from ..paths import display_name, input_path
from ..usage import EXIT_OK, UsageError
from . import live, options

ROLES = ("fsr", "loadcells", "muscles", "odometry")  # a board's KEY: its place in the config


def arguments(parser) -> None:
    parser.description = (
        "Run beside the serial boards: serve each board of the hardware config (its serial "
        "port) over Zenoh as zenoh:fsr, zenoh:loadcells, zenoh:muscles and zenoh:odometry, "
        "bytes both ways, every message signed with SW_ZENOH_SECRET. On the robot's "
        "machine, a hardware config with `port: zenoh:fsr` (and so on) reaches them "
        "through `--zenoh-connect` (or `--zenoh-listen`). A board's port vanishing, or this "
        "bridge stopping, is a safe stop there, with the board named; the bridge reopens a "
        "port that comes back. Runs until Ctrl-C or SIGTERM.")
    parser.add_argument("--config", metavar="FILE", required=True,
                        help="hardware config of this machine's boards (serial ports; `sw "
                        "emulate --config FILE` writes one for emulated boards)")
    live.zenoh_arguments(parser, "where the robot's command reaches the boards", flag=True)
    parser.add_argument("--robot-description", default="musashi_olegs", metavar="NAME|FILE",
                        help="the robot (its name in the keys, its stale_after; default: "
                        "musashi_olegs)")


def run(args) -> int:
    from ..runtime.backends.hardware import load_config
    from ..runtime.boards.bridge import BoardBridge
    from ..runtime.network import NetworkError

    path = input_path("--config", args.config)
    try:
        config = load_config(path)
    except (ValueError, OSError) as err:
        raise UsageError(str(err)) from None
    boards = [(role, getattr(config, role)) for role in ROLES if getattr(config, role)]
    served = [(role, link) for role, link in boards if link.port is not None]
    bridged = [role for role, link in served if link.port.startswith("zenoh:")]
    if bridged:
        raise UsageError(f"{display_name(path)}: {', '.join(bridged)} already a zenoh: port; "
                         "the bridge serves serial ports (give the boards' machine's config)")
    where = live.endpoints(args)
    if not where:
        raise UsageError("give --zenoh-listen ENDPOINT (where the robot's command connects) "
                         "or --zenoh-connect ENDPOINT")
    robot = options.robot_description(args.robot_description)
    try:
        network = live.network_for(args, robot, out=sys.stdout)
    except NetworkError as err:
        raise UsageError(str(err)) from None
    stop = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *a: stop.set())
    bridges = []
    try:
        for role, link in served:
            bridges.append(BoardBridge(network, role, link.port, link.baud, out=sys.stdout))
            try:
                bridges[-1].start()
            except OSError as err:
                raise UsageError(str(err)) from None
            print(f"  zenoh:{role:<10} <- {link.port} ({link.baud} baud)", flush=True)
        if config.odometry is not None and config.odometry.port is None:
            print("  odometry: over TCP in the config; the robot reaches it itself (not "
                  "bridged)", flush=True)
        print("serving; Ctrl-C to stop", flush=True)
        while not stop.is_set():
            stop.wait(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        for bridge in reversed(bridges):
            bridge.close()
        network.close()
        signal.signal(signal.SIGTERM, previous)
    return EXIT_OK


