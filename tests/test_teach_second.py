"""Teaching the second edition: several targets on one slider, choosing the exit that is
demonstrated, named taught values recorded from one snapshot, states that run by
themselves (a posture state, a state with nothing taught), parameters, and what an
operator can get wrong."""

from __future__ import annotations

import json
import math

import pytest
import yaml

from helpers import check_files, sw
from seatedwalk_dsl.runtime.backends.mock import MockRobot
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.engine import Engine
from seatedwalk_dsl.runtime.program import compile_motion
from seatedwalk_dsl.runtime.teaching.teacher import Teacher
from seatedwalk_dsl.runtime.teaching.view import view_for
from seatedwalk_dsl.runtime.telemetry import read_log

# lift: one taught C. pull: two targets in the ratio -1/2; three exits: C_knee alone, C_load
# and C_low together, and a fixed one (nothing to record). retract: a posture state.
# settle: every threshold fixed. lean: one taught C again, after the two that run alone.
TWO = """\
motion two(reach = 2 deg)
    rate 10 Hz
    balance buttock p 5.0 i 0.03
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    state lift:   lH-p := u step -2 deg until F_lfoot <= C
    state pull:   lK-p := u step -2 deg, lH-p := u step +1 deg
        until lK-p <= C_knee
        until F_lfoot >= C_load and lK-p <= C_low -> retract
        until lH-p >= -60 deg -> lift
    state retract: go lK-p = 90 deg, lH-p = -90 deg
    state settle: T-p := u step +1 deg until T-p >= reach
    state lean:   T-p := u step -2 deg until F_foot <= C
end
"""
SCRIPT = """\
motion: two
states:
  lift: {rate: -5 deg/s, until: F_lfoot <= 0 N, pause: 0.5 s}
  pull: {rate: -5 deg/s, until: lK-p <= 70 deg, exit: 2}
  lean: {rate: -5 deg/s, until: F_foot <= 0 N, pause: 0.5 s}
"""
LIFT, PULL, RETRACT, SETTLE, LEAN = range(5)


class Operator:
    """Plays (tick, commands) pairs; ticks are counted from the first poll."""

    def __init__(self, plan):
        self.plan = {tick: commands for tick, commands in plan}
        self.polls = 0
        self.views = []

    def poll(self, view):
        self.views.append((view.phase, view.index, view.exit, view.u, list(view.drives),
                           view.message))
        commands = self.plan.get(self.polls, [])
        self.polls += 1
        return list(commands)


def teacher(tmp_path, plan, text=TWO, replay=None):
    """A teacher of `two` on the mock, its operator playing `plan`; every record heard:
    (teacher, operator, saved, records)."""
    program, found = check_files(tmp_path, {"two.sw": text}, "two.sw", with_thresholds=False)
    assert program is not None, found
    motion = program.motions["two"]
    robot = program.robots[motion.robot]
    clock = SimulatedClock()
    mock = MockRobot(robot, clock)
    code = compile_motion(motion, robot, mock.sensors.names, replay, untaught_ok=True)
    saved, records = [], []
    operator = Operator(plan)
    engine = Engine(robot, mock, clock)
    engine.attach(records.append)
    t = Teacher(engine, code, operator, view_for(code, motion, {}),
                on_taught=lambda i, v: saved.append((i, v)))
    return t, operator, saved, records


def _lift_then(plan_after, at=30):
    """lift taught at tick 25 (lH-p at -100 deg, the foot off the floor), then `plan_after`
    with its ticks counted from `at`."""
    return [(0, [("u", -100)]), (25, [("next",)])] + [(at + k, c) for k, c in plan_after]


def test_next_records_every_taught_value_of_the_chosen_exit_from_one_snapshot(tmp_path):
    t, op, saved, records = teacher(tmp_path, _lift_then([
        (0, [("exit", 1), ("u", 70)]), (30, [("next",)]), (200, [("stop",)])]))
    result = t.teach()
    assert result.status == "stopped", result.faults
    (_, lift), (index, pull) = saved
    assert index == PULL and set(pull) == {"pull.C_load", "pull.C_low"}  # not C_knee
    load, low = pull["pull.C_load"], pull["pull.C_low"]
    assert (load.tick, load.time_s, load.u, load.sensors) == (low.tick, low.time_s, low.u,
                                                             low.sensors)
    assert low.value == low.u == 70.0 and load.value == load.sensors["F_lfoot"] > 0
    assert load.exit == low.exit == 1
    # the log names the exit demonstrated on the tick of *next*
    (tick,) = [r for r in records if r.get("exit") and r["state"] == "pull"]
    assert tick["exit"] == {"by": "until", "index": 1, "dwell": None, "to": "retract"}
    assert tick["tick"] == load.tick


def test_the_default_exit_holds_the_states_first_taught_value(tmp_path):
    t, op, saved, _ = teacher(tmp_path, _lift_then([(0, [("u", 80)]), (20, [("next",)]),
                                                    (21, [("stop",)])]))
    t.teach()
    assert [set(v) for _, v in saved] == [{"lift"}, {"pull.C_knee"}]
    assert {view[2] for view in op.views if view[1] == PULL and view[0] == "teaching"} == {0}


@pytest.mark.parametrize("command, message", [
    (("exit", 2), "exit 3 of `pull` (`until lH-p >= -60 deg -> lift`) has no taught value"),
    (("exit", 3), "`pull` has 3 exits: there is no exit 4"),
    (("exit", -1), "`pull` has 3 exits: there is no exit 0"),
])
def test_an_exit_that_cannot_be_demonstrated_is_refused_in_the_view(tmp_path, command, message):
    t, op, saved, _ = teacher(tmp_path, _lift_then([(0, [command, ("u", 80)]), (20, [("next",)]),
                                                    (21, [("stop",)])]))
    result = t.teach()
    assert result.status == "stopped" and result.faults == []
    said = [view for view in op.views if view[1] == PULL and view[5]]
    assert message in said[0][5] and {view[2] for view in said} == {0}  # said; exit 1 kept
    assert set(saved[1][1]) == {"pull.C_knee"}  # *next* recorded the default exit


@pytest.mark.parametrize("command, words", [
    (("u", "fast"), "state `pull`: u = 'fast' is not a number"),
    (("u", math.nan), "state `pull`: u = nan is not a number"),
    (("u", True), "state `pull`: u = True is not a number"),
    (("u",), "state `pull`: u = () is not a number"),
    (("exit", "2"), "state `pull`: exit '2' is not an exit's number"),
    (("jump", 1), "state `pull`: unknown command ('jump', 1)"),
])
def test_a_command_that_is_not_one_stops_safely_naming_the_state(tmp_path, command, words):
    t, op, saved, records = teacher(tmp_path, _lift_then([(0, [("u", 85)]), (10, [command])]))
    result = t.teach()
    assert result.status == "fault" and words in result.faults[0], result.faults
    assert "stopped with the robot held" in result.faults[0]
    assert [i for i, _ in saved] == [LIFT]
    held = records[-1]["joints"]
    assert t.engine.backend.commanded() == [held[j] for j in t.engine.joints]


def test_a_second_target_moves_in_the_ratio_of_the_steps_within_the_safe_speed(tmp_path):
    t, op, saved, records = teacher(tmp_path, _lift_then([(0, [("u", 60)]), (60, [("stop",)])]))
    t.teach()
    pull = [r["joints"] for r in records if r["state"] == "pull"]
    knee0, hip0 = pull[0]["lK-p"], pull[0]["lH-p"]
    assert (knee0, hip0) == (90.0, -100.0)
    for joints in pull:  # lH-p := u step +1 deg beside lK-p's -2: half as far, the other way
        assert joints["lH-p"] - hip0 == pytest.approx(-(joints["lK-p"] - knee0) / 2)
    assert pull[-1]["lK-p"] == 60.0 and pull[-1]["lH-p"] == -85.0
    safe = t.engine.safe_speed / 10 + 1e-9
    for a, b in zip(pull, pull[1:]):
        assert all(abs(b[j] - a[j]) <= safe for j in a if j != "T-r")
    shown = [view[4] for view in op.views if view[1] == PULL]
    assert shown[-1] == [60.0, -85.0]  # the view shows every target


def test_the_fastest_target_sets_the_pace_and_each_is_clamped_to_its_own_limits(tmp_path):
    text = TWO.replace("lK-p := u step -2 deg, lH-p := u step +1 deg",
                       "lK-p := u step -1 deg, lH-p := u step +4 deg")
    t, op, saved, records = teacher(tmp_path, _lift_then([(0, [("u", 50)]), (200, [("stop",)])]),
                                    text=text)
    t.teach()
    pull = [r["joints"] for r in records if r["state"] == "pull"]
    steps = [(b["lK-p"] - a["lK-p"], b["lH-p"] - a["lH-p"]) for a, b in zip(pull, pull[1:])]
    assert max(abs(h) for _, h in steps) == pytest.approx(1.0)  # lH-p at the safe speed ...
    assert max(abs(k) for k, _ in steps) == pytest.approx(0.25)  # ... lK-p a quarter of it
    assert pull[-1]["lK-p"] == 50.0 and pull[-1]["lH-p"] == 30.0  # lH-p stopped at its limit


def test_states_with_nothing_to_teach_run_by_themselves(tmp_path):
    """retract (a posture) and settle (fixed thresholds) run as replay runs them, the
    operator heard for stop; lean is taught after them."""
    plan = _lift_then([(0, [("u", 80)]), (20, [("next",)]),
                       (21, [("u", 10), ("next",)]),  # dropped: retract runs by itself
                       (180, [("u", -15)]), (260, [("next",)])])
    t, op, saved, records = teacher(tmp_path, plan)
    result = t.teach()
    assert result.status == "complete", result.faults
    assert [i for i, _ in saved] == [LIFT, PULL, LEAN]
    retract = [r for r in records if r["state"] == "retract"]
    assert retract[-1]["joints"]["lK-p"] == 90.0 and retract[-1]["joints"]["lH-p"] == -90.0
    assert (retract[-1]["exit"]["by"], retract[-1]["exit"]["to"]) == ("arrive", "settle")
    settle = [r for r in records if r["state"] == "settle"]
    assert settle[-1]["exit"]["to"] == "lean" and settle[-1]["joints"]["T-p"] == 2.0
    assert [r["u"] for r in settle[:3]] == [0.0, 1.0, 2.0]  # its own step, not the slider
    phases = {view[0] for view in op.views if view[1] in (RETRACT, SETTLE)}
    assert phases == {"running"}
    said = [view[5] for view in op.views if view[1] == RETRACT]
    assert any("runs by itself" in m for m in said)
    assert result.taught["lean"].value == 0.0


def test_stop_while_a_state_runs_by_itself(tmp_path):
    plan = _lift_then([(0, [("u", 80)]), (20, [("next",)]), (25, [("stop",)])])
    t, op, saved, records = teacher(tmp_path, plan)
    result = t.teach()
    assert result.status == "stopped" and result.faults == []
    assert records[-1]["state"] == "retract" and result.ticks == records[-1]["tick"] + 1


def test_back_skips_the_states_that_run_by_themselves(tmp_path):
    plan = _lift_then([(0, [("u", 80)]), (20, [("next",)]), (120, [("back",)]),
                       (121, [("u", 75)]), (150, [("next",)]), (151, [("stop",)])])
    t, op, saved, _ = teacher(tmp_path, plan)
    t.teach()
    assert [i for i, _ in saved] == [LIFT, PULL, PULL]


# -- through `sw teach` and `sw run` ----------------------------------------------------------

def _teach(tmp_path, script=SCRIPT, *args):
    (tmp_path / "two.sw").write_text(TWO)
    (tmp_path / "two.yaml").write_text(script)
    return sw("teach", "two.sw", "--panel", "script", "--script", "two.yaml", "--out",
              "two.thresholds.yaml", "--log", "t.jsonl", *args, cwd=tmp_path)


def test_a_scripted_teach_writes_both_values_of_the_exit_from_one_tick_and_replays(tmp_path):
    status, out, err = _teach(tmp_path)
    assert status == 0, err
    assert "pull.C_load: F_lfoot >= " in out and "(exit 2)" in out
    assert "not taught: `pull.C_knee`" in err
    values = yaml.safe_load((tmp_path / "two.thresholds.yaml").read_text())["thresholds"]
    assert list(values) == ["lift", "pull.C_load", "pull.C_low", "lean"]
    load, low = values["pull.C_load"], values["pull.C_low"]
    assert load["unit"] == "N" and low["unit"] == "deg"
    assert {k: load[k] for k in ("u", "tick", "time_s", "sensors")} == \
        {k: low[k] for k in ("u", "tick", "time_s", "sensors")}
    _, ticks, summary = read_log(tmp_path / "t.jsonl")
    assert summary["teaching"]["exits"] == {"lift": 0, "pull": 1, "lean": 0}
    assert [t["exit"]["index"] for t in ticks if t.get("exit") and t["state"] == "pull"] == [1]
    status, report, _ = sw("report", "t.jsonl", cwd=tmp_path)  # both values, each in its unit
    (line,) = [line for line in report.splitlines() if line.lstrip().startswith("pull ")]
    assert f"C_load = {load['value']:.4g} N, C_low = {low['value']:.4g} deg" in line, report
    # C_knee is still to teach: the run says so; taught (with --state pull), the motion runs
    status, _, err = sw("run", "two.sw", "--json", "--log", "r.jsonl", cwd=tmp_path)
    assert status == 1 and "pull.C_knee" in err
    (tmp_path / "knee.yaml").write_text("states:\n  pull: {rate: -5 deg/s, until: lK-p <= 60 "
                                        "deg}\n")
    status, out, err = sw("teach", "two.sw", "--panel", "script", "--script", "knee.yaml",
                          "--out", "two.thresholds.yaml", "--log", "t2.jsonl", "--state", "pull",
                          cwd=tmp_path)
    assert status == 0, err
    again = yaml.safe_load((tmp_path / "two.thresholds.yaml").read_text())["thresholds"]
    assert again["pull.C_load"] == load and again["pull.C_knee"]["value"] == pytest.approx(60,
                                                                                            abs=1)
    status, out, err = sw("run", "two.sw", "--json", "--log", "r.jsonl", cwd=tmp_path)
    assert status == 0, err
    assert json.loads(out)["faults"] == [] and json.loads(out)["loops"] == 1
    _, run, _ = read_log(tmp_path / "r.jsonl")
    fired = {t["state"]: t for t in run if t.get("exit")}
    assert fired["pull"]["exit"]["index"] == 1  # the load exit, as demonstrated ...
    assert fired["pull"]["joints"]["lK-p"] == pytest.approx(low["value"], abs=2.5)  # ... there
    entry = next(t["joints"] for t in run if t["state"] == "pull")
    assert fired["pull"]["joints"]["lH-p"] - entry["lH-p"] == pytest.approx(
        (entry["lK-p"] - fired["pull"]["joints"]["lK-p"]) / 2)  # the ratio, as taught


@pytest.mark.parametrize("script, words", [
    (SCRIPT.replace("exit: 2", "exit: 4"), "state `pull`: `exit: 4` names no exit: the state has "
                                           "3 (`exit: 1` to `exit: 3`)"),
    (SCRIPT.replace("exit: 2", "exit: 3"), "state `pull`: `exit: 3` (`until lH-p >= -60 deg -> "
                                           "lift`) has no taught value"),
    (SCRIPT.replace("exit: 2", "exit: two"), "exit"),
    (SCRIPT + "  retract: {rate: 1 deg/s, for: 1 s, exit: 1}\n",
     "state `retract`: `exit: 1`: the state runs by itself"),
    (SCRIPT.replace("until: lK-p <= 70 deg", "until: lK-q <= 70 deg"), "unknown sensor `lK-q`"),
])
def test_a_script_naming_an_exit_the_state_cannot_demonstrate_is_refused(tmp_path, script, words):
    status, out, err = _teach(tmp_path, script)
    assert status == 2 and words in err and "Traceback" not in err, err
    assert not (tmp_path / "t.jsonl").exists()  # before anything moved


def test_teach_takes_parameters(tmp_path):
    """`--param reach=4deg`: settle runs to 4 deg; a parameter no motion has is refused."""
    status, out, err = _teach(tmp_path, SCRIPT, "--param", "reach=4deg")
    assert status == 0, err
    _, ticks, _ = read_log(tmp_path / "t.jsonl")
    assert max(t["joints"]["T-p"] for t in ticks if t["state"] == "settle") == 4.0
    status, _, err = _teach(tmp_path, SCRIPT, "--param", "knee=4deg")
    assert status == 2 and "no motion of two.sw has a parameter `knee`" in err


def test_a_state_with_nothing_to_teach_cannot_be_re_taught(tmp_path):
    status, _, err = _teach(tmp_path, SCRIPT, "--state", "retract")
    assert status == 2 and "state `retract` has nothing to teach" in err


def test_replay_runs_a_taught_state_by_the_exit_that_was_demonstrated(tmp_path):
    """Re-teaching lean: lift and pull are replayed with what they were taught — pull by
    its second exit (C_knee was never taught) — and retract and settle run as ever."""
    replay = {"lift": 0.0, "pull.C_load": 10.0, "pull.C_low": 70.0}
    t, op, saved, records = teacher(tmp_path, [(0, [("u", -15)]), (60, [("next",)])],
                                    replay=replay)
    result = t.teach(only=LEAN)
    assert result.status == "complete", result.faults
    fired = {r["state"]: r for r in records if r.get("exit")}
    assert list(fired) == ["lift", "pull", "retract", "settle", "lean"]
    assert fired["pull"]["exit"]["index"] == 1 and fired["pull"]["joints"]["lK-p"] <= 70.0
    assert fired["pull"]["sensors"]["F_lfoot"] >= 10.0
    assert {view[0] for view in op.views[:5]} == {"replay"}  # heard while replaying
    assert [i for i, _ in saved] == [LEAN]


def test_stop_while_replaying(tmp_path):
    replay = {"lift": 0.0, "pull.C_knee": 60.0}
    t, op, saved, records = teacher(tmp_path, [(3, [("stop",)])], replay=replay)
    result = t.teach(only=LEAN)
    assert result.status == "stopped" and saved == [] and records[-1]["state"] == "lift"


def test_resume_goes_on_after_the_states_taught(tmp_path):
    """A session stopped after pull: resuming replays lift and pull (by the exit taught),
    runs retract and settle, and teaches lean; a state none of whose exits is known
    cannot be replayed."""
    (tmp_path / "two.thresholds.yaml.partial").write_text(
        "motion: two\nthresholds:\n  lift: {value: 0.0, unit: N}\n"
        "  pull.C_load: {value: 10.0, unit: N}\n  pull.C_low: {value: 70.0, unit: deg}\n")
    status, out, err = _teach(tmp_path, SCRIPT, "--resume")
    assert status == 0, err
    assert "taught 1 state of two" in out and "lean: F_foot <= 0 N" in out
    values = yaml.safe_load((tmp_path / "two.thresholds.yaml").read_text())["thresholds"]
    assert list(values) == ["lift", "pull.C_load", "pull.C_low", "lean"]
    (tmp_path / "two.thresholds.yaml").unlink()
    (tmp_path / "two.thresholds.yaml.partial").write_text(
        "motion: two\nthresholds:\n  lift: {value: 0.0, unit: N}\n"
        "  pull.C_load: {value: 10.0, unit: N}\n")
    status, out, err = _teach(tmp_path, SCRIPT, "--resume")
    assert status == 2 and "state `pull` comes before `lean` and has no threshold" in err


def test_e_stop_while_replaying(tmp_path):
    replay = {"lift": 0.0, "pull.C_knee": 60.0}
    t, op, saved, records = teacher(tmp_path, [(4, [("estop",)])], replay=replay)
    result = t.teach(only=LEAN)
    assert result.status == "e-stop" and result.faults == ["e-stop: operator"]
    assert records[-1]["state"] == "lift" and op.views[-1][0] == "replay"


def test_a_posture_state_with_a_taught_value_says_it_is_not_taught_here(tmp_path):
    (tmp_path / "g.sw").write_text(
        "motion g\n    state lift: lH-p := u step -2 deg until F_lfoot <= C\n"
        "    state down: go lH-p = -90 deg until F_lfoot >= C_touch\nend\n")
    (tmp_path / "g.yaml").write_text("states:\n  lift: {rate: -5 deg/s, until: F_lfoot <= 0 N}\n")
    status, out, err = sw("teach", "g.sw", "--panel", "script", "--script", "g.yaml", "--out",
                          "g.thresholds.yaml", "--log", "g.jsonl", cwd=tmp_path)
    assert status == 0, err
    assert "note: `down` is a posture state: it runs by itself while teaching, so its taught " \
           "values (`down.C_touch`) are not taught here" in err
    assert "not taught: `down.C_touch`" in err


def test_teaching_again_keeps_the_values_of_an_exit_not_demonstrated(tmp_path):
    """pull taught by its first exit, then the whole motion again by its second: the file
    has all three of pull's values, and says which it kept."""
    (tmp_path / "two.sw").write_text(TWO)
    (tmp_path / "one.yaml").write_text(SCRIPT.replace(", exit: 2", "").replace(
        "until: lK-p <= 70 deg", "until: lK-p <= 60 deg"))
    status, _, err = sw("teach", "two.sw", "--panel", "script", "--script", "one.yaml", "--out",
                        "two.thresholds.yaml", "--log", "t1.jsonl", cwd=tmp_path)
    assert status == 0, err
    status, out, err = _teach(tmp_path)
    assert status == 0, err
    values = yaml.safe_load((tmp_path / "two.thresholds.yaml").read_text())["thresholds"]
    assert list(values) == ["lift", "pull.C_knee", "pull.C_load", "pull.C_low", "lean"]
    assert values["pull.C_knee"]["value"] == pytest.approx(60, abs=1)
    assert "note: kept from two.thresholds.yaml: `pull.C_knee`" in err
    assert "not taught" not in err
    assert (tmp_path / "two.thresholds.yaml.~1~").exists()  # lift and lean were replaced


GUARDED = """\
motion guarded
    rate 10 Hz
    balance buttock p 5.0 i 0.3
    init K-p = 90 deg
    on lK-p <= 80 deg -> fail
    state bend:  K-p := u step -3 deg until lK-p <= 40 deg   # nothing to teach: runs alone
    state lean:  T-p := u step -2 deg until F_foot <= C
end
"""


def test_a_state_that_runs_by_itself_keeps_the_motions_fail_guard(tmp_path):
    """Teaching runs `bend` by itself; the guard that stops `sw run` at 80 deg stops the
    teaching session there too, before the knee bends any further."""
    (tmp_path / "g.sw").write_text(GUARDED)
    (tmp_path / "g.yaml").write_text("states:\n  lean: {rate: -2 deg/s, until: F_foot <= 0 N}"
                                     "\n")
    status, out, err = sw("run", "g.sw", "--set", "lean=0N", "--log", "r.jsonl", cwd=tmp_path)
    assert status == 1 and "leads to fail" in out + err
    status, out, err = sw("teach", "g.sw", "--panel", "script", "--script", "g.yaml", "--out",
                          "g.thresholds.yaml", "--log", "t.jsonl", cwd=tmp_path)
    assert status == 1 and "`on lK-p <= 80 deg` of `guarded` leads to fail" in out + err
    _, ticks, _ = read_log(tmp_path / "t.jsonl")
    assert min(t["joints"]["lK-p"] for t in ticks) >= 77  # one step past 80 deg at most
    assert not (tmp_path / "g.thresholds.yaml").exists()
