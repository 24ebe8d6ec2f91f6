"""`sw emulate` and `sw sensors`: emulated boards, and a live look at the real ones."""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path

from .compiler import display_name
from .paths import check_output, input_path
from .usage import EXIT_ERRORS, EXIT_OK, UsageError


def _robot(name: str):
    from .robot import RobotError, builtin, load

    try:
        return builtin(name) if not name.endswith((".yaml", ".yml")) else load(Path(name))
    except (RobotError, OSError) as err:
        raise UsageError(f"robot description {name}: {err}") from None


def cmd_emulate(args) -> int:
    """Start the three boards on pseudo-terminals, write the config, serve until stopped."""
    from .runtime.clock import MonotonicClock
    from .runtime.emulated import EmulatedRobot

    try:
        config = check_output(args.config, "hardware config")
    except OSError as err:
        raise UsageError(f"--config: {err}") from None
    _replaceable(config)
    folder = config.with_name(config.stem + ".ports")
    emulated = EmulatedRobot(_robot(args.robot_description), folder, MonotonicClock(),
                             rate_hz=args.rate, seed=args.seed).start()
    emulated.write_config(config)
    print(f"emulated boards (driven by the mock robot) on pseudo-terminals:\n"
          f"  FSR       {emulated.fsr.port}\n  loadcells {emulated.loadcells.port}\n"
          f"  muscles   {emulated.muscles.port}\n"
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
    from .runtime.hardware import load_config

    if config.suffix.lower() not in (".yaml", ".yml"):
        raise UsageError(f"--config {config}: a hardware config is a .yaml file")
    if config.exists():
        try:
            load_config(config)
        except ValueError:
            raise UsageError(f"--config {config}: exists and is not a hardware config; "
                             f"give a new file") from None


def cmd_sensors(args) -> int:
    """A live readout of every sensor and every board's health."""
    from .runtime.backends import BackendUnavailable, make_backend
    from .runtime.clock import MonotonicClock

    if args.tare and args.robot != "hardware":
        raise UsageError(f"--tare zeroes the loadcells of the real boards; --robot {args.robot} "
                         f"has none (use --robot hardware --config FILE)")
    robot = _robot(args.robot_description)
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
