"""Teaching: capture, back, stop, e-stop, resume, re-teach one state."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest
import yaml

from helpers import MOTIONS, REPO, check_files, sw
from seatedwalk_dsl import ir
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.engine import Engine
from seatedwalk_dsl.runtime.backends.mock import MockRobot
from seatedwalk_dsl.runtime.program import compile_motion
from seatedwalk_dsl.runtime.teaching.teacher import Teacher
from seatedwalk_dsl.runtime.teaching.view import view_for
from seatedwalk_dsl.runtime.telemetry import read_log
from seatedwalk_dsl.thresholds import sha256

SCRIPT = MOTIONS / "teach" / "move_forward.yaml"
TEACH = """\
motion m
    balance buttock p 5.0 i 0.3
    state lean: T-p := u step -2 deg until F_foot <= C
    state knee: K-p := u step -3 deg until lK-p <= C
    state up:   T-p := u step +2 deg until F_foot >= C
end
"""


class Operator:
    """Plays a list of (tick, command) pairs; ticks are counted from the first poll of a
    state being taught (a replay is heard too, for stop and e-stop: this one says nothing)."""

    def __init__(self, plan):
        self.plan = dict(plan)
        self.polls = 0
        self.views = []

    def poll(self, view):
        if view.phase != "teaching":
            return []
        self.views.append((view.index, view.u, view.target_u, view.s))
        command = self.plan.get(self.polls)
        self.polls += 1
        return [command] if command else []


def teacher(tmp_path, plan, text=TEACH, edit=None, replay=None):
    """A teacher of `m` (`edit(motion)` its IR, `replay` the thresholds of states replayed)
    on the mock, its operator playing `plan`: (teacher, operator, saved, mock)."""
    program, found = check_files(tmp_path, {"m.sw": text}, "m.sw")
    motion = program.motions["m"]
    motion = edit(motion) if edit else motion
    robot = program.robots[motion.robot]
    clock = SimulatedClock()
    mock = MockRobot(robot, clock)
    code = compile_motion(motion, robot, mock.sensors.names, replay, untaught_ok=True)
    view = view_for(code, motion, {})
    taught = []
    operator = Operator(plan)
    t = Teacher(Engine(robot, mock, clock), code, operator, view,
                on_taught=lambda i, v: taught.append((i, v)))
    return t, operator, taught, mock


def test_next_captures_the_sensor_value_with_provenance(tmp_path):
    t, op, saved, mock = teacher(tmp_path, [(0, ("u", -14)), (10, ("next",)), (11, ("u", 40)),
                                            (40, ("next",)), (41, ("u", 10)), (60, ("next",))])
    result = t.teach()
    assert result.status == "complete" and [i for i, _ in saved] == [0, 1, 2]
    lean = result.taught["lean"]
    assert lean.value == 0.0 and lean.u == -14.0  # F_foot reached 0 leaning back to -14 deg
    assert set(lean.sensors) == {"F_lfoot", "F_rfoot", "F_lhip", "F_rhip"}
    assert result.taught["knee"].value == result.taught["knee"].u == 40.0  # the command
    # u moves towards the operator's value at the safe joint speed (10 deg/s = 2 deg a tick)
    us = [u for index, u, _, _ in op.views if index == 0]
    assert us[:8] == [0.0, -2.0, -4.0, -6.0, -8.0, -10.0, -12.0, -14.0]


def _second_edition(motion):
    """TEACH's motion with exits that would end each state at once, were they evaluated:
    lean and knee also leave when the feet bear 0 N or more (to up, a branch), knee's taught
    comparison is one of an `and` with a dwell, and an `on` exit stops the motion when they
    do (a replay takes no branch; only a `-> fail` guard is kept, see test_teach_second)."""
    span = (1, 1, 1, 2)
    foot = motion.states[0].primary.sensor
    always = ir.Comparison(sensor=foot, op=">=", span=span, threshold=ir.FixedThreshold(
        value=ir.Quantity(value=0.0, unit="N")))

    def leave(goto, cond=always, dwell=1):
        return ir.Exit(condition=cond, dwell_s=dwell / 5 if dwell > 1 else 0.0,
                       dwell_ticks=dwell, goto=goto, span=span)

    lean, knee, up = motion.states
    knee_and = ir.Junction(kind="and", parts=(knee.primary, always), span=span)
    states = (lean.model_copy(update={"exits": (*lean.exits, leave("up"))}),
              knee.model_copy(update={"exits": (leave("next", knee_and, 2), leave("up"))}),
              up)
    return motion.model_copy(update={"states": states, "on_exits": (leave("stop"),)})


def test_teaching_records_the_primary_comparison_and_evaluates_no_other_exit(tmp_path):
    plan = [(0, ("u", -14)), (10, ("next",)), (11, ("u", 40)), (40, ("next",)), (41, ("u", 10)),
            (60, ("next",))]
    t, op, saved, _ = teacher(tmp_path, plan, edit=_second_edition)
    result = t.teach()
    assert result.status == "complete" and result.faults == [] and [i for i, _ in saved] == [
        0, 1, 2]
    assert (result.taught["lean"].value, result.taught["lean"].u) == (0.0, -14.0)
    assert result.taught["knee"].value == result.taught["knee"].u == 40.0  # inside the `and`
    assert t.view.states[1]["sensor"] == "lK-p" and t.view.states[1]["op"] == "<="
    plain, op_plain, _, _ = teacher(tmp_path, plan)
    assert plain.teach().taught == result.taught and op_plain.views == op.views


def test_replay_runs_each_state_by_its_primary_comparison_to_the_next(tmp_path):
    """Re-teaching `up`: lean and knee are replayed with their thresholds, in file order;
    their branches and the `on` exit to `stop` (which hold from the start) are not taken."""
    replay = {"lean": 0.0, "knee": 40.0}
    heard = {}
    for name, edit in (("second", _second_edition), ("part one", None)):
        t, _, saved, _ = teacher(tmp_path, [(0, ("u", 10)), (19, ("next",))], edit=edit,
                                 replay=replay)
        records = heard[name] = []
        t.engine.attach(records.append)
        result = t.teach(only=2)
        assert result.status == "complete" and [i for i, _ in saved] == [2]
    states = [r["state"] for r in heard["second"]]
    assert states.index("knee") > states.index("lean") > 0 and states[-1] == "up"
    assert heard["second"] == heard["part one"]


def test_slider_is_clamped_to_the_targets_limits(tmp_path):
    t, op, _, _ = teacher(tmp_path, [(0, ("u", -500)), (40, ("stop",))])
    result = t.teach()
    assert result.status == "stopped"
    assert min(u for _, u, _, _ in op.views) == -40.0  # T-p's lower limit


def test_back_reteaches_the_previous_state(tmp_path):
    t, op, saved, _ = teacher(tmp_path, [(0, ("u", -14)), (10, ("next",)), (12, ("back",)),
                                         (13, ("u", -16)), (20, ("next",)), (21, ("stop",))])
    result = t.teach()
    assert result.status == "stopped"
    assert [i for i, _ in saved] == [0, 0]  # taught twice
    assert saved[1][1]["lean"].u == -16.0


def test_estop_is_a_safe_stop(tmp_path):
    t, op, saved, mock = teacher(tmp_path, [(0, ("u", -14)), (5, ("estop",))])
    posture = None

    def hold_seen(angles):
        nonlocal posture
        posture = list(angles)
        MockRobot.command(mock, angles)

    mock.actuators.write = hold_seen
    result = t.teach()
    assert result.status == "e-stop" and result.faults == ["e-stop: operator"]
    assert saved == [] and posture == mock.cmd


def run_teach(tmp_path, *args, script=SCRIPT):
    out = tmp_path / "mf.thresholds.yaml"
    status, stdout, err = sw("teach", "motions/move_forward.sw", "--panel", "script", "--script",
                             str(script), "--out", str(out), "--log", str(tmp_path / "t.jsonl"),
                             *args)
    return status, stdout, err, out


def test_scripted_teaching_writes_the_file(tmp_path):
    status, out, err, path = run_teach(tmp_path)
    assert status == 0, err
    data = yaml.safe_load(path.read_text())
    assert data["motion"] == "move_forward" and data["robot"] == "musashi_olegs"
    assert data["source_sha256"] == sha256((MOTIONS / "move_forward.sw").read_text())
    assert data["taught"]["backend"] == "mock" and data["taught"]["by"].startswith("script")
    lean = data["thresholds"]["lean_back"]
    assert lean["unit"] == "N" and lean["value"] == 0.0
    assert set(lean) == {"value", "unit", "u", "tick", "time_s", "sensors"}
    assert data["thresholds"]["extend"]["value"] == pytest.approx(51.3, abs=1.0)
    assert not path.with_name(path.name + ".partial").exists()
    # what was taught runs, and lints clean next to the motion
    status, result, _ = sw("run", "motions/move_forward.sw", "--thresholds", str(path), "--json",
                           "--log", str(tmp_path / "r.jsonl"))
    assert status == 0 and json.loads(result)["loops"] == 1


def test_e6_teaching_takes_longer_than_reproduction(tmp_path):
    """E6: teaching >= 40 s of simulated time; reproduction at the paper's steps under half."""
    status, _, _, path = run_teach(tmp_path)
    assert status == 0
    _, out, _ = sw("run", "motions/move_forward.sw", "--thresholds", str(path), "--loops", "2",
                   "--json", "--log", str(tmp_path / "r.jsonl"))
    run = json.loads(out)
    _, ticks, summary = __import__("seatedwalk_dsl.runtime.telemetry", fromlist=["x"]).read_log(
        tmp_path / "t.jsonl")
    teaching_s = summary["teaching"]["duration_s"]
    loop_s = run["per_loop"][1]["ticks"] / 5.0
    assert teaching_s >= 40 and loop_s < teaching_s / 2
    status, report, _ = sw("report", str(tmp_path / "t.jsonl"), str(tmp_path / "r.jsonl"))
    assert status == 0 and f"teaching {teaching_s:.1f} s -> reproduction" in report


def test_teaching_log_ticks_carry_their_own_states_reading(tmp_path):
    """On a *next* the tick is logged under the state that was taught, with its reading:
    never the next state's name over the previous state's sensor value."""
    status, _, _, _ = run_teach(tmp_path)
    assert status == 0
    _, ticks, _ = read_log(tmp_path / "t.jsonl")
    force = [t for t in ticks if t["state"] in ("lean_back", "lean_fwd")]
    assert force and all(abs(t["s"] - t["sensors"]["F_lfoot"] - t["sensors"]["F_rfoot"]) < 1e-6
                         for t in force)


def test_reteach_one_state_keeps_the_others(tmp_path):
    status, _, _, path = run_teach(tmp_path)
    before = yaml.safe_load(path.read_text())["thresholds"]
    faster = tmp_path / "script.yaml"
    faster.write_text(SCRIPT.read_text().replace("until: F_foot >= 75.8 N",
                                                 "until: F_foot >= 60 N"))
    status, out, err, _ = run_teach(tmp_path, "--state", "lean_fwd", script=faster)
    assert status == 0, err
    after = yaml.safe_load(path.read_text())["thresholds"]
    assert after["lean_fwd"]["value"] < before["lean_fwd"]["value"]
    for name in ("lean_back", "extend", "bend_knees"):
        assert after[name] == before[name]


def test_reteach_needs_the_states_before_it(tmp_path):
    status, _, err, _ = run_teach(tmp_path, "--state", "lean_fwd")
    assert status == 2 and "teach the whole motion first" in err


@pytest.mark.slow
def test_bad_scripts_are_usage_errors(tmp_path):
    for text, message in [("motion: move_forward\nstates:\n  nope: {rate: 1 deg/s, for: 1 s}\n",
                           "no state nope"),
                          ("states:\n  lean_back: {rate: fast, for: 1 s}\n", "not like `-3 deg/s`"),
                          ("states:\n  lean_back: {rate: 1 deg/s, until: F_foot = 0 N}\n",
                           "not like"),
                          ("[1, 2", ""),
                          ("states:\n  lean_back: {rate: 0 deg/s, for: 1 s}\n", "not zero"),
                          ("states:\n  lean_back: {rate: 1e309 deg/s, for: 1 s}\n", "finite"),
                          ("states:\n  lean_back: {rate: 1 deg/s, for: 1 s, pause: 1e9 s}\n",
                           "at most 3600 s")]:
        script = tmp_path / "s.yaml"
        script.write_text(text)
        status, _, err, _ = run_teach(tmp_path, script=script)
        assert status == 2 and message in err and "Traceback" not in err


def test_a_script_that_cannot_meet_its_condition_is_a_fault_not_an_endless_run(tmp_path):
    """A sign typo drives `u` away from the threshold: once `u` could have crossed the
    target's whole range, the session stops safely instead of logging forever."""
    script = tmp_path / "s.yaml"
    script.write_text((MOTIONS / "teach/move_forward.yaml").read_text().replace(
        "lean_back:  {rate: -2 deg/s", "lean_back:  {rate: +2 deg/s"))
    status, _, err, _ = run_teach(tmp_path, script=script)
    assert status == 1 and "`lean_back`: `F_foot <= 0 N` not met after" in err
    assert (tmp_path / "t.jsonl").stat().st_size < 1_000_000


@pytest.mark.slow
def test_kill_9_loses_nothing_and_resume_finishes(tmp_path):
    out = tmp_path / "mf.thresholds.yaml"
    previous = (MOTIONS / "move_forward.thresholds.yaml").read_text()
    out.write_text(previous)
    partial = out.with_name(out.name + ".partial")
    proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "teach",
                             "motions/move_forward.sw", "--panel", "script", "--script",
                             str(SCRIPT), "--out", str(out),
                             "--realtime", "--log", str(tmp_path / "t.jsonl")],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # until two states are taught
        if partial.exists() and len(yaml.safe_load(partial.read_text())["thresholds"]) >= 2:
            break
        time.sleep(0.1)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert out.read_text() == previous  # the previous file is intact
    taught = yaml.safe_load(partial.read_text())["thresholds"]
    assert list(taught)[:2] == ["lean_back", "extend"]

    status, stdout, err, _ = run_teach(tmp_path, "--resume")
    assert status == 0, err
    final = yaml.safe_load(out.read_text())["thresholds"]
    assert list(final) == ["lean_back", "extend", "lean_fwd", "bend_knees"]
    assert final["lean_back"] == taught["lean_back"] and final["extend"] == taught["extend"]
    assert not partial.exists()


def test_no_state_timeout_while_teaching_but_safety_stays_on(tmp_path):
    # idle far past the robot's 60 s state timeout: the operator is in charge
    t, op, saved, mock = teacher(tmp_path, [(400, ("stop",))])
    result = t.teach()
    assert result.status == "stopped" and result.faults == [] and result.duration_s > 60

    t, op, saved, mock = teacher(tmp_path, [(0, ("u", -14)), (10, ("next",))])
    values = mock.values
    mock.values = lambda: [float("nan")] + values()[1:] if op.polls > 12 else values()
    result = t.teach()
    assert result.status == "fault" and "not finite: F_lfoot" in result.faults[0]
    assert [i for i, _ in saved] == [0]  # what was taught before the fault was handed over


def test_one_profile_for_a_sequence(tmp_path):
    """The main job: two motions taught into one profile, then the sequence runs with it."""
    profile = tmp_path / "mock.thresholds.yaml"
    for motion in ("move_forward", "rotate_right"):
        status, _, err = sw("teach", f"motions/{motion}.sw", "--panel", "script", "--script",
                            f"motions/teach/{motion}.yaml", "--out", str(profile),
                            "--log", str(tmp_path / f"{motion}.jsonl"))
        assert status == 0, err
    assert set(yaml.safe_load(profile.read_text())["motions"]) == {"move_forward", "rotate_right"}
    status, out, err = sw("run", "motions/carry_bag.sw", "--thresholds", str(profile), "--json",
                          "--log", str(tmp_path / "carry.jsonl"))
    assert status == 0, err
    assert json.loads(out)["loops"] == 7


def test_teaching_over_a_profile_keeps_the_values_it_replaces(tmp_path):
    """Re-teaching a motion whose thresholds file holds other values: the file as it was
    stays beside it, numbered, and the command says where."""
    shutil.copytree(MOTIONS, tmp_path / "motions")
    paper = (tmp_path / "motions/move_forward.thresholds.yaml").read_text()
    status, out, err = sw("teach", "motions/move_forward.sw", "--panel", "script", "--script",
                          "motions/teach/move_forward.yaml", "--log", "t.jsonl", cwd=tmp_path)
    assert status == 0, err
    assert "the values it replaced are kept in motions/move_forward.thresholds.yaml.~1~" in out
    assert (tmp_path / "motions/move_forward.thresholds.yaml.~1~").read_text() == paper
    assert (tmp_path / "motions/move_forward.thresholds.yaml").read_text() != paper


def test_finishing_one_motion_keeps_anothers_unfinished_states(tmp_path):
    """Two motions taught into one profile: completing one leaves the other's `.partial`
    states where they are."""
    out = tmp_path / "mf.thresholds.yaml"
    partial = tmp_path / "mf.thresholds.yaml.partial"
    partial.write_text("motion: rotate_right\nrobot: musashi_olegs\n"
                       "thresholds:\n  lift_right: {value: 20.0, unit: N}\n")
    status, _, err, _ = run_teach(tmp_path)
    assert status == 0, err
    assert out.exists() and partial.exists()
    assert ("lift_right: {value: 20.0" in partial.read_text()
            and "lean_back" not in partial.read_text())


def test_an_unreadable_partial_file_is_refused_before_anything_moves(tmp_path):
    (tmp_path / "mf.thresholds.yaml.partial").write_text("garbage: [\n")
    status, out, err, _ = run_teach(tmp_path)
    assert status == 2 and "partial" in err and "Traceback" not in err
    assert not (tmp_path / "t.jsonl").exists()
