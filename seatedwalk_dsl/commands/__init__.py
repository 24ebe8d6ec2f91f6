"""The `sw` command line (also `python -m seatedwalk_dsl`): one module per command.

Each `commands/<name>.py` defines `arguments(parser)`, the flags it reads, and
`run(args) -> int`. Only the module of the command named is imported (the others only
for `sw --help`), so `sw lint` loads none of the runtime.

Exit status (`seatedwalk_dsl.usage`): 0 no errors (warnings allowed), 1 errors found (or,
for `fmt --check`, a file would change), 2 a usage or I/O problem, 130 interrupted.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import sys

from .. import __version__
from ..render import printable
from ..usage import EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, UsageError

# name: the one line `sw --help` shows (in this order); `commands/<name>.py` has the rest
COMMANDS = {
    "lint": "check motion files and directories",
    "fmt": "print or rewrite files in canonical form",
    "compile": "print the checked IR or its JSON Schema",
    "run": "reproduce a motion or sequence on a robot",
    "teach": "teach a motion's thresholds",
    "record": "free teaching: move any joint, every tick logged like a run",
    "emulate": "emulated boards and tracking camera on pseudo-terminals",
    "sensors": "live readout of every sensor and board health",
    "experiments": "the paper's experiments next to the paper's figures",
    "report": "per-loop table and plots of a run's log",
    "extract": "write a motion's states and thresholds from recorded demonstrations",
    "sweep": "run a motion's loops over a range of one of its parameters",
    "model": "learn what one loop of each motion moves the chair, from run logs",
    "plan": "compose motion loops that reach a pose on a map",
    "go": "reach a pose: run a loop, read the pose, plan again",
    "bridge": "serve this machine's serial boards to a robot over Zenoh",
    "panel": "the web teaching panel here, for a robot teaching on another machine",
}


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line, like every other error of `sw` (exit status 2)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser, with the flags of the command `argv` names (of every command if it
    names none)."""
    parser = _Parser(
        prog="sw", description="The .sw motion language: check, format and compile motions "
        "taught with the constrained teaching method, and run them on a robot.",
        epilog="exit status: 0 no errors, 1 errors found, 2 usage or I/O problem, "
        "130 interrupted")
    parser.add_argument("--version", action="version", version=f"sw {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    named = next((a for a in argv or () if not a.startswith("-")), None)
    for name, help in COMMANDS.items():
        command = sub.add_parser(name, help=help)
        if named not in COMMANDS or named == name:
            module = importlib.import_module(f"{__name__}.{name}")
            module.arguments(command)
            command.set_defaults(run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    # Checking a file allocates many small objects that live until the end; with
    # the default thresholds the collector rescans them over and over (a third of
    # the time of a long file). Nothing here makes reference cycles worth chasing.
    gc.set_threshold(100_000, 50, 100)
    argv = sys.argv[1:] if argv is None else argv
    command = ""
    try:  # the parser too: Ctrl-C while it is built is Ctrl-C, exit 130
        args = build_parser(argv).parse_args(argv)
        command = args.command
        return args.run(args)
    except UsageError as err:
        print(printable(f"sw {command}: error: {err}"), file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        return EXIT_OK
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
