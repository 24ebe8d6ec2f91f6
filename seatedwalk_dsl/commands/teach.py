"""`sw teach`: teach a motion's thresholds from a panel, a keyboard or a script.

Everything taught is saved at once: after every *next* the states taught so far go
to `<out>.partial` (atomically), so a session that dies loses nothing; the thresholds
file itself is only replaced, atomically, when the session is complete. `--resume`
goes on from the `.partial` file; `--state NAME` re-teaches one state and keeps the
others.
"""

from __future__ import annotations

import sys
from datetime import datetime, timezone
from pathlib import Path

from .. import ir, thresholds
from ..atomic import write_atomic
from ..paths import display_name
from ..render import printable, render
from ..paths import check_output, input_path
from ..usage import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, UsageError
from . import live, moving, options


def arguments(parser) -> None:
    parser.description = ("Constrained teaching: go to p_init, then per state move "
                          "u (slider, keys or script) and press next; the sensor value at that "
                          "moment becomes the state's threshold C. Saved after every next to "
                          "<out>.partial; the thresholds file is replaced when complete.")
    parser.add_argument("file", metavar="FILE", help="a .sw file")
    parser.add_argument("--motion", metavar="NAME",
                        help="motion to teach (default: the file's only or last one)")
    moving.backend_arguments(parser,
                             fast="simulated clock (default with --panel script; never on "
                             "hardware)",
                             realtime="wall clock (default with a person at the panel, and "
                             "always on hardware)")
    parser.add_argument("--panel", choices=("web", "keys", "script", "zenoh"), default="web",
                        help="operator input (default: web; zenoh: the web panel on another "
                        "machine, served there by `sw panel`)")
    parser.add_argument("--script", metavar="FILE", help="teaching script (--panel script)")
    parser.add_argument("--out", metavar="FILE",
                        help="thresholds file to write (default: <stem>.thresholds.yaml beside "
                        "the motion; with --robot sim in the sim/ folder beside it)")
    parser.add_argument("--state", metavar="NAME", help="re-teach this state only; keep the others")
    options.add_param(parser, sequences=False)
    parser.add_argument("--resume", action="store_true", help="go on from <out>.partial")
    options.add_panel_server(parser)
    parser.add_argument("--log", metavar="FILE",
                        help="teaching log (default: runs/teach-<motion>-<UTC time>.jsonl; "
                        "x.mcap: also that MCAP for Foxglove, the log x.jsonl beside it)")
    parser.add_argument("--ros2", action="store_true", help=moving.ROS2_HELP)


def _motion_name(program, file: str, asked: str | None) -> str:
    named = options.motions_by_name(program)
    if asked:
        if asked not in named:
            raise UsageError(f"no motion `{asked}` in {file} (sequences are taught motion by "
                             f"motion)")
        return asked
    own = [(m.span[0], name) for name, m in named.items() if m.file == file]
    if not own:
        raise UsageError(f"{file} defines no motion to teach")
    return max(own)[1]


def _entry(values: dict[str, thresholds.Value], motion, backend: str, by: str):
    """The motion's entry: its taught values by key (`STATE`, `STATE.C_name`), in the
    order the motion has them."""
    return thresholds.MotionThresholds(
        robot=motion.robot, source_sha256=motion.source_sha256,
        taught=thresholds.Taught(by=by, backend=backend,
                                 at=datetime.now(timezone.utc).isoformat(timespec="seconds")),
        thresholds={key: values[key] for key in _keys(motion) if key in values})


def _keys(motion) -> dict[str, object]:
    """Every taught value of the motion by key, with the comparison that names it."""
    return {key: c for s in motion.states for key, c in s.taught().items()}


def _alone(state) -> bool:
    """A state that runs by itself while teaching (`teacher.alone`, from the IR)."""
    return state.go is not None or not state.taught()


def _known(path: Path, motion: str) -> dict[str, thresholds.Value]:
    try:
        entry = thresholds.entries(thresholds.read_file(path)).get(motion)
    except ValueError as err:
        raise UsageError(f"cannot use {display_name(path)}: {err}") from None
    return dict(entry.thresholds) if entry else {}


def default_out(motion_file: str, robot: str) -> Path:
    """Where taught thresholds go: beside the motion, or for the simulator in the `sim/`
    profile folder beside it, so that teaching in physics never replaces the robot's."""
    path = thresholds.default_path(motion_file)
    return path.parent / "sim" / path.name if robot == "sim" else path


def run(args) -> int:
    """Check the motion, find where to start, then teach it on the robot and save it."""
    from ..runtime.program import compile_motion
    from ..runtime.session import SessionError
    from ..runtime.teaching.teacher import Teacher
    from ..runtime.teaching.view import view_for

    config = input_path("--config", args.config)
    input_path("--script", args.script)
    moving.check_backend_args(args)
    if args.panel == "script" and not args.script:
        raise UsageError("--panel script needs --script FILE")
    what = _what_to_teach(args)
    if what is None:
        return EXIT_ERRORS
    program, motion, out, partial, replay, (session, first, only) = what
    robot = program.robots[motion.robot]
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    log = moving.open_log(args.log, Path("runs") / f"teach-{motion.name}-{stamp}.jsonl")
    bag = moving.ros2_bag(args, log)
    saved = _Saved(args, motion, partial, session)
    try:
        with moving.session_for(args, robot, config=config,
                                realtime=args.panel != "script") as robot_session:
            code = compile_motion(motion, robot, robot_session.backend.sensors.names, replay,
                                  untaught_ok=True)  # replay: the taught values known, by key
            view = view_for(code, motion, {n: v.value for n, v in session.items()})
            operator, closer = _operator(args, view, robot, robot_session)
            robot_session.on_exit(closer)
            header = _log_header(args, program, motion, code, robot_session)
            try:
                log.start(header)
            except OSError as err:
                raise SessionError(f"--log: {err}") from None
            robot_session.attach(log)
            shown = live.go_live(args, robot_session, header, operator)
            teacher = Teacher(robot_session.engine, code, operator, view,
                              on_taught=saved.on_taught)
            result = robot_session.drive(teacher.teach, first, only)
            summary = {"teaching": {
                "status": result.status, "duration_s": round(result.duration_s, 3),
                "ticks": result.ticks, "faults": result.faults,
                "taught": {key: t.value for key, t in result.taught.items()},
                "units": {key: saved.units[key] for key in result.taught},
                "exits": {key.partition(".")[0]: t.exit for key, t in result.taught.items()}}}
            log.close(summary)
            shown.finish(summary)
            status = _finish(result, motion, saved.values, saved.units, out, partial, log.path,
                           saved.final(out))
            moving.write_outputs("teach", args, log, bag, robot.angle_unit)  # after the file
            return status
    except SessionError as err:
        log.discard()
        raise UsageError(str(err)) from None
    except UsageError:
        log.discard()  # found before anything moved (the panel, the script)
        raise


def _what_to_teach(args):
    """(the program, the motion, the thresholds file, its `.partial`, the thresholds that
    replay the states before the first one to teach, `_where_to_start`), or None when the
    program has errors (they are printed)."""
    program = _load(args.file, None, args.param, with_thresholds=False)  # the motion itself
    if program is None:
        return None
    name = _motion_name(program, display_name(Path(args.file)), args.motion)
    out = Path(args.out) if args.out else default_out(program.motions[name].file, args.robot)
    partial = out.with_name(out.name + ".partial")
    try:  # a thresholds file that could not be written would lose what is taught
        check_output(args.out or out, "thresholds file")  # the text: a trailing / counts
        check_output(partial, "thresholds file")
    except OSError as err:
        raise UsageError(f"--out: {err}") from None
    replay: dict[str, float] = {}
    if _known(out, name):
        # what --out already holds for this motion, checked against it and in its units,
        # replays the states before the first one to teach
        checked = _load(args.file, str(out), args.param)
        if checked is None:
            return None
        replay = {key: c.threshold.value.value for key, c in
                  _keys(checked.motions[name]).items() if c.threshold.value is not None}
    motion = program.motions[name]
    start = _where_to_start(args, motion, out, partial, replay)
    return program, motion, out, partial, replay, start


def _load(file: str, thresholds_file: str | None, params: list[str],
          with_thresholds: bool = True):
    """The checked program (`--param`s given), or None when it has errors (printed)."""
    loader, program, diagnostics = options.load_program(file, thresholds_file, with_thresholds,
                                                        params=params)
    if program is None:
        print(render([d for d in diagnostics if d.severity == "error"], "full",
                     loader.sources, 1), file=sys.stderr)
    return program


class _Saved:
    """The states this session has taught: after every *next* all of them go to the
    `.partial` file (`on_taught`); `entry` is what the thresholds file gets."""

    def __init__(self, args, motion, partial: Path, session: dict[str, thresholds.Value]):
        self.motion, self.partial, self.backend = motion, partial, args.robot
        self.units = {key: c.sensor.unit for key, c in _keys(motion).items()}
        self.values = dict(session)
        self.by = {"script": f"script {args.script}", "web": "operator (web panel)",
                   "keys": "operator (keyboard)",
                   "zenoh": "operator (web panel over Zenoh)"}[args.panel]

    def on_taught(self, index, found) -> None:
        """*next* in state `index` taught `found` (by key): all of them saved at once."""
        for key, taught in found.items():
            self.values[key] = thresholds.Value(
                value=taught.value, unit=self.units[key], u=taught.u, tick=taught.tick,
                time_s=taught.time_s, sensors=taught.sensors)
        thresholds.write(self.partial, self.motion.name, self.entry())

    def entry(self) -> thresholds.MotionThresholds:
        return _entry(self.values, self.motion, self.backend, self.by)

    def final(self, out: Path) -> thresholds.MotionThresholds:
        """What the thresholds file gets when the session is complete: what it taught,
        over the values `out` holds (an exit not demonstrated keeps its values)."""
        try:
            before = _known(out, self.motion.name)
        except UsageError:
            before = {}  # unusable: the write says so
        return _entry({**before, **self.values}, self.motion, self.backend, self.by)


def _log_header(args, program, motion, code, robot_session) -> dict:
    """The teaching log's first line: what is taught, where, how."""
    return {"teach": motion.name, "plan": motion.name, "file": motion.file,
            "robot": motion.robot, "backend": args.robot, "panel": args.panel,
            "clock": "simulated" if robot_session.clock.simulated else "wall",
            "balance": not args.no_balance, "rates_hz": [code.rate_hz],
            "states": moving.states_of([(code, 1)], moving.units_of(program)),
            "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}


def _where_to_start(args, motion, out: Path, partial: Path, replay: dict[str, float]):
    """(the states already taught this session, the first state to teach, the only one or
    None) for `--resume`, `--state` or a new session; `replay` gains what resuming replays."""
    name, names = motion.name, [s.name for s in motion.states]
    for state in motion.states:
        if state.go is not None and state.taught():
            print(printable(f"note: `{state.name}` is a posture state: it runs by itself while "
                            f"teaching, so its taught values "
                            f"({', '.join(f'`{k}`' for k in state.taught())}) are not taught "
                            f"here; write them in the thresholds file"), file=sys.stderr)

    kept = _known(out, name)
    earlier = _known(partial, name) if partial.exists() else {}  # unreadable: refused now
    if earlier and not args.resume:
        print(f"note: {display_name(partial)} holds states of an earlier session of {name}; "
              f"starting over (--resume goes on from them), they are kept in a numbered "
              f"backup beside it when this session saves its first state", file=sys.stderr)
    if args.resume:
        if not partial.exists():
            raise UsageError(f"nothing to resume: no {display_name(partial)}")
        session = _known(partial, name)
        replay.update({n: v.value for n, v in session.items() if v.value is not None})
        # a state is taught once *next* has recorded any of its values (one exit's)
        first = next((i for i, s in enumerate(motion.states)
                      if not _alone(s) and not session.keys() & s.taught().keys()), None)
        if first is None:
            raise UsageError(f"{display_name(partial)} already holds every state; nothing to "
                             f"resume")
        only = None
    elif args.state:
        if args.state not in names:
            raise UsageError(f"no state `{args.state}` in `{name}` (states: {', '.join(names)})")
        state = motion.states[names.index(args.state)]
        if _alone(state):
            raise UsageError(f"state `{args.state}` has nothing to teach (a posture state, or "
                             f"every threshold fixed): it runs by itself")
        session = dict(kept)  # *next* replaces the values of the exit it demonstrates
        first = only = names.index(args.state)
    else:
        session, first, only = {}, 0, None
    for state in motion.states[:first]:
        # replayed by an exit whose taught values are all known (`Teacher`: the one taught)
        exits = [{c.threshold.key(state.name) for c in ir.comparisons(e.condition)
                  if c.threshold.kind == "taught"} for e in state.exits]
        if not _alone(state) and not any(keys and keys <= replay.keys() for keys in exits):
            raise UsageError(f"state `{state.name}` comes before `{names[first]}` and has no "
                             f"threshold to replay it with; teach the whole motion first")
    return session, first, only


def _finish(result, motion, values, units, out: Path, partial: Path, log_path: Path,
            entry) -> int:
    """Save what a session taught and say so: (exit status)."""
    name = motion.name
    if result.status == "complete":
        try:
            kept = thresholds.write(out, name, entry)
        except (OSError, ValueError) as err:  # ValueError: the file was changed meanwhile
            _unsaved(values, units, f"cannot write {display_name(out)}: {err}")
            return EXIT_ERRORS
        _forget(partial, name)
        states = len({t.key.partition(".")[0] for t in result.taught.values()})
        print(printable(f"taught {states} state{'s' if states != 1 else ''} of {name} in "
                        f"{result.duration_s:.1f} s -> {display_name(out)}"))
        if kept:
            print(printable(f"  the values it replaced are kept in {display_name(kept)}"))
        keys = _keys(motion)
        for key, t in result.taught.items():
            c = keys[key]
            state = next(s for s in motion.states if key in s.taught())
            which = f" (exit {t.exit + 1})" if len(state.exits) > 1 else ""
            print(printable(f"  {key}: {c.sensor.name} {c.op} {t.value:.4g} {units[key]}"
                            f"{which}"))
        print(printable(f"  log: {display_name(log_path)}"))
        taught = {key.partition(".")[0] for key in result.taught}
        again = [key for key in entry.thresholds if key not in values
                 and key.partition(".")[0] in taught]
        if again:
            print(printable(f"note: kept from {display_name(out)}: "
                            f"{', '.join(f'`{k}`' for k in again)} (their exit was not "
                            f"demonstrated this session)"), file=sys.stderr)
        missing = [key for key in keys if key not in entry.thresholds]
        if missing:
            print(printable(f"note: not taught: {', '.join(f'`{k}`' for k in missing)} (their "
                            f"exit was not demonstrated); `sw teach --state STATE` and choose "
                            f"it, or write them in {display_name(out)}"), file=sys.stderr)
        return EXIT_OK
    kept = f"; the states taught so far are in {display_name(partial)} " \
           f"(continue with --resume)" if partial.exists() else ""
    print(printable(f"teaching {result.status}: {display_name(out)} is unchanged{kept}"),
          file=sys.stderr)
    for fault in result.faults:
        print(printable(f"  {fault}"), file=sys.stderr)
    if any(fault.startswith("could not save") for fault in result.faults):
        _unsaved(values, units, "the states taught in this session were not all saved")
    return {"stopped": EXIT_OK, "e-stop": EXIT_INTERRUPTED}.get(result.status, EXIT_ERRORS)


def _forget(partial: Path, motion: str) -> None:
    """The session is complete: its states leave the `.partial` file; another motion's,
    taught into the same profile and not finished, stay."""
    try:
        others = {n: e for n, e in thresholds.entries(thresholds.read_file(partial)).items()
                  if n != motion}
    except (OSError, ValueError):
        return  # not ours to judge: leave it
    if others:
        write_atomic(partial, thresholds.dump(others))
    else:
        partial.unlink(missing_ok=True)


def _unsaved(values: dict, units: dict, why: str) -> None:
    """When a file cannot be written, what was taught is printed, never lost."""
    print(printable(f"sw teach: error: {why}; the values taught, to keep:"), file=sys.stderr)
    for name, value in values.items():
        print(f"  {name}: {{value: {value.value}, unit: {units.get(name, value.unit)}}}",
              file=sys.stderr)


def _operator(args, view, robot, session):
    """The operator input for --panel, and what to call when the session ends."""
    if args.panel == "script":
        from ..panel.script import ScriptError, ScriptOperator

        try:
            return ScriptOperator(Path(args.script), view, robot,
                                  {n: s.unit for n, s in robot.sensors.items()}), lambda: None
        except ScriptError as err:
            raise UsageError(str(err)) from None
    if args.panel == "zenoh":
        from ..panel.web import WebOperator

        return live.zenoh_operator(WebOperator(view), session, "index.html"), lambda: None
    if args.panel == "web":
        from ..panel.web import WebOperator, new_token, serve

        token = args.token if args.token is not None else new_token()
        operator = WebOperator(view)
        close = serve(operator, view, token, args.host, args.port, "teaching")
        return operator, close
    from ..panel.keys import KeysOperator

    try:
        operator = KeysOperator(view)
    except OSError as err:
        raise UsageError(str(err)) from None
    return operator, operator.close
