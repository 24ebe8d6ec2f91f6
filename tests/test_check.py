"""Every check: a failing example and a passing one, per code.

The passing example differs from the failing one only in the mistake, so each
pair shows exactly what the check is about.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from helpers import MOTION, check_files, codes
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.diagnostic import CODES


def edit(old: str, new: str, text: str = MOTION) -> str:
    assert old in text, old
    return text.replace(old, new)


ROBOT_NO_BUTTOCK = """\
name: stool_bot
joints:
  T-r: {lower: -30, upper: 30, max_speed: 30, default: 0}
  T-p: {lower: -40, upper: 40, max_speed: 30, default: 0}
  K-p: {lower: 0, upper: 140, max_speed: 40, default: 90}
safety: {state_timeout_s: 30, stale_after_s: 0.5, safe_joint_speed: 10}
sensors:
  F_foot: {unit: N, source: loadcell, range: [0, 500]}
"""
ROBOT_WITH_BUTTOCK = ROBOT_NO_BUTTOCK + """\
  F_lhip: {unit: raw, source: fsr, range: [0, 4]}
  F_rhip: {unit: raw, source: fsr, range: [0, 4]}
buttock: {joint: T-r, left: F_lhip, right: F_rhip}
"""
STOOL = """\
motion s
    robot "stool.yaml"
    balance buttock p 5.0 i 0.3
    state push: K-p := u step -1 deg until F_foot >= 10 N
end
"""


def nested(depth: int) -> str:
    """A motion inside `depth` sequences, each containing the next."""
    lines = [MOTION]
    for i in range(depth):
        inner = f"s{i + 1}" if i + 1 < depth else "m"
        lines.append(f"sequence s{i}\n    {inner} x1\nend\n")
    return "\n".join(lines)


# the first state's target and condition, for the task-space rows
LEAN_BACK = "T-p := u step -2 deg until F_foot <= 0 N"

# code -> (failing files, passing files); "m.sw" is the file checked.
CASES = {
    "SW001": ({"m.sw": edit("state extend:", "state extend")}, {"m.sw": MOTION}),
    "SW006": ({"m.sw": 'use "other.sw"\n' + MOTION},
              {"m.sw": 'use "other.sw"\n' + MOTION, "other.sw": edit("motion m", "motion o")}),
    "SW101": ({"m.sw": edit("K-p := u step -3", "lK-q := u step -3")},
              {"m.sw": edit("K-p := u step -3", "lK-p := u step -3")}),
    "SW102": ({"m.sw": edit("until F_foot <= 0 N", "until F_fot <= 0 N")}, {"m.sw": MOTION}),
    "SW103": ({"m.sw": MOTION + "sequence s\n    mm x2\nend\n"},
              {"m.sw": MOTION + "sequence s\n    m x2\nend\n"}),
    "SW104": ({"m.sw": edit("robot musashi_olegs", "robot musashi_olegz")},
              {"m.sw": STOOL.replace("    balance buttock p 5.0 i 0.3\n", ""),
               "stool.yaml": ROBOT_NO_BUTTOCK}),
    "SW105": ({"m.sw": edit("step -3 deg", "step -3 degs")}, {"m.sw": MOTION}),
    "SW106": ({"m.sw": 'use "other.sw"\n' + MOTION,
               "other.sw": 'use "m.sw"\n' + edit("motion m", "motion o")},
              {"m.sw": 'use "other.sw"\n' + MOTION, "other.sw": edit("motion m", "motion o")}),
    "SW107": ({"m.sw": edit("state lean_fwd:  ", "state lean_back: ")}, {"m.sw": MOTION}),
    "SW108": ({"m.sw": MOTION + "\n" + MOTION},
              {"m.sw": MOTION + "\n" + edit("motion m", "motion o")}),
    "SW109": ({"m.sw": "group K2 = lK-p, -rK-q\n" + edit("K-p := u step -3", "K2 := u step -3")},
              {"m.sw": "group K2 = lK-p, rK-p\n" + edit("K-p := u step -3", "K2 := u step -3")}),
    "SW110": ({"m.sw": "motion m\n    init T-p = 0 deg\nend\n"}, {"m.sw": MOTION}),
    "SW111": ({"m.sw": edit("rate 5 Hz", "rate 5 Hz\n    rate 10 Hz")}, {"m.sw": MOTION}),
    "SW112": ({"m.sw": MOTION.replace("motion m", "motion x2")},
              {"m.sw": MOTION.replace("motion m", "motion x2b")}),
    "SW113": ({"m.sw": edit("motion m", "motion m(load = 5 N, load = 6 N)")},
              {"m.sw": edit("motion m", "motion m(load = 5 N, lift = 6 N)")}),
    "SW114": ({"m.sw": edit("    state lean_back:", "    sensor F_foot = F_lfoot\n"
                            "    state lean_back:")},
              {"m.sw": edit("    state lean_back:", "    sensor left = F_lfoot\n"
                            "    state lean_back:")}),
    "SW115": ({"m.sw": edit("K-p := u step -3 deg", "K-p := u step -3 deg, lK-p := u step 1 deg")},
              {"m.sw": edit("K-p := u step -3 deg", "K-p := u step -3 deg, T-y := u step 1 deg")}),
    "SW121": ({"m.sw": edit("until F_foot <= 0 N", "until F_foot <= 0 N -> extnd")},
              {"m.sw": edit("until F_foot <= 0 N", "until F_foot <= 0 N -> extend")}),
    "SW122": ({"m.sw": edit("state extend:    ", "state next:      ")},
              {"m.sw": edit("state extend:    ", "state nxt:       ")}),
    "SW123": ({"m.sw": edit("motion m", "motion m(knee = 50 deg)").replace(
        "lK-p <= 51.3 deg", "lK-p <= kne")},
              {"m.sw": edit("motion m", "motion m(knee = 50 deg)").replace(
                  "lK-p <= 51.3 deg", "lK-p <= knee")}),
    "SW124": ({"m.sw": edit(LEAN_BACK, "lfot.x := u step +1 cm until lfoot.x >= 0.45 m")},
              {"m.sw": edit(LEAN_BACK, "lfoot.x := u step +1 cm until lfoot.x >= 0.45 m")}),
    "SW125": ({"m.sw": edit(LEAN_BACK, "lfoot.x := u step +1 cm until lfoot.w >= 0.45 m")},
              {"m.sw": edit(LEAN_BACK, "lfoot.x := u step +1 cm until lfoot.x >= 0.45 m")}),
    "SW126": ({"m.sw": edit(LEAN_BACK, "lfoot.y := u step +1 cm until F_foot <= 0 N")},
              {"m.sw": edit(LEAN_BACK, "lfoot.z := u step +1 cm until F_foot <= 0 N")}),
    "SW127": ({"m.sw": edit("H-r = 0 deg", "H-r = 0 deg, lfoot.x = 0.4 m")},
              {"m.sw": edit("H-r = 0 deg", "H-r = 0 deg, lH-y = 0 deg")}),
    "SW201": ({"m.sw": edit("step -3 deg", "step -3")}, {"m.sw": MOTION}),
    "SW202": ({"m.sw": edit("step -3 deg", "step -3 N")},
              {"m.sw": edit("step -3 deg", "step -0.05 rad")}),
    "SW203": ({"m.sw": edit("F_foot <= 0 N", "F_foot <= 0 deg")},
              {"m.sw": edit("lK-p <= 51.3 deg", "lK-p <= 0.9 rad")}),
    "SW204": ({"m.sw": edit("rate 5 Hz", "rate 5 s")}, {"m.sw": edit("rate 5 Hz", "rate 10 Hz")}),
    "SW205": ({"m.sw": edit("within 60 s", "within 60 Hz")},
              {"m.sw": edit("within 60 s", "within 2 s")}),
    "SW206": ({"m.sw": edit("T-p = 0 deg", "T-p = 0 N")},
              {"m.sw": edit("T-p = 0 deg", "T-p = 0 rad")}),
    "SW207": ({"m.sw": edit("p 5.0 i 0.3", "p 5.0")}, {"m.sw": edit("p 5.0 i 0.3", "i 0.3 p 5.0")}),
    "SW208": ({"m.sw": edit("step -3 deg", "step -3e309 deg")},
              {"m.sw": edit("step -3 deg", "step -3e0 deg")}),
    "SW209": ({"m.sw": edit("until F_foot <= 0 N", "until F_foot <= 0 N for 0.4 Hz")},
              {"m.sw": edit("until F_foot <= 0 N", "until F_foot <= 0 N for 0.4 s")}),
    "SW210": ({"m.sw": edit("motion m", "motion m(knee = 50 deg)") +
               "sequence s\n    m(knee = 50 N) x2\nend\n"},
              {"m.sw": edit("motion m", "motion m(knee = 50 deg)") +
               "sequence s\n    m(knee = 0.8 rad) x2\nend\n"}),
    "SW211": ({"m.sw": edit("    state lean_back:", "    sensor mix = F_lfoot - F_lhip\n"
                            "    state lean_back:")},
              {"m.sw": edit("    state lean_back:", "    sensor mix = F_lhip - F_rhip\n"
                            "    state lean_back:")}),
    "SW212": ({"m.sw": edit("F_foot >= 75.8 N", "F_foot >= 0 * C")},
              {"m.sw": edit("F_foot >= 75.8 N", "F_foot >= 0.9 * C")}),
    "SW301": ({"m.sw": edit("K-p = 90 deg", "K-p = 200 deg")},
              {"m.sw": edit("K-p = 90 deg", "K-p = 100 deg")}),
    "SW302": ({"m.sw": edit("lK-p <= 51.3 deg", "lK-p <= -10 deg")}, {"m.sw": MOTION}),
    "SW303": ({"m.sw": edit("step -3 deg", "step -20 deg")},
              {"m.sw": edit("step -3 deg", "step -8 deg")}),
    # the foot straight out (lK-p 10 deg): it cannot go 1 cm further forward, only back
    "SW304": ({"m.sw": edit("K-p = 90 deg", "K-p = 10 deg").replace(
        LEAN_BACK, "lfoot.x := u step +1 cm until F_foot <= 0 N")},
              {"m.sw": edit("K-p = 90 deg", "K-p = 10 deg").replace(
                  LEAN_BACK, "lfoot.x := u step -1 cm until F_foot <= 0 N")}),
    "SW305": ({"m.sw": edit(LEAN_BACK, "lfoot.x := u step +1 cm until torso.x >= 0.5 m")},
              {"m.sw": edit(LEAN_BACK, "lfoot.x := u step +1 cm until torso.x >= 0.2 m")}),
    "SW401": ({"m.sw": edit("step -3 deg", "step 0 deg")}, {"m.sw": MOTION}),
    "SW402": ({"m.sw": edit("K-p := u step -3 deg until lK-p <= 51.3 deg",
                            "K-p := u step +2 deg until lK-p <= 40 deg")},
              {"m.sw": edit("K-p := u step -3 deg until lK-p <= 51.3 deg",
                            "K-p := u step -2 deg until lK-p <= 40 deg")}),
    "SW403": ({"m.sw": edit("T-p := u step -2 deg until F_foot <= 0 N",
                            "T-p := u step -2 deg until lK-p <= 40 deg")},
              {"m.sw": edit("T-p := u step -2 deg until F_foot <= 0 N",
                            "T-p := u step -2 deg until T-p <= -20 deg")}),
    "SW404": ({"m.sw": edit("until F_foot <= 0 N", "until F_foot <= 0 N -> lean_fwd")},
              {"m.sw": edit("until F_foot <= 0 N", "until F_foot <= 0 N -> extend")}),
    "SW405": ({"m.sw": edit("lK-p >= 90 deg within", "lK-p >= 90 deg -> lean_back within")},
              {"m.sw": edit("lK-p >= 90 deg within", "lK-p >= 90 deg -> loop within")}),
    "SW406": ({"m.sw": edit("lK-p >= 90 deg within", "lK-p >= 90 deg for 60 s within")},
              {"m.sw": edit("lK-p >= 90 deg within", "lK-p >= 90 deg for 1 s within")}),
    "SW407": ({"m.sw": edit("until F_foot <= 0 N", "until F_foot <= C until T-p <= C")},
              {"m.sw": edit("until F_foot <= 0 N", "until F_foot <= C until T-p <= C_lean")}),
    "SW408": ({"m.sw": edit("    state lean_back:", "    on F_lhip >= C -> fail\n"
                            "    state lean_back:")},
              {"m.sw": edit("    state lean_back:", "    on F_lhip >= 3 raw -> fail\n"
                            "    state lean_back:")}),
    "SW409": ({"m.sw": edit("motion m", "motion m(knee = 150 deg)").replace(
        "K-p = 90 deg", "K-p = knee")},
              {"m.sw": edit("motion m", "motion m(knee = 100 deg)").replace(
                  "K-p = 90 deg", "K-p = knee")}),
    "SW501": ({"m.sw": MOTION + "sequence a\n    b x1\nend\nsequence b\n    a x1\nend\n"},
              {"m.sw": MOTION + "sequence a\n    b x1\nend\nsequence b\n    m x1\nend\n"}),
    "SW502": ({"m.sw": MOTION + "sequence s\n    m x0\nend\n"},
              {"m.sw": MOTION + "sequence s\n    m\nend\n"}),
    "SW503": ({"m.sw": MOTION + "sequence s\nend\n"},
              {"m.sw": MOTION + "sequence s\n    m x1\nend\n"}),
    "SW504": ({"m.sw": nested(70)}, {"m.sw": nested(20)}),
    "SW505": ({"m.sw": edit("motion m", "motion m(knee = 50 deg)").replace(
        "lK-p <= 51.3 deg", "lK-p <= knee") + "sequence s\n    m(knee = 200 deg)\nend\n"},
              {"m.sw": edit("motion m", "motion m(knee = 50 deg)").replace(
                  "lK-p <= 51.3 deg", "lK-p <= knee") + "sequence s\n    m(knee = 45 deg)\nend\n"}),
    "SW601": ({"m.sw": edit("T-p := u step -2 deg", "T-r := u step -2 deg")},
              {"m.sw": edit("T-p := u step -2 deg", "T-r := u step -2 deg").replace(
                  "    balance buttock p 5.0 i 0.3\n", "")}),
    "SW602": ({"m.sw": STOOL, "stool.yaml": ROBOT_NO_BUTTOCK},
              {"m.sw": STOOL, "stool.yaml": ROBOT_WITH_BUTTOCK}),
    "SW603": ({"m.sw": edit("balance buttock", "balance butock")}, {"m.sw": MOTION}),
}


@pytest.mark.parametrize("code", sorted(CASES))
def test_check_fails_then_passes(code, tmp_path):
    bad, good = CASES[code]
    _, found = check_files(tmp_path / "bad", bad, "m.sw")
    assert code in codes(found), [f"{d.code} {d.message}" for d in found]
    hit = next(d for d in found if d.code == code)
    assert hit.severity == CODES[code][0]
    assert hit.filename.endswith(".sw")

    program, clean = check_files(tmp_path / "good", good, "m.sw")
    assert code not in codes(clean), [f"{d.code} {d.message}" for d in clean]
    assert [d for d in clean if d.severity == "error"] == []
    assert program is not None


def test_every_code_has_a_test():
    """Codes outside this table are tested where their input lives."""
    elsewhere = {"SW002", "SW003", "SW004", "SW005",  # test_source.py
                 "SW701", "SW702", "SW703", "SW704", "SW705", "SW706",  # test_thresholds.py
                 "SW707"}
    assert set(CODES) == set(CASES) | elsewhere


def test_all_problems_reported_in_one_pass(check):
    text = (edit("step -3 deg", "step -3 degs")
            .replace("F_foot <= 0 N", "F_fot <= 0 N")
            .replace("K-p = 90 deg", "K-p = 200 deg")
            .replace("rate 5 Hz", "rate 5 s")) + "sequence s\n    nope x0\nend\n"
    _, found = check(text)
    assert {"SW105", "SW102", "SW301", "SW204", "SW103", "SW502"} <= set(codes(found))


def test_later_blocks_checked_after_a_syntax_error(check):
    broken = edit("state extend:", "state extend")
    later = edit("motion m", "motion o").replace("step -2 deg", "step -2 degs")
    _, found = check(broken + "\n" + later)
    assert codes(found).count("SW001") == 1
    assert "SW105" in codes(found)  # in the motion after the broken one


def test_several_syntax_errors_in_one_motion(check):
    text = edit("state extend:", "state extend").replace("step +2 deg until F_foot >= 75.8 N",
                                                         "step +2 deg until F_foot = 75.8 N")
    _, found = check(text)
    assert [d.span.line for d in found if d.code == "SW001"] == [7, 8]


def test_sequence_naming_a_broken_motion_is_not_also_unknown(check):
    _, found = check(edit("state extend:", "state extend") + "sequence s\n    m x2\nend\n")
    assert codes(found) == ["SW001"]


def test_did_you_mean(check):
    _, found = check(edit("K-p := u step -3", "lk-p := u step -3"))
    (d,) = [d for d in found if d.code == "SW101"]
    assert d.help == "did you mean `lK-p`?"
    assert (d.span.line, d.span.column, d.span.end_column) == (7, 23, 27)


def test_mirrored_group_sensor_direction(check):
    """H-r drives rH-r = -u: stepping u up moves rH-r down."""
    wrong = edit("K-p := u step -3 deg until lK-p <= 51.3 deg",
                 "H-r := u step +2 deg until rH-r >= -20 deg")
    right = edit("K-p := u step -3 deg until lK-p <= 51.3 deg",
                 "H-r := u step +2 deg until rH-r <= -20 deg")
    assert "SW402" in codes(check(wrong)[1])
    assert "SW402" not in codes(check(right)[1])


def test_balancer_joint_as_sensor_is_moved_by_the_balancer(check):
    text = edit("T-p := u step -2 deg until F_foot <= 0 N",
                "T-p := u step -2 deg until T-r >= 1 deg")
    assert "SW403" not in codes(check(text)[1])
    assert "SW403" in codes(check(text.replace("    balance buttock p 5.0 i 0.3\n", ""))[1])


def test_group_in_init_sets_members_mirrored(check):
    program, found = check(edit("H-r = 0 deg", "H-r = 10 deg"))
    assert not found
    p_init = program.motions["m"].p_init
    assert p_init["lH-r"].value == 10 and p_init["rH-r"].value == -10
    assert p_init["lK-p"].value == 90 and p_init["T-y"].value == 0  # robot default


def test_state_timeout_defaults_to_robot(check):
    program, _ = check(MOTION)
    states = program.motions["m"].states
    assert [(s.timeout_s, s.timeout_from) for s in states] == [
        (60.0, "robot"), (60.0, "robot"), (60.0, "robot"), (60.0, "within")]


def test_units_are_converted_to_the_targets(check):
    program, _ = check(edit("step -3 deg", "step -0.05 rad").replace("lK-p <= 51.3 deg",
                                                                     "lK-p <= 0.9 rad"))
    state = program.motions["m"].states[1]
    assert state.step.unit == "deg" and state.step.value == pytest.approx(-2.8648, abs=1e-4)
    assert state.primary.threshold.value.value == pytest.approx(51.566, abs=1e-3)


# -- numbers: finite and in range ------------------------------------------------------------

@pytest.mark.parametrize("old, new, code, words", [
    ("rate 5 Hz", "rate 1e309 Hz", "SW204", "rate `1e309 Hz` is too large to be a number"),
    ("rate 5 Hz", "rate 1e-320 Hz", "SW204", "below the lowest rate, 0.01 Hz"),
    ("rate 5 Hz", "rate 5000 Hz", "SW204", "above the highest rate, 1000 Hz"),
    ("rate 5 Hz", "rate -5 Hz", "SW204", "rate must be positive"),
    ("rate 5 Hz", "rate " + "9" * 400 + " Hz", "SW204", "characters)"),
    ("within 60 s", "within 1e309 s", "SW205", "too large to be a number"),
    ("within 60 s", "within 1e6 s", "SW205", "longer than a day"),
    ("p 5.0 i 0.3", "p 1e309 i 0.3", "SW207", "gain `p` `1e309` is too large"),
    ("p 5.0 i 0.3", "p 5.0 i -1e309", "SW207", "too large"),
    ("step -3 deg", "step -1e309 deg", "SW208", "step `-1e309 deg` is too large"),
    ("step -3 deg", "step -1e308 rad", "SW208", "too large"),  # finite in rad, not in deg
    ("F_foot <= 0 N", "F_foot <= 1e309 N", "SW208", "too large"),
    ("T-p = 0 deg", "T-p = 1e309 deg", "SW208", "too large"),
])
def test_numbers_out_of_range_are_errors(check, old, new, code, words):
    program, found = check(edit(old, new))
    hits = [d for d in found if d.code == code]
    assert program is None and hits, [f"{d.code} {d.message}" for d in found]
    assert words in hits[0].message


# -- --rate: a compile input ------------------------------------------------------------------

def at_rate(tmp_path, text: str, rate_hz: float):
    """(program, diagnostics) of `m.sw` holding `text`, compiled with `--rate`."""
    (tmp_path / "m.sw").write_text(text)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        return Loader(rate_hz=rate_hz).program(Path("m.sw"))
    finally:
        os.chdir(cwd)


def test_rate_override_is_every_motions_rate(check, tmp_path):
    program, found = at_rate(tmp_path, MOTION, 2.0)
    assert not found and program.motions["m"].rate_hz == 2.0
    program, found = at_rate(tmp_path, MOTION.replace("    rate 5 Hz\n", ""), 2.0)
    assert not found and program.motions["m"].rate_hz == 2.0


def test_rate_override_is_checked_for_speed_and_says_so(check, tmp_path):
    """-3 deg a tick at 50 Hz is 150 deg/s, above the knees' 40 deg/s (SW303)."""
    _, found = at_rate(tmp_path, MOTION, 50.0)
    hits = [d for d in found if d.code == "SW303"]
    assert hits and all("at --rate 50 Hz" in d.message for d in hits)
    assert "lower --rate" in hits[0].help
    _, found = check(MOTION)  # the file's own 5 Hz: fine
    assert "SW303" not in codes(found)


@pytest.mark.parametrize("rate", [0.0, -5.0, float("inf"), float("nan"), 1e-320, 5000.0])
def test_invalid_rate_override_is_sw204(check, tmp_path, rate):
    program, found = at_rate(tmp_path, MOTION, rate)
    (d,) = [d for d in found if d.code == "SW204"]
    assert program is None and d.message.startswith("--rate ") and "motion `m`" in d.message
    assert (d.span.line, d.filename) == (3, "m.sw")  # the motion's own `rate` line


def test_rate_override_keeps_the_files_rate_checked(check, tmp_path):
    _, found = at_rate(tmp_path, edit("rate 5 Hz", "rate 1e309 Hz"), 5.0)
    assert "SW204" in codes(found)


SEQ_MOTION = "motion m\n    state s: T-p := u step -2 deg until F_foot <= 0 N\nend\n"


def doubling(levels: int) -> str:
    """`s_i` holds `s_{i-1}` twice: 2**levels paths through a graph of `levels` sequences."""
    return SEQ_MOTION + "sequence s0\n    m m\nend\n" + "".join(
        f"sequence s{i}\n    s{i - 1} s{i - 1}\nend\n" for i in range(1, levels))


def test_shared_sequences_are_checked_once(tmp_path):
    """Cycle and depth checks are linear: a sequence reached along 2**39 paths is seen once."""
    import time
    started = time.monotonic()
    program, found = check_files(tmp_path / "a", {"m.sw": doubling(40)}, "m.sw")
    assert time.monotonic() - started < 5
    assert program is not None and [d for d in found if d.severity == "error"] == []
    _, found = check_files(tmp_path / "b", {"m.sw": doubling(80)}, "m.sw")
    deep = sorted(d.message for d in found if d.code == "SW504")
    # s_i nests i + 1 sequences: s64 .. s79 are deeper than 64
    assert len(deep) == 16 and {d.code for d in found} == {"SW504"}
    assert "sequence `s64` nests more than 64 sequences deep" in deep


def test_cycles_are_named_with_their_chain(tmp_path):
    cases = {
        "sequence a\n    b\nend\nsequence b\n    a\nend\n":
            {"sequence `a` contains itself: a -> b -> a",
             "sequence `b` contains itself: b -> a -> b"},
        "sequence a\n    a m\nend\n": {"sequence `a` contains itself: a -> a"},
        # `a` is above the cycle, not on it: only b and c are reported
        "sequence a\n    b c\nend\nsequence b\n    c\nend\nsequence c\n    m b\nend\n":
            {"sequence `b` contains itself: b -> c -> b",
             "sequence `c` contains itself: c -> b -> c"},
    }
    for i, (text, expected) in enumerate(cases.items()):
        _, found = check_files(tmp_path / str(i), {"m.sw": SEQ_MOTION + text}, "m.sw")
        assert {d.message for d in found if d.code == "SW501"} == expected
        assert {d.code for d in found} == {"SW501"}


def test_a_long_cycle_is_one_diagnostic_per_sequence_with_a_short_chain(tmp_path):
    n = 3000
    ring = "".join(f"sequence r{i}\n    r{(i + 1) % n}\nend\n" for i in range(n))
    _, found = check_files(tmp_path, {"m.sw": SEQ_MOTION + ring}, "m.sw")
    assert [d.code for d in found] == ["SW501"] * n
    first = next(d.message for d in found if d.message.startswith("sequence `r0` "))
    assert first == (f"sequence `r0` contains itself: r0 -> r1 -> r2 -> r3 -> r4 -> ... -> "
                     f"r{n - 1} -> r0 (a cycle of {n})")
    assert max(len(d.message) for d in found) < 200


def test_a_reading_too_deep_or_too_large_is_refused_before_it_runs(tmp_path):
    """A reading is compiled into one expression the tick evaluates: nested past 32 levels
    in the text it is a syntax error, and past 32 levels or 256 sensors once its `sensor`s
    are expanded SW211, each reported once (its uses say nothing more)."""
    deep = "abs(" * 40 + "F_foot" + ")" * 40
    _, found = check_files(tmp_path / "a", {"m.sw": edit(
        "until F_foot <= 0 N", f"until {deep} <= 0 N")})
    assert [(d.code, d.message) for d in found] == [
        ("SW001", "a reading nested more than 32 deep")]
    doubled = "".join(f"    sensor a{i} = a{i - 1} + a{i - 1}\n" for i in range(1, 12))
    _, found = check_files(tmp_path / "b", {"m.sw": edit(
        "    state lean_back:", "    sensor a0 = F_foot\n" + doubled + "    state lean_back:")
        .replace("until F_foot <= 0 N", "until a11 <= 0 N")})
    (d,) = found
    assert d.code == "SW211" and d.message.startswith("`a8 + a8` reads 512 sensors")


def test_a_posture_that_takes_longer_than_its_time_bound_is_refused(tmp_path):
    _, found = check_files(tmp_path, {"m.sw": MOTION.replace(
        "end\n", "    state home: go K-p = 90 deg in 5 s within 4 s\nend\n")})
    (d,) = [d for d in found if d.severity == "error"]
    assert d.code == "SW406" and "before the posture is reached" in d.message


@pytest.mark.parametrize("header, line, message", [
    ("motion m(F_foot = 3 N)", None, "a parameter cannot be named `F_foot`: it is a sensor"),
    ("motion m(lK-p = 3 deg)", None, "a parameter cannot be named `lK-p`: it is a joint"),
    ("motion m(knee = 3 deg)", "sensor knee = F_lfoot", "has the name of a parameter"),
    ("motion m", "sensor C_x = F_lfoot", "has the name of a taught value"),
    ("motion m", "sensor abs = F_lfoot", "has the name of a function"),
])
def test_a_name_is_one_thing_in_a_motion(tmp_path, header, line, message):
    text = edit("motion m", header)
    if line:
        text = text.replace("    state lean_back:", f"    {line}\n    state lean_back:")
    _, found = check_files(tmp_path, {"m.sw": text})
    assert [d.code for d in found] == ["SW113" if line is None else "SW114"]
    assert message in found[0].message


@pytest.mark.parametrize("state, code", [
    ("lK-p := u step -3 deg until -1 * lK-p <= -60 deg", "SW402"),
    ("lK-p := u step -3 deg, rK-p := u step 3 deg until lK-p - rK-p >= 30 deg", "SW402"),
    ("lK-p := u step -3 deg, rK-p := u step -3 deg until lK-p - rK-p >= 30 deg", "SW402"),
    ("lK-p := u step -3 deg until T-y + T-p >= 30 deg", "SW403"),
    ("lK-p := u step -3 deg until T-p - lK-p >= 30 deg", None),  # rises: it can come true
    ("lK-p := u step -3 deg until abs(lK-p - 2 * rK-p) >= 30 deg", None),  # abs: cannot tell
])
def test_the_direction_check_reads_a_computed_reading_of_the_states_joints(tmp_path, state,
                                                                           code):
    text = edit("K-p := u step -3 deg until lK-p <= 51.3 deg", state)
    _, found = check_files(tmp_path, {"m.sw": text})
    assert [d.code for d in found if d.severity == "error"] == ([code] if code else [])
