"""`sw fmt`: canonical, idempotent, comment-preserving, and the IR is unchanged."""

from __future__ import annotations

from helpers import MOTION, check_files, sw
from seatedwalk_dsl import ir
from seatedwalk_dsl.fmt import format_module
from seatedwalk_dsl.source import Source
from seatedwalk_dsl.syntax import parse

MESSY = """\
# header comment
use   "lib.sw"   # the library
group  K2 =lK-p ,-rK-p
motion   m   # trailing on the header
  robot musashi_olegs
  rate 5Hz
    # own-line comment before init


  init T-p=0 deg,
       K-p = 90 deg   # inside a statement
       , H-p=-90 deg
  state a: T-p:=u step -2deg until F_foot<=C
  state longer_name :K2 := u step +1 deg until lK-p>=1.2 rad within 60s # why
  # before end

end
sequence s
  m   x2
      lib_motion
end
# the end
"""
CANONICAL = """\
# header comment
use "lib.sw"  # the library

group K2 = lK-p, -rK-p

motion m  # trailing on the header
    robot musashi_olegs
    rate 5 Hz
    # own-line comment before init

    # inside a statement
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg
    state a:           T-p := u step -2 deg until F_foot <= C
    state longer_name: K2 := u step +1 deg until lK-p >= 1.2 rad within 60 s  # why
    # before end
end

sequence s
    m x2
    lib_motion
end
# the end
"""


def fmt(text: str) -> str:
    module, errors = parse(Source("x.sw", text))
    assert errors == []
    return format_module(module, Source("x.sw", text))


def test_canonical_form():
    assert fmt(MESSY) == CANONICAL


def test_idempotent():
    assert fmt(CANONICAL) == CANONICAL
    assert fmt(fmt(MOTION)) == fmt(MOTION)


def test_comments_all_kept():
    def comments(text):
        return sorted(line[line.index("#"):].strip() for line in text.splitlines() if "#" in line)
    assert comments(fmt(MESSY)) == comments(MESSY)


def test_same_ir(tmp_path):
    lib = MOTION.replace("motion m", "motion lib_motion")
    before, d1 = check_files(tmp_path / "a", {"x.sw": MESSY, "lib.sw": lib}, "x.sw")
    after, d2 = check_files(tmp_path / "b", {"x.sw": fmt(MESSY), "lib.sw": lib}, "x.sw")
    assert before is not None and after is not None, (d1, d2)
    assert ir.comparable(before) == ir.comparable(after)


def test_check_and_write(tmp_path):
    path = tmp_path / "x.sw"
    path.write_text(MESSY)
    status, out, _ = sw("fmt", "--check", "x.sw", cwd=tmp_path)
    assert status == 1 and out == "would reformat x.sw\n"
    assert path.read_text() == MESSY  # --check changes nothing
    status, out, _ = sw("fmt", "x.sw", cwd=tmp_path)
    assert status == 0 and out == CANONICAL and path.read_text() == MESSY
    status, _, err = sw("fmt", "-w", "x.sw", cwd=tmp_path)
    assert status == 0 and "reformatted x.sw" in err
    assert path.read_text() == CANONICAL
    status, out, _ = sw("fmt", "--check", "x.sw", cwd=tmp_path)
    assert status == 0 and out == ""


def test_syntax_error_is_not_formatted(tmp_path):
    path = tmp_path / "x.sw"
    path.write_text("motion m\n  state a T-p := u step 1 deg until F_foot <= C\nend\n")
    status, _, err = sw("fmt", "-w", "x.sw", cwd=tmp_path)
    assert status == 1 and "SW001" in err and "not formatted" in err
    assert "state a T-p" in path.read_text()


def test_bad_bytes_are_not_formatted(tmp_path):
    (tmp_path / "x.sw").write_bytes(b"motion \xff\n")
    status, _, err = sw("fmt", "x.sw", cwd=tmp_path)
    assert status == 1 and "SW002" in err and "Traceback" not in err


EXITS = """\
motion paddle
  on F_lhip>=900 raw for 0.4s->fail   # guard
  state lift: lH-p:=u step -2deg until F_lfoot<=0N for 0.4 s within 30s
  state plant :lH-p := u step +2 deg until F_lfoot >= C for 0.2 s  # first
     until lH-p>=-60 deg->lift


     # the time bound
     within 20 s -> retract
     at limit->stop # limits

  state pull: lK-p := u step +2 deg   # pulls
    until ((lK-p >= 88 deg or F_lfoot >= 30 N)) and (F_rfoot <= 5 N) -> loop
  state retract: lH-p := u step -1 deg until lH-p <= -90 deg or (F_lfoot >= 1 N  # back
      and F_rfoot >= 1 N)
  state hold: lH-p := u step -1 deg until F_lfoot >= 1 N within 5 s at limit
end
"""
EXITS_CANONICAL = """\
motion paddle
    on F_lhip >= 900 raw for 0.4 s -> fail  # guard
    state lift:    lH-p := u step -2 deg until F_lfoot <= 0 N for 0.4 s within 30 s
    state plant:   lH-p := u step +2 deg
        until F_lfoot >= C for 0.2 s  # first
        until lH-p >= -60 deg -> lift
        # the time bound
        within 20 s           -> retract
        at limit              -> stop  # limits

    state pull:    lK-p := u step +2 deg  # pulls
        until (lK-p >= 88 deg or F_lfoot >= 30 N) and F_rfoot <= 5 N -> loop
    # back
    state retract: lH-p := u step -1 deg until lH-p <= -90 deg or F_lfoot >= 1 N and F_rfoot >= 1 N
    state hold:    lH-p := u step -1 deg
        until F_lfoot >= 1 N
        within 5 s
        at limit
end
"""


def test_exits_canonical_form():
    """One line while a state has one `until` and no `->` nor `at limit`; else a clause a
    line, their `->`s aligned; no blank line inside a state; the fewest parentheses."""
    assert fmt(EXITS) == EXITS_CANONICAL
    assert fmt(EXITS_CANONICAL) == EXITS_CANONICAL


def test_exits_keep_their_comments_where_they_were():
    text = ("motion m\n  state a: T-p := u step 1 deg until F_foot >= C  # one\n"
            "    until F_lfoot >= 1 N -> a  # two\n  # between\n  within 5 s  # three\n"
            "  on F_lfoot >= 80 N -> stop # four\nend\n")
    assert fmt(text) == (
        "motion m\n    state a: T-p := u step 1 deg\n"
        "        until F_foot >= C          # one\n"
        "        until F_lfoot >= 1 N -> a  # two\n"
        "        # between\n"
        "        within 5 s              # three\n"  # aligned with the next line's
        "    on F_lfoot >= 80 N -> stop  # four\nend\n")


def _shape(node):
    """A node as plain data without its spans: what `fmt` must keep."""
    if isinstance(node, list):
        return [_shape(n) for n in node]
    if hasattr(node, "__dataclass_fields__"):
        return (type(node).__name__, *(_shape(getattr(node, f)) for f in node.__dataclass_fields__
                                       if f not in ("span", "threshold_span", "repeat_span",
                                                    "path_span")))
    return node


def test_exits_parse_back_to_the_same_nodes():
    for text in (EXITS, MESSY):
        before = parse(Source("x.sw", text))[0]
        after = parse(Source("x.sw", fmt(text)))[0]
        assert _shape(after.items) == _shape(before.items)


def test_exits_same_ir(tmp_path):
    before, d1 = check_files(tmp_path / "a", {"x.sw": EXITS}, "x.sw")
    after, d2 = check_files(tmp_path / "b", {"x.sw": fmt(EXITS)}, "x.sw")
    assert before is not None and after is not None, (d1, d2)
    assert ir.comparable(before) == ir.comparable(after)
