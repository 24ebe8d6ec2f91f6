"""Checks on sequences: their items, repeat counts, cycles and depth."""

from __future__ import annotations

from collections.abc import Mapping

from .. import nodes
from ..diagnostic import Diagnostic, Span, did_you_mean, make

MAX_SEQUENCE_DEPTH = 64
# A motion runs for seconds a loop: ten thousand loops are many hours.
MAX_REPEAT = 10_000
# A cycle longer than this is shown by its ends and its length.
_CHAIN_SHOWN = 16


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
