"""`sw sensors`: every sensor's value and every board's health, live (check the wiring)."""

from __future__ import annotations

import sys
import time

from ..paths import input_path
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError
from . import options


def arguments(parser) -> None:
    from ..runtime.backends import KINDS

    parser.description = ("Check the wiring before running anything: every "
                          "sensor's value and every board's health, live.")
    parser.add_argument("--robot", choices=KINDS, default="hardware",
                        help="backend (default: hardware)")
    parser.add_argument("--config", metavar="FILE", help="hardware configuration")
    parser.add_argument("--robot-description", default="musashi_olegs", metavar="NAME|FILE")
    parser.add_argument("--once", action="store_true", help="print one reading and exit")
    parser.add_argument("--tare", action="store_true",
                        help="take the loadcells' current counts as zero and print the offsets")


def run(args) -> int:
    """A live readout of every sensor and every board's health."""
    from ..runtime.backends import BackendUnavailable, make_backend
    from ..runtime.clock import MonotonicClock

    if args.tare and args.robot != "hardware":
        raise UsageError(f"--tare zeroes the loadcells of the real boards; --robot {args.robot} "
                         f"has none (use --robot hardware --config FILE)")
    robot = options.robot_description(args.robot_description)
    clock = MonotonicClock()
    try:
        backend = make_backend(args.robot, robot, clock,
                               config=input_path("--config", args.config))
    except BackendUnavailable as err:
        raise UsageError(str(err)) from None
    if args.tare:
        offsets = backend.loadcells.tare()
        print("# the loadcells' zero with the feet off the floor; put it in the config:")
        print(f"offsets: [{', '.join(f'{o:g}' for o in offsets)}]")
        backend.close()
        return EXIT_OK
    live = sys.stdout.isatty() and not args.once
    try:
        while True:
            snap = backend.sensors.read()
            values = "  ".join(f"{n} {v:8.3f}" for n, v in zip(backend.sensors.names, snap.values))
            health = "  ".join(
                f"{k} {v}" for k, v in snap.health.items()
                if " board." in k and not k.endswith(("skipped_bytes", "bad_frames")))
            age = clock.now() - snap.time
            line = f"{values}   age {age * 1000:5.0f} ms   {snap.fault or 'ok'}"
            if live:
                sys.stdout.write(f"\r\x1b[K{line}")
                sys.stdout.flush()
            else:
                print(line)
                if health:
                    print(f"  {health}")
            if args.once:
                return EXIT_ERRORS if snap.fault else EXIT_OK
            time.sleep(0.2)
    except KeyboardInterrupt:
        if live:
            print()
        return EXIT_OK
    finally:
        backend.close()
