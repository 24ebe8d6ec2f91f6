"""`sw report LOG...`: the per-loop table of a run's log (a teaching log: what each state
took and taught); `--plots DIR` draws them."""

from __future__ import annotations

import sys
from pathlib import Path

from ..logs import Log, LogError, load
from ..render import printable
from ..report import compare, table, teaching
from ..usage import EXIT_ERRORS, EXIT_OK


def arguments(parser) -> None:
    parser.description = ("Read a run's telemetry log: the per-loop displacement "
                          "table and, with --plots, PNGs of the buttock imbalance, the chair "
                          "trajectory and u and s per state. A teaching log: how long each "
                          "state took and what it taught.")
    parser.add_argument("logs", nargs="+", metavar="LOG",
                        help=".jsonl logs written by sw run or sw teach (a teaching log and a run "
                        "log together: their durations side by side)")
    parser.add_argument("--plots", metavar="DIR", help="write PNG plots into DIR")


def run(args) -> int:
    try:
        logs = [load(name) for name in args.logs]
    except LogError as err:
        print(f"sw report: error: {printable(str(err))}", file=sys.stderr)
        return EXIT_ERRORS
    folders = _folders(Path(args.plots), logs) if args.plots else []
    if folders:
        from ..plots import make_folder

    for folder in folders:  # before anything is printed: a bad DIR is a usage error
        make_folder(folder)
    for log in logs:
        print(printable(teaching(log) if log.teaching else table(log)))
        print()
    kinds = [log.teaching for log in logs]
    if True in kinds and False in kinds:
        print(printable(compare(logs[kinds.index(True)], logs[kinds.index(False)])))
        print()
    if args.plots:  # every plot drawn before any is written
        from ..plots import render, write

        rendered = [render(log, folder) for log, folder in zip(logs, folders)]
        for drawn in rendered:
            for line in write(drawn):
                print(printable(line))
    return EXIT_OK


def _folders(root: Path, logs: list[Log]) -> list[Path]:
    """DIR for one log; DIR/<stem> for each of several (numbered if stems repeat)."""
    if len(logs) == 1:
        return [root]
    out, used = [], set()
    for log in logs:
        stem, k = Path(log.name).stem, 1
        name = stem
        while name in used:
            k += 1
            name = f"{stem}-{k}"
        used.add(name)
        out.append(root / name)
    return out
