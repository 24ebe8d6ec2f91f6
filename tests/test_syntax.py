"""Source text -> syntax tree: the reference syntax, names, numbers, errors."""

from __future__ import annotations

import pytest

from helpers import MOTIONS
from seatedwalk_dsl import nodes
from seatedwalk_dsl.source import Source
from seatedwalk_dsl.syntax import parse


def items(text: str):
    module, errors = parse(Source("t.sw", text))
    assert errors == [], errors
    return module.items


def errors(text: str):
    return parse(Source("t.sw", text))[1]


def test_state_statement():
    (motion,) = items("motion m\n state lean_back: T-p := u step -2 deg until F_foot <= C"
                      " within 60 s\nend\n")
    (state,) = motion.body
    assert isinstance(state, nodes.StateStmt)
    (until,) = state.exits
    cond = until.condition
    assert (until.dwell, until.goto, state.at_limit) == (None, None, None)
    assert (state.name.text, state.target.text, cond.sensor.text, cond.op.text) == (
        "lean_back", "T-p", "F_foot", "<=")
    assert (state.step.number.text, state.step.number.value, state.step.unit.text) == (
        "-2", -2.0, "deg")
    assert cond.threshold is None  # taught
    duration = state.within.duration
    assert (duration.number.value, duration.unit.text, state.within.goto) == (60.0, "s", None)
    assert (state.span.line, state.span.column, state.span.end_column) == (2, 2, 69)
    assert (cond.threshold_span.column, cond.threshold_span.end_column) == (56, 57)
    assert (cond.span.column, cond.span.end_column) == (46, 57)


def test_header_statements_and_hyphenated_names():
    (motion,) = items('motion m\n robot "robots/x.yaml"\n rate 5Hz\n balance buttock p 5.0 i 0.3\n'
                      " init T-p = 0 deg, lK-p = +90 deg, H-p = -90 deg\n"
                      " state s: lK-p := u step +1.5e0 deg until rH-r >= 38N\nend\n")
    robot, rate, balance, init, state = motion.body
    assert robot.is_path and robot.name.text == "robots/x.yaml"
    assert (rate.rate.number.value, rate.rate.unit.text) == (5.0, "Hz")
    assert [(g.name.text, g.value.value) for g in balance.gains] == [("p", 5.0), ("i", 0.3)]
    assert [(a.target.text, a.value.number.value) for a in init.assignments] == [
        ("T-p", 0.0), ("lK-p", 90.0), ("H-p", -90.0)]
    threshold = state.exits[0].condition.threshold
    assert threshold.unit.text == "N" and threshold.number.value == 38.0
    assert state.step.number.text == "+1.5e0"


def test_groups_uses_sequences():
    use, group, seq = items('use "move_forward.sw"\ngroup H-r = lH-r, -rH-r\n'
                            "sequence carry_bag\n  move_forward x4\n  rotate_right\nend\n")
    assert use.path == "move_forward.sw"
    assert [(m.name.text, m.mirrored) for m in group.members] == [("lH-r", False), ("rH-r", True)]
    assert [(i.name.text, i.repeat) for i in seq.items] == [("move_forward", 4),
                                                            ("rotate_right", None)]


def test_keywords_are_names_where_a_name_is_expected():
    """Like lark's contextual lexer: `C`, `u`, `end`, `x1` are names after `motion`/`state`."""
    motion, seq = items("motion C\n state u: T-p := u step 1 deg until F_foot >= C\n"
                        " state end: T-p := u step 1 deg until F_foot >= C\nend\n"
                        "sequence x1\n  C x2\n  x4\nend\n")
    assert motion.name.text == "C" and [s.name.text for s in motion.body] == ["u", "end"]
    assert (seq.name.text == "x1"
            and [(i.name.text, i.repeat) for i in seq.items] == [("C", 2), ("x4", None)])


def test_keywords_are_whole_words():
    """`untilK-p` is a name, not `until K-p` (lark's own lexer would split it)."""
    (d,) = errors("motion m\n state s: T-p := u step 1 deg untilK-p >= C\nend\n")
    assert d.code == "SW001" and "untilK-p" in d.message


def test_comments_are_collected():
    module, _ = parse(Source("t.sw", "# a\nmotion m # b\n"
                                     " state s: T-p := u step 1 deg until F_foot >= C\nend # c\n"))
    assert [(c.text, c.line, c.column) for c in module.comments] == [("# a", 1, 1), ("# b", 2, 10),
                                                                      ("# c", 4, 5)]


@pytest.mark.parametrize("text, message, line, column", [
    ("motion m\n state s: T-p = u step 1 deg until F_foot >= C\nend\n",
     "unexpected `=`; expected `:=`", 2, 15),
    ("motion m\n state s: T-p := u step until F_foot >= C\nend\n",
     "unexpected `until`; expected a number", 2, 25),
    ("motion m\n state s: T-p := u step 1 deg until F_foot => C\nend\n",
     "unexpected `=`; expected `<=` or `>=`", 2, 44),
    ("motion m\n state s: T-p := u step 1 deg until F_foot >= C\n",
     "unexpected end of file; expected one of `balance`, `end`, `init`, `rate`, `robot`, `state`",
     2, 48),
    ("motion m\n rate 5 Hz\nmotion n\n rate 5 Hz\nend\n", "unexpected `motion`", 3, 1),
    ("@", "unexpected character `@`; expected one of `group`, `motion`, `sequence`, `use`", 1, 1),
])
def test_syntax_errors(text, message, line, column):
    (d,) = errors(text)
    assert d.code == "SW001" and d.message.startswith(message), d.message
    assert (d.span.line, d.span.column) == (line, column)


def test_unclosed_motion_helps():
    (d,) = errors("motion m\n rate 5 Hz\nmotion n\n rate 5 Hz\nend\n")
    assert d.help == "close `m` with `end`"


@pytest.mark.parametrize("path", sorted(MOTIONS.glob("*.sw")), ids=lambda p: p.name)
def test_shipped_motions_parse(path):
    assert items(path.read_text())


def test_the_fast_scanner_refuses_a_grammar_with_a_terminal_it_does_not_scan():
    """A terminal added to sw.lark without its group in the scanner fails at construction,
    instead of silently never being lexed."""
    from importlib import resources

    from lark import Lark

    from seatedwalk_dsl.lalr import Driver, GrammarMismatch, tables_of
    from seatedwalk_dsl.syntax import _OPTIONS, _Build, parser

    Driver(tables_of(parser()), _Build())  # the shipped grammar agrees
    text = resources.files("seatedwalk_dsl.grammars").joinpath("sw.lark").read_text()
    text = text.replace('use_decl: "use" STRING', 'use_decl: "use" (STRING | QUOTED)')
    text += "\nQUOTED: /'[^'\\n]*'/\n"
    with pytest.raises(GrammarMismatch, match="not scanned \\['QUOTED'\\]"):
        Driver(tables_of(Lark(text, **_OPTIONS)), _Build())
