"""`sw sweep`: a motion's loops over a range of one of its parameters, one log per value,
for `sw model` to learn what each value does."""

from __future__ import annotations

import math
import re
import sys
from datetime import datetime, timezone
from pathlib import Path

from ..paths import check_folder, display_name
from ..render import printable, render
from ..usage import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, UsageError
from . import moving, options

MAX_VALUES = 1000


def arguments(parser) -> None:
    parser.description = (
        "Run a motion's loops at each value of one of its parameters, from A to B by STEP, "
        "each value from the seated posture in a session of its own, one log per value "
        "(JSON Lines, as sw run writes). `sw model` learns from the logs what one loop "
        "moves the chair at each value; --model does it at once.")
    parser.epilog = ("example: sw sweep motions/move_forward.sw --param shorten=0..30:3deg "
                     "--loops 4 --seed 1 --model runs/mine.yaml. exit status: 0 every value "
                     "ran its loops, 1 a fault (the values after it do not run), 2 usage, "
                     "130 interrupted")
    parser.add_argument("file", metavar="FILE", help="a .sw file")
    parser.add_argument("--motion", metavar="NAME",
                        help="the motion (default: the file's only or last one)")
    parser.add_argument("--param", action="append", default=[], metavar="P=A..B:STEP",
                        help="the parameter to sweep, e.g. shorten=0..30:3deg (once; a unit "
                        "on any of A, B, STEP is the others'); NAME=QUANTITY fixes another "
                        "parameter for every value")
    parser.add_argument("--loops", type=options.positive_int, default=3, metavar="N",
                        help="loops at each value (default 3)")
    parser.add_argument("--thresholds", metavar="FILE|DIR",
                        help="thresholds file or profile folder, as for sw run (the model "
                        "records it)")
    moving.backend_arguments(parser, fast="simulated clock (default on mock and sim)",
                             realtime="wall clock (always on hardware)", across=False)
    parser.add_argument("--mock-params", metavar="FILE", help="mock: model parameters file")
    parser.add_argument("--out", metavar="DIR",
                        help="folder for the logs (default: runs/sweep-<motion>-<UTC time>)")
    parser.add_argument("--degree", type=int, choices=(0, 1, 2, 3), default=2,
                        help="with --model: the fit's degree in the parameter (default 2)")
    parser.add_argument("--model", metavar="FILE",
                        help="also write the model of these logs (as sw model --out FILE)")


_RANGE = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*([A-Za-z/%]*)\s*")


def sweep_range(text: str) -> tuple[str, list[float], str]:
    """`P=A..B:STEP` -> (P, the values from A to B by STEP, their unit)."""
    from .. import units

    name, sep, rest = text.partition("=")
    lo_text, dots, rest = rest.partition("..")
    hi_text, colon, step_text = rest.partition(":")
    if not (sep and dots and colon and name.strip()):
        raise UsageError(f"--param {text}: write P=A..B:STEP, e.g. shorten=0..30:3deg")
    parts = []
    for part in (lo_text, hi_text, step_text):
        match = _RANGE.fullmatch(part)
        if not match:
            raise UsageError(f"--param {text}: {part.strip()!r} is not a number with an "
                             "optional unit")
        parts.append((float(match.group(1)), match.group(2)))
    given = [u for _, u in parts if u]
    if not given:
        raise UsageError(f"--param {text}: give a unit, e.g. {name.strip()}=0..30:3deg")
    unit = given[-1]
    if unit not in units.UNITS:
        raise UsageError(f"--param {text}: unknown unit {unit!r}")
    lo, hi, step = (units.convert(v, u or unit, unit) if units.compatible(u or unit, unit)
                    else math.nan for v, u in parts)
    if any(u and not units.compatible(u, unit) for _, u in parts):
        raise UsageError(f"--param {text}: {', '.join(sorted(set(given)))} do not convert")
    if not all(math.isfinite(v) for v in (lo, hi, step)) or step <= 0 or hi < lo:
        raise UsageError(f"--param {text}: A..B:STEP needs A <= B and a STEP above 0")
    count = math.floor((hi - lo) / step + 1e-9) + 1
    if count > MAX_VALUES:
        raise UsageError(f"--param {text}: {count} values; at most {MAX_VALUES}")
    return name.strip(), [round(lo + i * step, 9) for i in range(count)], unit


def run(args) -> int:
    from ..runtime.session import SessionError
    from .run import missing_thresholds, motions_of, prepare, summary

    ranges = [p for p in args.param if ".." in p]
    fixed = [p for p in args.param if ".." not in p]
    if len(ranges) != 1:
        raise UsageError("give one --param P=A..B:STEP to sweep" if not ranges else
                         "sweep one parameter at a time (one --param P=A..B:STEP)")
    name, values, unit = sweep_range(ranges[0])
    moving.check_backend_args(args)
    mock_params = options.input_path("--mock-params", args.mock_params)
    config = options.input_path("--config", args.config)
    options.input_path("--thresholds", args.thresholds, folder_ok=True)
    # every value checked before the first moves: a value the motion refuses stops nothing
    programs = []
    for value in values:
        loader, program, diagnostics = options.load_program(
            args.file, args.thresholds, params=[*fixed, f"{name}={value:g}{unit}"])
        if program is None:
            print(render(diagnostics, "full", loader.sources, 1), file=sys.stderr)
            print(f"sw sweep: error: {name} = {value:g} {unit}: the motion does not check",
                  file=sys.stderr)
            return EXIT_ERRORS
        target = args.motion or options.default_target(program, display_name(Path(args.file)))
        if target not in options.motions_by_name(program):
            raise UsageError(f"no motion `{target}` in {args.file} (sw sweep runs a motion, "
                             "not a sequence)")
        if name not in {p.name for p in program.motions[target].params}:
            raise UsageError(f"--param {name}: motion `{target}` has no parameter `{name}`")
        missing = missing_thresholds(program, motions_of(program, target), {})
        if missing:
            raise UsageError(f"taught thresholds without a value: {', '.join(missing)} (teach "
                             "them, or give --thresholds)")
        programs.append((value, program, target))
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    folder = Path(args.out) if args.out else Path("runs") / f"sweep-{programs[0][2]}-{stamp}"
    try:
        check_folder(folder, "sweep logs")
    except OSError as err:
        raise UsageError(f"--out: {err}") from None
    if args.model:
        from ..paths import check_output

        try:
            check_output(args.model, "model")
        except OSError as err:
            raise UsageError(f"--model: {err}") from None
    folder.mkdir(parents=True, exist_ok=True)
    logs = []
    print(f"{programs[0][2]}: {len(values)} values of {name}, {args.loops} loops each, on "
          f"{args.robot}; logs in {display_name(folder)}")
    for index, (value, program, target) in enumerate(programs):
        log = moving.open_log(str(folder / f"{target}-{name}={value:g}{unit}.jsonl"), folder)
        robot = program.robots[program.motions[target].robot]
        try:
            with moving.session_for(_seeded(args, index), robot, mock_params, config) as session:
                plan, _, _ = prepare(args_for(args), session, program, target, {}, log,
                                     {"plan": target, "file": str(Path(args.file).resolve()),
                                      "robot": robot.name, "sweep": {name: [value, unit]},
                                      **({"thresholds": args.thresholds} if args.thresholds
                                         else {})})
                session.attach(log)
                result = session.run(plan)
                log.close(summary(result, target, args.robot, display_name(log.path)))
        except SessionError as err:
            log.discard()
            raise UsageError(str(err)) from None
        logs.append(log.path)
        line = f"  {name} = {value:g} {unit}: {len(result.per_loop)} loops"
        moved = _moved(log.path) if result.final_pose is not None else []
        if moved:  # as the model takes them: in the chair's frame at each loop's start
            mean = [sum(m[k] for m in moved) / len(moved) for k in range(3)]
            line += (f", mean dx {mean[0]:+.3f} m  dy {mean[1]:+.3f} m  dyaw "
                     f"{mean[2]:+.1f} deg")
        print(line)
        for fault in result.faults:
            print(printable(f"  FAULT (safe stop): {fault}"))
        if result.interrupted:
            return EXIT_INTERRUPTED
        if result.faults:
            print(f"sw sweep: error: a fault at {name} = {value:g} {unit}; the values after it "
                  "did not run", file=sys.stderr)
            return EXIT_ERRORS
    if args.model:
        from .model import write_model

        return write_model([str(p) for p in logs], args.model, args.degree)
    return EXIT_OK


def _moved(path: Path) -> list[tuple[float, float, float]]:
    """Each whole loop's displacement in the log, in the chair's frame at its start."""
    from ..logs import load
    from ..navigation.learn import loops

    return [loop.moved for loop in loops(load(str(path)))]


def args_for(args):
    """What `run.prepare` reads of the flags: a sweep logs no MCAP and draws no frames."""
    from types import SimpleNamespace

    return SimpleNamespace(robot=args.robot, no_balance=args.no_balance, no_mcap=True,
                           loops=args.loops,
                           frames=None)


def _seeded(args, index: int):
    """The backend flags for the `index`th value: the mock's noise seeded apart per value."""
    from types import SimpleNamespace

    return SimpleNamespace(**{**vars(args), "seed": None if args.seed is None
                              else args.seed + index})
