"""Thresholds files validated against their motion; writing them without losing a value."""

from __future__ import annotations

import pytest

from helpers import MOTIONS, check_files, codes
from seatedwalk_dsl.thresholds import sha256

TAUGHT = """\
motion m
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    state lean_back:  T-p := u step -2 deg until F_foot <= C
    state extend:     K-p := u step -3 deg until lK-p <= C
    state lean_fwd:   T-p := u step +2 deg until F_foot >= C
    state bend_knees: K-p := u step +1 deg until lK-p >= C within 60 s
end
"""
GOOD = """\
motion: m
robot: musashi_olegs
taught: {by: paper, backend: hardware, at: "2024-04-01T00:00:00Z"}
thresholds:
  lean_back:  {value: 0.0,  unit: N}
  extend:     {value: 51.3, unit: deg}
  lean_fwd:   {value: 75.8, unit: N}
  bend_knees: {value: 90.0, unit: deg}
"""


def run(tmp_path, thresholds: str | None, text: str = TAUGHT, **kw):
    files = {"m.sw": text}
    if thresholds is not None:
        files["m.thresholds.yaml"] = thresholds
    return check_files(tmp_path, files, "m.sw", **kw)


def test_values_are_applied(tmp_path):
    program, found = run(tmp_path, GOOD)
    assert found == []
    values = [s.primary.threshold.value.value for s in program.motions["m"].states]
    assert values == [0.0, 51.3, 75.8, 90.0]
    assert program.motions["m"].states[0].primary.threshold.source == "m.thresholds.yaml"


def test_rad_is_converted(tmp_path):
    program, found = run(tmp_path, GOOD.replace("{value: 51.3, unit: deg}",
                                                "{value: 0.9, unit: rad}"))
    assert found == []
    assert (program.motions["m"].states[1].primary.threshold.value.value
            == pytest.approx(51.566, 1e-4))


def test_no_file_is_a_warning_in_lint_and_an_error_in_run(tmp_path):
    program, found = run(tmp_path, None)
    assert codes(found) == ["SW701"] and found[0].severity == "warning"
    assert "lean_back" in found[0].message and program is not None
    program, found = run(tmp_path, None, missing_is_error=True)
    assert codes(found) == ["SW701"] and found[0].severity == "error" and program is None


def test_missing_state_and_null_value(tmp_path):
    text = (GOOD.replace("  extend:     {value: 51.3, unit: deg}\n", "")
            .replace("value: 90.0", "value: null"))
    _, found = run(tmp_path, text)
    assert codes(found) == ["SW701", "SW701"]
    assert {d.filename for d in found} == {"m.sw", "m.thresholds.yaml"}
    null = next(d for d in found if d.filename == "m.thresholds.yaml")
    assert null.span.line == 7  # bend_knees, one line up after extend was removed


def test_the_papers_unit_slip_is_caught(tmp_path):
    """Rotate-Left's C_4 printed as `0.0 deg` for the force F_rfoot."""
    text = (MOTIONS / "rotate_left.thresholds.yaml").read_text().replace(
        "lift_right:  {value: 0.0, unit: N}", "lift_right:  {value: 0.0, unit: deg}")
    _, found = check_files(tmp_path, {"rotate_left.sw": (MOTIONS / "rotate_left.sw").read_text(),
                                      "rotate_left.thresholds.yaml": text}, "rotate_left.sw")
    (d,) = found
    assert d.code == "SW702" and d.severity == "error"
    assert "`F_rfoot` is in `N`" in d.message and d.filename == "rotate_left.thresholds.yaml"
    line = text.splitlines()[d.span.line - 1]
    assert line[d.span.column - 1:d.span.end_column - 1] == "deg"


def test_unknown_unit(tmp_path):
    _, found = run(tmp_path, GOOD.replace("unit: N}", "unit: newton}", 1))
    assert codes(found) == ["SW702"]


def test_state_that_no_longer_exists(tmp_path):
    _, found = run(tmp_path, GOOD + "  old_state:  {value: 1.0, unit: N}\n")
    assert codes(found) == ["SW703"] and found[0].span.line == 9


def test_stale_hash_is_a_warning_and_matching_hash_is_clean(tmp_path):
    _, found = run(tmp_path, GOOD.replace("robot:", f"source_sha256: {'3f0c' * 16}\nrobot:"))
    assert codes(found) == ["SW704"] and found[0].severity == "warning"
    _, found = run(tmp_path, GOOD.replace("robot:", f"source_sha256: {sha256(TAUGHT)}\nrobot:"))
    assert found == []


@pytest.mark.parametrize("text", [
    "- just\n- a list\n",
    "",
    "motion: [unclosed\n",
    "motion: m\nthresholds:\n  extend: {value: fast, unit: deg}\n",
    "motion: m\nthresholds: {}\nextra_key: 1\n",
    "thresholds: {}\n",
])
def test_malformed_files(tmp_path, text):
    program, found = run(tmp_path, text)
    assert "SW705" in codes(found) and program is None
    for d in found:
        assert 1 <= d.span.line <= max(1, len(text.splitlines()) + 1)


def test_file_for_another_motion_or_robot(tmp_path):
    _, found = run(tmp_path, GOOD.replace("motion: m", "motion: other"))
    assert codes(found) == ["SW706"]
    _, found = run(tmp_path, GOOD.replace("robot: musashi_olegs", "robot: other_bot"))
    assert codes(found) == ["SW706"]


def test_value_for_a_fixed_threshold_is_ignored(tmp_path):
    text = TAUGHT.replace("lK-p <= C", "lK-p <= 51.3 deg")
    program, found = run(tmp_path, GOOD.replace("{value: 51.3", "{value: 40.0"), text)
    assert codes(found) == ["SW707"]
    assert program.motions["m"].states[1].primary.threshold.value.value == 51.3


def test_taught_joint_threshold_outside_limits(tmp_path):
    _, found = run(tmp_path, GOOD.replace("value: 51.3", "value: 151.3"))
    assert codes(found) == ["SW302"] and found[0].filename == "m.thresholds.yaml"


def test_several_motions_in_one_file(tmp_path):
    text = TAUGHT + "\n" + TAUGHT.replace("motion m", "motion n")
    body = "\n".join(GOOD.splitlines()[3:])
    indented = "\n".join("    " + line for line in body.splitlines())
    multi = f"robot: musashi_olegs\nmotions:\n  m:\n{indented}\n  n:\n{indented}\n"
    program, found = run(tmp_path, multi, text)
    assert found == [], found
    assert program.motions["n"].states[2].primary.threshold.value.value == 75.8


def test_thresholds_option_picks_another_profile(tmp_path):
    (tmp_path / "sim.yaml").write_text(GOOD.replace("75.8", "12.5"))
    from pathlib import Path

    program, found = run(tmp_path, GOOD, thresholds_file=Path("sim.yaml"))
    assert found == []
    assert program.motions["m"].states[2].primary.threshold.value.value == 12.5


def test_used_motion_takes_thresholds_next_to_its_own_file(tmp_path):
    files = {"main/carry.sw": 'use "../lib/m.sw"\nsequence c\n    m x2\nend\n',
             "lib/m.sw": TAUGHT, "lib/m.thresholds.yaml": GOOD}
    program, found = check_files(tmp_path, files, "main/carry.sw")
    assert found == []
    assert program.motions["m"].states[1].primary.threshold.source == "lib/m.thresholds.yaml"


def test_thresholds_option_serves_a_used_motion_only_if_it_has_its_entry(tmp_path):
    """`--thresholds FILE` serves the main file's own motions, and a used motion that FILE
    has an entry for; another used motion keeps the file beside its own `.sw` file."""
    from pathlib import Path

    files = {"main/carry.sw": 'use "../lib/m.sw"\nsequence c\n    m x2\nend\n',
             "lib/m.sw": TAUGHT, "lib/m.thresholds.yaml": GOOD,
             "given.yaml": GOOD.replace("75.8", "12.5")}
    program, found = check_files(tmp_path, files, "main/carry.sw",
                                 thresholds_file=Path("given.yaml"))
    assert found == []
    assert program.motions["m"].states[2].primary.threshold.source == "given.yaml"
    (tmp_path / "given.yaml").write_text(GOOD.replace("motion: m", "motion: other"))
    program, found = check_files(tmp_path, {}, "main/carry.sw",
                                 thresholds_file=Path("given.yaml"))
    assert found == []
    assert program.motions["m"].states[2].primary.threshold.source == "lib/m.thresholds.yaml"


def test_an_entry_for_a_state_with_errors_is_not_reported_as_unknown(tmp_path):
    """The state's own error is reported; its entry is not also "no state" (SW703)."""
    text = TAUGHT.replace("K-p := u step -3 deg until lK-p <= C",
                          "K-p := u step -3 deg until lK-q <= C")
    _, found = run(tmp_path, GOOD, text)
    assert codes(found) == ["SW102"]


def test_a_profile_folder_serves_every_motion(tmp_path):
    """`--thresholds motions/sim`: each motion, used ones too, takes <stem>.thresholds.yaml
    from the folder instead of from beside its own file."""
    from pathlib import Path

    files = {"main/carry.sw": 'use "../lib/m.sw"\nsequence c\n    m x2\nend\n',
             "lib/m.sw": TAUGHT, "lib/m.thresholds.yaml": GOOD,
             "sim/m.thresholds.yaml": GOOD.replace("75.8", "12.5")}
    program, found = check_files(tmp_path, files, "main/carry.sw", thresholds_file=Path("sim"))
    assert found == []
    state = program.motions["m"].states[2]
    assert state.primary.threshold.value.value == 12.5
    assert state.primary.threshold.source == "sim/m.thresholds.yaml"
    (tmp_path / "sim" / "m.thresholds.yaml").unlink()
    program, found = check_files(tmp_path, {}, "main/carry.sw", thresholds_file=Path("sim"),
                                 missing_is_error=True)
    assert program is None and codes(found) == ["SW701"]
    assert "sim/m.thresholds.yaml" in found[0].message  # not silently the file beside m.sw


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf", "1e309", "1.0e+309", "-1e400"])
@pytest.mark.parametrize("field", ["value", "u", "time_s"])
def test_values_are_finite(tmp_path, value, field):
    text = GOOD.replace("lean_fwd:   {value: 75.8, unit: N}",
                        f"lean_fwd:   {{value: 75.8, unit: N, {field}: {value}}}"
                        if field != "value" else f"lean_fwd:   {{value: {value}, unit: N}}")
    program, found = run(tmp_path, text)
    assert program is None and "SW705" in codes(found)
    (d,) = [d for d in found if d.code == "SW705"]
    assert "finite" in d.message and d.span.line == 7


def test_no_message_cites_a_document_users_do_not_have(tmp_path):
    for text in (None, "- a list\n", "motion: m\nthresholds: {}\nextra: 1\n"):
        _, found = run(tmp_path, text)
        for d in found:
            assert "SPEC" not in d.message and "SPEC" not in (d.help or ""), d


# -- writing: nothing taught is lost ---------------------------------------------------------

def entry(**values):
    from seatedwalk_dsl import thresholds

    return thresholds.MotionThresholds(
        robot="musashi_olegs", taught=thresholds.Taught(by="test"),
        thresholds={name: thresholds.Value(value=v, unit="N") for name, v in values.items()})


def test_replacing_an_entry_keeps_the_old_file_as_a_numbered_backup(tmp_path):
    from seatedwalk_dsl import thresholds

    path = tmp_path / "m.thresholds.yaml"
    path.write_text(GOOD)  # the paper's values
    kept = thresholds.write(path, "m", entry(lean_back=1.0, extend=50.0, lean_fwd=70.0,
                                             bend_knees=88.0))
    assert kept == tmp_path / "m.thresholds.yaml.~1~" and kept.read_text() == GOOD
    second = path.read_text()
    kept = thresholds.write(path, "m", entry(lean_back=2.0))
    assert kept == tmp_path / "m.thresholds.yaml.~2~" and kept.read_text() == second
    assert (tmp_path / "m.thresholds.yaml.~1~").read_text() == GOOD
    assert thresholds.entries(thresholds.read_file(path))["m"].thresholds["lean_back"].value == 2.0


def test_adding_states_or_motions_makes_no_backup(tmp_path):
    """A teaching session's partial file grows state by state: nothing is lost."""
    from seatedwalk_dsl import thresholds

    path = tmp_path / "m.thresholds.yaml.partial"
    assert thresholds.write(path, "m", entry(lean_back=1.0)) is None
    assert thresholds.write(path, "m", entry(lean_back=1.0, extend=50.0)) is None
    assert thresholds.write(path, "n", entry(a=1.0)) is None  # another motion: kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.thresholds.yaml.partial"]
    assert set(thresholds.entries(thresholds.read_file(path))) == {"m", "n"}
    # re-teaching a state (panel: *back*) replaces a value: kept
    kept = thresholds.write(path, "m", entry(lean_back=3.0, extend=50.0))
    assert kept is not None and "lean_back: {value: 1.0" in kept.read_text()


def test_backup_numbers_follow_the_highest(tmp_path):
    from seatedwalk_dsl import thresholds

    path = tmp_path / "m.thresholds.yaml"
    path.write_text(GOOD)
    (tmp_path / "m.thresholds.yaml.~7~").write_text("old\n")
    kept = thresholds.write(path, "m", entry(lean_back=1.0))
    assert kept.name == "m.thresholds.yaml.~8~" and kept.read_text() == GOOD


def test_written_files_have_no_yaml_aliases(tmp_path):
    """Shared values are written out: the reader refuses aliases."""
    from seatedwalk_dsl import thresholds

    sensors = {"F_lhip": 1.0}
    value = thresholds.Value(value=1.0, unit="N", sensors=sensors)
    taught = thresholds.MotionThresholds(thresholds={"a": value, "b": value})
    path = tmp_path / "x.thresholds.yaml"
    thresholds.write(path, "m", taught)
    thresholds.write(path, "n", taught)
    assert "*" not in path.read_text() and "&" not in path.read_text()
    assert set(thresholds.entries(thresholds.read_file(path))) == {"m", "n"}


def test_reading_a_secret_for_writing_does_not_quote_it(tmp_path):
    from seatedwalk_dsl import thresholds

    (tmp_path / "secret").write_text("password: hunter2\n")
    (tmp_path / "m.thresholds.yaml").symlink_to(tmp_path / "secret")
    with pytest.raises(ValueError) as err:
        thresholds.write(tmp_path / "m.thresholds.yaml", "m", entry(a=1.0))
    assert "hunter2" not in str(err.value) and "password" not in str(err.value)


def _parse_problems(text: str) -> list[tuple[int, str]]:
    from seatedwalk_dsl import source as _source, thresholds as _thresholds
    out: list = []
    _thresholds.parse(_source.Source("t.thresholds.yaml", text), out)
    assert {d.code for d in out} <= {"SW705"}
    return [(d.span.line, d.message) for d in out]


@pytest.mark.parametrize("written", ["true", '"51.3"', "0x33", "1:00", "0o17", "'1'"])
@pytest.mark.parametrize("key", ["value", "u", "time_s", "sensors"])
def test_a_number_is_written_as_a_decimal(written, key):
    value = f"{{x: {written}}}" if key == "sensors" else written
    extra = f", {key}: {value}" if key != "value" else ""
    text = ("motion: m\nthresholds:\n"
            f"  s: {{value: {written if key == 'value' else 1}, unit: deg{extra}}}\n")
    problems = _parse_problems(text)
    assert problems and problems[0][0] == 3, problems
    assert _parse_problems("motion: m\nthresholds:\n  s: {value: 51, unit: deg, u: -2.5e1, "
                           "time_s: 3, sensors: {x: 1.5}}\n") == []


@pytest.mark.parametrize("text, line", [
    ("motion: m\nthresholds:\n  a: {value: 1, unit: deg}\n  a: {value: 2, unit: deg}\n", 4),
    ("motion: m\nmotion: n\nthresholds: {}\n", 2),
    ("motions:\n  m:\n    thresholds: {a: {value: 1, unit: deg, unit: N}}\n", 3),
])
def test_duplicate_keys_are_an_error_at_the_second(text, line):
    problems = _parse_problems(text)
    assert len(problems) == 1 and problems[0][0] == line and "duplicate key" in problems[0][1]


def test_duplicate_keys_in_a_robot_description():
    from seatedwalk_dsl.robot import RobotError, parse_robot
    with pytest.raises(RobotError, match="duplicate key `T-p`") as err:
        parse_robot("name: r\njoints:\n  T-p: {lower: -1, upper: 1, max_speed: 1, default: 0}\n"
                    "  T-p: {lower: -9, upper: 9, max_speed: 1, default: 0}\n", "r.yaml")
    assert err.value.line == 4


@pytest.mark.parametrize("sha, ok", [("zz", False), ("a" * 63, False), ("a" * 64, True),
                                     ("0" * 64 + "0", False)])
def test_source_sha256_is_64_hex_digits(sha, ok):
    problems = _parse_problems(f"motion: m\nsource_sha256: {sha}\nthresholds: {{}}\n")
    assert (problems == []) == ok, problems


# -- named taught values: `STATE.C_name` beside `STATE` ---------------------------------------

def _named(motion):
    """TAUGHT's motion with, in lean_back, a second exit `until lK-p <= C_knee -> extend`, and
    in lean_fwd a scaled named value `until F_foot >= 0.8 * C_load`; bend_knees fixed."""
    from seatedwalk_dsl import ir

    lean, extend, fwd, bend = motion.states
    knee = extend.primary.sensor
    span = (20, 5, 20, 30)

    def until(sensor, op, threshold, goto="next"):
        return ir.Exit(condition=ir.Comparison(sensor=sensor, op=op, threshold=threshold,
                                               span=span),
                       dwell_s=0.0, dwell_ticks=1, goto=goto, span=span)

    lean = lean.model_copy(update={"exits": (*lean.exits, until(
        knee, "<=", ir.TaughtThreshold(name="C_knee"), "extend"))})
    fwd = fwd.model_copy(update={"exits": (until(
        fwd.primary.sensor, ">=", ir.TaughtThreshold(name="C_load", scale=0.8)),)})
    bend = bend.model_copy(update={"exits": (until(bend.primary.sensor, ">=", ir.FixedThreshold(
        value=ir.Quantity(value=90.0, unit="deg"))),)})
    return motion.model_copy(update={"states": (lean, extend, fwd, bend)})


NAMED = """\
motion: m
robot: musashi_olegs
thresholds:
  lean_back:  {value: 0.0,  unit: N}
  lean_back.C_knee: {value: 60.0, unit: deg}
  extend:     {value: 51.3, unit: deg}
  lean_fwd.C_load: {value: 70.0, unit: N}
"""


def apply_named(tmp_path, text: str, missing_is_error: bool = False):
    """`text` applied to `_named`'s motion: (motion, diagnostics)."""
    from seatedwalk_dsl import source, thresholds

    program, found = run(tmp_path, None, with_thresholds=False)
    assert found == []
    motion = _named(program.motions["m"])
    out: list = []
    loaded = thresholds.parse(source.Source("m.thresholds.yaml", text), out)
    motion = thresholds.apply(motion, program.robots[motion.robot], loaded, "m.thresholds.yaml",
                              missing_is_error, out)
    return motion, out


def test_named_values_are_applied_beside_the_states_own(tmp_path):
    motion, found = apply_named(tmp_path, NAMED)
    assert found == []
    lean, _, fwd, _ = motion.states
    assert {k: c.threshold.value.value for k, c in lean.taught().items()} == {
        "lean_back": 0.0, "lean_back.C_knee": 60.0}
    load = fwd.taught()["lean_fwd.C_load"].threshold
    assert load.value.value == 70.0 and load.effective(load.value.value) == 56.0  # 0.8 * C
    assert load.source == "m.thresholds.yaml" and load.scale == 0.8
    rad = apply_named(tmp_path, NAMED.replace("{value: 60.0, unit: deg}",
                                              "{value: 1.0, unit: rad}"))[0]
    assert rad.states[0].taught()["lean_back.C_knee"].threshold.value.value == pytest.approx(
        57.2958, 1e-4)


@pytest.mark.parametrize("edit, code, line, words", [
    (("  lean_back.C_knee: {value: 60.0, unit: deg}\n", ""), "SW701", 20,
     "`lean_back.C_knee` has not been taught (no value in `m.thresholds.yaml`)"),
    (("{value: 60.0, unit: deg}", "{value: null, unit: deg}"), "SW701", 5,
     "`lean_back.C_knee` has not been taught"),
    (("{value: 60.0, unit: deg}", "{value: 60.0, unit: N}"), "SW702", 5,
     "threshold `lean_back.C_knee` is in `N`, but `lK-p` is in `deg`"),
    (("{value: 60.0, unit: deg}", "{value: 160.0, unit: deg}"), "SW302", 5,
     "taught threshold 160 deg for `lK-p` is outside its joint limits"),
    (("lean_back.C_knee:", "lean_back.C_kne:"), "SW703", 5,
     "state `lean_back` has no taught value `C_kne`"),
    (("lean_back.C_knee:", "lean_bak.C_knee:"), "SW703", 5,
     "motion `m` has no state `lean_bak` (key `lean_bak.C_knee`)"),
    (("  extend:", "  extend.C_x: {value: 1.0, unit: deg}\n  extend:"), "SW703", 6,
     "state `extend` has no taught value `C_x`"),
    (("lean_fwd.C_load:", "lean_fwd:"), "SW703", 7, "state `lean_fwd` has no `C`"),
    (("  extend:", "  bend_knees.C_top: {value: 1.0, unit: deg}\n  extend:"), "SW707", 6,
     "state `bend_knees` has fixed thresholds only; `bend_knees.C_top` is ignored"),
    (("  extend:", "  lean_back.: {value: 1.0, unit: N}\n  extend:"), "SW705", 6,
     "`lean_back.` names no taught value after the `.`"),
    (("  extend:", "  lean_back.C_: {value: 1.0, unit: N}\n  extend:"), "SW705", 6,
     "`lean_back.C_`: `C_` needs a name (`C_load`)"),
    (("  extend:", "  lean_back.foo: {value: 1.0, unit: N}\n  extend:"), "SW705", 6,
     "`lean_back.foo`: `foo` is not a taught value's name (`C` or `C_name`)"),
    (("  extend:", "  lean_back.C: {value: 1.0, unit: N}\n  extend:"), "SW705", 6,
     "a state's own `C` is keyed by the state's name, `lean_back`"),
    (("  extend:", "  .C_load: {value: 1.0, unit: N}\n  extend:"), "SW705", 6,
     "`.C_load` names no state"),
])
def test_named_values_problems(tmp_path, edit, code, line, words):
    """Each problem with a named value: its code, where it is (the YAML key, or for a value
    the file lacks the comparison in the `.sw` file), and a message naming the key."""
    motion, found = apply_named(tmp_path, NAMED.replace(*edit))
    (d,) = [d for d in found if d.code == code]
    assert codes(found).count("SW701") == len(found) - (code != "SW701")  # a renamed key
    assert (d.code, d.span.line) == (code, line) and words in d.message, d
    if code == "SW701" and line == 20:
        assert d.filename == "m.sw" and "lean_back.C_knee: {value: ..., unit: deg}" in d.help
    if words.startswith("state `lean_back` has no taught"):
        assert d.help == "did you mean `lean_back.C_knee`?"
    if "lean_bak" in words:
        assert d.help == "did you mean `lean_back.C_knee`?"
    if code == "SW705":
        assert "STATE.C_name" in d.help and d.severity == "error"


def test_no_file_names_every_taught_key(tmp_path):
    from seatedwalk_dsl import thresholds

    program, _ = run(tmp_path, None, with_thresholds=False)
    motion = _named(program.motions["m"])
    out: list = []
    thresholds.apply(motion, program.robots["musashi_olegs"], None, "m.thresholds.yaml", True,
                     out)
    (d,) = out
    assert d.code == "SW701" and d.severity == "error"
    assert "(`lean_back`, `lean_back.C_knee`, `extend`, `lean_fwd.C_load`)" in d.message


def test_writing_keeps_named_values_and_backs_up_a_changed_one(tmp_path):
    """A teaching session's file holds `STATE` and `STATE.C_name`; a write that changes a
    named value keeps the file as it was, one that adds one makes no backup."""
    from seatedwalk_dsl import thresholds

    path = tmp_path / "m.thresholds.yaml"
    assert thresholds.write(path, "m", entry(lean_back=0.0, **{"lean_back.C_knee": 1.0})) is None
    text = path.read_text()
    assert "lean_back.C_knee: {value: 1.0, unit: N}" in text
    assert thresholds.write(path, "m", entry(**{"lean_back": 0.0, "lean_back.C_knee": 1.0,
                                                "lean_fwd.C_load": 2.0})) is None
    kept = thresholds.write(path, "m", entry(**{"lean_back": 0.0, "lean_back.C_knee": 3.0,
                                                "lean_fwd.C_load": 2.0}))
    assert kept is not None and "lean_back.C_knee: {value: 1.0" in kept.read_text()
    back = thresholds.entries(thresholds.read_file(path))["m"].thresholds
    assert list(back) == ["lean_back", "lean_back.C_knee", "lean_fwd.C_load"]
    assert back["lean_back.C_knee"].value == 3.0


def test_a_taught_joint_threshold_is_checked_as_compared_too(tmp_path):
    """`C - 200 deg` with 59.7 deg taught waits for -140.3 deg, which the knee never reaches:
    an error in the thresholds file, as `sw run --set` says of the same value."""
    motion = "motion m\n    state a: lK-p := u step -3 deg until lK-p <= C - 200 deg\nend\n"
    taught = "motion: m\nthresholds:\n  a: {value: 59.7, unit: deg}\n"
    _, found = check_files(tmp_path, {"m.sw": motion, "m.thresholds.yaml": taught}, "m.sw")
    (d,) = found
    assert d.code == "SW302" and d.filename == "m.thresholds.yaml"
    assert "-140.3 deg (the taught 59.7 deg as compared)" in d.message
