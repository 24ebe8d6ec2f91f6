"""`sw run`: flags, the --json object, logs on every kind of exit."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys

import pytest
from mcap.reader import make_reader

from helpers import MOTION, REPO, lines_in, sw, wait_until
from seatedwalk_dsl import logs
from seatedwalk_dsl.runtime.telemetry import read_log

KEYS = {"motion", "robot", "loops", "ticks", "duration_s", "final_pose", "per_loop", "faults",
        "log"}


def test_json_object(tmp_path):
    log = tmp_path / "a.jsonl"
    status, out, _ = sw("run", "motions/move_forward.sw", "--loops", "2", "--json", "--log",
                        str(log))
    result = json.loads(out)
    assert status == 0 and set(result) == KEYS
    assert set(result["final_pose"]) == {"x", "y", "yaw_deg"}
    assert [set(loop) for loop in result["per_loop"]] == [
        {"loop", "dx", "dy", "dyaw_deg", "ticks"}] * 2
    assert result["motion"] == "move_forward" and result["robot"] == "musashi_olegs"
    assert result["log"] == str(log)


def test_log_holds_every_tick_and_mcap_opens(tmp_path):
    log = tmp_path / "a.jsonl"
    _, out, _ = sw("run", "motions/carry_bag.sw", "--json", "--log", str(log))
    result = json.loads(out)
    run, ticks, summary = read_log(log)
    assert run["plan"] == "carry_bag" and summary == result
    assert [t["tick"] for t in ticks] == list(range(result["ticks"]))
    first = ticks[0]
    assert set(first) >= {"time", "tick", "motion", "state", "loop", "u", "s", "C", "joints",
                          "sensors", "balancer", "pose", "fault"}
    assert len(first["joints"]) == 13 and set(first["sensors"]) == {"F_lfoot", "F_rfoot",
                                                                    "F_lhip", "F_rhip"}
    with open(log.with_suffix(".mcap"), "rb") as handle:
        topics = {c.topic for c in make_reader(handle).get_summary().channels.values()}
        handle.seek(0)
        messages = list(make_reader(handle).iter_messages(topics=["/seatedwalk/tick"]))
    assert len(messages) == result["ticks"]  # the raw tick records, one per tick, as before
    assert messages[0][1].topic == "/seatedwalk/tick"
    assert json.loads(messages[5][2].data)["tick"] == 5
    # and Foxglove's own (tests/test_foxglove.py reads them)
    assert {"/robot/scene", "/tf", "/chair/pose", "/telemetry", "/state", "/log"} <= topics


def test_default_target_and_loops(tmp_path):
    status, out, _ = sw("run", "motions/rotate_left.sw", "--json", "--log",
                        str(tmp_path / "l.jsonl"))
    result = json.loads(out)
    assert status == 0 and result["motion"] == "rotate_left" and result["loops"] == 1


def test_human_output(tmp_path):
    status, out, _ = sw("run", "motions/move_forward.sw", "--log", str(tmp_path / "l.jsonl"))
    assert status == 0 and "loop  1: dx +0.201 m" in out and "final pose" in out


def test_missing_thresholds_say_how_to_teach(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION.replace("<= 51.3 deg", "<= C"))
    status, _, err = sw("run", "m.sw", cwd=tmp_path)
    assert (status == 1 and "m.extend" in err and "sw teach m.sw --motion m" in err
            and "--set" in err)
    status, out, _ = sw("run", "m.sw", "--set", "extend=51.3deg", "--json", "--log", "x.jsonl",
                        cwd=tmp_path)
    assert status == 0 and json.loads(out)["loops"] == 1


@pytest.mark.slow
def test_usage_errors(tmp_path):
    for args, message in [
        (("--motion", "nope"), "no motion or sequence `nope`"),
        (("--set", "lean_fwd=38"), "not a quantity"),
        (("--set", "lean_fwd=38deg"), "is in N, not deg"),
        (("--set", "nothing=1N"), "no state `nothing`"),
        (("--robot", "hardware"), "needs --config FILE"),
        (("--loops", "0"), "must be at least 1"),
        (("--set", "extend=150deg"), "could never hold"),  # lK-p reaches 0 to 140 deg
        (("--set", "extend=-1000deg"), "could never hold"),
        (("--set", "extend=1e308rad"), "not a finite quantity"),
    ]:
        status, _, err = sw("run", "motions/move_forward.sw", *args, "--log",
                            str(tmp_path / "x.jsonl"))
        assert status == 2 and message in err, (args, err)


def test_errors_in_the_motion(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION.replace("step -3 deg", "step -3 N"))
    status, _, err = sw("run", "m.sw", cwd=tmp_path)
    assert status == 1 and "SW202" in err


def _start(tmp_path, *extra):
    log = tmp_path / "live.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "run", "motions/carry_bag.sw",
                             "--realtime", "--rate", "50", "--json", "--log", str(log), *extra],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    wait_until(lambda: lines_in(log) > 10, 60, "the run ticking", proc=proc)
    return proc, log


def _stopped(proc, log, sig, code):
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == code, err
    result = json.loads(out)
    (fault,) = result["faults"]
    _, ticks, summary = read_log(log)
    assert summary == result and len(ticks) == result["ticks"]  # every tick that ran is logged
    return fault


def test_ctrl_c_is_an_estop(tmp_path):
    proc, log = _start(tmp_path)
    assert _stopped(proc, log, signal.SIGINT, 130) == "e-stop"


def test_sigterm_stops_safely(tmp_path):
    proc, log = _start(tmp_path)
    assert _stopped(proc, log, signal.SIGTERM, 130) == "e-stop: SIGTERM"


def test_kill_9_leaves_every_tick_on_disk(tmp_path):
    proc, log = _start(tmp_path)
    ticked = lines_in(log)
    wait_until(lambda: lines_in(log) > ticked + 10, 60, "ten more ticks on disk", proc=proc)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    _, ticks, summary = read_log(log)  # a torn last line is dropped, nothing else
    assert summary is None and ticks
    assert [t["tick"] for t in ticks] == list(range(len(ticks)))


def _on_a_terminal(tmp_path, columns: int | None = None):
    """`sw run` with stderr on a real pseudo-terminal (`columns` wide if given): (exit
    status, stdout, all the terminal received)."""
    import fcntl
    import pty
    import struct
    import termios

    leader, follower = pty.openpty()
    if columns:
        fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "run",
                             "motions/move_forward.sw", "--realtime", "--rate", "100", "--log",
                             str(tmp_path / "p.jsonl")],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=follower)
    os.close(follower)
    out, _ = proc.communicate(timeout=60)
    seen = b""
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    os.close(leader)
    return proc.returncode, out, seen


def test_progress_line_on_a_terminal(tmp_path):
    """On a terminal (a real pseudo-terminal here) a live line shows state, loop, u and s."""
    status, out, seen = _on_a_terminal(tmp_path)
    assert status == 0 and b"loop  1: dx" in out
    assert b"\r" in seen and b"move_forward loop 1 lean_back: u=" in seen and b" s=" in seen
    assert re.search(rb"lean_back: u=-?[0-9.]+ deg s=[0-9.]+ N", seen)  # units on u and s


def test_no_progress_line_when_not_a_terminal(tmp_path):
    status, _, err = sw("run", "motions/move_forward.sw", "--log", str(tmp_path / "p.jsonl"))
    assert status == 0 and err == ""


def test_progress_line_fits_a_narrow_terminal(tmp_path):
    """The live line is cut to the terminal's width (here 40 columns)."""
    _, _, seen = _on_a_terminal(tmp_path, columns=40)
    lines = [part.replace(b"\x1b[K", b"") for part in seen.split(b"\r")]
    lines = [line for line in lines if line.startswith(b"move_forward loop")]
    assert lines and all(len(line) <= 39 for line in lines), lines[:3]


def test_rate_flag_keeps_durations_durations(tmp_path):
    """`within 4 s` is 4 s at any --rate: the state's bound is compiled at the flag's rate."""
    (tmp_path / "m.sw").write_text(MOTION.replace(
        "until lK-p >= 90 deg within 60 s", "until F_lhip >= 100 raw within 4 s"))
    for rate in ("10", "0.5"):
        status, out, err = sw("run", "m.sw", "--rate", rate, "--json", "--log", f"r{rate}.jsonl",
                              cwd=tmp_path)
        assert status == 1, err
        (fault,) = json.loads(out)["faults"]
        assert "bend_knees" in fault and ("timeout" in fault or "limit" in fault), fault
        _, ticks, _ = read_log(tmp_path / f"r{rate}.jsonl")
        state = [t["time"] for t in ticks if t["state"] == "bend_knees"]
        assert 4.0 - 2 / float(rate) <= state[-1] - state[0] <= 4.0 + 2 / float(rate), (rate, state)


def test_run_and_report_print_the_same_numbers(tmp_path):
    """What `sw run` prints for each loop is what `sw report` prints of its log."""
    log = tmp_path / "c.jsonl"
    status, out, _ = sw("run", "motions/carry_bag.sw", "--no-mcap", "--log", str(log))
    assert status == 0
    ran = re.findall(r"loop +\d+: dx ([-+][0-9.]+) m  dy ([-+][0-9.]+) m  dyaw +([-+][0-9.]+)", out)
    status, table, _ = sw("report", str(log))
    reported = re.findall(r"^ +\d+  \S+ +([-+][0-9.]+) +([-+][0-9.]+) +([-+][0-9.]+) ", table, re.M)
    assert len(ran) == 7 and ran == reported


def test_nested_repeats_that_multiply_past_any_run_are_refused(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION + "sequence a\n    m x10000\nend\n"
                                   "sequence b\n    a x10000\nend\n"
                                   "sequence c\n    b x10000\nend\n")
    status, out, err = sw("run", "m.sw", "--motion", "c", "--log", "c.jsonl", cwd=tmp_path)
    assert status == 2 and "more than 100,000 motions" in err and out == ""
    assert not (tmp_path / "c.jsonl").exists()


def test_set_of_a_named_taught_value_and_param_change_the_run(tmp_path):
    text = """\
motion m(knee = 60 deg)
    init K-p = 90 deg, T-p = 0 deg
    state extend: K-p := u step -3 deg, T-p := u step +1 deg until lK-p <= knee
    state plant:  T-p := u step -1 deg until F_foot >= C_load + 2 N
    state back:   go K-p = 90 deg, T-p = 0 deg
end
"""
    (tmp_path / "m.sw").write_text(text)
    status, _, err = sw("run", "m.sw", "--no-mcap", "--log", "a.jsonl", cwd=tmp_path)
    assert status == 1 and "m.plant.C_load" in err
    ticks = {}
    for knee in ("60deg", "45deg"):
        status, out, err = sw("run", "m.sw", "--set", "plant.C_load=0N", "--param",
                              f"knee={knee}", "--json", "--no-mcap", "--log", f"{knee}.jsonl",
                              cwd=tmp_path)
        assert status == 0, err
        records = logs.read(str(tmp_path / f"{knee}.jsonl")).ticks  # checked as sw report reads it
        extend = [r for r in records if r["state"] == "extend"]
        plant = [r for r in records if r["state"] == "plant"]
        assert extend[-1]["joints"]["lK-p"] == float(knee[:-3]) and plant[0]["C"] == 2.0
        assert [r["exit"]["by"] for r in records if "exit" in r] == ["until", "until", "arrive"]
        ticks[knee] = json.loads(out)["ticks"]
    assert ticks["45deg"] > ticks["60deg"]  # more steps out, a longer way back
    status, _, err = sw("run", "m.sw", "--set", "plant.C_lod=1N", cwd=tmp_path)
    assert status == 2 and "did you mean `C_load`?" in err
