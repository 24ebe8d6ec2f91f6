"""`sw extract LOG... --out FILE.sw`: a motion's states and thresholds from recordings."""

from __future__ import annotations

import sys
from pathlib import Path

from ..logs import LogError, load, shown
from ..paths import OutputError, check_output
from ..render import printable
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError


def arguments(parser) -> None:
    parser.description = (
        "Write a motion from recorded demonstrations (logs of sw record, or of sw run, "
        "JSON Lines). Each recording is cut into states by what moved in the commanded "
        "joints (one joint, a group such as K-p, or several joints in a fixed ratio, in one "
        "direction; pauses separate states; a short move back that corrects an overshoot "
        "belongs to the move it corrects; joints moving in a changing ratio make a posture, "
        "`go`). Repetitions are aligned by the ticks marked as repetition starts, else by "
        "the sequence of states that repeats. For each state the exit is the sensor, derived "
        "sensor or moved joint, with <= or >=, whose value at the stops agrees best across "
        "the repetitions, that travels clear of the noise measured in the logs, and that was "
        "not already true before the stop; its threshold is the middle of the bracket between "
        "the readings before the stops and the stops (else their mean). "
        "Writes FILE.sw (each threshold a taught C), FILE.thresholds.yaml beside it (with "
        "the logs, ticks, mean and spread of each value) and prints a report of the "
        "candidates weighed.")
    parser.epilog = ("exit status: 0 written, 1 the logs do not make a motion (not logs, "
                     "empty, of different robots, nothing repeated), 2 a usage or I/O problem")
    parser.add_argument("logs", nargs="+", metavar="LOG",
                        help=".jsonl recordings of one robot: several repetitions of one motion, "
                        "in one log or across several")
    parser.add_argument("--out", required=True, metavar="FILE.sw",
                        help="the motion to write; its thresholds go beside it as "
                        "FILE.thresholds.yaml (replaced; the old file kept as FILE.~N~ when "
                        "a value changes)")
    parser.add_argument("--name", metavar="NAME",
                        help="the motion's name (default: from FILE's name)")
    parser.add_argument("--report", metavar="FILE",
                        help="write the report to FILE instead of printing it")
    parser.add_argument("--plots", metavar="DIR",
                        help="write a PNG per state into DIR: each repetition's control and the "
                        "chosen reading against its threshold")


def _outputs(args) -> tuple[Path, Path]:
    out = Path(args.out)
    if not out.name.endswith(".sw"):
        raise UsageError(f"--out {shown(args.out)}: give the motion a .sw file name")
    from .. import thresholds

    beside = thresholds.default_path(str(out))
    for path, what in ((out, "motion"), (beside, "thresholds file")) + (
            ((Path(args.report), "report"),) if args.report else ()):
        try:
            check_output(path, what)
        except OutputError as err:
            raise UsageError(f"cannot write {shown(err)}") from None
    if args.report and Path(args.report).resolve() in (out.resolve(), beside.resolve()):
        raise UsageError(f"--report {shown(args.report)}: that is where the motion or its "
                         "thresholds go; give the report a file of its own")
    return out, beside


def run(args) -> int:
    from ..extraction import motion, recording, report, write
    from ..extraction.write import NAME

    out, beside = _outputs(args)
    if args.name is not None and not NAME.fullmatch(args.name):
        raise UsageError(f"--name {shown(args.name)}: a motion's name is letters, digits and "
                         "_, parts joined by -")
    if args.plots:
        from ..plots import make_folder

        make_folder(Path(args.plots))
    try:
        recs = [recording.from_log(load(name)) for name in args.logs]
        ex = motion.extract(recs, args.name or write.motion_name(out))
    except (LogError, motion.ExtractionError) as err:
        print(printable(f"sw extract: error: {err}"), file=sys.stderr)
        return EXIT_ERRORS
    text = write.text(ex, out, beside.name)
    drawn = []
    if args.plots:
        from ..extraction.plots import render

        drawn = render(ex, Path(args.plots))
    from .. import thresholds
    from ..atomic import write_atomic

    out.parent.mkdir(parents=True, exist_ok=True)
    old = write_atomic(out, text, backup=out.exists())  # a motion there is kept, not lost
    if old is not None:
        print(printable(f"kept the old {out.name} as {old}"), file=sys.stderr)
    try:
        kept = thresholds.write(beside, ex.name, write.entry(ex, text))
    except ValueError as err:
        raise UsageError(f"{shown(beside)}: cannot be updated: {shown(err)}") from None
    if kept is not None:
        print(printable(f"kept the old thresholds as {kept}"), file=sys.stderr)
    said = report.text(ex)
    if args.report:
        write_atomic(Path(args.report), said)
    else:
        sys.stdout.write(printable(said))
    if drawn:
        from ..plots import write as write_plots

        for line in write_plots(drawn):
            print(printable(line), file=sys.stderr)
    status = _lint(out)
    print(printable(f"wrote {out} and {beside}"), file=sys.stderr)
    return status


def _lint(out: Path) -> int:
    """The written motion, checked as `sw lint` checks it."""
    from ..loader import Loader
    from ..render import render

    _, found = Loader().program(out)
    if found:
        print(render(found, "concise", {}, 1), file=sys.stderr)
        print(printable(f"sw extract: error: the motion written to {out} does not lint clean"),
              file=sys.stderr)
        return EXIT_ERRORS
    return EXIT_OK
