"""The fast LALR parser: the grammar's parse tables, run by a loop of our own with the lexer
fused in (`Driver`).

lark builds the tables from `grammars/sw.lark`; `tables_of` takes what the driver runs out
of a built lark parser as plain data, numbered canonically (the same grammar always gives
the same tables, whatever the hash seed). `grammars/sw_tables.py` ships them, so that a
process loads them instead of building them (`python -m seatedwalk_dsl.grammars` writes
it). The reductions are the methods of a builder object (`syntax._Build`), one per rule.
"""

from __future__ import annotations

import re
from operator import itemgetter

from lark import Token
from lark.exceptions import UnexpectedCharacters, UnexpectedToken
from lark.lexer import PatternStr
from lark.parsers.lalr_analysis import Shift

# The grammar's terminals that are regular expressions, each scanned by its own group of
# the scanner (REPEAT and POINT classify a scanned word); every other terminal is a literal
# string.
SCANNED = frozenset({"COMMENT", "STRING", "OP", "NUMBER", "NAME", "REPEAT", "POINT"})


def tables_of(lark) -> dict:
    """The tables of a built lark LALR parser (`keep_all_tokens`), as literals:

    - `terminals`: `(name, literal string or None, regular expression)`, by name;
    - `ignore`: the terminals the lexer skips;
    - `rules`: `(origin, ((symbol, is_terminal), ...), expand1)`, by origin and expansion;
    - `states`: per state, `{symbol: (True, next state)}` to shift (a rule's symbol: the
      state after reducing to it) and `{symbol: (False, rule)}` to reduce;
    - `start_states` and `end_states`, by start symbol.

    States are numbered in the order a breadth-first walk from the start states meets
    them, symbols in sorted order; rules by their sort order.
    """
    table = lark.parser.parser._parse_table
    rules = sorted({arg for actions in table.states.values() for action, arg in actions.values()
                    if action is not Shift}, key=_rule_key)
    rule_number = {rule: i for i, rule in enumerate(rules)}
    assert len({_rule_key(r) for r in rules}) == len(rules), "two rules alike"
    order = [table.start_states[start] for start in lark.options.start]
    number = {state: i for i, state in enumerate(order)}
    for state in order:  # grows as it goes: breadth first
        for symbol in sorted(table.states[state], key=str):
            action, arg = table.states[state][symbol]
            if action is Shift and arg not in number:
                number[arg] = len(order)
                order.append(arg)
    assert len(order) == len(table.states), "a state no start state reaches"
    states = tuple({str(symbol): (True, number[arg]) if action is Shift
                    else (False, rule_number[arg])
                    for symbol, (action, arg) in sorted(table.states[state].items(),
                                                        key=lambda item: str(item[0]))}
                   for state in order)
    return {
        "terminals": tuple(sorted(
            (t.name, t.pattern.value if isinstance(t.pattern, PatternStr) else None,
             t.pattern.to_regexp()) for t in lark.terminals)),
        "ignore": tuple(sorted(lark.lexer_conf.ignore)),
        "rules": tuple((str(r.origin.name), tuple((str(s.name), s.is_term) for s in r.expansion),
                        bool(r.options.expand1)) for r in rules),
        "states": states,
        "start_states": {s: number[table.start_states[s]] for s in lark.options.start},
        "end_states": {s: number[table.end_states[s]] for s in lark.options.start},
    }


def _rule_key(rule) -> tuple:
    return str(rule.origin.name), tuple(str(s.name) for s in rule.expansion)


class GrammarMismatch(RuntimeError):
    """The grammar has a terminal the fast scanner does not scan (or the other way round):
    an edit of `sw.lark` that needs the same edit in `Driver`."""


def check_terminals(tables: dict, scanned: frozenset = SCANNED) -> None:
    """Fail at construction, never silently mis-lex: the grammar's regular-expression
    terminals must be exactly those the scanner has groups for, and what it ignores blanks
    and comments only."""
    ignored = set(tables["ignore"])
    blanks = {name for name, _, _ in tables["terminals"] if name in ignored and name not in scanned}
    patterns = {name for name, literal, _ in tables["terminals"]
                if literal is None and name not in blanks}
    blank = {name for name, _, regexp in tables["terminals"]
             if name in blanks and not re.fullmatch(regexp, " \t\f\r\n")}
    if patterns != scanned or blank:
        raise GrammarMismatch(
            f"the grammar's terminals and the fast scanner's differ: not scanned "
            f"{sorted(patterns - scanned)}, scanned but not in the grammar "
            f"{sorted(scanned - patterns)}, ignored and not blanks {sorted(blank)}; "
            "update seatedwalk_dsl/lalr.py's Driver with grammars/sw.lark")
    regexp = {name: pattern for name, _, pattern in tables["terminals"]}
    if not regexp["POINT"].startswith(regexp["NAME"]):
        raise GrammarMismatch("POINT must begin with NAME's expression: the scanner reads a "
                              "point as a word that goes on (`lfoot` `.x`)")


def word_pattern(regexp: dict[str, str]) -> str:
    """What the scanner takes for a word: a NAME, or a POINT (`lfoot.x`, a NAME that goes on
    with `.` and an axis). One expression, so that a word is scanned once."""
    return f"{regexp['NAME']}(?:{regexp['POINT'][len(regexp['NAME']):]})?"


class Driver:
    """The grammar's LALR tables run by a loop of our own with the lexer fused in.

    lark's own driver feeds its parser one token at a time through a generator and several
    calls, and makes a Token and a tree-builder call for each: together more than half of
    `sw lint`'s time (bench/lint.py). Words are classified by what the parser accepts next,
    the way lark's contextual lexer does: `motion C` names a motion `C`, while
    `until F_foot <= C` is the taught threshold. One regular expression scans every
    terminal, blanks before a token included. Errors are lark's `UnexpectedToken` and
    `UnexpectedCharacters`; property tests check that the nodes are those the builder makes
    of lark's own parse tree.
    """

    def __init__(self, tables: dict, build):
        check_terminals(tables)
        regexp = {name: pattern for name, _, pattern in tables["terminals"]}
        self.literals = {name: literal for name, literal, _ in tables["terminals"]
                         if literal is not None}
        word, named = re.compile(regexp["NAME"]), {v: k for k, v in self.literals.items()}
        self.keywords = {s: name for s, name in named.items() if word.fullmatch(s)}  # "u": "U"
        symbols = sorted((s for s in named if s not in self.keywords), key=len,
                         reverse=True)  # the longest first: `:=` before `:`
        self.repeat = re.compile(regexp["REPEAT"])
        self.signs = {s: named[s] for s in "+-" if s in named}  # PLUS, MINUS
        # the terminal that each group of the scanner scans (a word's is classified later)
        self.kinds = ["", "NL", "$END", "COMMENT", "STRING", "OP", "NUMBER", "NAME",
                      *(named[s] for s in symbols)]
        self.scanner = re.compile(r"[ \t\f\r]*(?:" + "|".join([
            r"(\n[ \t\f\r\n]*)",  # line ends, blank lines and the next line's indent at once
            r"(\Z)",
            *(f"({regexp[name]})" for name in ("COMMENT", "STRING", "OP", "NUMBER")),
            f"({word_pattern(regexp)})",
            *(f"({re.escape(s)})" for s in symbols),
        ]) + ")")
        assert self.scanner.groups == len(self.kinds) - 1, "a terminal's regexp has a group"
        self.blanks = re.compile(r"[ \t\f\r]*")
        self.terminals = set(regexp) | {"$END"}
        self.start_states, self.end_states = tables["start_states"], tables["end_states"]
        # A rule is (length, reduction, the symbol it makes); rows as in `tables_of`, with
        # each reduction's rule number replaced by the rule.
        rules = [(len(expansion), _reduction(origin, expansion, expand1, build), origin)
                 for origin, expansion, expand1 in tables["rules"]]
        self.states = [{symbol: (True, arg) if shift else (False, rules[arg])
                        for symbol, (shift, arg) in row.items()} for row in tables["states"]]

    def parse(self, text: str, pos: int, end: int, start: str, comments: list):
        """The nodes of `text[pos:end]` from the grammar's rule `start`; comments appended."""
        states, keywords, kinds = self.states, self.keywords, self.kinds
        repeat, match = self.repeat.fullmatch, self.scanner.scanner(text, pos, end).match
        first = _first
        stack, values, end_state = [self.start_states[start]], [], self.end_states[start]
        row = states[stack[-1]]  # the current state's actions
        line, line_start, token = text.count("\n", 0, pos) + 1, text.rfind("\n", 0, pos) + 1, None
        while True:
            m = match()  # each match starts where the last one ended
            if m is None:
                raise self._unexpected_character(text, pos, end, line, line_start, stack,
                                                 end_state)
            index = m.lastindex
            value, pos = m.group(index), m.end()
            if index == 1:  # newlines
                line += value.count("\n")
                line_start = text.rfind("\n", 0, pos) + 1
                continue
            if index == 2:  # end of the text
                kind, token = "$END", _end_token(token)
            else:
                begin = pos - len(value)
                column = begin - line_start + 1
                if index == 3:
                    comments.append(("COMMENT", value, line, column, column + pos - begin, begin))
                    continue
                kind = kinds[index]
                if index == 6 and kind not in row and value[0] in "+-":
                    # `C -2 N`: where a number cannot stand, its sign is the operator (as
                    # lark's contextual lexer reads it), and the scan resumes after it
                    sign = self.signs.get(value[0])
                    if sign in row:
                        kind, value, pos = sign, value[0], begin + 1
                        match = self.scanner.scanner(text, pos, end).match
                if index == 7:  # a word: keyword, repeat count or name, by what the parser accepts
                    kind = keywords.get(value)
                    if kind not in row:
                        if "." in value and "POINT" not in row:
                            # `lfoot.x` where no point may stand: the word ends at its `.`,
                            # as lark's contextual lexer reads it, and the scan resumes there
                            pos = begin + value.index(".")
                            value = value[:pos - begin]
                            match = self.scanner.scanner(text, pos, end).match
                            kind = keywords.get(value)
                        if kind not in row:
                            kind = "POINT" if "." in value else \
                                "REPEAT" if "REPEAT" in row and repeat(value) else "NAME"
                token = (kind, value, line, column, column + pos - begin, begin)
            while True:
                try:
                    shift, arg = row[kind]
                except KeyError:
                    error = UnexpectedToken(lark_token(token),
                                            self._acceptable(stack, end_state))
                    error.after = values[-1] if values and type(values[-1]) is tuple else None
                    raise error from None
                if shift:  # never `$END`: the grammar's start rules end before it
                    stack.append(arg)
                    values.append(token)
                    row = states[arg]
                    break
                size, reduction, origin = arg
                if reduction is first:  # a unit rule (`?rule`): the value stays as it is
                    goto = stack[-1] = states[stack[-2]][origin][1]
                else:
                    cut = len(values) - size  # the stack holds one state more than values
                    children = values[cut:]
                    del values[cut:], stack[cut + 1:]
                    values.append(reduction(children))
                    goto = states[stack[-1]][origin][1]
                    stack.append(goto)
                if goto == end_state and kind == "$END":
                    return values[-1]
                row = states[goto]

    def _unexpected_character(self, text, pos, end, line, line_start, stack, end_state
                              ) -> Exception:
        pos = self.blanks.match(text, pos, end).end()
        return UnexpectedCharacters(text, pos, line, pos - line_start + 1,
                                    allowed=self._acceptable(stack, end_state) & self.terminals)

    def _acceptable(self, stack: list, end_state: int) -> set[str]:
        """The terminals that may come next. Not every terminal of the state's row: LALR
        merges states, so a row also reduces on terminals that the stack below rules out
        (`,` after a state's threshold); each is tried on a copy of the stack."""
        if stack[-1] == end_state:  # the start rule is complete: only the end may follow
            return {"$END"}
        return {kind for kind in self.states[stack[-1]]
                if kind.isupper() and self._shifts(list(stack), kind, end_state)}

    def _shifts(self, stack: list, kind: str, end_state: int) -> bool:
        """Whether `kind` is shifted (or ends the parse) after the reductions it causes on
        `stack`, which this changes."""
        while True:
            action = self.states[stack[-1]].get(kind)
            if action is None:
                return False
            shift, arg = action
            if shift:
                return True
            size, _, origin = arg
            del stack[len(stack) - size:]
            goto = self.states[stack[-1]][origin][1]
            if goto == end_state and kind == "$END":
                return True
            stack.append(goto)


def _end_token(last: tuple | None) -> tuple:
    """`$END`, placed on the last token (as lark does)."""
    return ("$END", "", *last[2:]) if last else ("$END", "", 1, 1, None, 0)


def lark_token(t: tuple) -> Token:
    """Our token `(type, value, line, column, end_column, offset)` as lark's, for errors."""
    kind, value, line, column, end_column, offset = t
    return Token(kind, value, offset, line, column, line, end_column, offset + len(value))


_first = itemgetter(0)


class _Inline(list):
    """The children of an inlined rule (`_item`, lark's `x*` helpers), spliced into the parent's."""


def _reduction(origin: str, expansion: tuple, single: bool, build):
    """What reducing by a rule makes of its children, as lark's tree builder would with
    `keep_all_tokens`: inlined rules (`_name`) splice their children into the parent's,
    `?rule` with one child is that child, every other rule is its `build` method."""
    inline = origin.startswith("_")
    method = None if inline else getattr(build, origin, None)
    assert inline or method or single, f"{type(build).__name__} has no method for `{origin}`"
    splice = frozenset(i for i, (symbol, is_term) in enumerate(expansion)
                       if not is_term and symbol.startswith("_"))
    if single and len(expansion) == 1 and not splice:
        return _first  # always its one child, as it is
    if not splice and not inline and not single:
        return method

    def reduce(children):
        if splice:
            # a left-recursive list (`x*`) grows in place, as in lark: linear, not quadratic
            out = children[0] if 0 in splice else _Inline()
            for i in range(1 if 0 in splice else 0, len(children)):
                if i in splice:
                    out.extend(children[i])
                else:
                    out.append(children[i])
        else:
            out = _Inline(children) if inline else children
        if inline:
            return out
        if single and len(out) == 1:
            return out[0]
        return method(out)

    return reduce
