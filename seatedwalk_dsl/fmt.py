"""The canonical form of a `.sw` file (`sw fmt`).

Works on the syntax tree, so it needs no robot and changes no value: numbers are
printed as written, only spacing, indentation, line breaks and the alignment of
state names change. Comments are kept: a comment after code on a statement's
last line stays there, every other comment goes on its own line before the next
statement (indented like it). One blank line is kept where the source had one
or more; blocks are separated by one.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import nodes
from .source import Source

INDENT = "    "


@dataclass
class _Line:
    """One output line-to-be and where it came from."""

    text: str
    first: int  # first source line it stands for
    last: int  # last source line (trailing comments attach here)
    indent: str  # indentation of comments placed before it
    block_start: bool = False  # a top-level item: forced blank line before it
    opens: bool = False  # a block header: no blank line directly after it
    closes: bool = False  # `end`: no blank line directly before it
    tight: bool = False  # a state's exit clause: no blank line before it or its comments
    shares_last: bool = False  # the next line starts on `last`: a comment there is the next's


_q = nodes.value_text  # a quantity or a parameter, as written


def _stmt(stmt: nodes.MotionStmt, name_width: int) -> str:
    if isinstance(stmt, nodes.RobotStmt):
        return f'robot "{stmt.name.text}"' if stmt.is_path else f"robot {stmt.name.text}"
    if isinstance(stmt, nodes.RateStmt):
        return f"rate {_q(stmt.rate)}"
    if isinstance(stmt, nodes.BalanceStmt):
        gains = "".join(f" {g.name.text} {g.value.text}" for g in stmt.gains)
        return f"balance {stmt.kind.text}{gains}"
    if isinstance(stmt, nodes.InitStmt):
        return "init " + ", ".join(f"{a.target.text} = {_q(a.value)}" for a in stmt.assignments)
    if isinstance(stmt, nodes.OnStmt):
        return f"on {_exit(stmt)} -> {stmt.goto.text}"
    if isinstance(stmt, nodes.SensorStmt):
        return f"sensor {stmt.name.text} = {nodes.reading_text(stmt.expr)}"
    clauses = " ".join(text if goto is None else f"{text} -> {goto.text}"
                       for text, goto, _ in _clauses(stmt))
    return _header(stmt, name_width) + (" " + clauses if clauses else "")


def _header(stmt: nodes.StateStmt, name_width: int) -> str:
    label = f"{stmt.name.text}:".ljust(name_width)
    if stmt.go is not None:
        go = stmt.go
        posture = ", ".join(f"{a.target.text} = {_q(a.value)}" for a in go.assignments)
        duration = f" in {_q(go.duration)}" if go.duration is not None else ""
        goto = f" -> {go.goto.text}" if go.goto is not None else ""
        return f"state {label} go {posture}{duration}{goto}"
    drives = ", ".join(f"{d.target.text} := u step {_q(d.step)}" for d in stmt.drives)
    return f"state {label} {drives}"


def _one_line(stmt: nodes.StateStmt) -> bool:
    """Part one's form: at most one `until`, nothing else leads elsewhere, no `at limit`
    (a posture state's own `->` is part of its `go`)."""
    return (len(stmt.exits) <= 1 and all(e.goto is None for e in stmt.exits)
            and stmt.at_limit is None and (stmt.within is None or stmt.within.goto is None))


_Clause = tuple[str, nodes.Name | None, nodes.Until | nodes.Within | nodes.AtLimit]


def _clauses(stmt: nodes.StateStmt) -> list[_Clause]:
    """A state's exit clauses in the canonical order: each up to its `->`, its target, and
    its node."""
    clauses = [(f"until {_exit(e)}", e.goto, e) for e in stmt.exits]
    if stmt.within is not None:
        clauses.append((f"within {_q(stmt.within.duration)}", stmt.within.goto, stmt.within))
    if stmt.at_limit is not None:
        clauses.append(("at limit", stmt.at_limit.goto, stmt.at_limit))
    return clauses


def _exit(node: nodes.Until | nodes.OnStmt) -> str:
    dwell = f" for {_q(node.dwell)}" if node.dwell is not None else ""
    return _cond(node.condition) + dwell


def _cond(cond: nodes.Condition, parent: str | None = None) -> str:
    """With the fewest parentheses: only an `or` inside an `and` needs them."""
    if isinstance(cond, nodes.Comparison):
        return (f"{nodes.reading_text(cond.sensor)} {cond.op.text} "
                f"{nodes.threshold_text(cond.threshold)}")
    text = f" {cond.op} ".join(_cond(part, cond.op) for part in cond.parts)
    return f"({text})" if parent == "and" and cond.op == "or" else text


def _state_lines(stmt: nodes.StateStmt, name_width: int) -> list[_Line]:
    """A state on several lines: its header, then each clause, the `->`s aligned."""
    span, indent = stmt.span, INDENT * 2
    lines = [_Line(INDENT + _header(stmt, name_width), span.line, stmt.head_end.end_line,
                   INDENT)]
    clauses = _clauses(stmt)
    width = max((len(text) for text, goto, _ in clauses if goto is not None), default=0)
    for text, goto, node in clauses:
        if goto is not None:
            text = f"{text.ljust(width)} -> {goto.text}"
        lines.append(_Line(indent + text, node.span.line, node.span.end_line, indent,
                           tight=True))
    for line, after in zip(lines, lines[1:]):
        line.shares_last = after.first == line.last
    return lines


def _item_lines(item: nodes.Item) -> list[_Line]:
    span = item.span
    if isinstance(item, nodes.Use):
        return [_Line(f'use "{item.path}"', span.line, span.end_line, "", block_start=True)]
    if isinstance(item, nodes.GroupDecl):
        members = ", ".join(("-" if m.mirrored else "") + m.name.text for m in item.members)
        return [_Line(f"group {item.name.text} = {members}", span.line, span.end_line, "",
                      block_start=True)]
    name = item.name
    keyword = "motion" if isinstance(item, nodes.Motion) else "sequence"
    params = ""
    if isinstance(item, nodes.Motion) and item.params:
        params = "(" + ", ".join(f"{p.name.text} = {_q(p.default)}" for p in item.params) + ")"
    head_end = item.params[-1].span.end_line if params else name.span.end_line
    lines = [_Line(f"{keyword} {name.text}{params}", span.line, head_end, "",
                   block_start=True, opens=True)]
    if isinstance(item, nodes.Motion):
        width = max((len(s.name.text) + 1 for s in item.body if isinstance(s, nodes.StateStmt)),
                    default=0)
        for stmt in item.body:
            if isinstance(stmt, nodes.StateStmt) and not _one_line(stmt):
                lines += _state_lines(stmt, width)
                continue
            lines.append(_Line(INDENT + _stmt(stmt, width), stmt.span.line, stmt.span.end_line,
                               INDENT))
    else:
        for seq_item in item.items:
            repeat = f" {seq_item.repeat_text}" if seq_item.repeat is not None else ""
            args = "" if not seq_item.args else "(" + ", ".join(
                f"{a.name.text} = {_q(a.value)}" for a in seq_item.args) + ")"
            lines.append(_Line(f"{INDENT}{seq_item.name.text}{args}{repeat}", seq_item.span.line,
                               seq_item.span.end_line, INDENT))
    lines.append(_Line("end", span.end_line, span.end_line, INDENT, closes=True))
    return lines


def format_module(module: nodes.Module, source: Source) -> str:
    """The canonical text of a module that parsed without errors."""
    lines = [line for item in module.items for line in _item_lines(item)]
    comments = sorted(module.comments, key=lambda c: (c.line, c.column))
    out: list[str] = []
    ci = 0
    prev: _Line | None = None
    trailing: dict[int, tuple[int, str]] = {}  # output line -> (code width, comment)

    def blank_before(line_no: int) -> bool:
        return line_no > 1 and not source.line(line_no - 1).strip()

    def emit(text: str, line_no: int, block_start: bool, blank_ok: bool = True) -> None:
        if out and out[-1] != "" and blank_ok:
            after_header = prev is not None and prev.opens and not block_start
            if (block_start and prev is not None and not _same_kind(prev, text)) or (
                    not after_header and blank_before(line_no)):
                out.append("")
        out.append(text)

    for line in lines:
        # comments before this line, or inside it but not at its end
        leading = []
        while ci < len(comments) and (comments[ci].line < line.first or (
                comments[ci].line < line.last)):
            leading.append(comments[ci])
            ci += 1
        first_of_item = True
        inside = False  # a comment from within a multi-line statement, moved above it
        for comment in leading:
            was_inside, inside = inside, comment.line >= line.first
            # the statement's own blank line goes before the comments moved above it
            anchor = line.first if inside else comment.line
            emit(line.indent + comment.text.rstrip(), anchor,
                 line.block_start and first_of_item, not (was_inside or line.tight))
            first_of_item = False
            prev = _Line("", comment.line, comment.line, line.indent)
        comment = None
        if ci < len(comments) and comments[ci].line == line.last and not line.shares_last:
            comment = comments[ci].text.rstrip()
            ci += 1
        emit(line.text, line.first, line.block_start and first_of_item,
             not (line.closes or inside or line.tight))
        if comment is not None:
            trailing[len(out) - 1] = (len(line.text), comment)
        prev = line
    for comment in comments[ci:]:
        emit(comment.text.rstrip(), comment.line, False)
    _align(out, trailing)
    return "\n".join(out) + "\n" if out else ""


def _align(out: list[str], trailing: dict[int, tuple[int, str]]) -> None:
    """Trailing comments of consecutive lines start in one column (as gofmt does)."""
    run: list[int] = []
    for index in sorted(trailing) + [-1]:
        if run and index != run[-1] + 1:
            column = max(trailing[i][0] for i in run) + 2
            for i in run:
                out[i] = out[i].ljust(column) + trailing[i][1]
            run = []
        run.append(index)


def _same_kind(prev: _Line, text: str) -> bool:
    """Consecutive `use` lines, or `group` lines, stay together."""
    for keyword in ("use ", "group "):
        if prev.text.startswith(keyword) and text.startswith(keyword):
            return True
    return False
