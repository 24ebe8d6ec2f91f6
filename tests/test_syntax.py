"""Source text -> syntax tree: the reference syntax, names, numbers, errors."""

from __future__ import annotations

import pytest

from helpers import MOTIONS
from seatedwalk_dsl import nodes
from seatedwalk_dsl.diagnostic import Span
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
    step = state.drives[0].step
    assert (step.number.text, step.number.value, step.unit.text) == (
        "-2", -2.0, "deg")
    assert type(cond.threshold) is nodes.Taught and cond.threshold.name.text == "C"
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
    assert state.drives[0].step.number.text == "+1.5e0"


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


def test_a_keyword_read_as_a_name_is_said_so():
    """`step until ...`: `until` stands where a parameter may, so the error comes after it;
    the help says why."""
    (d,) = errors("motion m\n state s: T-p := u step until F_foot >= C\nend\n")
    assert d.help.startswith("`until` is read as a name where a name may stand")


@pytest.mark.parametrize("text, message, line, column", [
    ("motion m\n state s: T-p = u step 1 deg until F_foot >= C\nend\n",
     "unexpected `=`; expected `:=`", 2, 15),
    # `until` where a quantity or a parameter may stand is a parameter's name (as lark's
    # contextual lexer reads it): the error is at what follows
    ("motion m\n state s: T-p := u step until F_foot >= C\nend\n",
     "unexpected `F_foot`; expected `,` or `until`", 2, 31),
    ("motion m\n state s: T-p := u step 1 deg until F_foot => C\nend\n",
     "unexpected `=`; expected one of `+`, `-`, `<=` or `>=`", 2, 44),
    ("motion m\n state s: T-p := u step 1 deg until F_foot >= C\n",
     "unexpected end of file; expected a statement or `end`", 2, 48),
    ("motion m\n rate 5 Hz\nmotion n\n rate 5 Hz\nend\n", "unexpected `motion`", 3, 1),
    ("@", "unexpected character `@`; expected one of `group`, `motion`, `sequence`, `use`", 1, 1),
])
def test_syntax_errors(text, message, line, column):
    (d,) = errors(text)
    assert d.code == "SW001" and d.message.startswith(message), d.message
    assert (d.span.line, d.span.column) == (line, column)


@pytest.mark.parametrize("body, message", [
    # only what may come here: not the `,` of an init nor the `)` of a group (LALR rows
    # reduce on those too)
    ("state s: T-p := u step 1 deg until F_foot >= 5 N\n stat x",
     "unexpected `stat`; expected one of `and`, `or`, `for`, `->`, `until`, `within`, "
     "`at limit`, a statement or `end`"),
    ("state s: T-p := u step 1 deg until F_foot >= 5 N -> a b",
     "unexpected `b`; expected one of `until`, `within`, `at limit`, a statement or `end`"),
    ("state s: T-p := u step 1 deg until F_foot >= C within 3 s until lK-p >= C",
     "unexpected `until`; expected one of `->`, `at limit`, a statement or `end`"),
    ("state s: T-p := u step 1 deg until F_foot >= C at edge",
     "unexpected `edge`; expected `limit`"),
    ("state s: T-p := u step 1 deg until F_foot >= C ->", "unexpected `end`; expected a name"),
    ("state s: T-p := u step 1 deg until (F_foot >= C", "unexpected `end`; expected `)`"),
    ("state s: T-p := u step 1 deg until",
     "unexpected `end`; expected one of `(`, `abs`, a name or a number"),
    ("state s: T-p := u step 1 deg", "unexpected `end`; expected `,` or `until`"),
    ("on F_foot >= 5 N", "unexpected `end`; expected `for` or `->`"),
    ("on F_foot >= 5 N for 1 s", "unexpected `end`; expected `->`"),
])
def test_syntax_errors_of_exits(body, message):
    (d,) = errors(f"motion m\n {body}\nend\n")
    assert d.message == message


def test_a_statement_expected_helps():
    (d,) = errors("motion m\n state s: T-p := u step 1 deg until F_foot >= C -> next\n"
                  " stat t: T-p := u step 1 deg until F_foot >= C\nend\n")
    assert d.message.startswith("unexpected `stat`") and "`state`, `on`" in d.help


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


PADDLE = """\
motion paddle
    on F_lhip >= 900 raw for 0.4 s -> fail
    state lift:   lH-p := u step -2 deg until F_lfoot <= 0 N for 0.4 s within 30 s
    state plant:  lH-p := u step +2 deg
        until F_lfoot >= C for 0.2 s
        until lH-p >= -60 deg -> lift
        within 20 s -> retract
        at limit -> stop
    state pull:   lK-p := u step +2 deg
        until (lK-p >= 88 deg or F_lfoot >= 30 N) and F_rfoot <= 5 N -> loop
end
"""


def test_exits_of_a_state():
    (motion,) = items(PADDLE)
    on, lift, plant, pull = motion.body
    assert isinstance(on, nodes.OnStmt) and on.goto.text == "fail"
    assert (on.dwell.number.value, on.condition.sensor.text) == (0.4, "F_lhip")
    assert (on.span.line, on.span.column, on.span.end_column) == (2, 5, 43)
    (until,) = lift.exits
    assert (until.dwell.unit.text, until.goto, lift.within.duration.number.value) == ("s", None,
                                                                                     30.0)
    first, branch = plant.exits
    assert (first.dwell.number.text, first.goto, first.condition.threshold.name.text) == (
        "0.2", None, "C")
    assert branch.goto.text == "lift" and branch.goto.span == Span(6, 34, 6, 38)
    assert (branch.span.line, branch.span.column, branch.span.end_column) == (6, 9, 38)
    assert plant.within.goto.text == "retract" and plant.at_limit.goto.text == "stop"
    assert plant.at_limit.span == Span(8, 9, 8, 25)
    assert (plant.span.line, plant.span.end_line, plant.span.end_column) == (4, 8, 25)
    assert pull.exits[0].goto.text == "loop" and pull.within is None and pull.at_limit is None


def test_exit_clauses_may_leave_out_their_targets():
    (motion,) = items("motion m\n state s: T-p := u step 1 deg until F_foot >= C -> next"
                      " within 2 s at limit\nend\n")
    (state,) = motion.body
    assert (state.within.goto, state.at_limit.goto) == (None, None)
    assert state.at_limit.span == Span(2, 68, 2, 76) == state.span._replace(column=68)


def _shape(cond) -> str:
    if isinstance(cond, nodes.Comparison):
        return cond.sensor.text
    return "(" + f" {cond.op} ".join(_shape(p) for p in cond.parts) + ")"


@pytest.mark.parametrize("condition, shape", [
    ("a >= C and b >= 1 or c >= 1", "((a and b) or c)"),
    ("a >= C or b >= 1 and c >= 1", "(a or (b and c))"),
    ("(a >= C or b >= 1) and c >= 1", "((a or b) and c)"),
    ("(a >= C and b >= 1) and c >= 1", "(a and b and c)"),  # flattened
    ("a >= C and (b >= 1 and (c >= 1))", "(a and b and c)"),
    ("a >= C or (b >= 1 or c >= 1) or d >= 1", "(a or b or c or d)"),
    ("((a >= C))", "a"),  # a parenthesised comparison is that comparison
    ("((a >= C or b >= 1)) and c >= 1", "((a or b) and c)"),
])
def test_conditions(condition, shape):
    (motion,) = items(f"motion m\n state s: T-p := u step 1 deg until {condition}\nend\n")
    assert _shape(motion.body[0].exits[0].condition) == shape


def test_condition_spans_leave_out_their_own_parentheses():
    """A junction runs from its first part to its last, a parenthesised part's parentheses
    included; the exit's span runs to the last parenthesis."""
    text = "motion m\n on ((a >= 1 or b >= 2)) and c >= 3 -> fail\n on (d >= 4) -> stop\nend\n"
    (motion,) = items(text)
    first, second = motion.body
    junction = first.condition
    assert junction.span == Span(2, 5, 2, 36)  # from the first `(`, its part's
    assert junction.parts[0].span == Span(2, 7, 2, 23)  # without its parentheses
    assert second.condition.span == Span(3, 6, 3, 12) and second.span == Span(3, 2, 3, 21)
    (motion,) = items("motion m\n state s: T-p := u step 1 deg until (a >= 1)\nend\n")
    (until,) = motion.body[0].exits
    assert (until.condition.span.end_column, until.span.end_column) == (44, 45)
    assert motion.body[0].span.end_column == 45


def test_the_new_keywords_are_names_where_a_name_is_expected():
    """`for`, `and`, `or`, `on`, `at`, `limit` name states, sensors, targets and motions."""
    (motion,) = items("motion on\n state on: for := u step 1 deg until and >= 1 or or <= 2\n"
                      " state at: limit := u step 1 deg until on >= C -> on\nend\n")
    on, at = motion.body
    assert (motion.name.text, on.name.text, on.target.text, at.exits[0].goto.text) == (
        "on", "on", "for", "on")
    assert [p.sensor.text for p in on.exits[0].condition.parts] == ["and", "or"]


def test_a_keyword_wins_over_a_unit_where_both_may_come():
    """`5 for`: the unit is an optional name, but `for` is the keyword (as in lark's
    contextual lexer), so a number without a unit may be followed by the dwell."""
    (motion,) = items("motion m\n state s: T-p := u step 1 deg until F_foot >= 5 for 1 s\n"
                      " state t: T-p := u step 1 until F_foot >= 5 or F_foot <= 1 and F_foot"
                      " >= 2 at limit\nend\n")
    s, t = motion.body
    assert s.exits[0].condition.threshold.unit is None and s.exits[0].dwell.number.value == 1
    assert t.drives[0].step.unit is None and t.exits[0].condition.op == "or"
    assert t.at_limit is not None
    (d,) = errors("motion m\n state s: T-p := u step 1 deg until F_foot >= 5 on\nend\n")
    assert d.message.startswith("unexpected `end`")  # `on` began a statement


def test_recovery_splits_at_on_and_keeps_exit_lines_with_their_state():
    text = ("motion m\n state s: T-p := u step 1 deg\n   until F_foot >= C -> t\n"
            "   within 5 s = x\n on F_foot >= 1 N =\n"
            " state t: T-p := u step 1 deg\n   until F_foot >= C\n   at limit -> s\nend\n")
    found = errors(text)
    assert [(d.span.line, d.message.split(";")[0]) for d in found] == [
        (4, "unexpected `=`"), (5, "unexpected `=`")]


def test_recovery_parses_on_after_a_statement_that_ends_mid_line():
    """The statement after one that ends mid-line is parsed from there; a statement may be
    followed by another or by `end`."""
    text = ("motion m\n state s: T-p := u step 1 deg until F_foot >= C on F_foot >= 1 N = x\n"
            " init T-p = 5 deg and\nend\n")
    assert [(d.span.line, d.message) for d in errors(text)] == [
        (2, "unexpected `=`; expected one of `and`, `or`, `for` or `->`"),
        (3, "unexpected `and`; expected one of `,`, a statement or `end`")]
