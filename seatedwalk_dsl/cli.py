"""The `sw` command line (also `python -m seatedwalk_dsl`).

Exit status: 0 no errors (warnings allowed), 1 errors found (or, for
`fmt --check`, a file would change), 2 a usage or I/O problem.
"""

from __future__ import annotations

import argparse
import gc
import importlib
import json
import re
import sys
from pathlib import Path

from . import __version__
from .atomic import write_atomic
from .compiler import Compiler, display_name
from .diagnostic import Diagnostic, Span, has_errors, make
from .render import FORMATS, full, printable, render
from .usage import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, UsageError


def _motion_files(paths: list[str]) -> list[Path]:
    """Files as given, and the `*.sw` files under directories, sorted."""
    files: list[Path] = []
    for text in paths:
        path = Path(text)
        if path.is_dir():
            found = sorted(p for p in path.rglob("*.sw") if p.is_file())
            if not found:
                print(printable(f"sw: warning: no .sw files under {text}"), file=sys.stderr)
            files.extend(found)
        elif path.exists():
            files.append(path)
        else:
            raise UsageError(f"no such file or directory: {text}")
    return files


def cmd_lint(args) -> int:
    from .paths import input_path

    files = _motion_files(args.paths)
    if args.thresholds and len(files) != 1:
        raise UsageError("--thresholds applies to one motion file; name exactly one")
    input_path("--thresholds", args.thresholds, folder_ok=True)
    compiler = Compiler()
    diagnostics: set[Diagnostic] = set()
    for file in files:
        try:
            _, found = compiler.program(file, Path(args.thresholds) if args.thresholds else None)
        except OSError as err:
            raise UsageError(f"cannot read {file}: {err.strerror or err}") from None
        diagnostics.update(found)
    ordered = sorted(diagnostics, key=Diagnostic.sort_key)
    print(render(ordered, args.format, compiler.sources, len(files)))
    return EXIT_ERRORS if has_errors(ordered) else EXIT_OK


def cmd_fmt(args) -> int:
    from .diagnostic import hide_content
    from .fmt import format_module
    from .source import MAX_BYTES, SourceError, read
    from .syntax import parse

    status = EXIT_OK
    for file in _motion_files(args.paths):
        name = display_name(file)
        try:
            source = read(file, name)
        except OSError as err:
            raise UsageError(f"cannot read {file}: {err.strerror or err}") from None
        except SourceError as err:
            d = make(err.code, err.message, name, Span.point(err.line, err.column), err.help)
            print(full(d if err.shown else hide_content(d), None), file=sys.stderr)
            status = EXIT_ERRORS
            continue
        module, errors = parse(source)
        if errors:
            if not source.shown:  # not ours by name: say where, never what
                errors = [hide_content(d) for d in errors]
            print(render(errors, "full", {name: source} if source.shown else {}, 1),
                  file=sys.stderr)
            print(printable(f"sw fmt: {name}: not formatted (syntax errors)"), file=sys.stderr)
            status = EXIT_ERRORS
            continue
        text = format_module(module, source)
        size = len(text.encode("utf-8"))
        if size > MAX_BYTES and text != source.text:
            # `sw lint` would refuse the file (SW004): keep it as it is
            d = make("SW004", f"formatted, the file would be too large ({size:,} bytes; the "
                     f"limit is {MAX_BYTES:,})", name, Span(1, 1, 1, 1),
                     "split it into files joined with `use`")
            print(full(d, None), file=sys.stderr)
            print(printable(f"sw fmt: {name}: not formatted"), file=sys.stderr)
            status = EXIT_ERRORS
            continue
        if args.check:
            if text != source.text:
                print(printable(f"would reformat {name}"))
                status = EXIT_ERRORS
        elif args.write:
            if text != source.text:
                write_atomic(file, text)
                print(printable(f"reformatted {name}"), file=sys.stderr)
        else:
            sys.stdout.write(text)
    return status


def cmd_compile(args) -> int:
    from . import ir

    if args.emit == "schema":
        print(json.dumps(ir.Program.model_json_schema(), indent=2))
        return EXIT_OK
    if not args.file:
        raise UsageError("compile needs a FILE (or --emit schema)")
    from .paths import input_path
    from .run import load_program

    input_path("--thresholds", args.thresholds, folder_ok=True)
    compiler, program, diagnostics = load_program(args.file, args.thresholds)
    if diagnostics:
        print(render(diagnostics, "full", compiler.sources, 1), file=sys.stderr)
    if program is None:
        return EXIT_ERRORS
    print(program.model_dump_json(indent=2))
    return EXIT_OK


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line, like every other error of `sw` (exit status 2)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="sw", description="The .sw motion language: check, format and compile motions "
        "taught with the constrained teaching method.",
        epilog="exit status: 0 no errors, 1 errors found, 2 usage or I/O problem")
    parser.add_argument("--version", action="version", version=f"sw {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    lint = sub.add_parser("lint", help="check motion files and directories",
                          description="Check .sw files (directories are searched for *.sw) and "
                          "their thresholds files; every problem is reported in one pass.")
    lint.add_argument("paths", nargs="+", metavar="PATH", help=".sw files or directories")
    lint.add_argument("--format", choices=FORMATS, default="full",
                      help="full (default): excerpt and help; concise: one line each; json")
    lint.add_argument("--thresholds", metavar="FILE|DIR",
                      help="thresholds file for the (single) motion file named, or a profile "
                      "folder holding <stem>.thresholds.yaml files (e.g. motions/sim)")
    lint.set_defaults(run=cmd_lint)

    fmt = sub.add_parser("fmt", help="print or rewrite files in canonical form",
                         description="Canonical formatting (comments kept). Prints the result "
                         "unless --check or -w is given.")
    fmt.add_argument("paths", nargs="+", metavar="PATH", help=".sw files or directories")
    mode = fmt.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true",
                      help="change nothing; exit 1 if any file is not canonical")
    mode.add_argument("-w", "--write", action="store_true", help="rewrite files in place")
    fmt.set_defaults(run=cmd_fmt)

    comp = sub.add_parser("compile", help="print the checked IR or its JSON Schema",
                          description="Check FILE and print its IR (motions, sequences and "
                          "robots in scope, thresholds applied) as JSON.")
    comp.add_argument("file", nargs="?", metavar="FILE", help="a .sw file")
    comp.add_argument("--emit", choices=("ir", "schema"), default="ir",
                      help="ir (default): the program; schema: the IR's JSON Schema")
    comp.add_argument("--thresholds", metavar="FILE|DIR",
                      help="thresholds file for FILE's motions (default: <stem>.thresholds.yaml), "
                      "or a profile folder holding such files (e.g. motions/sim)")
    comp.set_defaults(run=cmd_compile)

    run = sub.add_parser("run", help="reproduce a motion or sequence on a robot",
                         description="Reproduce a motion or a sequence: go to p_init, step each "
                         "state until its condition holds, loop, with the buttock balancer "
                         "alongside. Logs every tick (JSON Lines, and MCAP for Foxglove).")
    run.add_argument("file", metavar="FILE", help="a .sw file")
    run.add_argument("--motion", metavar="NAME",
                     help="motion or sequence to run (default: the file's only or last one)")
    run.add_argument("--thresholds", metavar="FILE|DIR",
                     help="a thresholds file: for FILE's motions, and every used motion it has "
                     "an entry for; or a profile folder (e.g. motions/sim) holding each "
                     "motion's <stem>.thresholds.yaml (default: beside each motion)")
    _backend_args(run, fast="simulated clock, as fast as possible (default on mock and sim)",
                  realtime="wall clock (default on hardware)")
    run.add_argument("--loops", type=_positive_int, metavar="N",
                     help="loops of a motion, runs of a sequence (default 1)")
    run.add_argument("--set", action="append", metavar="STATE=QUANTITY",
                     help="override one threshold, e.g. --set lean_fwd=38N (repeatable; "
                     "MOTION.STATE=... in a sequence)")
    run.add_argument("--rate", type=_control_rate, metavar="HZ",
                     help="control rate instead of the motion's (checked like `rate`: every "
                     "`within` stays a duration, step x rate against the joints' speeds)")
    run.add_argument("--log", metavar="FILE",
                     help="telemetry log (default: runs/<name>-<UTC time>.jsonl; the MCAP "
                     "file goes beside it)")
    run.add_argument("--no-mcap", action="store_true", help="write the JSON Lines log only")
    run.add_argument("--json", action="store_true", help="print the result as one JSON object")
    run.add_argument("--mock-params", metavar="FILE", help="mock: model parameters file")
    run.add_argument("--frames", metavar="DIR",
                     help="sim: render key frames to PNGs in DIR (start, each state of the "
                     "first loop, end); offscreen, MUJOCO_GL=egl (default) or osmesa")
    run.set_defaults(run=_lazy("run", "cmd_run"))

    teach = sub.add_parser("teach", help="teach a motion's thresholds",
                           description="Constrained teaching: go to p_init, then per state move "
                           "u (slider, keys or script) and press next; the sensor value at that "
                           "moment becomes the state's threshold C. Saved after every next to "
                           "<out>.partial; the thresholds file is replaced when complete.")
    teach.add_argument("file", metavar="FILE", help="a .sw file")
    teach.add_argument("--motion", metavar="NAME",
                       help="motion to teach (default: the file's only or last one)")
    _backend_args(teach, fast="simulated clock (default with --panel script)",
                  realtime="wall clock (default with a person at the panel)")
    teach.add_argument("--panel", choices=("web", "keys", "script"), default="web",
                       help="operator input (default: web)")
    teach.add_argument("--script", metavar="FILE", help="teaching script (--panel script)")
    teach.add_argument("--out", metavar="FILE",
                       help="thresholds file to write (default: <stem>.thresholds.yaml beside "
                       "the motion; with --robot sim in the sim/ folder beside it)")
    teach.add_argument("--state", metavar="NAME", help="re-teach this state only; keep the others")
    teach.add_argument("--resume", action="store_true", help="go on from <out>.partial")
    teach.add_argument("--host", default="127.0.0.1", help="web panel address (default 127.0.0.1)")
    teach.add_argument("--port", type=_port, default=0, help="web panel port (default: a free one)")
    teach.add_argument("--token", type=_token,
                       help="web panel access token (default: a random one per session; "
                       "always required, printed in the address)")
    teach.add_argument("--log", metavar="FILE",
                       help="teaching log (default: runs/teach-<motion>-<UTC time>.jsonl)")
    teach.set_defaults(run=_lazy("teach", "cmd_teach"))

    emu = sub.add_parser("emulate",
                         help="emulated FSR, loadcell and muscle boards on pseudo-terminals",
                         description="Start emulated FSR, loadcell and muscle boards on "
                         "pseudo-terminals, driven by the mock robot model (the sensors "
                         "respond to the commanded muscle lengths), write a hardware config "
                         "pointing at them, and serve until stopped.")
    emu.add_argument("--config", metavar="FILE", required=True, help="hardware config to write")
    emu.add_argument("--robot-description", default="musashi_olegs", metavar="NAME|FILE",
                     help="robot description (default: musashi_olegs)")
    emu.add_argument("--rate", type=_rate, default=100.0, metavar="HZ",
                     help="frames per second of each board (default 100)")
    emu.add_argument("--seed", type=_seed, metavar="N", help="seeded sensor noise")
    emu.set_defaults(run=_lazy("hardware_cli", "cmd_emulate"))

    sens = sub.add_parser("sensors", help="live readout of every sensor and board health",
                          description="Check the wiring before running anything: every "
                          "sensor's value and every board's health, live.")
    sens.add_argument("--robot", choices=("mock", "sim", "hardware"), default="hardware")
    sens.add_argument("--config", metavar="FILE", help="hardware configuration")
    sens.add_argument("--robot-description", default="musashi_olegs", metavar="NAME|FILE")
    sens.add_argument("--once", action="store_true", help="print one reading and exit")
    sens.add_argument("--tare", action="store_true",
                      help="take the loadcells' current counts as zero and print the offsets")
    sens.set_defaults(run=_lazy("hardware_cli", "cmd_sensors"))

    exp = sub.add_parser("experiments", help="the paper's experiments next to the paper's figures",
                         description="Run the paper's experiments E1-E7 and print them next "
                         "to the paper's figures. On the mock: the paper's thresholds, each "
                         "result checked against its tolerance (E1-E3 within 20% of the "
                         "paper's figure, E7 within 0.15 m, E4-E6 as the paper describes them). "
                         "With --robot sim also in the physics simulator, with the thresholds "
                         "taught there (DIR/sim/), each checked for the paper's direction and "
                         "order of magnitude; that takes a while, so each experiment prints a "
                         "plain line on stderr as it starts and as it ends (stdout keeps only "
                         "the table, or the JSON). Exit 1 if any check fails.")
    exp.add_argument("--robot", choices=("mock", "sim"), default="mock",
                     help="mock (default), or sim: the mock and the simulator side by side")
    exp.add_argument("--motions", default="motions", metavar="DIR",
                     help="the paper's motions, thresholds and teaching scripts (default: motions)")
    exp.add_argument("--json", action="store_true", help="print the rows as JSON")
    exp.set_defaults(run=_lazy("experiments", "cmd_experiments"))

    rep = sub.add_parser("report", help="per-loop table and plots of a run's log",
                         description="Read a run's telemetry log: the per-loop displacement "
                         "table and, with --plots, PNGs of the buttock imbalance, the chair "
                         "trajectory and u and s per state. A teaching log: how long each "
                         "state took and what it taught.")
    rep.add_argument("logs", nargs="+", metavar="LOG",
                     help=".jsonl logs written by sw run or sw teach (a teaching log and a run "
                     "log together: their durations side by side)")
    rep.add_argument("--plots", metavar="DIR", help="write PNG plots into DIR")
    rep.set_defaults(run=_lazy("report", "cmd_report"))
    return parser


def _lazy(module: str, function: str):
    """A command that imports its module only when it runs (the lint path stays light)."""
    def run(args) -> int:
        return getattr(importlib.import_module(f"seatedwalk_dsl.{module}"), function)(args)
    return run


def _backend_args(parser, fast: str, realtime: str) -> None:
    """What `sw run` and `sw teach` share: the backend, the balancer, the clock."""
    parser.add_argument("--robot", choices=("mock", "sim", "hardware"), default="mock",
                        help="backend (default: mock)")
    parser.add_argument("--config", metavar="FILE",
                        help="hardware configuration (--robot hardware)")
    parser.add_argument("--no-balance", action="store_true", help="turn the buttock balancer off")
    speed = parser.add_mutually_exclusive_group()
    speed.add_argument("--fast", dest="realtime", action="store_false", default=None, help=fast)
    speed.add_argument("--realtime", dest="realtime", action="store_true", help=realtime)
    parser.add_argument("--seed", type=_seed, metavar="N", help="mock: seeded sensor noise")


def _integer(text: str, low: int, high: int) -> int:
    if not re.fullmatch(r"[+-]?[0-9]{1,20}", text.strip()):
        raise argparse.ArgumentTypeError(f"not a whole number from {low} to {high}: {text!r}")
    value = int(text)
    if value < low:
        raise argparse.ArgumentTypeError(f"must be at least {low}, not {value}")
    if value > high:
        raise argparse.ArgumentTypeError(f"must be at most {high}, not {value}")
    return value


def _positive_int(text: str) -> int:
    return _integer(text, 1, 10**9)


def _seed(text: str) -> int:
    return _integer(text, 0, 2**63 - 1)


def _port(text: str) -> int:
    return _integer(text, 0, 65535)


def _control_rate(text: str) -> float:
    """`--rate`: a control rate in Hz, within the bounds of a `rate` line."""
    from .lower import rate_problem

    value = _rate(text)
    problem = rate_problem(value)
    if problem:
        raise argparse.ArgumentTypeError(f"{text} Hz {problem}")
    return value


def _token(text: str) -> str:
    """A web panel token: 1 to 256 printable ASCII characters, no spaces."""
    if not re.fullmatch(r"[!-~]{1,256}", text):
        raise argparse.ArgumentTypeError("a token is 1 to 256 printable ASCII characters, "
                                         "without spaces")
    return text


def _rate(text: str) -> float:
    """A rate in Hz: a finite number above 0 and at most 10 kHz."""
    try:
        value = float(text.removesuffix("Hz").strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of Hz: {text!r}") from None
    if not 0 < value <= 10_000:  # also false for NaN
        raise argparse.ArgumentTypeError(f"must be above 0 and at most 10000 Hz, not {text}")
    return value


def main(argv: list[str] | None = None) -> int:
    # Checking a file allocates many small objects that live until the end; with
    # the default thresholds the collector rescans them over and over (a third of
    # the time of a long file). Nothing here makes reference cycles worth chasing.
    gc.set_threshold(100_000, 50, 100)
    command = ""
    try:  # the parser too: Ctrl-C while it is built is Ctrl-C, exit 130
        args = build_parser().parse_args(argv)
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
