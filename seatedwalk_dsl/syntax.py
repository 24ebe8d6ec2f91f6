"""Source text -> syntax tree (`nodes.Module`), with syntax errors as diagnostics.

The grammar lives in `grammars/sw.lark`. Parsing is LALR; on an error the file is
re-parsed block by block (a block starts at a line that begins with `motion`,
`sequence`, `group` or `use`), and a broken motion statement by statement, so
that one typo does not hide the errors after it.
"""

from __future__ import annotations

import re
from functools import lru_cache

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import PatternStr

from . import nodes
from .diagnostic import Diagnostic, Span, make
from .source import Source

_BLOCK_START = re.compile(r"^[ \t]*(motion|sequence|group|use)(?![A-Za-z0-9_-])", re.M)
_STMT_START = re.compile(r"^[ \t]*(robot|rate|balance|init|state|end)(?![A-Za-z0-9_-])", re.M)

# How the grammar's named terminals read in "expected ..." messages.
_TERMINAL_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "STRING": 'a quoted path ("...")',
    "OP": "`<=` or `>=`",
    "REPEAT": "a repeat count (`x2`)",
    "MINUS": "`-`",
    "$END": "end of file",
}


class _CommentSink:
    """Collects comments the lexer skips; `fmt` puts them back."""

    def __init__(self) -> None:
        self.comments: list[Token] = []

    def __call__(self, token: Token) -> Token:
        self.comments.append(token)
        return token


_sink = _CommentSink()


@lru_cache(maxsize=1)
def parser() -> Lark:
    return Lark.open_from_package(
        "seatedwalk_dsl.grammars", "sw.lark",
        parser="lalr", propagate_positions=True, maybe_placeholders=False,
        start=["start", "motion_stmt"], lexer_callbacks={"COMMENT": _sink},
    )


def _span(meta, line_offset: int) -> Span:
    return Span(meta.line + line_offset, meta.column, meta.end_line + line_offset, meta.end_column)


class _Build(Transformer):
    """lark tree -> `nodes`; `line_offset` places a block parsed on its own."""

    def __init__(self, line_offset: int = 0):
        super().__init__()
        self.off = line_offset

    def _tok(self, token: Token) -> Span:
        off = self.off
        return Span(token.line + off, token.column, token.end_line + off, token.end_column)

    def _name(self, token: Token) -> nodes.Name:
        return nodes.Name(str(token), self._tok(token))

    def NUMBER(self, token: Token) -> nodes.Number:  # noqa: N802 (lark's naming)
        return nodes.Number(str(token), float(token), self._tok(token))

    @v_args(meta=True)
    def start(self, meta, children):
        return children

    @v_args(meta=True)
    def use_decl(self, meta, children):
        (path,) = children
        return nodes.Use(str(path)[1:-1], self._tok(path), _span(meta, self.off))

    @v_args(meta=True)
    def group_decl(self, meta, children):
        name, *members = children
        return nodes.GroupDecl(self._name(name), members, _span(meta, self.off))

    @v_args(meta=True)
    def member(self, meta, children):
        return nodes.Member(self._name(children[-1]), len(children) == 2, _span(meta, self.off))

    @v_args(meta=True)
    def motion(self, meta, children):
        name, *body = children
        return nodes.Motion(self._name(name), body, _span(meta, self.off))

    @v_args(meta=True)
    def robot_stmt(self, meta, children):
        (token,) = children
        is_path = token.type == "STRING"
        name = nodes.Name(str(token)[1:-1] if is_path else str(token), self._tok(token))
        return nodes.RobotStmt(name, is_path, _span(meta, self.off))

    @v_args(meta=True)
    def rate_stmt(self, meta, children):
        return nodes.RateStmt(children[0], _span(meta, self.off))

    @v_args(meta=True)
    def balance_stmt(self, meta, children):
        kind, *gains = children
        return nodes.BalanceStmt(self._name(kind), gains, _span(meta, self.off))

    @v_args(meta=True)
    def gain(self, meta, children):
        name, value = children
        return nodes.Gain(self._name(name), value)

    @v_args(meta=True)
    def init_stmt(self, meta, children):
        return nodes.InitStmt(children, _span(meta, self.off))

    @v_args(meta=True)
    def assignment(self, meta, children):
        target, value = children
        return nodes.Assignment(self._name(target), value, _span(meta, self.off))

    @v_args(meta=True)
    def state_stmt(self, meta, children):
        name, target, step, sensor, op, threshold, *rest = children
        quantity, threshold_span = threshold
        return nodes.StateStmt(
            self._name(name), self._name(target), step, self._name(sensor), self._name(op),
            quantity, threshold_span, rest[0] if rest else None, _span(meta, self.off))

    @v_args(meta=True)
    def within(self, meta, children):
        return children[0]

    @v_args(meta=True)
    def taught(self, meta, children):
        return None, _span(meta, self.off)

    @v_args(meta=True)
    def fixed(self, meta, children):
        return children[0], children[0].span

    @v_args(meta=True)
    def quantity(self, meta, children):
        number = children[0]
        unit = self._name(children[1]) if len(children) == 2 else None
        return nodes.Quantity(number, unit, _span(meta, self.off))

    @v_args(meta=True)
    def sequence(self, meta, children):
        name, *items = children
        return nodes.Sequence(self._name(name), items, _span(meta, self.off))

    @v_args(meta=True)
    def seq_item(self, meta, children):
        name = self._name(children[0])
        if len(children) == 2:
            repeat = children[1]
            return nodes.SeqItem(name, int(str(repeat)[1:]), self._tok(repeat), _span(meta, self.off))
        return nodes.SeqItem(name, None, None, _span(meta, self.off))


def _describe(terminal: str) -> str:
    if terminal in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[terminal]
    try:
        pattern = parser().get_terminal(terminal).pattern
    except KeyError:
        return terminal
    return f"`{pattern.value}`" if isinstance(pattern, PatternStr) else terminal


def _expected(allowed) -> str:
    words = sorted({_describe(t) for t in allowed})
    if len(words) == 1:
        return words[0]
    if len(words) > 6:
        return "one of " + ", ".join(words[:6]) + ", ..."
    return "one of " + ", ".join(words)


def _syntax_error(err: UnexpectedInput, source: Source, chunk: tuple[int, int], off: int,
                  block: str | None) -> Diagnostic:
    """A lark error inside the text slice `chunk` (char offsets) as a diagnostic."""
    if isinstance(err, UnexpectedToken) and err.token.type == "$END":
        if chunk[1] < len(source.text):  # the next block begins here
            line, column = source.position(chunk[1])
            nxt = source.text[chunk[1]:chunk[1] + 40].split()[0]
            span = Span(line, column, line, column + len(nxt))
            message = f"unexpected `{nxt}`; expected {_expected(err.expected)}"
        else:  # zero-width, just after the last thing written
            end = chunk[0] + len(source.text[chunk[0]:chunk[1]].rstrip())
            line, column = source.position(end)
            span = Span(line, column, line, column)
            message = f"unexpected end of file; expected {_expected(err.expected)}"
        hint = f"close `{block}` with `end`" if block and "`end`" in message else None
        return make("SW001", message, source.name, span, hint)
    line, column = err.line + off, err.column
    if isinstance(err, UnexpectedToken):
        token = err.token
        span = Span(line, column, token.end_line + off, token.end_column)
        shown = str(token).replace("\n", "\\n")
        message = f"unexpected `{shown}`; expected {_expected(err.expected)}"
        hint = None
        if ":=" in message and str(token) in (":", "=", "=="):
            hint = "a state's control is written `TARGET := u`"
        elif token.type == "NAME" and "a number" in message:
            hint = "quantities are a number and a unit, e.g. `-2 deg`"
        return make("SW001", message, source.name, span, hint)
    assert isinstance(err, UnexpectedCharacters)
    char = source.text[err.pos_in_stream] if err.pos_in_stream < len(source.text) else ""
    shown = repr(char)[1:-1] if not char.isprintable() else char
    message = f"unexpected character `{shown}`"
    if err.allowed:
        message += f"; expected {_expected(err.allowed)}"
    return make("SW001", message, source.name, Span.point(line, column))


def _chunks(text: str, pattern: re.Pattern, start: int, end: int) -> list[tuple[int, int]]:
    starts = [m.start() for m in pattern.finditer(text, start, end)]
    if not starts or starts[0] != start:
        starts.insert(0, start)
    return list(zip(starts, starts[1:] + [end]))


def _parse_chunk(text: str, chunk: tuple[int, int], off: int, start: str = "start"):
    tree = parser().parse(text[chunk[0]:chunk[1]], start=start)
    return _Build(off).transform(tree)


def _block_name(text: str) -> str | None:
    words = text.split(None, 2)
    return words[1] if len(words) > 1 and words[0] in ("motion", "sequence") else None


def _recover(source: Source, module: nodes.Module, diagnostics: list[Diagnostic]) -> None:
    """Parse block by block; inside a broken motion, statement by statement."""
    text = source.text
    for chunk in _chunks(text, _BLOCK_START, 0, len(text)):
        off = source.position(chunk[0])[0] - 1
        try:
            module.items.extend(_parse_chunk(text, chunk, off))
            continue
        except UnexpectedInput as err:
            block = _block_name(text[chunk[0]:chunk[1]])
            first = _syntax_error(err, source, chunk, off, block)
        if block:
            module.broken[block] = Span.point(off + 1, 1)
        found = [first]
        if text[chunk[0]:chunk[1]].lstrip().startswith("motion"):
            header_end = text.find("\n", chunk[0])
            body = (header_end + 1 if header_end >= 0 else chunk[1], chunk[1])
            for stmt in _chunks(text, _STMT_START, *body):
                piece = text[stmt[0]:stmt[1]]
                if not piece.strip() or piece.lstrip().startswith(("end", "#")):
                    continue
                stmt_off = source.position(stmt[0])[0] - 1
                try:
                    _parse_chunk(text, stmt, stmt_off, "motion_stmt")
                except UnexpectedInput as err:
                    found.append(_syntax_error(err, source, stmt, stmt_off, None))
        seen = set()
        for diag in sorted(found, key=Diagnostic.sort_key):
            if diag.span.line not in seen:  # one syntax error per line is enough
                seen.add(diag.span.line)
                diagnostics.append(diag)
    # `fmt` refuses files with syntax errors, so their comments are not kept.


def parse(source: Source) -> tuple[nodes.Module, list[Diagnostic]]:
    """Parse a whole file. Never raises on bad input: errors come back as SW001."""
    module = nodes.Module()
    diagnostics: list[Diagnostic] = []
    _sink.comments.clear()
    try:
        module.items = _Build().transform(parser().parse(source.text, start="start"))
        module.comments = [nodes.Comment(str(t), t.line, t.column) for t in _sink.comments]
        return module, diagnostics
    except UnexpectedInput:
        pass
    _recover(source, module, diagnostics)
    return module, diagnostics
