"""Task space in the language: a named point's coordinate (`lfoot.x`) as a target of `:=`
and as a reading, from the text to the IR, its diagnostics and its canonical form."""

from __future__ import annotations

import json

import pytest

from helpers import MOTION, check_files, codes, sw
from seatedwalk_dsl import ir, kinematics, nodes, syntax
from seatedwalk_dsl.fmt import format_module
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.source import Source

ROBOT = builtin("musashi_olegs")
INIT = "    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg\n"
# the forms, as the language reference gives them
FORMS = """\
motion reach
    rate 5 Hz
""" + INIT + """\
    state reach: lfoot.x := u step +1 cm until lfoot.x >= 0.45 m   # IK: x moves, z held
    state press: lfoot.z := u step -5 mm until F_lfoot >= C
    state both:  lfoot.x := u step +1 cm, rfoot.x := u step +1 cm until lfoot.x >= C
    state mixed: lfoot.x := u step +1 cm, T-p := u step -1 deg until com.x <= 0.05 m
end
"""
TAUGHT = """\
motion: reach
robot: musashi_olegs
thresholds:
  press: {value: 20.0, unit: N}
  both: {value: 55, unit: cm}
"""


def motion_with(*states: str, init: str = INIT, header: str = "motion m\n") -> str:
    return header + init + "".join(f"    state s{i}: {s}\n" for i, s in enumerate(states)) \
        + "end\n"


def lint(tmp_path, text: str, files: dict | None = None):
    """(program, diagnostics) of `m.sw` holding `text`."""
    return check_files(tmp_path, {"m.sw": text, **(files or {})}, "m.sw")


def only(found, code: str):
    hits = [d for d in found if d.code == code]
    assert len(hits) == 1, [f"{d.code} {d.message}" for d in found]
    return hits[0]


def underlined(text: str, d) -> str:
    """What a diagnostic's span covers in `text` (one line)."""
    line = text.splitlines()[d.span.line - 1]
    assert d.span.end_line == d.span.line
    return line[d.span.column - 1:d.span.end_column - 1]


def seated_reach(point: str, axis: str) -> tuple[float, float]:
    model = kinematics.model(ROBOT)
    return model.reach(point, axis, [ROBOT.joints[j].default for j in model.joints])


# -- parsing ------------------------------------------------------------------------------------

def test_both_parsers_read_the_forms_alike():
    module, errors = syntax.parse(Source("m.sw", FORMS))
    assert errors == []
    assert module.items == syntax.reference_nodes(FORMS)


def test_a_point_is_one_word_with_the_spans_of_its_point_and_axis():
    (motion,) = syntax.parse(Source("m.sw", FORMS))[0].items
    reach = motion.body[2]
    target, sensor = reach.drives[0].target, reach.exits[0].condition.sensor
    assert type(target) is nodes.Point and type(sensor) is nodes.Point
    assert (target.text, target.point.text, target.axis.text) == ("lfoot.x", "lfoot", "x")
    line = 4
    assert target.span == (line, 18, line, 25)
    assert target.point.span == (line, 18, line, 23) and target.axis.span == (line, 24, line, 25)
    mixed = motion.body[5]
    assert [d.target.text for d in mixed.drives] == ["lfoot.x", "T-p"]
    assert type(mixed.drives[1].target) is nodes.Name


@pytest.mark.parametrize("reading", [
    "abs(lfoot.x - rfoot.x)", "2 * com.x", "lfoot.z + rfoot.z - torso.x"])
def test_a_point_reads_inside_sums_abs_and_sensor_lines(reading):
    text = motion_with(f"T-p := u step -1 deg until {reading} >= 0.1 m").replace(
        "    state", f"    sensor spread = {reading}\n    state")
    module, errors = syntax.parse(Source("m.sw", text))
    assert errors == [] and module.items == syntax.reference_nodes(text)
    sensor_stmt = module.items[0].body[1]
    assert nodes.reading_text(sensor_stmt.expr) == reading


@pytest.mark.parametrize("text, column", [
    ("    state s: lfoot . x := u step 1 cm until F_foot >= 1 N\n", 20),
    ("    state s: T-p := u step 1 deg until F_foot >= 1 N -> a.b\n", 58),
])
def test_a_point_stands_only_as_one_word_and_only_as_a_target_or_a_reading(text, column):
    (error,) = syntax.parse(Source("m.sw", "motion m\n" + text + "end\n"))[1]
    assert error.code == "SW001" and (error.span.line, error.span.column) == (2, column)
    assert error.message.startswith("unexpected character `.`")
    assert "`POINT.AXIS` (`lfoot.x`)" in error.help


# -- lowering -----------------------------------------------------------------------------------

def test_a_point_target_lowers_to_its_chain_in_metres_within_its_reach(tmp_path):
    program, found = lint(tmp_path, FORMS, {"m.thresholds.yaml": TAUGHT})
    assert found == []
    reach, press, both, mixed = program.motions["reach"].states
    target = reach.target
    assert (target.name, target.kind, target.point, target.axis, target.unit) == (
        "lfoot.x", "point", "lfoot", "x", "m")
    assert target.members == (ir.Member(joint="lH-p", sign=1), ir.Member(joint="lK-p", sign=1))
    assert (target.lower, target.upper) == pytest.approx(seated_reach("lfoot", "x"))
    assert (reach.step.value, reach.step.unit) == (pytest.approx(0.01), "m")
    assert press.step.value == pytest.approx(-0.005) and press.target.axis == "z"
    sensor = reach.primary.sensor
    assert (sensor.name, sensor.kind, sensor.unit, sensor.point, sensor.axis) == (
        "lfoot.x", "point", "m", "lfoot", "x")
    assert reach.primary.threshold.value == ir.Quantity(value=0.45, unit="m")
    assert both.primary.threshold.value.value == pytest.approx(0.55)
    assert [t.name for t, _ in mixed.drives] == ["lfoot.x", "T-p"]
    assert mixed.also[0].step == ir.Quantity(value=-1.0, unit="deg")


def test_the_reach_is_from_the_motions_init(tmp_path):
    program, _ = lint(tmp_path, motion_with("lfoot.x := u step -1 cm until F_foot <= 1 N",
                                            init="    init lK-p = 60 deg\n"))
    target = program.motions["m"].states[0].target
    model = kinematics.model(ROBOT)
    q = [60.0 if j == "lK-p" else ROBOT.joints[j].default for j in model.joints]
    assert (target.lower, target.upper) == pytest.approx(model.reach("lfoot", "x", q))
    assert (target.lower, target.upper) != pytest.approx(seated_reach("lfoot", "x"))


def test_a_point_reading_in_a_sensor_line_and_an_on_exit(tmp_path):
    text = motion_with("T-p := u step -1 deg until stance >= 5 cm").replace(
        "    state", "    sensor stance = lfoot.x - rfoot.x\n    on com.x >= 30 cm -> fail\n"
                    "    state")
    program, found = lint(tmp_path, text)
    assert found == []
    motion = program.motions["m"]
    stance = motion.states[0].primary.sensor
    assert stance.kind == "computed" and stance.unit == "m"
    assert [a.kind for a in stance.expr.args] == ["point", "point"]
    guard = motion.on_exits[0].condition
    assert guard.sensor.kind == "point" and guard.threshold.value.value == pytest.approx(0.3)


# -- diagnostics of names and units ------------------------------------------------------------

@pytest.mark.parametrize("state, code, shown, message, help", [
    ("lfot.x := u step +1 cm until F_foot <= 1 N", "SW124", "lfot",
     "unknown point `lfot` (the points of `musashi_olegs`: lfoot, rfoot, torso, com)",
     "did you mean `lfoot`?"),
    ("T-p := u step -1 deg until hand.x >= 1 m", "SW124", "hand",
     "unknown point `hand` (the points of `musashi_olegs`: lfoot, rfoot, torso, com)", None),
    ("lfoot.X := u step +1 cm until F_foot <= 1 N", "SW125", "X",
     "unknown axis `X` of point `lfoot`", "did you mean `x`?"),
    ("T-p := u step -1 deg until com.w >= 1 m", "SW125", "w",
     "unknown axis `w` of point `com`",
     "an axis is x (forward), y (left) or z (up), in the seat's frame"),
    ("lfoot.y := u step +1 cm until F_foot <= 1 N", "SW126", "y",
     "`lfoot.y` cannot be a target: its chain lH-p, lK-p controls x and z",
     "move `lfoot.x` or `lfoot.z`; `lfoot.y` may still be read in a condition"),
    ("torso.z := u step +1 cm until F_foot <= 1 N", "SW126", "z",
     "`torso.z` cannot be a target: its chain T-p controls x",
     "move `torso.x`; `torso.z` may still be read in a condition"),
    ("lfoot.x := u step +1 deg until F_foot <= 1 N", "SW202", "+1 deg",
     "step is in `deg` but must be in `m` or another length unit", None),
    ("lfoot.x := u step +1 cm until lfoot.x >= 40 N", "SW203", "40 N",
     "threshold for `lfoot.x` is in `N` but must be in `m` or another length unit", None),
    ("lfoot.x := u step +1 cm, lK-p := u step 1 deg until F_foot <= 1 N", "SW115", "lK-p",
     "state `s0` moves `lK-p` twice", "`lfoot.x` already moves it: a joint takes one step a tick"),
    ("lfoot.x := u step +1 cm, lfoot.z := u step 1 cm until F_foot <= 1 N", "SW115",
     "lfoot.z", "state `s0` moves `lH-p` twice",
     "`lfoot.x` already moves it: a joint takes one step a tick"),
])
def test_names_and_units(tmp_path, state, code, shown, message, help):
    text = motion_with(state)
    program, found = lint(tmp_path, text)
    d = only(found, code)
    assert (d.severity, d.message, d.help) == ("error", message, help)
    assert d.span.line == 3 and underlined(text, d) == shown
    assert [x.code for x in found] == [code]  # nothing reported twice


@pytest.mark.parametrize("text, keyword, shown", [
    (motion_with("T-p := u step -1 deg until F_foot <= 1 N",
                 init="    init T-p = 0 deg, lfoot.x = 40 cm\n"), "init", "lfoot.x"),
    (motion_with("go lK-p = 90 deg, rfoot.z = -40 cm"), "go", "rfoot.z"),
])
def test_init_and_go_set_joints_and_groups_not_points(tmp_path, text, keyword, shown):
    program, found = lint(tmp_path, text)
    d = only(found, "SW127")
    assert d.message == f"`{keyword}` sets joints and groups, not a point: `{shown}`"
    side = shown[0]
    assert d.help == (f"set the joints of its chain ({side}H-p, {side}K-p) here, or move the "
                      f"point in a state: `state NAME: {shown} := u step ...`")
    assert underlined(text, d) == shown
    assert [x.code for x in found] == ["SW127"]


STOOL = """\
name: stool_bot
joints:
  T-p: {lower: -40, upper: 40, max_speed: 30, default: 0}
safety: {state_timeout_s: 30, stale_after_s: 0.5, safe_joint_speed: 10}
sensors:
  F_foot: {unit: N, source: loadcell, range: [0, 500]}
"""


def test_a_robot_without_points(tmp_path):
    text = 'motion m\n    robot "stool.yaml"\n' \
        "    state s: T-p := u step -1 deg until torso.x <= 0 m\nend\n"
    _, found = lint(tmp_path, text, {"stool.yaml": STOOL})
    d = only(found, "SW124")
    assert d.message == "robot `stool_bot` has no named points: `torso.x` cannot be moved or read"
    assert d.help == "name them under `body.points` in the robot description"
    assert underlined(text, d) == "torso"


# -- checks -------------------------------------------------------------------------------------

def test_the_start_must_be_reachable_from_init(tmp_path):
    """The knee almost straight (10 deg) puts the foot 0.934 m forward, its chain's limit:
    one more centimetre is out of reach, back is not."""
    init = "    init lK-p = 10 deg\n"
    text = motion_with("lfoot.x := u step +1 cm until F_lfoot >= 5 N", init=init)
    _, found = lint(tmp_path, text)
    d = only(found, "SW304")
    assert d.message == ("`lfoot.x` cannot take one step (+0.01 m) from init: it is 0.934 m "
                         "there, and IK reaches [0.774, 0.934] m from init")
    assert underlined(text, d) == "lfoot.x"
    assert "(lH-p, lK-p) has room" in d.help
    _, found = lint(tmp_path / "back", motion_with(
        "lfoot.x := u step -1 cm until F_lfoot >= 5 N", init=init))
    assert "SW304" not in codes(found)


def test_a_point_step_too_fast_for_a_joint_of_its_chain_warns_naming_it(tmp_path):
    """10 cm of the sole forward a tick at 5 Hz turns the knee about 13 deg a tick (one step
    solved by IK, as a run solves it)."""
    text = motion_with("lfoot.x := u step +10 cm until F_lfoot >= 5 N")
    _, found = lint(tmp_path, text)
    d = only(found, "SW303")
    assert d.severity == "warning"
    assert d.message == ("step +0.1 m of `lfoot.x` at rate 5 Hz moves `lK-p` at about 65.6 "
                         "deg/s from init, above its maximum speed 40 deg/s")
    assert underlined(text, d) == "+10 cm" and d.help == "use a smaller step or a lower rate"
    _, found = lint(tmp_path / "slow", motion_with(
        "lfoot.x := u step +5 cm until F_lfoot >= 5 N"))
    assert found == []


@pytest.mark.parametrize("state, code, message", [
    ("lfoot.x := u step +1 cm until lfoot.x <= 0.3 m", "SW402",
     "`lfoot.x` rises with every step of `lfoot.x` (+0.01 m), so `lfoot.x <= ...` can only "
     "hold on entry"),
    ("lfoot.x := u step +1 cm until lfoot.x >= 90 cm", "SW302",
     "threshold 0.9 m for `lfoot.x` is outside what IK reaches from init [-0.66, 0.75] m"),
    ("T-p := u step -1 deg until lfoot.x >= 0.5 m", "SW403",
     "condition on `lfoot.x`, which state `s0` does not move: it is true on entry or never"),
    ("lfoot.z := u step -5 mm until lfoot.x >= 0.5 m", "SW403",
     "condition on `lfoot.x`, which IK holds where it is on entry while `lfoot.z` moves: it "
     "is true on entry or never"),
    ("lfoot.x := u step +1 cm until torso.x >= 0.5 m", "SW305",
     "threshold 0.5 m for `torso.x` is beyond what it reaches from init [-0.37, 0.37] m (its "
     "chain T-p, its other axes held)"),
    ("lfoot.x := u step +1 cm until F_lfoot >= 5 N or lfoot.x <= 0.3 m", None, None),
    ("lfoot.x := u step +1 cm until F_lfoot >= 5 N and lfoot.x <= 0.3 m", "SW402", None),
])
def test_conditions_on_points(tmp_path, state, code, message):
    _, found = lint(tmp_path, motion_with(state))
    if code is None:
        assert found == []
        return
    d = only(found, code)
    assert message is None or d.message == message
    assert d.span.line == 3


@pytest.mark.parametrize("state", [
    "lfoot.x := u step +1 cm until lK-p >= 100 deg",  # IK turns the knee: either way
    "lfoot.x := u step +1 cm until lK-p + lH-p <= 0 deg",
    "lfoot.x := u step +1 cm until com.x >= 0.1 m",  # the leg moves the centre of mass
    "lfoot.x := u step +1 cm, T-p := u step -1 deg until com.x <= 0.05 m",
    "T-p := u step -1 deg until torso.x <= -0.1 m",
    "lfoot.z := u step -5 mm until lfoot.y >= 0.5 m",  # y: not held, not controlled
])
def test_what_the_checks_cannot_tell_is_not_reported(tmp_path, state):
    _, found = lint(tmp_path, motion_with(state))
    assert found == []


def test_the_balancer_moves_the_centre_of_mass(tmp_path):
    text = MOTION.replace("T-p := u step -2 deg until F_foot <= 0 N",
                          "lH-y := u step 1 deg until com.y >= 0.01 m")
    assert "SW403" not in codes(lint(tmp_path, text)[1])
    no_balancer = text.replace("    balance buttock p 5.0 i 0.3\n", "")
    assert "SW403" not in codes(lint(tmp_path / "b", no_balancer)[1])  # lH-y moves it too
    still = no_balancer.replace("lH-y := u step 1 deg", "rH-y := u step 1 deg").replace(
        "com.y", "lfoot.y")
    assert "SW403" in codes(lint(tmp_path / "c", still)[1])


def test_reach_is_computed_once_per_point_and_posture(tmp_path, monkeypatch):
    calls = []
    reach = kinematics.Model.reach

    def counted(self, point, axis, q, *args):
        calls.append((point, axis))
        return reach(self, point, axis, q, *args)

    monkeypatch.setattr(kinematics.Model, "reach", counted)
    states = [f"lfoot.x := u step +1 cm until lfoot.x >= 0.{50 + i} m or torso.x >= 0.3 m"
              for i in range(20)]
    _, found = lint(tmp_path, motion_with(*states, init="    init T-p = 1 deg\n"))
    assert found == []
    assert calls.count(("lfoot", "x")) == 1 and calls.count(("torso", "x")) <= 1


# -- fmt ----------------------------------------------------------------------------------------

MESSY = """\
motion reach
  init   T-p=0deg
  sensor gap  =  lfoot.x-rfoot.x
  on abs( com.x ) >= 0.3m -> fail
  state reach: lfoot.x:=u step +1cm until lfoot.x>=0.45 m # IK
  state both:  lfoot.x := u step +1 cm,rfoot.x := u step +1 cm until 2*lfoot.x >= 0.8 m
  state mixed: lfoot.x := u step +1 cm, T-p := u step -1 deg
     until com.x <= 0.05 m -> loop
end
"""
CANONICAL = """\
motion reach
    init T-p = 0 deg
    sensor gap = lfoot.x - rfoot.x
    on abs(com.x) >= 0.3 m -> fail
    state reach: lfoot.x := u step +1 cm until lfoot.x >= 0.45 m  # IK
    state both:  lfoot.x := u step +1 cm, rfoot.x := u step +1 cm until 2 * lfoot.x >= 0.8 m
    state mixed: lfoot.x := u step +1 cm, T-p := u step -1 deg
        until com.x <= 0.05 m -> loop
end
"""


def fmt(text: str) -> str:
    module, errors = syntax.parse(Source("m.sw", text))
    assert errors == []
    return format_module(module, Source("m.sw", text))


def test_fmt_prints_points_canonically_and_stays():
    assert fmt(MESSY) == CANONICAL
    assert fmt(CANONICAL) == CANONICAL
    assert fmt(FORMS) == FORMS.replace(" m   # IK", " m  # IK")


def test_fmt_keeps_the_ir(tmp_path):
    before, found = lint(tmp_path / "a", MESSY)
    after, _ = lint(tmp_path / "b", CANONICAL)
    assert found == [] and ir.comparable(before) == ir.comparable(after)


# -- sw compile ---------------------------------------------------------------------------------

def test_compile_emits_point_targets_and_readings(tmp_path):
    (tmp_path / "m.sw").write_text(FORMS)
    (tmp_path / "m.thresholds.yaml").write_text(TAUGHT)
    status, out, err = sw("compile", "m.sw", "--emit", "ir", cwd=tmp_path)
    assert status == 0 and err == ""
    state = json.loads(out)["motions"]["reach"]["states"][0]
    assert {k: state["target"][k] for k in ("name", "kind", "point", "axis", "unit")} == {
        "name": "lfoot.x", "kind": "point", "point": "lfoot", "axis": "x", "unit": "m"}
    assert [m["joint"] for m in state["target"]["members"]] == ["lH-p", "lK-p"]
    assert state["step"] == {"value": 0.01, "unit": "m"}
    sensor = state["exits"][0]["condition"]["sensor"]
    assert (sensor["kind"], sensor["point"], sensor["axis"]) == ("point", "lfoot", "x")
    program = ir.Program.model_validate_json(out)
    assert program.motions["reach"].states[3].also[0].target.name == "T-p"


def test_the_schema_has_point_targets_and_readings():
    status, out, _ = sw("compile", "--emit", "schema")
    defs = json.loads(out)["$defs"]
    assert status == 0
    assert "point" in defs["Target"]["properties"]["kind"]["enum"]
    assert "point" in defs["SensorRef"]["properties"]["kind"]["enum"]
    assert {"point", "axis"} <= set(defs["Target"]["properties"])
    assert set(defs["Quantity"]["properties"]["unit"]["enum"]) >= {"m", "cm", "mm"}


# -- parameters ---------------------------------------------------------------------------------

PARAMETRIC = motion_with("lfoot.x := u step stride until lfoot.x >= reach",
                         header="motion m(stride = 1 cm, reach = 45 cm)\n")


def test_a_length_parameter_stands_for_a_point_step_and_threshold(tmp_path):
    program, found = lint(tmp_path, PARAMETRIC + "sequence s\n    m(reach = 0.5 m) x2\nend\n")
    assert found == []
    (state,) = program.motions["m"].states
    assert state.step.value == pytest.approx(0.01)
    assert state.primary.threshold.value.value == pytest.approx(0.45)
    given = program.motions["m(reach = 0.5 m)"].states[0]
    assert given.primary.threshold.value.value == pytest.approx(0.5)


@pytest.mark.parametrize("header, code, message", [
    ("motion m(stride = 1 deg, reach = 45 cm)", "SW202",
     "step is parameter `stride`, in `deg`, but must be in `m`"),
    ("motion m(stride = 1 cm, reach = 45 N)", "SW203",
     "threshold for `lfoot.x` is parameter `reach`, in `N`, but must be in `m`"),
])
def test_a_parameter_in_the_wrong_unit_for_a_point(tmp_path, header, code, message):
    _, found = lint(tmp_path, PARAMETRIC.replace("motion m(stride = 1 cm, reach = 45 cm)",
                                                 header))
    assert only(found, code).message == message


def test_an_argument_in_the_wrong_unit_for_a_length_parameter(tmp_path):
    _, found = lint(tmp_path, PARAMETRIC + "sequence s\n    m(reach = 5 deg)\nend\n")
    d = only(found, "SW210")
    assert "`reach`" in d.message and "cm" in d.message


@pytest.mark.parametrize("given, code, reach", [((50.0, "cm"), None, 0.5),
                                                 ((450.0, "mm"), None, 0.45),
                                                 ((5.0, "deg"), "SW210", None)])
def test_param_on_the_command_line_for_a_length(tmp_path, given, code, reach):
    (tmp_path / "m.sw").write_text(PARAMETRIC)
    program, found = Loader(params={"reach": given}).program(tmp_path / "m.sw")
    assert codes(found) == ([code] if code else [])
    if reach is not None:
        threshold = program.motions["m"].states[0].primary.threshold
        assert threshold.value.value == pytest.approx(reach)


def test_a_taught_coordinate_outside_its_reach_in_a_thresholds_file(tmp_path):
    """A thresholds file's value for the state's own point target is held to what IK
    reaches from init, as a joint's is to its limits (SW302, at the value)."""
    text = ("motion m\n    init K-p = 90 deg, H-p = -90 deg\n"
            "    state reach: lfoot.x := u step +2 cm until lfoot.x >= C\nend\n")
    entry = "motion: m\nthresholds:\n  reach: {value: %s, unit: %s}\n"
    _, found = check_files(tmp_path, {"m.sw": text, "m.thresholds.yaml": entry % (5, "m")})
    (d,) = found
    assert d.code == "SW302" and d.filename.endswith("m.thresholds.yaml")
    assert "taught threshold 5 m for `lfoot.x` is outside what IK reaches from init" in d.message
    _, found = check_files(tmp_path, {"m.sw": text, "m.thresholds.yaml": entry % (60, "cm")})
    assert found == []
