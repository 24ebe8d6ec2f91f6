"""Files -> checked `ir.Program`: reading, `use`, robots, sequences, thresholds.

`Loader` keeps every file it has read (so a file used by several others is
parsed once and its diagnostics reported once) and the sources of everything it
read (so diagnostics can show excerpts from `.sw` and thresholds files alike).
A `use`d file must be a `.sw` file by its real name (after symlinks), and a robot
description `.yaml`/`.yml` (`robot.load`): anything else is refused unread (SW006,
SW104), so not even the names it defines reach a hint, a list or the IR. The file
named on the command line, or a thresholds file, that is not ours by name
(`source.shows_content`: a thresholds file symlinked to a secret) is still read and
checked, but its diagnostics say only what they are about and where, never what it holds.

`Loader(rate_hz=...)` is `--rate`: every motion's rate, set before the checks, so
that SW204 and SW303 see it and every duration in the IR stays a duration.
`Loader(params=...)` is `--param`: the value of every motion's parameter of that name.
A sequence item that passes arguments (`paddle_left(knee = 55 deg) x2`) is a motion of its
own, lowered and checked with them: `NAME(P = Q, ...)` in `Program.motions`.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from . import check, ir, nodes, robot as robots, thresholds, units
from .diagnostic import Diagnostic, Span, did_you_mean, has_errors, hide_content, make
from .lower import Lowering
from .paths import display_name
from .robot import RobotDescription
from .source import MAX_PATH, NotARegularFile, Source, SourceError, read
from .syntax import parse

MAX_USE_DEPTH = 32
_REPEAT = re.compile(r"x[0-9]+")


@dataclass
class FileUnit:
    """One `.sw` file, parsed and lowered; sequences are resolved per program."""

    name: str  # as shown in diagnostics
    path: Path
    source: Source | None = None
    module: nodes.Module | None = None
    motions: dict[str, ir.Motion] = field(default_factory=dict)  # those without errors
    lowered: dict[str, ir.Motion] = field(default_factory=dict)  # all that have an IR
    state_names: dict[str, set[str]] = field(default_factory=dict)  # as written, per motion
    nodes_of: dict[str, nodes.Motion] = field(default_factory=dict)  # own motions, as written
    lowering: Lowering | None = None
    # motions its sequences give arguments: key `NAME(P = Q)` -> (the motion's name, the
    # file that defines it, the motion lowered with them, or None if that had errors)
    instances: dict[str, tuple[str, "FileUnit", ir.Motion | None]] = field(default_factory=dict)
    defined: dict[str, tuple[str, Span]] = field(default_factory=dict)  # name -> (kind, span)
    sequences: dict[str, ir.Sequence] = field(default_factory=dict)  # those without errors
    # every own sequence's sub-sequences, errors or not, for the cycle check
    nesting: dict[str, tuple[list[str], Span]] = field(default_factory=dict)
    robots: dict[str, RobotDescription] = field(default_factory=dict)
    uses: list["FileUnit"] = field(default_factory=list)
    scope: dict[str, tuple[str, "FileUnit"]] = field(default_factory=dict)  # name -> (kind, owner)
    diagnostics: list[Diagnostic] = field(default_factory=list)


class Loader:
    def __init__(self, rate_hz: float | None = None,
                 params: dict[str, tuple[float, str]] | None = None) -> None:
        """`rate_hz`: `--rate`, every motion's rate instead of its own (None: their own).
        `params`: `--param`, name -> (value, unit), for every motion with that parameter."""
        self.rate_hz = rate_hz
        self.params = params or {}
        self.units: dict[Path, FileUnit] = {}
        self.sources: dict[str, Source] = {}  # those whose content diagnostics may show
        self.hidden: set[str] = set()  # display names of files whose content is not shown
        self._loading: list[Path] = []

    # -- files -------------------------------------------------------------------

    def unit(self, path: Path, name: str | None = None) -> FileUnit:
        """The file at `path`, read and lowered once. OSError if it cannot be read."""
        key = path.resolve()
        if key in self.units:
            return self.units[key]
        unit = FileUnit(name or display_name(path), key)
        try:
            unit.source = read(path, unit.name)
        except SourceError as err:
            if not err.shown:
                self.hidden.add(unit.name)
            unit.diagnostics.append(make(err.code, err.message, unit.name,
                                         Span.point(err.line, err.column), err.help))
            self.units[key] = unit
            return unit
        if unit.source.shown:
            self.sources[unit.name] = unit.source
        else:
            self.hidden.add(unit.name)
        self.units[key] = unit
        self._loading.append(key)
        try:
            self._lower(unit)
        finally:
            self._loading.pop()
        return unit

    def _lower(self, unit: FileUnit) -> None:
        """Parse the file, then lower it in the order its names need: the files it uses and
        its groups, its motions, the scope they make, then its sequences (which name them)."""
        module, unit.diagnostics = parse(unit.source)
        unit.module = module
        if not module.items and not module.broken and not unit.diagnostics:
            unit.diagnostics.append(make(
                "SW005", "file defines no motion, sequence or group", unit.name,
                Span(1, 1, 1, 1), "a motion file holds `motion NAME ... end` blocks"))
            return
        for name, span in module.broken.items():
            unit.defined.setdefault(name, ("broken", span))
        groups = self._uses_and_groups(unit)
        self._motions(unit, groups)
        self._scope(unit)
        self._sequences(unit)
        check.check_nesting(_nesting_graph(unit), unit.nesting, unit.name, unit.diagnostics)

    def _uses_and_groups(self, unit: FileUnit) -> dict[str, nodes.GroupDecl]:
        """Load every file the unit uses; its group declarations by name (the first wins)."""
        groups: dict[str, nodes.GroupDecl] = {}
        for item in unit.module.items:
            if isinstance(item, nodes.Use):
                self._use(unit, item)
            elif isinstance(item, nodes.GroupDecl):
                if item.name.text in groups:
                    unit.diagnostics.append(make(
                        "SW109", f"group `{item.name.text}` is declared twice", unit.name,
                        item.name.span, f"the first is on line {groups[item.name.text].span.line}"))
                else:
                    groups[item.name.text] = item
        return groups

    def _use(self, unit: FileUnit, use: nodes.Use) -> None:
        if len(use.path.encode("utf-8", "surrogateescape")) > MAX_PATH:
            # before resolving it: that costs its length times its number of parts
            unit.diagnostics.append(make("SW006", f"`use` path is longer than {MAX_PATH:,} bytes",
                                         unit.name, use.path_span, "no file has such a path"))
            return
        target = (unit.path.parent / use.path)
        shown = os.path.normpath(os.path.join(os.path.dirname(unit.name), use.path))
        if target.resolve() in self._loading:
            unit.diagnostics.append(make("SW106", f"`use \"{use.path}\"` makes a cycle: the file "
                                         "is already being loaded", unit.name, use.path_span,
                                         "remove one of the `use` lines of the cycle"))
            return
        if len(self._loading) >= MAX_USE_DEPTH:
            unit.diagnostics.append(make("SW106", f"`use` chain deeper than {MAX_USE_DEPTH} files",
                                         unit.name, use.path_span))
            return
        if os.path.isfile(target) and not _is_motion_file(target):
            # refused unread: the names a file not ours defines must not reach a hint
            unit.diagnostics.append(make("SW006", f"`{shown}` is not a motion file: a used "
                                         "file must be a `.sw` motion file", unit.name,
                                         use.path_span, "`use` names a `.sw` file (judged "
                                         "after following symlinks)"))
            return
        try:
            used = self.unit(target, shown)
        except OSError as err:
            unit.diagnostics.append(make("SW006", f"cannot read `{shown}`: "
                                         f"{err.strerror or err}", unit.name, use.path_span,
                                         "`use` names a motion file (a regular `.sw` file)"
                                         if isinstance(err, NotARegularFile) else
                                         "paths in `use` are relative to this file"))
            return
        unit.uses.append(used)

    def _motions(self, unit: FileUnit, groups: dict[str, nodes.GroupDecl]) -> None:
        """Define every motion and sequence name, in file order (so that SW108 is on the
        later one), and lower and check each motion."""
        resolve = self._robot_resolver(unit)
        lowering = unit.lowering = Lowering(unit.name, thresholds.sha256(unit.source.text),
                                            groups, unit.diagnostics, self.rate_hz)
        for item in unit.module.items:
            if isinstance(item, (nodes.Motion, nodes.Sequence)):
                if not self._define(unit, item):
                    continue
            if isinstance(item, nodes.Motion):
                self._motion(unit, item, lowering, resolve)

    def _robot_resolver(self, unit: FileUnit):
        def resolve(name: str, is_path: bool) -> tuple[str, RobotDescription]:
            if not is_path:
                if name not in robots.BUILTIN:
                    raise LookupError(robots.BUILTIN)
                return name, robots.builtin(name)
            if len(name.encode("utf-8", "surrogateescape")) > MAX_PATH:
                raise OSError(f"the path is longer than {MAX_PATH:,} bytes")
            path = unit.path.parent / name
            return display_name(path), robots.load(path)
        return resolve

    def _define(self, unit: FileUnit, item: nodes.Motion | nodes.Sequence) -> bool:
        name = item.name.text
        kind = "motion" if isinstance(item, nodes.Motion) else "sequence"
        if _REPEAT.fullmatch(name):
            # in a sequence `a x2` would repeat `a`, never run `x2`
            unit.diagnostics.append(make("SW112", f"`{name}` cannot name a {kind}: in a sequence "
                                         "it reads as a repeat count", unit.name, item.name.span,
                                         f"choose another name, e.g. `{kind}_{name}`"))
        if name in unit.defined:
            first = unit.defined[name][1]
            unit.diagnostics.append(make("SW108", f"`{name}` is defined twice in this file",
                                         unit.name, item.name.span,
                                         f"the first is on line {first.line}"))
            return False
        unit.defined[name] = (kind, item.name.span)
        return True

    def _motion(self, unit: FileUnit, item: nodes.Motion, lowering: Lowering, resolve) -> None:
        unit.nodes_of[item.name.text] = item
        motion, ok = self._checked(unit, item, self._cli_args(unit, item), unit.diagnostics,
                                   resolve)
        if motion is None:
            return  # no robot: nothing to check it against
        unit.lowered[motion.name] = motion
        unit.state_names[motion.name] = {
            s.name.text for s in item.body if isinstance(s, nodes.StateStmt)}
        if ok:
            unit.motions[motion.name] = motion

    def _checked(self, unit: FileUnit, item: nodes.Motion, args: dict[str, float],
                 out: list[Diagnostic], resolve=None) -> tuple[ir.Motion | None, bool]:
        """A motion of `unit` lowered with `args` and checked into `out`: (its IR, whether
        it has no errors)."""
        lowering = unit.lowering
        saved, lowering.diagnostics = lowering.diagnostics, out
        before = len(out)
        try:
            motion, ok, key, robot = lowering.motion(item, resolve or
                                                     self._robot_resolver(unit), args)
        finally:
            lowering.diagnostics = saved
        if motion is None:
            return None, False
        unit.robots[key] = robot
        check.check_motion(motion, robot, out, self.rate_hz is not None and
                           motion.rate_hz == self.rate_hz)
        if ok:
            check.check_flow(motion, out)
        return motion, ok and not has_errors(out[before:])

    def _cli_args(self, unit: FileUnit, item: nodes.Motion) -> dict[str, float]:
        """`--param` values for the motion's parameters, in each default's unit; one in a
        unit the parameter cannot take is SW210, at the parameter."""
        args = {}
        for param in item.params:
            given = self.params.get(param.name.text)
            unit_text = param.default.unit.text if param.default.unit else None
            if given is None or unit_text not in units.UNITS:
                continue
            value, given_unit = given
            if not units.compatible(given_unit, unit_text):
                unit.diagnostics.append(make(
                    "SW210", f"--param {param.name.text}={units.format_value(value)}"
                    f"{given_unit}: parameter `{param.name.text}` of `{item.name.text}` is in "
                    f"`{unit_text}`", unit.name, param.span))
                continue
            args[param.name.text] = units.convert(value, given_unit, unit_text)
        return args
    def _scope(self, unit: FileUnit) -> None:
        """Names the file can refer to: its own, then those its `use`s bring in."""
        scope = {name: (kind, unit) for name, (kind, _) in unit.defined.items()}
        for used in unit.uses:
            for name, (kind, owner) in used.scope.items():
                if name in scope and scope[name][1] is not owner:
                    other = scope[name][1]
                    span = unit.defined[name][1] if other is unit else _use_span(unit, used)
                    unit.diagnostics.append(make(
                        "SW108", f"`{name}` is defined in both `{other.name}` and `{owner.name}`",
                        unit.name, span, "rename one of them"))
                    continue
                scope[name] = (kind, owner)
        unit.scope = scope

    def _sequences(self, unit: FileUnit) -> None:
        """Check and resolve the file's own sequences against its scope."""
        for item in unit.module.items:
            # a sequence defined twice (SW108) is resolved once, the first time
            if isinstance(item, nodes.Sequence) and \
                    unit.defined[item.name.text][1] is item.name.span:
                unit.nesting[item.name.text] = (
                    [i.name.text for i in item.items
                     if unit.scope.get(i.name.text, ("",))[0] == "sequence"], item.name.span)
                ok = check.check_sequence(item, unit.scope, unit.name, unit.diagnostics)
                keys = [self._instance(unit, i) for i in item.items]
                if ok and None not in keys:
                    unit.sequences[item.name.text] = _sequence(unit, item, keys)

    def _instance(self, unit: FileUnit, item: nodes.SeqItem) -> str | None:
        """The key in `Program.motions` or `.sequences` that a sequence item runs: its name,
        or for a motion given arguments `NAME(P = Q, ...)`, lowered and checked with them
        (SW123: unknown parameter; SW210: an argument's unit; SW505: the motion has errors
        with them). None after a diagnostic."""
        name = item.name.text
        if not item.args:
            return name
        kind, owner = unit.scope.get(name, ("", None))
        def error(code, message, span, help=None):
            unit.diagnostics.append(make(code, message, unit.name, span, help))
        if kind != "motion":
            if kind == "sequence":
                error("SW123", f"`{name}` is a sequence: it takes no arguments", item.args[0].span)
            return None  # unknown or broken: reported already
        node = owner.nodes_of.get(name)
        if node is None:
            return None  # its robot did not resolve: reported already
        declared = {p.name.text: p for p in node.params}
        args = {n: v for n, v in self._cli_args(owner, node).items()}
        given, ok = {}, True
        for arg in item.args:
            param = declared.get(arg.name.text)
            if param is None or arg.name.text in given:
                why = "is given twice" if param is not None else "is not a parameter of " \
                    f"`{name}`"
                error("SW123", f"`{arg.name.text}` {why}", arg.name.span,
                      None if param is not None else did_you_mean(arg.name.text, declared)
                      or (f"its parameters are {', '.join(f'`{p}`' for p in declared)}"
                          if declared else f"`{name}` has no parameters"))
                ok = False
                continue
            given[arg.name.text] = arg
            value = self._argument(unit, arg, param, name)
            if value is None:
                ok = False
            else:
                args[arg.name.text] = value
        if not ok or name not in owner.motions:
            return None  # the motion's own errors are reported where it is
        key = f"{name}(" + ", ".join(f"{a.name.text} = {nodes.value_text(a.value)}"
                                     for a in item.args) + ")"
        if key not in unit.instances:
            out: list[Diagnostic] = []
            motion, clean = self._checked(owner, node, args, out)
            errors = [d for d in out if d.severity == "error"]
            if errors:
                first = errors[0]
                where = f"line {first.span.line}" if first.filename == unit.name else \
                    f"`{first.filename}` line {first.span.line}"
                more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
                error("SW505", f"with {key.removeprefix(name)[1:-1]}, motion `{name}` has "
                      f"errors{more}; the first, on {where}: {first.message}", item.span)
            unit.instances[key] = (name, owner, motion if clean else None)
        return key if unit.instances[key][2] is not None else None

    def _argument(self, unit: FileUnit, arg: nodes.Arg, param: nodes.Param, motion: str
                  ) -> float | None:
        """An argument's value in its parameter's unit, or None after a diagnostic."""
        want = param.default.unit.text if param.default.unit else None
        if want not in units.UNITS:
            return None  # the declaration's error is reported
        if type(arg.value) is nodes.Ref:
            unit.diagnostics.append(make("SW123", f"`{arg.value.name.text}`: a sequence has no "
                                         "parameters to pass on", unit.name, arg.value.span,
                                         f"give a quantity: `{arg.name.text} = "
                                         f"{nodes.value_text(param.default)}`"))
            return None
        q = arg.value
        if q.unit is None or q.unit.text not in units.UNITS or \
                not units.compatible(q.unit.text, want):
            got = "has no unit" if q.unit is None else f"is in `{q.unit.text}`"
            unit.diagnostics.append(make("SW210", f"argument `{arg.name.text} = "
                                         f"{nodes.value_text(q)}` {got}, but parameter "
                                         f"`{arg.name.text}` of `{motion}` is in `{want}`",
                                         unit.name, q.span,
                                         f"write `{q.number.text} {want}`" if q.unit is None
                                         else None if q.unit.text in units.UNITS
                                         else did_you_mean(q.unit.text, units.UNITS)))
            return None
        return units.convert(q.number.value, q.unit.text, want)

    def sequences_in_scope(self, unit: FileUnit) -> dict[str, ir.Sequence]:
        return {name: owner.sequences[name] for name, (kind, owner) in unit.scope.items()
                if kind == "sequence" and name in owner.sequences}

    # -- programs ------------------------------------------------------------------

    def program(self, path: Path, thresholds_file: Path | None = None,
                missing_is_error: bool = False, with_thresholds: bool = True
                ) -> tuple[ir.Program | None, list[Diagnostic]]:
        """The checked program of one file, with thresholds applied, and every diagnostic.

        With `with_thresholds=False` no thresholds file is read: taught thresholds stay
        without a value (`sw teach`, which is about to teach them). OSError if `path`
        itself cannot be read (a directory, a pipe or a device included). The program is
        None if there are errors. Every motion has the loader's `rate_hz` if one was given.
        """
        unit = self.unit(path)
        out: list[Diagnostic] = []
        for u in _closure(unit):
            out.extend(u.diagnostics)
        files = _ThresholdsFiles(self, unit, thresholds_file, out)
        motions: dict[str, ir.Motion] = {}
        robots_used: dict[str, RobotDescription] = {}
        for name, (kind, owner) in unit.scope.items():
            if kind != "motion" or name not in owner.lowered:
                continue
            motion = owner.lowered[name]
            robot = owner.robots[motion.robot]
            if with_thresholds:
                # Motions with errors are matched against their thresholds too, so
                # that one run shows every problem; only clean ones enter the program.
                loaded, shown = files.of(name, owner)
                motion = thresholds.apply(motion, robot, loaded, shown, missing_is_error, out,
                                          owner.state_names[name])
            if name in owner.motions:
                motions[name], robots_used[motion.robot] = motion, robot
        for u in _closure(unit):
            for key, (name, owner, motion) in u.instances.items():
                if motion is not None and key not in motions:
                    robot = owner.robots[motion.robot]
                    if with_thresholds:
                        loaded, shown = files.of(name, owner)
                        motion = thresholds.apply(motion, robot, loaded, shown,
                                                  missing_is_error, out, owner.state_names[name])
                    motions[key], robots_used[motion.robot] = motion, robot
        hidden = self.hidden
        diagnostics = _dedupe([hide_content(d) if d.filename in hidden else d for d in out])
        if has_errors(diagnostics):
            return None, diagnostics
        program = ir.Program(file=unit.name, motions=motions,
                             sequences=self.sequences_in_scope(unit), robots=robots_used)
        return program, diagnostics


class _ThresholdsFiles:
    """Which thresholds file serves each motion of one program; each file is read once.

    `--thresholds FILE` serves the program file's own motions, and every used one it has
    an entry for; the others take `<stem>.thresholds.yaml` beside their own `.sw` file.
    A folder is a thresholds profile (`motions/sim/`): every motion takes its file from
    there, named as beside its own `.sw` file.
    """

    def __init__(self, loader: Loader, unit: FileUnit, given: Path | None,
                 out: list[Diagnostic]) -> None:
        self.loader, self.unit, self.out = loader, unit, out
        self.profile = given if given and given.is_dir() else None
        self.given = None if self.profile else given
        self.cache: dict[Path, thresholds.Loaded | None] = {}  # by resolved path
        # read up front, also when thresholds are not applied (`with_thresholds=False`)
        self.given_loaded = self.read(self.given) if self.given else None
        self.defaults: dict[str, Path] = {}  # a defining file -> its motions' thresholds file
        self.files: dict[Path, tuple] = {}  # a thresholds file -> (what it holds, its name)

    def of(self, name: str, owner: FileUnit) -> tuple[thresholds.Loaded | None, str]:
        """What the thresholds file of motion `name` (defined in `owner`) holds, and its name."""
        file = self._path(name, owner)
        if file not in self.files:  # resolving paths is slow; a file has many motions
            self.files[file] = (self.read(file), display_name(file))
        return self.files[file]

    def _path(self, name: str, owner: FileUnit) -> Path:
        given = self.given_loaded
        mentioned = given is not None and given.doc is not None and \
            given.doc.for_motion(name)[0] is not None
        if self.given and (owner is self.unit or mentioned):
            return self.given
        if owner.name not in self.defaults:
            beside = thresholds.default_path(owner.name)
            self.defaults[owner.name] = self.profile / beside.name if self.profile else beside
        return self.defaults[owner.name]

    def read(self, file: Path) -> thresholds.Loaded | None:
        """The file parsed, or None if there is none or it is unusable (after diagnostics)."""
        key = file.resolve()
        if key not in self.cache:
            self.cache[key] = None
            if file.exists():
                name = display_name(file)
                source = thresholds.read_source(file, name, self.out)
                if source is not None:
                    if source.shown:
                        self.loader.sources[name] = source
                    else:
                        self.loader.hidden.add(name)
                    self.cache[key] = thresholds.parse(source, self.out)
        return self.cache[key]


def _is_motion_file(path: Path) -> bool:
    """Whether `path`'s real name, after symlinks, is a `.sw` file's."""
    try:
        return os.path.realpath(path).endswith(".sw")
    except (OSError, ValueError):
        return False


def _closure(unit: FileUnit) -> list[FileUnit]:
    seen, order, stack = set(), [], [unit]
    while stack:
        u = stack.pop()
        if id(u) in seen:
            continue
        seen.add(id(u))
        order.append(u)
        stack.extend(reversed(u.uses))
    return order


def _sequence(unit: FileUnit, node: nodes.Sequence, keys: list[str]) -> ir.Sequence:
    """The IR of a sequence `check.check_sequence` passed: each item names one in scope
    (`keys`: what each runs, a motion given arguments by its own key)."""
    items = tuple(ir.SequenceItem(
        name=key, kind=unit.scope[item.name.text][0], repeat=item.repeat or 1,
        args=tuple(ir.Argument(name=a.name.text, value=ir.Quantity(
            value=a.value.number.value, unit=a.value.unit.text), span=ir.loc(a.span))
            for a in item.args), span=ir.loc(item.span))
        for item, key in zip(node.items, keys))
    return ir.Sequence(name=node.name.text, items=items, file=unit.name,
                       span=ir.loc(node.name.span))


def _nesting_graph(unit: FileUnit) -> dict[str, list[str]]:
    """Every sequence in the unit's scope -> the sequences it contains, as its file saw them."""
    return {name: owner.nesting[name][0] for name, (kind, owner) in unit.scope.items()
            if kind == "sequence" and name in owner.nesting}


def _use_span(unit: FileUnit, used: FileUnit) -> Span:
    for item in unit.module.items:
        if isinstance(item, nodes.Use) and (unit.path.parent / item.path).resolve() == used.path:
            return item.path_span
    return Span(1, 1, 1, 1)


def _dedupe(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return sorted(set(diagnostics), key=Diagnostic.sort_key)
