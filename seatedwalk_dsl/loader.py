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
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from . import check, ir, nodes, robot as robots, thresholds
from .diagnostic import Diagnostic, Span, did_you_mean, has_errors, hide_content, make
from .lower import Lowering
from .paths import display_name
from .robot import RobotDescription
from .source import MAX_PATH, NotARegularFile, Source, SourceError, read
from .syntax import parse

MAX_USE_DEPTH = 32
_REPEAT = re.compile(r"x[0-9]+")
MAX_SEQUENCE_DEPTH = 64
# A motion runs for seconds a loop: ten thousand loops are many hours.
MAX_REPEAT = 10_000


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
    defined: dict[str, tuple[str, Span]] = field(default_factory=dict)  # name -> (kind, span)
    sequences: dict[str, ir.Sequence] = field(default_factory=dict)  # those without errors
    # every own sequence's sub-sequences, errors or not, for the cycle check
    nesting: dict[str, tuple[list[str], Span]] = field(default_factory=dict)
    robots: dict[str, RobotDescription] = field(default_factory=dict)
    uses: list["FileUnit"] = field(default_factory=list)
    scope: dict[str, tuple[str, "FileUnit"]] = field(default_factory=dict)  # name -> (kind, owner)
    diagnostics: list[Diagnostic] = field(default_factory=list)


class Loader:
    def __init__(self, rate_hz: float | None = None) -> None:
        """`rate_hz`: `--rate`, every motion's rate instead of its own (None: their own)."""
        self.rate_hz = rate_hz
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
        module, unit.diagnostics = parse(unit.source)
        unit.module = module
        out = unit.diagnostics
        sha = thresholds.sha256(unit.source.text)
        if not module.items and not module.broken and not out:
            out.append(make("SW005", "file defines no motion, sequence or group", unit.name,
                            Span(1, 1, 1, 1), "a motion file holds `motion NAME ... end` blocks"))
            return
        for name, span in module.broken.items():
            unit.defined.setdefault(name, ("broken", span))

        groups: dict[str, nodes.GroupDecl] = {}
        for item in module.items:
            if isinstance(item, nodes.Use):
                self._use(unit, item)
            elif isinstance(item, nodes.GroupDecl):
                if item.name.text in groups:
                    out.append(make("SW109", f"group `{item.name.text}` is declared twice",
                                    unit.name, item.name.span,
                                    f"the first is on line {groups[item.name.text].span.line}"))
                else:
                    groups[item.name.text] = item

        resolve = self._robot_resolver(unit)
        lowering = Lowering(unit.name, sha, groups, out, self.rate_hz)
        for item in module.items:
            if isinstance(item, (nodes.Motion, nodes.Sequence)):
                if not self._define(unit, item):
                    continue
            if isinstance(item, nodes.Motion):
                motion, ok, key, robot = lowering.motion(item, resolve)
                if motion is not None:
                    unit.robots[key] = robot
                    unit.lowered[motion.name] = motion
                    unit.state_names[motion.name] = {
                        s.name.text for s in item.body if isinstance(s, nodes.StateStmt)}
                    before = len(out)
                    check.check_motion(motion, robot, out, self.rate_hz is not None and
                                       motion.rate_hz == self.rate_hz)
                    if ok and not has_errors(out[before:]):
                        unit.motions[motion.name] = motion
        self._scope(unit)
        for item in module.items:
            # a sequence defined twice (SW108) is resolved once, the first time
            if isinstance(item, nodes.Sequence) and \
                    unit.defined[item.name.text][1] is item.name.span:
                unit.nesting[item.name.text] = (
                    [i.name.text for i in item.items
                     if unit.scope.get(i.name.text, ("",))[0] == "sequence"], item.name.span)
                sequence = self._sequence(unit, item)
                if sequence is not None:
                    unit.sequences[sequence.name] = sequence
        self._check_cycles(unit)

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

    def _sequence(self, unit: FileUnit, node: nodes.Sequence) -> ir.Sequence | None:
        out = unit.diagnostics
        if not node.items:
            out.append(make("SW503", f"sequence `{node.name.text}` is empty", unit.name,
                            node.name.span, "list motions or sequences, e.g. `move_forward x2`"))
            return None
        items, ok = [], True
        for item in node.items:
            name = item.name.text
            if item.repeat is not None and item.repeat < 1:
                out.append(make("SW502", f"`{name}` repeats {item.repeat} times", unit.name,
                                item.repeat_span, "a repeat count is at least x1; remove the item "
                                "to skip it"))
                ok = False
            elif item.repeat is not None and item.repeat > MAX_REPEAT:
                written = item.repeat_text or f"x{item.repeat}"
                if len(written) > 16:
                    written = f"{written[:8]}… ({len(written) - 1:,} digits)"
                out.append(make("SW502", f"`{name}` repeats {written} times: more than "
                                f"x{MAX_REPEAT}", unit.name, item.repeat_span,
                                f"a repeat count is at most x{MAX_REPEAT}"))
                ok = False
            if name not in unit.scope:
                out.append(make("SW103", f"unknown motion or sequence `{name}`", unit.name,
                                item.name.span, did_you_mean(name, unit.scope)
                                or "define it here, or bring it in with `use \"FILE\"`"))
                ok = False
                continue
            kind = unit.scope[name][0]
            if kind == "broken":
                ok = False  # its syntax error is already reported
                continue
            items.append(ir.SequenceItem(name=name, kind=kind, repeat=item.repeat or 1,
                                         span=ir.loc(item.span)))
        if not ok:
            return None
        return ir.Sequence(name=node.name.text, items=tuple(items), file=unit.name,
                           span=ir.loc(node.name.span))

    def _check_cycles(self, unit: FileUnit) -> None:
        """Cycles and depth of the file's own sequences, in time linear in the nesting graph.

        Strongly connected components (Tarjan's, without recursion) find every sequence
        on a cycle (SW501); the others have a depth, computed once per sequence from its
        children's (SW504 above `MAX_SEQUENCE_DEPTH`). A cycle is reported where its
        sequences are defined; a sequence above one counts the cycle's members once.
        """
        graph = {name: owner.nesting[name][0] for name, (kind, owner) in unit.scope.items()
                 if kind == "sequence" and name in owner.nesting}
        component = _components(graph, list(unit.nesting))
        members: dict[int, list[str]] = {}
        for name, c in component.items():
            members.setdefault(c, []).append(name)
        cyclic = {c for c, names in members.items()
                  if len(names) > 1 or names[0] in graph.get(names[0], ())}
        # Tarjan numbers components sinks first: children are done before their parents
        depth: dict[str, int] = {}
        for c in sorted(members):
            for name in members[c]:
                depth[name] = 1 + max((depth.get(child, 1) for child in graph.get(name, ())
                                       if component.get(child) != c or c not in cyclic),
                                      default=0)
        walks: dict[int, tuple] = {}
        for start, (_, span) in unit.nesting.items():
            c = component[start]
            if c in cyclic:
                if c not in walks:
                    walks[c] = _cycle_trees(graph, component, c, members[c])
                chain = _cycle_chain(start, *walks[c])
                unit.diagnostics.append(make(
                    "SW501", f"sequence `{start}` contains itself: {chain}",
                    unit.name, span, "break the cycle"))
            elif depth[start] > MAX_SEQUENCE_DEPTH:
                unit.diagnostics.append(make(
                    "SW504", f"sequence `{start}` nests more than {MAX_SEQUENCE_DEPTH} "
                    "sequences deep", unit.name, span, "flatten the sequence"))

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
        units = _closure(unit)
        for u in units:
            out.extend(u.diagnostics)
        motions: dict[str, ir.Motion] = {}
        robots_used: dict[str, RobotDescription] = {}
        loaded_cache: dict[Path, thresholds.Loaded | None] = {}
        # A folder is a thresholds profile (`motions/sim/`): every motion takes its file
        # from there, named as beside its own `.sw` file.
        profile = thresholds_file if thresholds_file and thresholds_file.is_dir() else None
        if profile:
            thresholds_file = None
        given = self._thresholds(thresholds_file, loaded_cache, out) if thresholds_file else None
        defaults: dict[str, Path] = {}  # a defining file -> its motions' thresholds file
        files: dict[Path, tuple] = {}  # a thresholds file -> (what it holds, its display name)
        for name, (kind, owner) in unit.scope.items():
            if kind != "motion" or name not in owner.lowered:
                continue
            # Motions with errors are matched against their thresholds too, so
            # that one run shows every problem; only clean ones enter the program.
            motion = owner.lowered[name]
            robot = owner.robots[motion.robot]
            if not with_thresholds:
                if name in owner.motions:
                    motions[name], robots_used[motion.robot] = motion, robot
                continue
            # --thresholds serves the file's own motions, and every used one it has an entry for
            mentioned = given is not None and given.doc is not None and \
                given.doc.for_motion(name)[0] is not None
            if thresholds_file and (owner is unit or mentioned):
                file = thresholds_file
            else:
                if owner.name not in defaults:
                    beside = thresholds.default_path(owner.name)
                    defaults[owner.name] = profile / beside.name if profile else beside
                file = defaults[owner.name]
            if file not in files:  # resolving paths is slow; a file has many motions
                files[file] = (self._thresholds(file, loaded_cache, out), display_name(file))
            loaded, shown = files[file]
            applied = thresholds.apply(motion, robot, loaded, shown, missing_is_error, out,
                                       owner.state_names[name])
            if name in owner.motions:
                motions[name] = applied
                robots_used[motion.robot] = robot
        hidden = self.hidden
        diagnostics = _dedupe([hide_content(d) if d.filename in hidden else d for d in out])
        if has_errors(diagnostics):
            return None, diagnostics
        program = ir.Program(file=unit.name, motions=motions,
                             sequences=self.sequences_in_scope(unit), robots=robots_used)
        return program, diagnostics

    def _thresholds(self, file: Path, cache: dict, out: list[Diagnostic]):
        key = file.resolve()
        if key not in cache:
            cache[key] = None
            if file.exists():
                name = display_name(file)
                source = thresholds.read_source(file, name, out)
                if source is not None:
                    if source.shown:
                        self.sources[name] = source
                    else:
                        self.hidden.add(name)
                    cache[key] = thresholds.parse(source, out)
        return cache[key]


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


def _components(graph: dict[str, list[str]], roots: list[str]) -> dict[str, int]:
    """Tarjan's strongly connected components of what `roots` reach, without recursion.

    name -> component number; components are numbered sinks first (reverse topological
    order), so every child's component has a number no higher than its parent's.
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    component: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    count = 0
    for root in roots:
        if root in index:
            continue
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        work = [(root, 0)]
        while work:
            name, i = work[-1]
            children = graph.get(name, ())
            if i < len(children):
                work[-1] = (name, i + 1)
                child = children[i]
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, 0))
                elif child in on_stack:
                    low[name] = min(low[name], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[name])
            if low[name] == index[name]:
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component[member] = count
                    if member == name:
                        break
                count += 1
    return component


def _cycle_trees(graph: dict[str, list[str]], component: dict[str, int], c: int,
                 members: list[str]):
    """Shortest paths inside component `c`: from `root` to each member (parent pointers) and
    from each member to `root` (next pointers), with their lengths; breadth-first, linear."""
    root = members[0]
    parent, forward = {root: None}, {root: 0}
    queue = [root]
    for name in queue:
        for child in graph.get(name, ()):
            if component.get(child) == c and child not in forward:
                parent[child], forward[child] = name, forward[name] + 1
                queue.append(child)
    callers: dict[str, list[str]] = {}
    for name in members:
        for child in graph.get(name, ()):
            if component.get(child) == c:
                callers.setdefault(child, []).append(name)
    after, back = {root: None}, {root: 0}
    queue = [root]
    for name in queue:
        for caller in callers.get(name, ()):
            if caller not in back:
                after[caller], back[caller] = name, back[name] + 1
                queue.append(caller)
    first = next(k for k in graph[root] if component.get(k) == c)
    return root, first, parent, forward, after, back


# A cycle longer than this is shown by its ends and its length.
_CHAIN_SHOWN = 16


def _cycle_chain(start: str, root: str, first: str, parent: dict, forward: dict,
                 after: dict, back: dict) -> str:
    """`start -> ... -> start`: shortest paths to `root` and back, any loop in the walk cut
    out; a walk longer than `_CHAIN_SHOWN` is shown by its ends and its length."""
    if start == root:  # root, its first child in the cycle, and on back to root
        names, length = [root, first], 1 + back[first]
    else:  # to root, then root's tree path to start
        names, length = [start], back[start] + forward[start]
    limit = 5 if length > _CHAIN_SHOWN else length + 1
    while len(names) < limit and not (names[-1] == root and len(names) > 1):
        names.append(after[names[-1]])
    end = [start]
    while len(end) < (4 if length > _CHAIN_SHOWN else length + 1) and end[-1] != root:
        end.append(parent[end[-1]])
    end.reverse()
    if length > _CHAIN_SHOWN:
        return f"{' -> '.join(names)} -> ... -> {' -> '.join(end)} (a cycle of {length})"
    walk = names + end[1:] if start != root else names
    simple: list[str] = []
    for name in walk[:-1]:
        if name in simple:
            del simple[simple.index(name) + 1:]
        else:
            simple.append(name)
    return " -> ".join(simple + [start])


def _use_span(unit: FileUnit, used: FileUnit) -> Span:
    for item in unit.module.items:
        if isinstance(item, nodes.Use) and (unit.path.parent / item.path).resolve() == used.path:
            return item.path_span
    return Span(1, 1, 1, 1)


def _dedupe(diagnostics: list[Diagnostic]) -> list[Diagnostic]:
    return sorted(set(diagnostics), key=Diagnostic.sort_key)
