"""The engine runs the second edition's exits (docs/language.md, "A tick"): several exits
in order, compound conditions, dwell, exits to a state, `next`, `loop`, `stop`, `fail`,
`within ... -> T`, `at limit`, the motion's `on` exits, and the loop's bound.

Most cases build their IR here (a part-one file compiled by the loader, its states' exits
replaced by validated IR models), so that each is exactly the case meant, the checker's
refusals aside: the engine runs what the IR says. One test reads a file in the new forms."""

from __future__ import annotations

import functools
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from helpers import check_files
from seatedwalk_dsl import ir
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.program import compile_motion
from seatedwalk_dsl.runtime.session import Session, SessionError
from test_engine import Scripted

RATE = 5.0
SPAN = (1, 1, 1, 2)
REFS = {name: ir.SensorRef(name=name, kind="sensor", unit="N") for name in ("F_lfoot", "F_rfoot")}
REFS["F_foot"] = ir.SensorRef(name="F_foot", kind="derived", unit="N", parts=("F_lfoot", "F_rfoot"))
REFS.update({joint: ir.SensorRef(name=joint, kind="joint", unit="deg", members=(
    ir.Member(joint=joint, sign=1),)) for joint in ("lK-p", "T-p")})
# three states: a and b step the knees, c leans the torso
ABC = """\
motion m
    init K-p = 90 deg
    state a: K-p := u step -10 deg until lK-p <= 60 deg
    state b: K-p := u step +10 deg until lK-p >= 90 deg
    state c: T-p := u step +10 deg until T-p >= 20 deg
end
motion n
    init K-p = 90 deg
    state x: K-p := u step -10 deg until lK-p <= 80 deg
end
"""


def cmp(sensor: str, op: str, value: float | None = None) -> ir.Comparison:
    """`sensor op value` (its unit), or `sensor op C` (untaught) without a value."""
    ref = REFS[sensor]
    threshold = ir.TaughtThreshold() if value is None else ir.FixedThreshold(
        value=ir.Quantity(value=value, unit=ref.unit))
    return ir.Comparison(sensor=ref, op=op, threshold=threshold, span=SPAN)


def both(*parts):
    return ir.Junction(kind="and", parts=parts, span=SPAN)


def either(*parts):
    return ir.Junction(kind="or", parts=parts, span=SPAN)


def until(cond, goto: str = "next", dwell: int = 1) -> ir.Exit:
    return ir.Exit(condition=cond, dwell_s=0.0 if dwell == 1 else dwell / RATE,
                   dwell_ticks=dwell, goto=goto, span=SPAN)


FEET_30 = cmp("F_lfoot", ">=", 30)  # the scripted left foot reaches 30 N when told to


@functools.lru_cache(maxsize=None)
def part_one(text: str) -> ir.Program:
    """A part-one file, compiled once."""
    program, found = check_files(Path(tempfile.mkdtemp()), {"m.sw": text}, "m.sw")
    assert program is not None, found
    return program


def edited(program: ir.Program, motion: str, on=(), **states) -> ir.Program:
    """`program` with `motion`'s `on` exits and some of its states' fields replaced:
    `states` maps a state's name to its new fields (`exits` a list of `Exit`s)."""
    m = program.motions[motion]
    new = []
    for state in m.states:
        fields = {**dict(state), **states.get(state.name, {})}
        fields["exits"] = tuple(fields["exits"])
        new.append(ir.State(**fields))
    motions = {**program.motions, motion: ir.Motion(**{**dict(m), "states": tuple(new),
                                                       "on_exits": tuple(on)})}
    return program.model_copy(update={"motions": motions})


def feet(left=(), default: float = 0.0):
    """Sensors: F_lfoot is `left[read]` (`default` past its end), the rest quiet."""
    return lambda t, cmd: [left[t] if t < len(left) else default, 10.0, 2.0, 2.0]


def run(program: ir.Program, name: str = "m", sensors=None, loops: int = 1,
        general: bool = False, overrides=None):
    """Run `name` on the scripted robot: (result, records). `general`: every state on the
    general path, none on the fast one."""
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    records: list[dict] = []
    with Session(robot, Scripted(robot, clock, sensors), clock=clock) as session:
        session.attach(records.append)
        plan = session.plan(program, name, loops, overrides)
        for motion, _ in plan.items:
            for state in motion.states:
                state.fast = state.fast and not general
        result = session.run(plan)
    return result, records


def ran(records, key="state"):
    """The ticks after the ramp (one tick: the knees are already at 90 deg)."""
    assert records[0]["state"] == "p_init" and records[1]["state"] != "p_init"
    return [r[key] for r in records[1:]]


# -- dwell ---------------------------------------------------------------------------------

def test_a_dwell_fires_on_the_nth_reading_in_a_row_and_a_false_one_starts_it_again():
    program = edited(part_one(ABC), "m", a={"exits": [until(FEET_30, dwell=3)]})
    # reads: the ramp's, then a's: 0, 40, 40, 0 (restart), 40, 40, 40 (third in a row)
    result, records = run(program, sensors=feet([0, 0, 40, 40, 0, 40, 40, 40], 40), loops=1)
    a = [r for r in records if r["state"] == "a"]
    assert [r["u"] for r in a] == [90, 80, 70, 60, 50, 40, 30]  # it steps while it dwells
    assert a[-1]["exit"] == {"by": "until", "index": 0, "to": "b", "dwell": 3}
    assert [r.get("exit") for r in a[:-1]] == [None] * 6
    first = result.transitions[0]
    assert (first.state, first.tick, first.by, first.to, first.dwell) == ("a", 7, "until", "b", 3)


def test_dwell_counts_start_again_when_a_state_is_entered():
    # the foot is loaded throughout; b's exit needs two readings in b itself
    program = edited(part_one(ABC), "m", a={"exits": [until(FEET_30)]},
                     b={"exits": [until(FEET_30, dwell=2)]})
    result, records = run(program, sensors=feet(default=40))
    assert ran(records)[:4] == ["a", "b", "b", "c"]
    assert [(t.state, t.tick) for t in result.transitions][:2] == [("a", 1), ("b", 3)]


# -- several exits, compound conditions --------------------------------------------------------

def test_the_first_exit_that_fires_wins_and_leads_where_it_says():
    program = edited(part_one(ABC), "m", a={"exits": [
        until(cmp("lK-p", "<=", 60), "c"),  # the knee reaches 60 deg on the fourth tick
        until(FEET_30, "b")]})
    result, records = run(program, sensors=feet([0, 0, 0, 0, 40, 40], 0))
    assert ran(records)[:5] == ["a", "a", "a", "a", "c"]  # both hold on tick 4: the first
    assert records[4]["exit"] == {"by": "until", "index": 0, "to": "c", "dwell": 1}
    result, records = run(program, sensors=feet([0, 0, 40], 0))
    assert ran(records)[:3] == ["a", "a", "b"]
    assert records[2]["exit"] == {"by": "until", "index": 1, "to": "b", "dwell": 1}


def test_and_or_conditions():
    knee = cmp("lK-p", "<=", 70)
    program = edited(part_one(ABC), "m", a={"exits": [until(both(FEET_30, knee))]})
    _, records = run(program, sensors=feet([0, 40, 40, 0, 0, 40], 0))
    # the foot on reads 1-2 (the knee not yet at 70), the knee from tick 3: both on read 5
    assert [r["state"] for r in records[1:7]] == ["a"] * 5 + ["b"]
    program = edited(part_one(ABC), "m", a={"exits": [until(either(FEET_30, knee))]})
    _, records = run(program, sensors=feet([0, 0, 40], 0))
    assert [r["state"] for r in records[1:4]] == ["a", "a", "b"]
    # a derived sensor: F_rfoot reads 10, so F_lfoot at 35 makes F_foot 45
    program = edited(part_one(ABC), "m", a={"exits": [until(cmp("F_foot", ">=", 45), dwell=2)]})
    _, records = run(program, sensors=feet([0, 35, 34, 35, 35], 0))
    assert [r["state"] for r in records[1:6]] == ["a", "a", "a", "a", "b"]


# -- targets -----------------------------------------------------------------------------------

def test_loop_counts_the_loop_and_starts_the_first_state():
    program = edited(part_one(ABC), "m", a={"exits": [until(FEET_30, "loop")]})
    result, records = run(program, sensors=feet([0, 0, 40, 0, 40]), loops=2)
    assert result.faults == [] and ran(records) == ["a", "a", "a", "a"]
    assert [(lp.loop, lp.ticks) for lp in result.per_loop] == [(1, 2), (2, 2)]
    assert [t.to for t in result.transitions] == ["loop", "loop"]
    assert [r["loop"] for r in records[1:]] == [1, 1, 2, 2]
    # `next` after the last state ends the loop too
    program = edited(part_one(ABC), "m", c={"exits": [until(cmp("T-p", ">=", 10))]})
    result, records = run(program, loops=2)
    assert result.faults == [] and result.loops == 2
    assert [t.to for t in result.transitions] == ["b", "c", "loop"] * 2


def test_stop_ends_the_motion_whatever_loops_are_left_and_the_plan_moves_on():
    text = ABC + "sequence s\n    m x3\n    n\nend\n"
    program = edited(part_one(text), "m", b={"exits": [until(FEET_30, "stop")]})
    result, records = run(program, "s", sensors=feet(default=40))
    assert result.faults == []
    assert [(t.motion, t.state, t.to) for t in result.transitions] == [
        ("m", "a", "b"), ("m", "b", "stop"), ("n", "x", "loop")]
    assert [(lp.motion, lp.loop) for lp in result.per_loop] == [("n", 1)]  # m's never ended
    assert [r["item"] for r in records if r["motion"] == "n"][0] == 1


def test_fail_is_a_safe_stop_that_names_the_state_and_the_exit():
    program = edited(part_one(ABC), "m", a={"exits": [until(cmp("lK-p", "<=", 50)),
                                                      until(FEET_30, "fail", dwell=2)]})
    result, records = run(program, sensors=feet([0, 0, 40, 40]))
    assert result.faults == ["exit `until F_lfoot >= 30 N for 0.4 s` of state `a` of `m` "
                             "leads to fail"]
    last = records[-1]
    assert (last["state"], last["fault"], last["exit"]) == (
        "a", result.faults[0], {"by": "until", "index": 1, "to": "fail", "dwell": 2})
    assert result.transitions[-1].to == "fail" and result.ticks == 3  # the fault tick: no step


# -- on exits ----------------------------------------------------------------------------------

def test_on_exits_come_first_in_every_state():
    program = edited(part_one(ABC), "m", on=[until(FEET_30, "c")],
                     a={"exits": [until(cmp("lK-p", "<=", 80))]})
    # on read 2 both a's own exit and the `on` exit hold: the `on` exit is first
    _, records = run(program, sensors=feet([0, 0, 40], 0))
    assert [r["state"] for r in records[1:4]] == ["a", "a", "c"]
    assert records[2]["exit"] == {"by": "on", "index": 0, "to": "c", "dwell": 1}
    # in b too
    _, records = run(program, sensors=feet([0, 0, 0, 0, 40], 0))
    assert [r["state"] for r in records[1:5]] == ["a", "a", "b", "b"]
    assert records[4]["exit"]["by"] == "on"
    # an `on` exit's `next` is the state after the current one
    program = edited(part_one(ABC), "m", on=[until(FEET_30, "next", dwell=2)],
                     a={"exits": [until(cmp("lK-p", "<=", 0))]})
    result, _ = run(program, sensors=feet([0, 0, 40, 40]))
    assert [(t.state, t.by, t.to) for t in result.transitions[:1]] == [("a", "on", "b")]


def test_an_on_exit_to_fail_names_the_motion_and_the_state():
    guard = until(either(cmp("F_lfoot", ">=", 30), cmp("F_rfoot", "<=", 1)), "fail")
    program = edited(part_one(ABC), "m", on=[guard])
    result, _ = run(program, sensors=feet([0, 0, 0, 0, 0, 40]))
    assert result.faults == ["exit `on F_lfoot >= 30 N or F_rfoot <= 1 N` of `m` leads to fail "
                             "in state `b`"]


# -- time bound, at limit ------------------------------------------------------------------------

def test_within_leads_to_its_target_after_its_ticks_of_stepping():
    program = edited(part_one(ABC), "m", a={"exits": [until(FEET_30)], "timeout_s": 1.0,
                                            "timeout_from": "within", "timeout_goto": "c"})
    result, records = run(program)
    assert ran(records)[:7] == ["a"] * 6 + ["c"]
    assert [r["u"] for r in records[1:7]] == [90, 80, 70, 60, 50, 40]  # 5 steps, then out
    assert records[6]["exit"] == {"by": "within", "index": None, "to": "c", "dwell": None}


def test_within_without_a_target_is_todays_fault():
    program = edited(part_one(ABC), "m", a={"exits": [until(FEET_30, dwell=2)],
                                            "timeout_s": 1.0, "timeout_from": "within"})
    result, records = run(program)
    assert result.faults == ["state timeout: state `a` of `m` (u = 40, F_lfoot = 10, waiting "
                             "for >= 30)"]
    assert sum(r["state"] == "a" for r in records) == 6
    # at the limit when the time is up: the other wording
    program = edited(part_one(ABC), "m", c={"exits": [until(FEET_30, dwell=2)],
                                            "timeout_s": 1.0, "timeout_from": "within"},
                     a={"exits": [until(cmp("lK-p", "<=", 100), "c")]})
    result, _ = run(program)
    assert result.faults[0].startswith("limit reached before condition: state `c` of `m`")


def test_at_limit_leads_on_once_the_step_is_clamped():
    program = edited(part_one(ABC), "m", a={"exits": [until(cmp("lK-p", "<=", 100), "c")]},
                     b={"exits": [until(cmp("lK-p", ">=", 0), "stop")]},
                     c={"exits": [until(FEET_30)], "at_limit_goto": "b"})
    result, records = run(program)
    c = [r for r in records if r["state"] == "c"]
    assert result.faults == [] and ran(records)[-1] == "b"
    assert [r["u"] for r in c] == [0, 10, 20, 30, 40]  # T-p's upper limit is 40 deg
    assert c[-1]["exit"] == {"by": "at limit", "index": None, "to": "b", "dwell": None}
    assert records[records.index(c[-1]) + 1]["state"] == "b"


def test_at_limit_is_the_limit_the_step_runs_into():
    # b starts at the knees' lower limit (0 deg) and steps up, away from it: no exit
    program = edited(part_one(ABC), "m", a={"exits": [until(cmp("lK-p", "<=", 0))]},
                     b={"exits": [until(cmp("lK-p", ">=", 30))], "at_limit_goto": "fail"})
    result, records = run(program)
    assert result.faults == [] and ran(records).count("b") == 4


def test_a_bare_at_limit_fails_at_once_without_waiting_for_the_time_bound():
    program = edited(part_one(ABC), "m", a={"exits": [until(cmp("lK-p", "<=", 100), "c")]},
                     c={"exits": [until(FEET_30)], "at_limit_goto": "fail", "timeout_s": 30.0,
                        "timeout_from": "within"})
    result, records = run(program)
    assert result.faults == ["exit `at limit` of state `c` of `m` leads to fail"]
    assert records[-1]["u"] == 40 and records[-1]["fault"] == result.faults[0]
    assert len(records) == 7  # the ramp, a's exit, c's four steps, the tick at the limit


def test_in_a_tick_safety_comes_first_then_the_exits_then_the_time_bound_and_at_limit():
    bounded = {"exits": [until(FEET_30, dwell=2)], "timeout_s": 1.0, "timeout_from": "within",
               "at_limit_goto": "fail"}
    program = edited(part_one(ABC), "m", a=bounded)
    # the exit's second reading is a's sixth tick, its time bound's: the exit fires
    result, _ = run(program, sensors=feet([0, 0, 0, 0, 0, 40, 40]))
    assert result.faults == [] and result.transitions[0].tick == 6
    # ... but not on a snapshot that fails the safety checks
    result, _ = run(program, sensors=feet([0, 0, 0, 0, 0, 40, math.nan]))
    assert result.faults == ["sensor value not finite: F_lfoot"]
    # at the limit (c's T-p at 40 deg on its fifth tick) the exit still comes first
    program = edited(part_one(ABC), "m", a={"exits": [until(cmp("lK-p", "<=", 100), "c")]},
                     c={**bounded, "timeout_s": 30.0})
    result, _ = run(program, sensors=feet([0, 0, 0, 0, 0, 40, 40]))
    assert result.faults == [] and [(t.tick, t.by) for t in result.transitions][:2] == [
        (1, "until"), (6, "until")]


# -- the loop's bound --------------------------------------------------------------------------

def test_a_loop_that_cycles_past_its_states_time_bounds_is_a_fault():
    always_a, always_b = until(cmp("lK-p", "<=", 100), "b"), until(cmp("lK-p", ">=", 0), "a")
    program = edited(part_one(ABC), "m",
                     a={"exits": [always_a], "timeout_s": 1.0, "timeout_from": "within"},
                     b={"exits": [always_b], "timeout_s": 1.0, "timeout_from": "within"},
                     c={"timeout_s": 1.0, "timeout_from": "within"})
    result, records = run(program)
    bound = 3 * (5 + 1)  # every state's five ticks of stepping and the tick that leaves it
    assert result.faults == [f"loop of `m` longer than its states' time bounds: {bound} ticks"]
    assert len(result.transitions) == bound and result.loops == 0
    assert records[-1]["fault"] == result.faults[0] and records[-1]["tick"] == bound + 1


def test_a_loop_that_branches_back_within_its_bound_runs():
    back = until(FEET_30, "a")  # once, on the sixth read: b goes back to a
    program = edited(part_one(ABC), "m", b={"exits": [back, until(cmp("lK-p", ">=", 90))]})
    result, records = run(program, sensors=feet([0] * 6 + [40]))
    assert result.faults == [] and result.loops == 1
    assert [t.state for t in result.transitions] == ["a", "b", "a", "b", "c"]


SECOND = """\
motion m
    init K-p = 90 deg
    on F_rfoot <= 1 N for 0.4 s -> fail
    state a: K-p := u step -5 deg
        until F_lfoot >= 30 N for 0.4 s -> c
        until lK-p <= 60 deg
    state b: K-p := u step +5 deg until lK-p >= 90 deg
    state c: T-p := u step +5 deg
        until T-p >= 35 deg and F_lfoot <= 5 N
        within 4 s -> b
        at limit -> stop
end
"""


def test_the_second_edition_written_in_a_file_runs_as_built():
    program, found = check_files(Path(tempfile.mkdtemp()), {"m.sw": SECOND}, "m.sw")
    assert program is not None, found
    result, records = run(program, sensors=feet([0, 0, 40, 40], 40))
    assert result.faults == [] and result.per_loop == []
    assert [(t.state, t.by, t.index, t.to, t.dwell) for t in result.transitions] == [
        ("a", "until", 0, "c", 2), ("c", "at limit", None, "stop", None)]
    assert [r["u"] for r in records if r["state"] == "c"] == [0, 5, 10, 15, 20, 25, 30, 35, 40]
    quiet = run(program, sensors=lambda t, cmd: [0.0, 0.0, 2.0, 2.0])[0]
    assert quiet.faults == ["exit `on F_rfoot <= 1 N for 0.4 s` of `m` leads to fail in state "
                            "`a`"]


# -- programs ------------------------------------------------------------------------------------

def test_the_tables_keep_the_paper_s_states_on_the_fast_path():
    program = part_one(ABC)
    motion = program.motions["m"]
    robot = program.robots[motion.robot]
    code = compile_motion(motion, robot, tuple(robot.sensors))
    assert [s.fast for s in code.states] == [True] * 3 and code.loop_ticks is None
    dwell = edited(program, "m", b={"exits": [until(FEET_30, dwell=2)]}).motions["m"]
    assert [s.fast for s in compile_motion(dwell, robot, tuple(robot.sensors)).states] == \
        [True, False, True]
    back = edited(program, "m", c={"exits": [until(FEET_30, "a")]}).motions["m"]
    code = compile_motion(back, robot, tuple(robot.sensors))
    assert [s.fast for s in code.states] == [False] * 3  # a cycle: every state is bounded
    assert code.loop_ticks == 3 * (300 + 1)


def test_set_overrides_the_taught_c_of_a_compound_condition_and_untaught_is_refused():
    taught = both(cmp("F_lfoot", ">="), cmp("lK-p", "<=", 80))
    program = edited(part_one(ABC), "m", a={"exits": [until(taught)]})
    with pytest.raises(SessionError, match="state `a` of `m` has no taught threshold"):
        run(program)
    result, records = run(program, sensors=feet([0, 0, 0, 25]), overrides={"a": 25.0})
    assert [t.tick for t in result.transitions][:1] == [3]
    assert records[1]["C"] == 25.0  # the record's C is the taught one
    motion = program.motions["m"]
    robot = program.robots[motion.robot]
    code = compile_motion(motion, robot, tuple(robot.sensors), untaught_ok=True)
    assert math.isnan(code.states[0].threshold) and code.states[0].sensor == "F_lfoot"


# -- invariants ------------------------------------------------------------------------------------

PART_ONE = """\
motion m
    balance buttock p 5.0 i 0.3
    state a: K-p := u step -10 deg until lK-p <= 60 deg within 2 s
    state b: T-p := u step +5 deg until F_foot >= 40 N within 3 s
    state c: T-p := u step -5 deg until F_lfoot <= 12 N
    state d: K-p := u step +10 deg until lK-p >= 90 deg
end
"""
loads = st.lists(st.floats(0, 40, allow_nan=False), min_size=1, max_size=60)


@settings(max_examples=60, deadline=None)
@given(left=loads, right=loads, hips=st.lists(st.floats(0.5, 3.5), min_size=1, max_size=30))
def test_the_fast_and_the_general_path_agree_on_part_one_states(left, right, hips):
    def sensors(t, cmd):
        return [left[t % len(left)], right[t % len(right)], hips[t % len(hips)], 2.0]

    fast = run(part_one(PART_ONE), sensors=sensors, loops=3)
    general = run(part_one(PART_ONE), sensors=sensors, loops=3, general=True)
    assert fast[1] == general[1]  # every record, the balancer's included
    assert (fast[0].transitions, fast[0].per_loop, fast[0].faults, fast[0].ticks) == (
        general[0].transitions, general[0].per_loop, general[0].faults, general[0].ticks)


@settings(max_examples=80, deadline=None)
@given(readings=st.lists(st.booleans(), max_size=40), dwell=st.integers(1, 6))
def test_a_dwell_of_n_fires_on_the_nth_true_reading_in_a_row_and_never_before(readings, dwell):
    program = edited(part_one(ABC), "m", a={"exits": [until(FEET_30, dwell=dwell)]},
                     b={"exits": [until(cmp("lK-p", ">=", 0), "stop")]})
    result, _ = run(program, sensors=feet([0.0] + [40.0 if r else 0.0 for r in readings]))
    firsts = [i for i in range(dwell, len(readings) + 1) if all(readings[i - dwell:i])]
    if firsts:
        assert result.faults == [] and result.transitions[0].tick == firsts[0]
        assert result.transitions[0].dwell == dwell
    else:
        assert len(result.faults) == 1 and "before condition: state `a` of `m`" in result.faults[0]


targets = st.sampled_from(["a", "b", "c", "next", "loop", "stop"])
exits = st.builds(lambda value, op, goto, dwell: until(cmp("F_lfoot", op, value), goto, dwell),
                  st.sampled_from([5.0, 15.0, 25.0]), st.sampled_from(["<=", ">="]), targets,
                  st.integers(1, 3))


@settings(max_examples=80, deadline=None)
@given(a=st.lists(exits, min_size=1, max_size=3), b=st.lists(exits, min_size=1, max_size=3),
       c=st.lists(exits, min_size=1, max_size=3), on=st.lists(exits, max_size=2),
       values=st.lists(st.sampled_from([0.0, 10.0, 20.0, 30.0]), max_size=80))
def test_one_transition_a_tick_that_does_not_step_and_leads_where_it_says(a, b, c, on, values):
    bound = {"timeout_s": 1.0, "timeout_from": "within", "timeout_goto": "next"}
    program = edited(part_one(ABC), "m", on=on, a={"exits": a, **bound},
                     b={"exits": b, **bound}, c={"exits": c, **bound})
    result, records = run(program, sensors=feet(values, 30.0), loops=2)
    ticks = [t.tick for t in result.transitions]
    assert ticks == sorted(set(ticks))  # at most one a tick
    assert [r["tick"] for r in records if "exit" in r] == ticks
    by_tick = {r["tick"]: r for r in records}
    for t in result.transitions:
        record = by_tick[t.tick]
        assert record["exit"] == t.exit() and record["state"] == t.state
        assert record["joints"] == by_tick[t.tick - 1]["joints"]  # no step
        after = by_tick.get(t.tick + 1)
        if after is not None and after["motion"] == "m" and t.to not in ("loop", "stop"):
            assert after["state"] == t.to
        elif after is not None and t.to == "loop":
            assert after["state"] == "a" and after["loop"] == t.loop + 1
