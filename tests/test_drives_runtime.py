"""The engine runs the second edition's remaining forms (docs/language.md, "A tick"): several
targets in one state, posture (`go`) states, computed readings, taught values with names
and arithmetic; teaching's replay of them; and what `sw run` makes of them (`--set
STATE.C_name`, the log; `sw run` itself in test_run.py).

Each case is a `.sw` text, checked by the loader and run on a scripted backend (sensors a
function of the read), or on the mock."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from helpers import check_files
from seatedwalk_dsl import logs
from seatedwalk_dsl.commands import moving
from seatedwalk_dsl.commands.run import missing_thresholds, overrides_for
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.engine import Engine
from seatedwalk_dsl.runtime.program import compile_motion, plan as make_plan
from seatedwalk_dsl.runtime.session import Session, SessionError
from seatedwalk_dsl.runtime.telemetry import JsonlLog
from seatedwalk_dsl.usage import UsageError
from test_engine import SENSORS, Scripted


def program_of(text: str, **kw):
    program, found = check_files(Path(tempfile.mkdtemp()), {"m.sw": text}, "m.sw",
                                 with_thresholds=False, **kw)
    assert program is not None, [str(d) for d in found]
    return program


def run(text_or_program, sensors=None, loops: int = 1, overrides=None, name: str = "m"):
    """Run `name` on the scripted robot: (result, records)."""
    program = program_of(text_or_program) if isinstance(text_or_program, str) \
        else text_or_program
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    records: list[dict] = []
    with Session(robot, Scripted(robot, clock, sensors), clock=clock) as session:
        session.attach(records.append)
        result = session.run(session.plan(program, name, loops, overrides))
    return result, records


def of(records, state: str, *joints: str) -> list[tuple]:
    """Each tick of `state`: (u, the joints' commands after it)."""
    return [(r["u"], *(r["joints"][j] for j in joints)) for r in records if r["state"] == state]


def reads(**columns):
    """Sensors by read (the ramp's is read 0): each named sensor's list, then its last
    value; the others at the scripted robot's quiet values."""
    quiet = dict(zip(SENSORS, (10.0, 10.0, 2.0, 2.0)))

    def sensors(t, cmd):
        return [columns[n][min(t, len(columns[n]) - 1)] if n in columns else quiet[n]
                for n in SENSORS]
    return sensors


# -- several targets ---------------------------------------------------------------------------

TWO = """\
motion m
    init K-p = 90 deg, T-p = 0 deg
    state pull: lK-p := u step -6 deg, T-p := u step +5 deg until lK-p <= 30 deg
end
"""


def test_every_target_steps_by_its_own_step_on_the_same_tick_each_within_its_limits():
    result, records = run(TWO)
    assert result.faults == []
    ticks = of(records, "pull", "lK-p", "T-p", "rK-p")
    # lK-p from 90 by -6, T-p from 0 by +5 up to its upper limit (40 deg); rK-p stays
    assert ticks[:-1] == [(90 - 6 * k, 90 - 6 * (k + 1), min(40, 5 * (k + 1)), 90)
                          for k in range(10)]
    assert ticks[-1] == (30, 30, 40, 90)  # the exit's tick: no step
    assert records[-1]["exit"] == {"by": "until", "index": 0, "to": "loop", "dwell": 1}


def test_at_limit_waits_for_every_target_at_the_limit_its_step_runs_into():
    text = """\
motion m
    init T-p = 0 deg, H-r = 0 deg
    state open: T-p := u step +5 deg, lH-r := u step +3 deg until F_lfoot >= 100 N
        at limit -> stop
end
"""
    result, records = run(text)
    ticks = of(records, "open", "T-p", "lH-r")
    # T-p is at 40 deg after 8 steps; lH-r at 45 deg after 15: the exit comes then
    assert len(ticks) == 16 and ticks[7][1:] == (40, 24) and ticks[-1] == (40, 40, 45)
    assert records[-1]["exit"] == {"by": "at limit", "index": None, "to": "stop", "dwell": None}
    assert result.faults == []


def test_several_targets_stuck_at_their_limits_fault_as_one_does_when_time_is_up():
    text = TWO.replace("until lK-p <= 30 deg", "until F_lfoot >= 100 N within 5 s").replace(
        "-6 deg", "-10 deg")
    result, _ = run(text)
    assert result.faults == ["limit reached before condition: state `pull` of `m` (u = 0, "
                             "F_lfoot = 10, waiting for >= 100)"]
    # one of them at its limit is not the state at its limit
    result, _ = run(text.replace("+5 deg", "+1 deg"))
    assert result.faults[0].startswith("state timeout: state `pull`")


def test_the_tables_list_every_target_and_keep_such_states_off_the_fast_path():
    program = program_of(TWO)
    motion = program.motions["m"]
    robot = program.robots[motion.robot]
    (state,) = compile_motion(motion, robot, SENSORS).states
    joints = list(robot.joints)
    assert [(d.members, d.first, d.first_sign, d.step, d.lower, d.upper) for d in state.drives] \
        == [(((joints.index("lK-p"), 1.0),), joints.index("lK-p"), 1.0, -6.0, 0.0, 140.0),
            (((joints.index("T-p"), 1.0),), joints.index("T-p"), 1.0, 5.0, -40.0, 40.0)]
    assert not state.fast and state.members == state.drives[0].members
    (single,) = compile_motion(program_of(TWO.replace(", T-p := u step +5 deg", ""))
                               .motions["m"], robot, SENSORS).states
    assert single.fast and len(single.drives) == 1


# -- posture states ----------------------------------------------------------------------------

GO = """\
motion m
    init K-p = 90 deg, H-p = -90 deg
    state bend: lK-p := u step -6 deg, lH-p := u step -2 deg until lK-p <= 60 deg
    state back: go lK-p = 90 deg, lH-p = -90 deg in 1 s
end
"""


def test_a_posture_state_moves_linearly_lands_on_its_posture_and_arrives_the_tick_after():
    result, records = run(GO, loops=2)
    assert result.faults == [] and result.loops == 2
    back = of(records, "back", "lK-p", "lH-p")
    # bend left lK-p at 60 and lH-p at -100; 1 s at 5 Hz is five equal steps
    assert back[:6] == [(60, 66, -98), (66, 72, -96), (72, 78, -94), (78, 84, -92),
                        (84, 90, -90), (90, 90, -90)]
    arrival = [r for r in records if r["state"] == "back"][5]
    assert arrival["exit"] == {"by": "arrive", "index": None, "to": "loop", "dwell": None}
    assert math.isnan(arrival["s"]) and math.isnan(arrival["C"])  # it compares nothing
    assert [(t.state, t.by, t.to) for t in result.transitions] == [
        ("bend", "until", "back"), ("back", "arrive", "loop")] * 2


def test_without_in_a_posture_is_reached_at_the_safe_speed_by_every_target_together():
    result, records = run(GO.replace(" in 1 s", ""))
    back = of(records, "back", "lK-p", "lH-p")
    # 30 deg for lK-p at 2 deg a tick (10 deg/s at 5 Hz): 15 steps; lH-p's 10 deg in as many
    assert len(back) == 16 and back[-1] == (90, 90, -90) and back[-2][1:] == (90, -90)
    assert [b[1] for b in back[:-1]] == [60 + 2 * (k + 1) for k in range(15)]
    assert [b[2] for b in back[:-1]] == pytest.approx([-100 + 10 / 15 * (k + 1)
                                                       for k in range(15)])
    assert records[-1]["exit"]["by"] == "arrive"


def test_an_until_exit_or_an_on_exit_fires_before_the_arrival():
    text = GO.replace("in 1 s", "in 1 s -> bend\n        until F_lfoot >= 30 N -> stop")
    # bend's six reads (1-6), then back's: F_lfoot 40 on its third read
    result, records = run(text, sensors=reads(F_lfoot=[0.0] * 9 + [40.0]))
    assert [(t.state, t.by, t.to) for t in result.transitions] == [
        ("bend", "until", "back"), ("back", "until", "stop")]
    assert of(records, "back", "lK-p")[-1] == (72, 72)  # two steps, then the exit
    # ... and on the tick it would arrive, the `until` exit still comes first
    result, _ = run(text, sensors=reads(F_lfoot=[0.0] * 12 + [40.0]))
    assert [(t.by, t.to, t.tick) for t in result.transitions][1:] == [("until", "stop", 12)]
    # an `on` exit comes before both
    guarded = text.replace("init K-p", "on F_rfoot <= 1 N -> fail\n    init K-p")
    result, _ = run(guarded, sensors=reads(F_rfoot=[10.0] * 8 + [0.0]))
    assert result.faults == ["exit `on F_rfoot <= 1 N` of `m` leads to fail in state `back`"]


def test_a_posture_state_that_has_not_arrived_when_its_time_is_up_is_todays_fault():
    # at the safe speed (`in` left out: lint cannot know how long it takes) within 1 s
    result, records = run(GO.replace("in 1 s", "within 1 s"))
    assert result.faults == ["state timeout: state `back` of `m` (u = 70, not yet at its "
                             "posture, `go lK-p = 90 deg, lH-p = -90 deg`)"]
    assert records[-1]["joints"]["lK-p"] == 70  # five steps of 2 deg (10 deg/s at 5 Hz)


def test_a_posture_state_leads_to_fail_with_its_go_named():
    text = GO.replace("in 1 s", "in 1 s -> fail").replace(
        "until lK-p <= 60 deg", "\n        until lK-p <= 60 deg\n"
                                "        until F_lfoot >= 30 N -> stop")  # a way to end
    result, _ = run(text)
    assert result.faults == ["exit `go lK-p = 90 deg, lH-p = -90 deg in 1 s` of state `back` "
                             "of `m` leads to fail"]


@settings(max_examples=40, deadline=None)
@given(knee=st.integers(20, 130), hip=st.integers(-120, 20), to_knee=st.integers(20, 130),
       to_hip=st.integers(-120, 20), seconds=st.one_of(st.none(), st.sampled_from(
           [0.1, 0.2, 0.3, 0.7, 1.0, 1.3, 2.5])))
def test_a_posture_state_lands_exactly_on_its_posture_from_any_start(knee, hip, to_knee, to_hip,
                                                                     seconds):
    within = "" if seconds is None else f" in {seconds} s"
    text = (f"motion m\n    init K-p = {knee} deg, H-p = {hip} deg\n"
            f"    state go_to: go lK-p = {to_knee} deg, lH-p = {to_hip} deg{within} -> stop\nend\n")
    result, records = run(text)
    ticks = [r for r in records if r["state"] == "go_to"]
    assert result.faults == [] and ticks[-1]["exit"]["by"] == "arrive"
    n = len(ticks) - 1  # the ticks that stepped
    if seconds is None:
        far = max(abs(to_knee - knee), abs(to_hip - hip))
        assert n == max(1, math.ceil(far / 2.0))  # the safe speed: 2 deg a tick
    else:
        assert n == math.ceil(seconds * 5 - 1e-9)
    for joint, start, goal in (("lK-p", knee, to_knee), ("lH-p", hip, to_hip)):
        path = [start] + [t["joints"][joint] for t in ticks]
        assert path[n] == goal and path[-1] == goal  # exactly, not nearly
        steps = [b - a for a, b in zip(path, path[1:n + 1])]
        assert steps == pytest.approx([(goal - start) / n] * n)
        if seconds is None:
            assert all(abs(s) <= 2.0 + 1e-9 for s in steps)


# -- computed readings -------------------------------------------------------------------------

COMPUTED = """\
motion m
    init K-p = 90 deg, T-p = 0 deg
    sensor imbalance = F_lhip - F_rhip
    on abs(imbalance) >= 3.0 raw for 0.4 s -> fail
    state lean: T-p := u step +2 deg until imbalance >= 1 raw
    state back: T-p := u step -2 deg until 2 * F_lfoot - F_rfoot <= 5 N
end
"""


def test_computed_readings_are_compared_and_reported_as_s():
    sensors = reads(F_lhip=[2.0, 2.0, 2.5, 3.2, 2.0], F_lfoot=[10.0] * 6 + [7.0, 7.5])
    result, records = run(COMPUTED, sensors=sensors)
    assert result.faults == []
    assert [(t.state, t.tick) for t in result.transitions] == [("lean", 3), ("back", 6)]
    for r in records[1:]:
        s = r["sensors"]
        expected = s["F_lhip"] - s["F_rhip"] if r["state"] == "lean" \
            else 2 * s["F_lfoot"] - s["F_rfoot"]
        assert r["s"] == pytest.approx(expected)
    # the reading the engine reports is the one it compares
    program = program_of(COMPUTED)
    motion = program.motions["m"]
    robot = program.robots[motion.robot]
    code = compile_motion(motion, robot, SENSORS)
    engine = Engine(robot, Scripted(robot, SimulatedClock()), SimulatedClock())
    values, cmd = [9.0, 3.0, 2.75, 1.5], [0.0] * len(robot.joints)
    assert [engine.sensor_value(s, values, cmd) for s in code.states] == [1.25, 15.0]
    assert [s.fast for s in code.states] == [False, False]


def test_an_on_exit_on_abs_of_a_computed_reading_guards_both_ways():
    # +3.5: lean's own exit fires on the first reading, the guard's count goes on in back
    for left, right, state in ((5.5, 2.0, "back"), (2.0, 5.5, "lean")):
        result, records = run(COMPUTED, sensors=reads(F_lhip=[2.0, left], F_rhip=[2.0, right]))
        assert result.faults == ["exit `on abs(imbalance) >= 3 raw for 0.4 s` of `m` leads to "
                                 f"fail in state `{state}`"]
        assert records[-1]["tick"] == 2  # the second reading in a row


# -- taught values: names, scale, offset -------------------------------------------------------

TAUGHT = """\
motion m
    init K-p = 90 deg, T-p = 0 deg
    state plant: T-p := u step +2 deg until F_lfoot >= C_load + 2 N
    state reach: K-p := u step -3 deg until lK-p <= 0.5 * C
    state sit:   K-p := u step +3 deg until lK-p >= 90 deg and F_lfoot >= C_rest
end
"""


def test_the_engine_compares_with_the_effective_threshold_and_records_it():
    overrides = {"plant.C_load": 10.0, "reach": 140.0, "sit.C_rest": 0.0}
    # F_lfoot reaches 11 N (above C_load, below C_load + 2) and then 12 N
    result, records = run(TAUGHT, sensors=reads(F_lfoot=[0.0, 11.0, 11.0, 12.0]),
                          overrides=overrides)
    assert result.faults == []
    assert [(t.state, t.tick) for t in result.transitions] == [
        ("plant", 3), ("reach", 11), ("sit", 19)]
    assert {r["state"]: r["C"] for r in records[1:]} == {"plant": 12.0, "reach": 70.0,
                                                         "sit": 0.0}
    assert [r["joints"]["lK-p"] for r in records if r["state"] == "reach"][-1] == 69.0


def test_an_untaught_value_is_refused_by_its_key():
    with pytest.raises(SessionError, match="state `plant` of `m` has no taught threshold "
                                           "`plant.C_load`"):
        run(TAUGHT, overrides={"reach": 140.0, "sit.C_rest": 0.0})
    with pytest.raises(SessionError, match="state `sit` of `m` has no taught threshold "
                                           "`sit.C_rest`"):
        run(TAUGHT, overrides={"reach": 140.0, "plant.C_load": 0.0})


def test_a_thresholds_file_s_taught_values_are_scaled_and_offset_too(tmp_path):
    thresholds = ("motion: m\nrobot: musashi_olegs\nthresholds:\n"
                  "  plant.C_load: {value: 10, unit: N}\n  reach: {value: 140, unit: deg}\n"
                  "  sit.C_rest: {value: 0, unit: N}\n")
    program, found = check_files(tmp_path, {"m.sw": TAUGHT, "m.thresholds.yaml": thresholds},
                                 "m.sw")
    assert program is not None, [str(d) for d in found]
    code = make_plan(program, "m", SENSORS).items[0][0]
    assert [s.threshold for s in code.states] == [12.0, 70.0, 0.0]
    # --set gives the raw value: scale and offset still apply
    code = make_plan(program, "m", SENSORS, overrides={"reach": 100.0}).items[0][0]
    assert code.states[1].threshold == 50.0


def test_each_exit_offers_teaching_its_taught_readings_raw():
    text = TAUGHT.replace("F_lfoot >= C_load + 2 N", "2 * F_lfoot - F_rfoot >= C_load + 2 N")
    program = program_of(text)
    motion = program.motions["m"]
    robot = program.robots[motion.robot]
    code = compile_motion(motion, robot, SENSORS, untaught_ok=True)
    values, cmd = [9.0, 3.0, 2.0, 2.0], [float(j) for j in range(len(robot.joints))]
    knee = list(robot.joints).index("lK-p")
    assert [[(key, read(values, cmd)) for key, read in s.exits[0].taught]
            for s in code.states] == [[("plant.C_load", 15.0)], [("reach", float(knee))],
                                      [("sit.C_rest", 9.0)]]
    assert all(math.isnan(s.threshold) for s in code.states)


# -- teaching's replay --------------------------------------------------------------------------

# -- sw run ------------------------------------------------------------------------------------

def test_set_names_a_taught_value_by_its_key_checks_its_unit_and_suggests_names():
    program = program_of(TAUGHT)
    assert overrides_for(program, "m", ["plant.C_load=12N", "reach=1rad",
                                        "m.sit.C_rest=3 N", "m.reach.C=100deg"]) == {
        "plant.C_load": 12.0, "reach": pytest.approx(math.degrees(1)),
        "m": {"sit.C_rest": 3.0, "reach": 100.0}}
    for written, message in [
        ("plant.C_lod=1N", "no taught `C_lod` in state `plant` (it has C_load); did you mean "
                           "`C_load`?"),
        ("plnt.C_load=1N", "no state `plnt` in `m`; did you mean `plant`?"),
        ("mm.plant.C_load=1N", "no motion `mm` in `m`; did you mean `m`?"),
        ("plant.C_load=1deg", "`F_lfoot` is in N, not deg"),
        ("plant=1N", "state `plant` has no `C`; set `plant.C_load`"),
        ("reach=300deg", "`lK-p` reaches 0 to 140 deg (SW302)"),  # 0.5 x 300 is out of reach
        ("plant.C_load", "write STATE=QUANTITY"),
    ]:
        with pytest.raises(UsageError) as err:
            overrides_for(program, "m", [written])
        assert message in str(err.value), (written, str(err.value))
    missing = missing_thresholds(program, [program.motions["m"]], {"plant.C_load": 1.0})
    assert missing == ["m.reach", "m.sit.C_rest"]


def test_set_in_a_state_without_a_taught_value_sets_its_first_comparison():
    program = program_of(GO.replace("in 1 s", "in 1 s\n        until F_lfoot >= 30 N"))
    assert overrides_for(program, "m", ["bend=70deg", "back=20N"]) == {"bend": 70.0,
                                                                        "back": 20.0}
    result, _ = run(program, overrides={"bend": 70.0})
    assert result.transitions[0].tick == 5  # 90 -> 66 in four steps: 70 passed
    with pytest.raises(UsageError, match="compares nothing"):
        overrides_for(program_of(GO), "m", ["back=1N"])


def test_a_set_for_one_motion_leaves_the_other_motions_of_a_sequence_alone():
    text = (TWO + TWO.replace("motion m", "motion n") + "sequence s\n    m\n    n\nend\n")
    program = program_of(text)
    overrides = overrides_for(program, "s", ["n.pull=60deg"])
    result, records = run(program, overrides=overrides, name="s")
    assert result.faults == []
    assert {r["motion"]: (r["C"], r["joints"]["lK-p"]) for r in records
            if r["state"] == "pull"} == {"m": (30.0, 30.0), "n": (60.0, 60.0)}


def test_a_posture_state_s_log_is_a_log_sw_report_reads(tmp_path):
    program = program_of(GO)
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    log = JsonlLog(tmp_path / "run.jsonl")
    with Session(robot, Scripted(robot, clock), clock=clock) as session:
        plan = session.plan(program, "m", 1)
        units = moving.units_of(program)
        log.start({"plan": "m", "states": moving.states_of(plan.items, units)})
        session.attach(log)
        result = session.run(plan)
    log.close({"loops": result.loops, "faults": result.faults, "ticks": result.ticks})
    read = logs.load(str(tmp_path / "run.jsonl"))
    assert read.run["states"]["m"] == [
        {"name": "bend", "sensor": "lK-p", "op": "<=", "threshold": 60.0, "unit": "deg",
         "u_unit": "deg"},
        {"name": "back", "u_unit": "deg"}]
    arrival = [t for t in read.ticks if t["state"] == "back"][-1]
    assert arrival["exit"] == {"by": "arrive", "index": None, "to": "loop", "dwell": None}
    assert arrival["s"] is None and arrival["C"] is None
    assert units[("m", "back")] == ("deg", None)
