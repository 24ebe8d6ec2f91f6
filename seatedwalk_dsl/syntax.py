"""Source text -> syntax tree (`nodes.Module`), with syntax errors as diagnostics.

The grammar lives in `grammars/sw.lark`. Parsing is LALR, by `lalr.Driver` on the tables
shipped in `grammars/sw_tables.py`, the reductions being `_Build`'s methods; on an error
the file is re-parsed block by block (a block starts at a line that begins with `motion`,
`sequence`, `group` or `use`), and a broken motion statement by statement, so
that one typo does not hide the errors after it.
"""

from __future__ import annotations

import re
from functools import lru_cache
from typing import NamedTuple

from lark import Lark, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from . import grammars, lalr, nodes
from .diagnostic import Diagnostic, Span, make
from .source import Source

_BLOCK_START = re.compile(r"^[ \t]*(motion|sequence|group|use)(?![A-Za-z0-9_-])", re.M)
# `until`, `within` and `at` lines continue a state: they are not statement starts.
_STMT_START = re.compile(r"^[ \t]*(robot|rate|balance|init|state|on|sensor|end)"
                         r"(?![A-Za-z0-9_-])", re.M)

# A repeat count of more than 18 digits is taken as this: larger than any limit.
HUGE_REPEAT = 10 ** 18

# How the grammar's named terminals read in "expected ..." messages.
_TERMINAL_WORDS = {
    "NAME": "a name",
    "NUMBER": "a number",
    "STRING": 'a quoted path ("...")',
    "OP": "`<=` or `>=`",
    "REPEAT": "a repeat count (`x2`)",
    "POINT": "a point's coordinate (`lfoot.x`)",
    "MINUS": "`-`",
    "PLUS": "`+`",
    "AT": "`at limit`",
    "$END": "end of file",
}
# The keywords that start a motion's statements: all expected at once, they read as one.
_STATEMENTS = frozenset({"ROBOT", "RATE", "BALANCE", "INIT", "STATE", "ON", "SENSOR"})
_A_STATEMENT = "a statement"
# Words listed last, in the order they may be written (the rest come first, sorted).
_LAST = ["`and`", "`or`", "`for`", "`->`", "`until`", "`within`", "`at limit`", _A_STATEMENT,
         "`end`"]


# A token is a tuple `(type, value, line, column, end_column, offset)` (tokens never span
# lines): the parser makes one for every word and symbol, and a tuple is made several times
# faster than lark's Token. A node is one of `nodes`, with a `span`.


_tuple_new = tuple.__new__  # `_tuple_new(Span, (...))`: twice as fast as `Span(...)`


def _pos(node) -> Span:
    if type(node) is tuple:
        return _tuple_new(Span, (node[2], node[3], node[2], node[4]))
    return node.span


def _span(children) -> Span:
    """From the first child's start to the last one's end (one of the hottest paths)."""
    first, last = children[0], children[-1]
    if type(first) is tuple:
        line, column = first[2], first[3]
    else:
        line, column = first.span.line, first.span.column
    if type(last) is tuple:
        return _tuple_new(Span, (line, column, last[2], last[4]))
    end = last.span
    return _tuple_new(Span, (line, column, end.end_line, end.end_column))


def _name(token: tuple) -> nodes.Name:
    return nodes.Name(token[1], _tuple_new(Span, (token[2], token[3], token[2], token[4])))


def _target(token: tuple) -> nodes.Name | nodes.Point:
    """A NAME token as a name, a POINT token (`lfoot.x`) as the point and its axis."""
    if token[0] != "POINT":
        return _name(token)
    line, column, end = token[2], token[3], token[4]
    dot = token[1].index(".")
    return nodes.Point(nodes.Name(token[1][:dot], _tuple_new(Span, (line, column, line,
                                                                      column + dot))),
                       nodes.Name(token[1][dot + 1:], _tuple_new(Span, (line, column + dot + 1,
                                                                          line, end))),
                       _tuple_new(Span, (line, column, line, end)))


def _number(token: tuple) -> nodes.Number:
    return nodes.Number(token[1], float(token[1]), _pos(token))


class _Group(NamedTuple):
    """A parenthesised condition while it is built: the span of its text with the
    parentheses, which the enclosing node's span includes and the condition's own does not."""

    node: nodes.Comparison | nodes.Junction
    span: Span


def _ungroup(node):
    return node.node if type(node) is _Group else node


def _junction(op: str, children) -> nodes.Junction:
    """`a op b op ...`: parts of the same `op` (parenthesised) are flattened into it."""
    parts = []
    for part in children[::2]:
        node = _ungroup(part)
        if type(node) is nodes.Junction and node.op == op:
            parts.extend(node.parts)
        else:
            parts.append(node)
    return nodes.Junction(op, parts, _span(children))


def _reading(node) -> nodes.Expr:
    """A reading as the parser hands it: a bare NAME token is a sensor's name, a POINT
    token a point's coordinate."""
    return _target(node) if type(node) is tuple else node


# A reading nests at most this deep (`abs(abs(...))`): deeper is a syntax error, so that
# nothing after the parser recurses without bound.
MAX_READING_DEPTH = 32


class ReadingTooDeep(UnexpectedInput):
    """A reading nested deeper than `MAX_READING_DEPTH`, raised while it is built."""

    def __init__(self, span: Span):
        super().__init__()
        self.span = span


_LEAVES = (nodes.Name, nodes.Point)  # a reading's leaves: they do not nest


def _depth(span: Span, *parts) -> int:
    depth = 1 + max(0 if type(p) in _LEAVES else p.depth for p in parts)
    if depth > MAX_READING_DEPTH:
        raise ReadingTooDeep(span)
    return depth


def _dwell_goto(children) -> tuple[nodes.Value | None, nodes.Name | None]:
    """The `for D` and `-> TARGET` of an `until` or `on` exit, either left out."""
    dwell = goto = None
    for c in children[2:]:
        if type(c) is nodes.Name:
            goto = c
        else:
            dwell = c
    return dwell, goto


class _In(NamedTuple):
    """`in D` of a `go` while it is built."""

    value: nodes.Value
    span: Span


class _Listed(list):
    """`(P = Q, ...)` while it is built: the items, and the span with the parentheses."""

    __slots__ = ("span",)

    def __init__(self, items, span: Span):
        super().__init__(items)
        self.span = span


class _Build(Transformer):
    """Reductions -> `nodes`, called by the parser as it goes (no lark tree is built), or
    over a lark parse tree (`reference_nodes`).

    The grammar keeps all tokens, so every node's span runs from its first token
    to its last, keywords included.
    """

    def start(self, children):
        return list(children)

    def use_decl(self, children):
        path = children[1]
        return nodes.Use(path[1][1:-1], _pos(path), _span(children))

    def group_decl(self, children):
        members = [c for c in children[3:] if isinstance(c, nodes.Member)]
        return nodes.GroupDecl(_name(children[1]), members, _span(children))

    def member(self, children):
        return nodes.Member(_name(children[-1]), len(children) == 2, _span(children))

    def motion(self, children):
        params = children[2] if type(children[2]) is _Listed else None
        body = children[3 if params is not None else 2:-1]
        return nodes.Motion(_name(children[1]), body, _span(children), params or [])

    def params(self, children):  # ( P = Q, ... )
        return _Listed(children[1:-1:2], _span(children))

    def param(self, children):
        return nodes.Param(_name(children[0]), children[2], _span(children))

    def robot_stmt(self, children):
        token = children[1]
        is_path = token[0] == "STRING"
        name = nodes.Name(token[1][1:-1] if is_path else token[1], _pos(token))
        return nodes.RobotStmt(name, is_path, _span(children))

    def rate_stmt(self, children):
        return nodes.RateStmt(children[1], _span(children))

    def balance_stmt(self, children):
        return nodes.BalanceStmt(_name(children[1]), children[2:], _span(children))

    def gain(self, children):
        return nodes.Gain(_name(children[0]), _number(children[1]), _span(children))

    def init_stmt(self, children):
        return nodes.InitStmt([c for c in children[1:] if isinstance(c, nodes.Assignment)],
                              _span(children))

    def assignment(self, children):
        return nodes.Assignment(_target(children[0]), children[2], _span(children))

    def state_stmt(self, children):
        # state NAME : DRIVE, DRIVE... (or GO), then its exits: until..., within, at limit
        drives, exits, go, within, at_limit = [], [], None, None, None
        for c in children[3:]:  # one pass: a long file has many states
            kind = type(c)
            if kind is nodes.Until:
                exits.append(c)
            elif kind is nodes.Drive:
                drives.append(c)
            elif kind is nodes.Within:
                within = c
            elif kind is nodes.AtLimit:
                at_limit = c
            elif kind is nodes.Go:
                go = c
        return nodes.StateStmt(_name(children[1]), drives, go, exits, within, at_limit,
                               _span(children))

    def drive(self, children):  # TARGET := u step VALUE
        return nodes.Drive(_target(children[0]), children[4], _span(children))

    def go(self, children):  # go ASSIGNMENT, ... [in D] [-> TARGET]
        assignments = [c for c in children[1:] if type(c) is nodes.Assignment]
        duration = next((c.value for c in children if type(c) is _In), None)
        goto = children[-1] if type(children[-1]) is nodes.Name else None
        return nodes.Go(assignments, duration, goto, _span(children))

    def go_in(self, children):
        return _In(children[1], _span(children))

    def sensor_stmt(self, children):  # sensor NAME = EXPR
        return nodes.SensorStmt(_name(children[1]), _reading(children[3]), _span(children))

    def sum(self, children):  # EXPR (+|-) TERM: a left-leaning chain, flattened
        first, last = _reading(children[0]), _reading(children[2])
        terms = first.terms if type(first) is nodes.Sum else [("+", first)]
        terms = [*terms, (children[1][1], last)]
        span = _span(children)
        return nodes.Sum(terms, span, _depth(span, *(t for _, t in terms)))

    def scaled_reading(self, children):  # NUMBER * READING
        arg, span = _reading(children[2]), _span(children)
        return nodes.Scaled(_number(children[0]), arg, span, _depth(span, arg))

    def magnitude(self, children):  # abs ( EXPR )
        arg, span = _reading(children[2]), _span(children)
        return nodes.Abs(arg, span, _depth(span, arg))

    def scaled(self, children):  # NUMBER * C
        return nodes.Taught(_name(children[2]), _number(children[0]), None, None,
                            _span(children))

    def offset(self, children):  # C (+|-) VALUE
        return nodes.Taught(_name(children[0]), None, children[1][1], children[2],
                            _span(children))

    def ref(self, children):
        name = _name(children[0])
        return nodes.Ref(name, name.span)

    def until(self, children):
        dwell, goto = _dwell_goto(children) if len(children) > 2 else (None, None)
        return nodes.Until(_ungroup(children[1]), dwell, goto, _span(children))

    def within(self, children):  # within D [-> TARGET]
        return nodes.Within(children[1], children[2] if len(children) > 2 else None,
                            _span(children))

    def at_limit(self, children):  # at limit [-> TARGET]
        return nodes.AtLimit(children[2] if len(children) > 2 else None, _span(children))

    def on_stmt(self, children):
        dwell, goto = _dwell_goto(children)
        return nodes.OnStmt(_ungroup(children[1]), dwell, goto, _span(children))

    def dwell(self, children):
        return children[1]  # its span ends where `for D`'s does: enough for the exit's

    def goto(self, children):
        return _name(children[1])

    def disjunction(self, children):
        return _junction("or", children)

    def conjunction(self, children):
        return _junction("and", children)

    def group(self, children):
        return _Group(_ungroup(children[1]), _span(children))

    def comparison(self, children):
        threshold = children[2]  # a Quantity, a Ref (a parameter, or `C`...) or a Taught
        if type(threshold) is nodes.Ref and nodes.looks_taught(threshold.name.text):
            threshold = nodes.Taught(threshold.name, None, None, None, threshold.span)
        return nodes.Comparison(_reading(children[0]), _name(children[1]), threshold,
                                threshold.span, _span(children))

    def quantity(self, children):
        unit = _name(children[1]) if len(children) == 2 else None
        return nodes.Quantity(_number(children[0]), unit, _span(children))

    def sequence(self, children):
        return nodes.Sequence(_name(children[1]), children[2:-1], _span(children))

    def seq_item(self, children):
        name = _name(children[0])
        args = list(children[1]) if len(children) > 1 and type(children[1]) is _Listed else []
        if len(children) > 1 and type(children[-1]) is tuple:
            repeat = children[-1]
            digits = repeat[1][1:]
            # int() refuses more than 4,300 digits, and takes quadratic time to get there
            count = int(digits) if len(digits) <= 18 else HUGE_REPEAT
            return nodes.SeqItem(name, count, _pos(repeat), _span(children), repeat[1], args)
        return nodes.SeqItem(name, None, None, _span(children), None, args)

    def args(self, children):  # ( P = Q, ... )
        return _Listed(children[1:-1:2], _span(children))

    def arg(self, children):
        return nodes.Arg(_name(children[0]), children[2], _span(children))


_OPTIONS = dict(parser="lalr", maybe_placeholders=False, keep_all_tokens=True,
                start=["start", "motion_stmt"])


@lru_cache(maxsize=1)
def parser() -> Lark:
    """The grammar and its LALR tables, built by lark (`_driver()` runs them, shipped)."""
    return Lark.open_from_package("seatedwalk_dsl.grammars", "sw.lark", **_OPTIONS)


@lru_cache(maxsize=1)
def _driver() -> lalr.Driver:
    """The fast parser on the shipped tables; on tables built from the grammar if it was
    edited since they were made (`python -m seatedwalk_dsl.grammars` makes them anew)."""
    tables = grammars.shipped_tables()
    return lalr.Driver(lalr.tables_of(parser()) if tables is None else tables, _Build())


def reference_parser() -> Lark:
    """The same grammar with lark's own contextual lexer and parse trees (for tests)."""
    return Lark.open_from_package("seatedwalk_dsl.grammars", "sw.lark", lexer="contextual",
                                  propagate_positions=True, **_OPTIONS)


class _FromTree(_Build):
    """`_Build` over a lark parse tree: its Tokens as our token tuples."""

    def __default_token__(self, token):
        return (token.type, str(token), token.line, token.column, token.end_column,
                token.start_pos)


def reference_nodes(text: str, lark: Lark | None = None) -> list:
    """The top-level nodes of `text` by lark's own parser and `_Build` (tests, bench)."""
    return _FromTree().transform((lark or reference_parser()).parse(text, start="start"))


def _describe(terminal: str) -> str:
    if terminal in _TERMINAL_WORDS:
        return _TERMINAL_WORDS[terminal]
    literal = _driver().literals.get(terminal)
    return terminal if literal is None else f"`{literal}`"


def _expected(allowed) -> str:
    allowed = set(allowed)
    words = set()
    if _STATEMENTS <= allowed:
        allowed -= _STATEMENTS
        words.add(_A_STATEMENT)
    if "NAME" in allowed:  # a point stands wherever a name of a joint does: one word
        allowed.discard("POINT")
    if "OP" in allowed:  # the two comparisons read as two words among the others
        allowed.discard("OP")
        words |= {"`<=`", "`>=`"}
    words |= {_describe(t) for t in allowed}
    words = sorted(words, key=lambda w: (_LAST.index(w) if w in _LAST else -1, w))
    if len(words) > 10:
        words[9:] = ["..."]
    if len(words) <= 2:
        return " or ".join(words)
    return "one of " + ", ".join(words[:-1]) + " or " + words[-1]


def _syntax_error(err: UnexpectedInput, source: Source, chunk: tuple[int, int],
                  block: str | None) -> Diagnostic:
    """A lark error inside the text slice `chunk` (char offsets) as a diagnostic."""
    if isinstance(err, ReadingTooDeep):
        return make("SW001", f"a reading nested more than {MAX_READING_DEPTH} deep",
                    source.name, err.span, "name its parts with `sensor NAME = EXPR`")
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
    if isinstance(err, UnexpectedToken):
        token = err.token
        span = Span(token.line, token.column, token.end_line, token.end_column)
        message = f"unexpected `{token}`; expected {_expected(err.expected)}"
        hint = None
        after = getattr(err, "after", None)  # the token before, when the fast parser knows it
        if after is not None and after[0] == "NAME" and after[1] in _driver().keywords:
            hint = (f"`{after[1]}` is read as a name where a name may stand (a parameter, a "
                    "target): is something missing before it?")
        elif ":=" in message and str(token) in (":", "="):
            hint = "a state's control is written `TARGET := u`"
        elif token.type == "NAME" and "a number" in message:
            hint = "quantities are a number and a unit, e.g. `-2 deg`"
        elif _A_STATEMENT in message:
            hint = ("a statement starts with `state`, `on`, `sensor`, `init`, `rate`, "
                    "`robot` or `balance`; the motion ends with `end`")
        return make("SW001", message, source.name, span, hint)
    assert isinstance(err, UnexpectedCharacters)
    char = source.text[err.pos_in_stream]
    shown = char if char.isprintable() else repr(char)[1:-1]
    message = f"unexpected character `{shown}`"
    if err.allowed:
        message += f"; expected {_expected(err.allowed)}"
    hint = None
    if char == ".":
        hint = ("a point's coordinate is one word, `POINT.AXIS` (`lfoot.x`), and stands "
                "where a target of `:=` or a reading does")
    return make("SW001", message, source.name, Span.point(err.line, err.column), hint)


def _chunks(text: str, pattern: re.Pattern, start: int, end: int) -> list[tuple[int, int]]:
    starts = [m.start() for m in pattern.finditer(text, start, end)]
    if not starts or starts[0] != start:
        starts.insert(0, start)
    return list(zip(starts, starts[1:] + [end]))


def _parse(text: str, chunk: tuple[int, int], start: str = "start"):
    return _driver().parse(text, chunk[0], chunk[1], start, [])


def _block_name(text: str) -> str | None:
    words = text.split(None, 2)
    return words[1] if len(words) > 1 and words[0] in ("motion", "sequence") else None


def _recover(source: Source, module: nodes.Module, diagnostics: list[Diagnostic]) -> None:
    """Parse block by block; inside a broken motion, statement by statement."""
    text = source.text
    for chunk in _chunks(text, _BLOCK_START, 0, len(text)):
        try:
            module.items.extend(_parse(text, chunk))
            continue
        except UnexpectedInput as err:
            block = _block_name(text[chunk[0]:chunk[1]])
            found = [_syntax_error(err, source, chunk, block)]
        if block:
            line, column = source.position(chunk[0])
            module.broken[block] = Span.point(line, column)
        if text[chunk[0]:chunk[1]].lstrip().startswith("motion"):
            header_end = text.find("\n", chunk[0])
            body = (header_end + 1 if header_end >= 0 else chunk[1], chunk[1])
            found += _statement_errors(source, body)
        lines = set()
        for diag in sorted(found, key=Diagnostic.sort_key):
            if diag.span.line not in lines:  # one syntax error per line is enough
                lines.add(diag.span.line)
                diagnostics.append(diag)


def _statement_errors(source: Source, body: tuple[int, int]) -> list[Diagnostic]:
    """The syntax errors of a broken motion's body, parsed statement by statement."""
    text, found = source.text, []
    for start, end in _chunks(text, _STMT_START, *body):
        piece = text[start:end].lstrip()
        if not piece or piece.startswith(("end", "#")):
            continue
        while True:
            try:
                _parse(text, (start, end), "motion_stmt")
            except UnexpectedToken as err:
                if err.expected == {"$END"} and start < err.token.start_pos:
                    start = err.token.start_pos  # a statement ended, another begins on its line
                    continue
                expected = set(err.expected) - {"$END"}
                if "$END" in err.expected or _STATEMENTS <= expected:  # the motion goes on
                    err.expected = expected | _STATEMENTS | {"END"}  # or ends
                found.append(_syntax_error(err, source, (start, end), None))
            except UnexpectedInput as err:
                found.append(_syntax_error(err, source, (start, end), None))
            break
    return found


def parse(source: Source) -> tuple[nodes.Module, list[Diagnostic]]:
    """Parse a whole file. Never raises on bad input: errors come back as SW001.

    A file with syntax errors keeps the blocks that parsed (so that they are
    still checked) but not its comments: `fmt` refuses such files.
    """
    module = nodes.Module()
    diagnostics: list[Diagnostic] = []
    found: list[tuple] = []
    try:
        module.items = _driver().parse(source.text, 0, len(source.text), "start", found)
    except UnexpectedInput:
        _recover(source, module, diagnostics)
        return module, diagnostics
    module.comments = [nodes.Comment(t[1], t[2], t[3]) for t in found]
    return module, diagnostics
