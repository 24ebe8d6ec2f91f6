"""Source text -> syntax tree (`nodes.Module`), with syntax errors as diagnostics.

The grammar lives in `grammars/sw.lark`. Parsing is LALR; on an error the file is
re-parsed block by block (a block starts at a line that begins with `motion`,
`sequence`, `group` or `use`), and a broken motion statement by statement, so
that one typo does not hide the errors after it.
"""

from __future__ import annotations

import re
from functools import lru_cache

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import Lexer, PatternStr
from lark.utils import TextSlice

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


class _Lexer(Lexer):
    """A lexer for lark's LALR parser that behaves like lark's contextual lexer.

    Words are classified by what the parser accepts next, the way the contextual
    lexer does: `motion C` names a motion `C`, while `until F_foot <= C` is the
    taught threshold. It scans with one regular expression instead of one per
    parser state and skips blanks inside each match, which with the tree built
    during the parse makes parsing about 2.5 times faster (bench/lint.py); tests
    check that it yields the same tokens as lark's own lexer. The patterns and
    keywords come from the grammar's terminals.
    """

    __future_interface__ = 2

    def __init__(self, conf):
        by_name = {t.name: t for t in conf.terminals}
        self.keywords: dict[str, str] = {}  # "state" -> "STATE"
        self.symbols: dict[str, str] = {}  # ":=" -> "__ANON_0"
        word = re.compile(by_name["NAME"].pattern.to_regexp())
        for t in conf.terminals:
            if isinstance(t.pattern, PatternStr):
                table = self.keywords if word.fullmatch(t.pattern.value) else self.symbols
                table[t.pattern.value] = t.name
        symbols = "|".join(re.escape(s) for s in sorted(self.symbols, key=len, reverse=True))
        self.repeat = re.compile(by_name["REPEAT"].pattern.to_regexp())
        # Blanks before a token are part of its match: half as many matches.
        self.kinds = ["", "NL", "END", "COMMENT", "STRING", "OP", "NUMBER", "NAME", "SYMBOL"]
        self.scanner = re.compile(r"[ \t\f\r]*(?:" + "|".join([
            r"(\n)",
            r"(\Z)",
            f"({by_name['COMMENT'].pattern.to_regexp()})",
            f"({by_name['STRING'].pattern.to_regexp()})",
            f"({by_name['OP'].pattern.to_regexp()})",
            f"({by_name['NUMBER'].pattern.to_regexp()})",
            f"({by_name['NAME'].pattern.to_regexp()})",
            f"({symbols})",
        ]) + ")")
        assert self.scanner.groups == len(self.kinds) - 1, "a terminal's regexp has a group"
        self.blanks = re.compile(r"[ \t\f\r]*")
        self.terminals = {t.name for t in conf.terminals} | {"$END"}
        self.comments: list[Token] = []  # `fmt` puts them back

    def lex(self, lexer_state, parser_state):
        sliced = lexer_state.text
        text, pos, end = sliced.text, sliced.start, sliced.end
        line = text.count("\n", 0, pos) + 1
        line_start = text.rfind("\n", 0, pos) + 1
        states = parser_state.parse_conf.states
        keywords, symbols, kinds = self.keywords, self.symbols, self.kinds
        match = self.scanner.match
        while True:
            m = match(text, pos, end)
            if m is None:
                pos = self.blanks.match(text, pos, end).end()
                raise UnexpectedCharacters(text, pos, line, pos - line_start + 1,
                                           allowed=self.terminals & set(states[parser_state.position]),
                                           state=parser_state)
            index = m.lastindex
            if index == 1:  # newline
                pos = m.end()
                line += 1
                line_start = pos
                continue
            if index == 2:  # end of the text
                return
            start, stop = m.span(index)
            value = m.group(index)
            kind = kinds[index]
            column = start - line_start + 1
            if index == 3:
                self.comments.append(Token("COMMENT", value, start, line, column, line,
                                          column + stop - start, stop))
                pos = stop
                continue
            if index == 7:  # a word: keyword, repeat count or name, by what the parser accepts
                accepts = states[parser_state.position]
                keyword = keywords.get(value)
                if keyword is not None and keyword in accepts:
                    kind = keyword
                elif "REPEAT" in accepts and self.repeat.fullmatch(value):
                    kind = "REPEAT"
            elif index == 8:
                kind = symbols[value]
            yield Token(kind, value, start, line, column, line, column + stop - start, stop)
            pos = stop


def _pos(node) -> Span:
    return node.span if type(node) is not Token else \
        Span(node.line, node.column, node.end_line, node.end_column)


def _span(children) -> Span:
    """From the first child's start to the last one's end (one of the hottest paths)."""
    first, last = children[0], children[-1]
    if type(first) is Token:
        line, column = first.line, first.column
    else:
        line, column = first.span.line, first.span.column
    if type(last) is Token:
        return Span(line, column, last.end_line, last.end_column)
    end = last.span
    return Span(line, column, end.end_line, end.end_column)


def _name(token: Token) -> nodes.Name:
    return nodes.Name(str(token), Span(token.line, token.column, token.end_line, token.end_column))


def _number(token: Token) -> nodes.Number:
    return nodes.Number(str(token), float(token), _pos(token))


class _Build(Transformer):
    """Reductions -> `nodes`, called by the parser as it goes (no lark tree is built).

    The grammar keeps all tokens, so every node's span runs from its first token
    to its last, keywords included.
    """

    def start(self, children):
        return children

    def use_decl(self, children):
        path = children[1]
        return nodes.Use(str(path)[1:-1], _pos(path), _span(children))

    def group_decl(self, children):
        members = [c for c in children[3:] if isinstance(c, nodes.Member)]
        return nodes.GroupDecl(_name(children[1]), members, _span(children))

    def member(self, children):
        return nodes.Member(_name(children[-1]), len(children) == 2, _span(children))

    def motion(self, children):
        return nodes.Motion(_name(children[1]), children[2:-1], _span(children))

    def robot_stmt(self, children):
        token = children[1]
        is_path = token.type == "STRING"
        name = nodes.Name(str(token)[1:-1] if is_path else str(token), _pos(token))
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
        return nodes.Assignment(_name(children[0]), children[2], _span(children))

    def state_stmt(self, children):
        # state NAME : TARGET := u step QUANTITY until SENSOR OP THRESHOLD [within]
        threshold = children[11]  # `C` (a Name) or a Quantity
        quantity = threshold if isinstance(threshold, nodes.Quantity) else None
        within = children[12] if len(children) > 12 else None
        return nodes.StateStmt(
            _name(children[1]), _name(children[3]), children[7], _name(children[9]),
            _name(children[10]), quantity, threshold.span, within, _span(children))

    def within(self, children):
        return children[1]

    def taught(self, children):
        return _name(children[0])

    def quantity(self, children):
        unit = _name(children[1]) if len(children) == 2 else None
        return nodes.Quantity(_number(children[0]), unit, _span(children))

    def sequence(self, children):
        return nodes.Sequence(_name(children[1]), children[2:-1], _span(children))

    def seq_item(self, children):
        name = _name(children[0])
        if len(children) == 2:
            repeat = children[1]
            return nodes.SeqItem(name, int(str(repeat)[1:]), _pos(repeat), _span(children))
        return nodes.SeqItem(name, None, None, _span(children))


_OPTIONS = dict(parser="lalr", maybe_placeholders=False, keep_all_tokens=True,
                start=["start", "motion_stmt"])


@lru_cache(maxsize=1)
def parser() -> Lark:
    """The parser `sw` uses: LALR, the fast lexer, nodes built during the parse."""
    return Lark.open_from_package("seatedwalk_dsl.grammars", "sw.lark", lexer=_Lexer,
                                  transformer=_Build(), **_OPTIONS)


def reference_parser() -> Lark:
    """The same grammar with lark's own contextual lexer and parse trees (for tests)."""
    return Lark.open_from_package("seatedwalk_dsl.grammars", "sw.lark", lexer="contextual",
                                  propagate_positions=True, **_OPTIONS)


def _lexer() -> _Lexer:
    return parser().parser.lexer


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


def _syntax_error(err: UnexpectedInput, source: Source, chunk: tuple[int, int],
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
    if isinstance(err, UnexpectedToken):
        token = err.token
        span = Span(token.line, token.column, token.end_line, token.end_column)
        message = f"unexpected `{token}`; expected {_expected(err.expected)}"
        hint = None
        if ":=" in message and str(token) in (":", "="):
            hint = "a state's control is written `TARGET := u`"
        elif token.type == "NAME" and "a number" in message:
            hint = "quantities are a number and a unit, e.g. `-2 deg`"
        return make("SW001", message, source.name, span, hint)
    assert isinstance(err, UnexpectedCharacters)
    char = source.text[err.pos_in_stream]
    shown = char if char.isprintable() else repr(char)[1:-1]
    message = f"unexpected character `{shown}`"
    if err.allowed:
        message += f"; expected {_expected(err.allowed)}"
    return make("SW001", message, source.name, Span.point(err.line, err.column))


def _chunks(text: str, pattern: re.Pattern, start: int, end: int) -> list[tuple[int, int]]:
    starts = [m.start() for m in pattern.finditer(text, start, end)]
    if not starts or starts[0] != start:
        starts.insert(0, start)
    return list(zip(starts, starts[1:] + [end]))


def _parse(text: str, chunk: tuple[int, int], start: str = "start"):
    return parser().parse(TextSlice(text, chunk[0], chunk[1]), start=start)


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
            for stmt in _chunks(text, _STMT_START, *body):
                piece = text[stmt[0]:stmt[1]].lstrip()
                if not piece or piece.startswith(("end", "#")):
                    continue
                try:
                    _parse(text, stmt, "motion_stmt")
                except UnexpectedInput as err:
                    found.append(_syntax_error(err, source, stmt, None))
        lines = set()
        for diag in sorted(found, key=Diagnostic.sort_key):
            if diag.span.line not in lines:  # one syntax error per line is enough
                lines.add(diag.span.line)
                diagnostics.append(diag)


def parse(source: Source) -> tuple[nodes.Module, list[Diagnostic]]:
    """Parse a whole file. Never raises on bad input: errors come back as SW001.

    A file with syntax errors keeps the blocks that parsed (so that they are
    still checked) but not its comments: `fmt` refuses such files.
    """
    module = nodes.Module()
    diagnostics: list[Diagnostic] = []
    comments = _lexer().comments
    comments.clear()
    try:
        module.items = parser().parse(source.text, start="start")
    except UnexpectedInput:
        _recover(source, module, diagnostics)
        return module, diagnostics
    finally:
        found, comments[:] = list(comments), []
    module.comments = [nodes.Comment(str(t), t.line, t.column) for t in found]
    return module, diagnostics
