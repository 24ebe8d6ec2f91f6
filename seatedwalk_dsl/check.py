"""Checks on resolved motions (limits, speeds, reachability, the balancer), on control
rates, on sequences (their items, repeat counts, cycles, depth) and on a motion's entry
in a thresholds file (where it was taught, which states it has values for).

Each check appends coded diagnostics and carries on. Name and unit errors were
reported while lowering; `thresholds.apply` reports what it finds filling in values
(a value missing, its unit, its range). The sequence checks take what `loader`
resolved, since only it knows every file: the names in a file's scope and the
nesting of its sequences.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from . import ir, nodes
from .diagnostic import Diagnostic, Span, did_you_mean, make
from .robot import RobotDescription
from .units import format_value

if TYPE_CHECKING:  # for annotations only: `thresholds` imports this module
    from .thresholds import Loaded, MotionThresholds

MAX_SEQUENCE_DEPTH = 64
# A motion runs for seconds a loop: ten thousand loops are many hours.
MAX_REPEAT = 10_000
# A cycle longer than this is shown by its ends and its length.
_CHAIN_SHOWN = 16


# -- motions ---------------------------------------------------------------------------

def _range_text(lower: float, upper: float, unit: str) -> str:
    return f"[{format_value(lower)}, {format_value(upper)}] {unit}"


def check_motion(motion: ir.Motion, robot: RobotDescription, out: list[Diagnostic],
                 rate_flag: bool = False) -> None:
    """Append the motion's problems to `out`. `rate_flag`: its rate is `--rate`'s, and
    the messages the rate causes say so."""
    def report(code: str, message: str, where: ir.Loc, help: str | None = None) -> None:
        out.append(make(code, message, motion.file, ir.span_of(where), help))

    unit = robot.angle_unit
    for setting in motion.init:
        target = setting.target
        if not target.lower <= setting.value <= target.upper:
            report("SW301", f"`{target.name} = {format_value(setting.value)} {unit}` is outside "
                   f"the joint limits {_range_text(target.lower, target.upper, unit)}",
                   setting.span)

    for state in motion.states:
        _check_state(state, motion, robot, report, rate_flag)


def _check_state(state: ir.State, motion: ir.Motion, robot: RobotDescription, report,
                 rate_flag: bool) -> None:
    target, step, cond = state.target, state.step.value, state.primary
    unit = target.unit
    if target.lower > target.upper:
        report("SW109", f"the joints of group `{target.name}` have no common range",
               state.target_span)
    if step == 0:
        report("SW401", f"state `{state.name}` has a zero step: `u` never moves", state.step_span,
               "give `step` a non-zero value")
    speed = abs(step) * motion.rate_hz
    for member in target.members:
        joint = robot.joints[member.joint]
        if speed > joint.max_speed:
            at = "--rate " if rate_flag else ""
            report("SW303", f"step {format_value(step)} {unit} at "
                   f"{at}{format_value(motion.rate_hz)} "
                   f"Hz is {format_value(speed)} {unit}/s, above `{member.joint}`'s maximum speed "
                   f"{format_value(joint.max_speed)} {unit}/s", state.step_span,
                   f"use a smaller step or a lower {at.strip() or 'rate'}")
            break

    balancer = motion.balancer
    if balancer and any(m.joint == balancer.joint for m in target.members):
        report("SW601", f"state `{state.name}` drives `{balancer.joint}`, which the buttock "
               "balancer controls", state.target_span,
               "remove the `balance` line, or drive another joint in this state")

    sensor = cond.sensor
    threshold = cond.threshold
    if sensor.kind in ("joint", "group") and isinstance(threshold, ir.FixedThreshold):
        lower, upper = robot.u_range((m.joint, m.sign) for m in sensor.members)
        value = threshold.value.value
        if not lower <= value <= upper:
            report("SW302", f"threshold {format_value(value)} {unit} for `{sensor.name}` is "
                   f"outside its joint limits {_range_text(lower, upper, unit)}", cond.span,
                   "the commanded angle can never reach it")
    if sensor.kind in ("joint", "group") and step != 0:
        _check_direction(state, motion, report)


def _check_direction(state: ir.State, motion: ir.Motion, report) -> None:
    """Joint sensors read the commanded angle: only this state's target moves it."""
    cond = state.primary
    first = cond.sensor.members[0]  # a group reads as its first member
    moved = {m.joint: m.sign for m in state.target.members}
    if first.joint not in moved:
        if motion.balancer and first.joint == motion.balancer.joint:
            return  # the balancer moves it
        report("SW403", f"condition on `{cond.sensor.name}`, which state `{state.name}` does "
               f"not move: it is true on entry or never", cond.span,
               f"step `{cond.sensor.name}` itself, or use a sensor that `{state.target.name}` "
               "changes")
        return
    rate = first.sign * moved[first.joint] * state.step.value  # sensor change per tick
    away = (cond.op == "<=" and rate > 0) or (cond.op == ">=" and rate < 0)
    if away:
        direction = "rises" if rate > 0 else "falls"
        report("SW402", f"`{cond.sensor.name}` {direction} with every step of "
               f"`{state.target.name}` ({state.step.value:+g} {state.step.unit}), so "
               f"`{cond.sensor.name} {cond.op} ...` can only hold on entry", cond.span,
               f"flip the sign of the step, or the condition to "
               f"`{'>=' if cond.op == '<=' else '<='}`")


# -- sequences -------------------------------------------------------------------------

def check_sequence(node: nodes.Sequence, scope: Mapping[str, tuple], filename: str,
                   out: list[Diagnostic]) -> bool:
    """Append the problems of a sequence's items to `out`; whether it has none.

    `scope`: name -> (kind, ...) of every motion and sequence the file can name. An
    item naming a `broken` one fails without a word: its syntax error is reported.
    """
    if not node.items:
        out.append(make("SW503", f"sequence `{node.name.text}` is empty", filename,
                        node.name.span, "list motions or sequences, e.g. `move_forward x2`"))
        return False
    ok = True
    for item in node.items:
        name = item.name.text
        if not _check_repeat(item, filename, out):
            ok = False
        if name not in scope:
            out.append(make("SW103", f"unknown motion or sequence `{name}`", filename,
                            item.name.span, did_you_mean(name, scope)
                            or "define it here, or bring it in with `use \"FILE\"`"))
            ok = False
        elif scope[name][0] == "broken":
            ok = False
    return ok


def _check_repeat(item: nodes.SeqItem, filename: str, out: list[Diagnostic]) -> bool:
    """An item's repeat count, if it has one, is from x1 to `MAX_REPEAT` (SW502)."""
    name = item.name.text
    if item.repeat is not None and item.repeat < 1:
        out.append(make("SW502", f"`{name}` repeats {item.repeat} times", filename,
                        item.repeat_span, "a repeat count is at least x1; remove the item "
                        "to skip it"))
        return False
    if item.repeat is not None and item.repeat > MAX_REPEAT:
        written = item.repeat_text or f"x{item.repeat}"
        if len(written) > 16:  # `x` and a million digits is not shown whole
            written = f"{written[:8]}… ({len(written) - 1:,} digits)"
        out.append(make("SW502", f"`{name}` repeats {written} times: more than "
                        f"x{MAX_REPEAT}", filename, item.repeat_span,
                        f"a repeat count is at most x{MAX_REPEAT}"))
        return False
    return True


def check_nesting(graph: dict[str, list[str]], own: dict[str, tuple[list[str], Span]],
                  filename: str, out: list[Diagnostic]) -> None:
    """Cycles and depth of a file's own sequences, in time linear in the nesting graph.

    `graph`: every sequence in the file's scope -> the sequences it contains; `own`: the
    file's own sequences -> (their sub-sequences, where they are defined). Strongly
    connected components (Tarjan's, without recursion) find every sequence on a cycle
    (SW501); the others have a depth, computed once per sequence from its children's
    (SW504 above `MAX_SEQUENCE_DEPTH`). A cycle is reported where its sequences are
    defined; a sequence above one counts the cycle's members once.
    """
    component = _components(graph, list(own))
    members: dict[int, list[str]] = {}
    for name, c in component.items():
        members.setdefault(c, []).append(name)
    cyclic = {c for c, names in members.items()
              if len(names) > 1 or names[0] in graph.get(names[0], ())}
    depth = _depths(graph, component, members, cyclic)
    walks: dict[int, tuple] = {}  # a cycle's shortest paths, found once for all its members
    for start, (_, span) in own.items():
        c = component[start]
        if c in cyclic:
            if c not in walks:
                walks[c] = _cycle_trees(graph, component, c, members[c])
            chain = _cycle_chain(start, *walks[c])
            out.append(make("SW501", f"sequence `{start}` contains itself: {chain}",
                            filename, span, "break the cycle"))
        elif depth[start] > MAX_SEQUENCE_DEPTH:
            out.append(make("SW504", f"sequence `{start}` nests more than {MAX_SEQUENCE_DEPTH} "
                            "sequences deep", filename, span, "flatten the sequence"))


def _depths(graph: dict[str, list[str]], component: dict[str, int],
            members: dict[int, list[str]], cyclic: set[int]) -> dict[str, int]:
    """How many sequences deep each one nests; a cycle's members count once."""
    # Tarjan numbers components sinks first: children are done before their parents
    depth: dict[str, int] = {}
    for c in sorted(members):
        for name in members[c]:
            depth[name] = 1 + max((depth.get(child, 1) for child in graph.get(name, ())
                                   if component.get(child) != c or c not in cyclic),
                                  default=0)
    return depth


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


# -- thresholds ------------------------------------------------------------------------

def check_thresholds_entry(motion: ir.Motion, entry: MotionThresholds, loaded: Loaded,
                           base: tuple, filename: str, declared: set[str] | None,
                           out: list[Diagnostic]) -> None:
    """A motion's entry in a thresholds file (`base`: its path in the YAML document): where
    it was taught (SW706, SW704), and values for states the motion does not have (SW703)
    or does not teach (SW707). `declared` names every state of the source."""
    if entry.robot is not None and entry.robot != motion.robot and \
            Path(entry.robot).name != Path(motion.robot).name:
        out.append(make("SW706", f"thresholds were taught on robot `{entry.robot}`, the motion "
                        f"runs on `{motion.robot}`", filename,
                        loaded.span(*base, "robot", value=True)))
    if entry.source_sha256 is not None and entry.source_sha256 != motion.source_sha256:
        out.append(make("SW704", f"thresholds were taught from another version of "
                        f"`{motion.file}` (sha256 differs)", filename,
                        loaded.span(*base, "source_sha256", value=True),
                        "re-teach the states you changed, or update `source_sha256` if the "
                        "change does not affect them"))
    by_name = {s.name: s for s in motion.states}
    for name in entry.thresholds:
        if name not in by_name and declared is not None and name in declared:
            continue  # the state has errors of its own
        if name not in by_name:
            out.append(make("SW703", f"motion `{motion.name}` has no state `{name}`", filename,
                            loaded.span(*base, "thresholds", name), "remove the entry"))
        elif by_name[name].primary.threshold.kind == "fixed":
            out.append(make("SW707", f"state `{name}` has a fixed threshold; this value is "
                            "ignored", filename, loaded.span(*base, "thresholds", name)))
