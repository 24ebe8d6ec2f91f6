"""`sw compile`: the checked IR as JSON, and its JSON Schema."""

from __future__ import annotations

import json

import pydantic
import pytest

from helpers import MOTION, sw
from seatedwalk_dsl import ir


def test_ir_round_trips_through_json():
    status, out, err = sw("compile", "motions/carry_bag.sw", "--emit", "ir")
    assert status == 0 and err == ""
    program = ir.Program.model_validate_json(out)
    assert set(program.motions) == {"move_forward", "rotate_right"}
    assert set(program.sequences) == {"carry_bag"}
    assert set(program.robots) == {"musashi_olegs"}
    assert json.loads(program.model_dump_json()) == json.loads(out)
    state = program.motions["move_forward"].states[1]
    assert state.target.members == (ir.Member(joint="lK-p", sign=1),
                                    ir.Member(joint="rK-p", sign=1))
    assert state.primary.threshold.value == ir.Quantity(value=51.3, unit="deg")
    assert program.motions["move_forward"].file == "motions/move_forward.sw"
    assert state.span == (12, 5, 12, 69)  # line, column, end line, end column


def test_schema():
    status, out, _ = sw("compile", "--emit", "schema")
    schema = json.loads(out)
    assert status == 0 and schema["title"] == "Program"
    assert {"Motion", "State", "Sequence", "Exit", "Comparison", "Junction", "Balancer",
            "RobotDescription", "TaughtThreshold", "FixedThreshold"} <= set(schema["$defs"])
    assert schema["$defs"]["State"]["additionalProperties"] is False


def test_errors_print_diagnostics_and_no_ir(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION.replace("step -3 deg", "step -3 N"))
    status, out, err = sw("compile", "m.sw", cwd=tmp_path)
    assert status == 1 and out == "" and "SW202" in err


def test_missing_file_is_a_usage_error(tmp_path):
    status, _, err = sw("compile", "nope.sw", cwd=tmp_path)
    assert status == 2 and "no such file" in err


def test_ir_is_frozen_and_strict():
    q = ir.Quantity(value=1.0, unit="deg")
    with pytest.raises(pydantic.ValidationError):
        q.value = 2.0
    with pytest.raises(pydantic.ValidationError):
        ir.Quantity(value=1.0, unit="deg", comment="x")
    with pytest.raises(pydantic.ValidationError):
        ir.Quantity(value=1.0, unit="furlong")


# -- --rate is a compile input: durations stay durations ------------------------------------

@pytest.mark.parametrize("rate, within, ticks", [(10.0, 4, 40), (0.5, 60, 30), (5.0, 60, 300)])
def test_rate_override_keeps_within_a_duration(tmp_path, monkeypatch, rate, within, ticks):
    """`within 4 s` at --rate 10 is 40 ticks (4 s), not 20 (2 s, as when the compiled
    tables' rate was changed); at --rate 0.5, `within 60 s` is 30 ticks, not 78 s."""
    from seatedwalk_dsl.commands.options import load_program
    from seatedwalk_dsl.runtime.program import compile_motion

    text = MOTION.replace("within 60 s", f"within {within} s")
    (tmp_path / "m.sw").write_text(text)
    monkeypatch.chdir(tmp_path)
    _, program, found = load_program("m.sw", None, rate_hz=rate)
    assert not [d for d in found if d.severity == "error"]
    motion = program.motions["m"]
    robot = program.robots[motion.robot]
    code = compile_motion(motion, robot, tuple(robot.sensors))
    assert code.rate_hz == rate
    last = code.states[-1]
    assert last.timeout_ticks == ticks and last.timeout_ticks / code.rate_hz == within
    # the robot's default timeout (60 s) too
    assert code.states[0].timeout_ticks / code.rate_hz == pytest.approx(60, abs=1 / rate)


def test_rate_override_reaches_used_files(tmp_path, monkeypatch):
    from seatedwalk_dsl.commands.options import load_program

    (tmp_path / "a.sw").write_text(MOTION.replace("motion m", "motion a"))
    (tmp_path / "m.sw").write_text('use "a.sw"\n' + MOTION)
    monkeypatch.chdir(tmp_path)
    _, program, _ = load_program("m.sw", None, rate_hz=2.0)
    assert {m.rate_hz for m in program.motions.values()} == {2.0}


def test_compile_without_rate_keeps_the_files(tmp_path, monkeypatch):
    from seatedwalk_dsl.commands.options import load_program

    (tmp_path / "m.sw").write_text(MOTION)
    monkeypatch.chdir(tmp_path)
    _, program, _ = load_program("m.sw", None)
    assert program.motions["m"].rate_hz == 5.0
