"""The second edition's exits end to end, as a user meets them: written in a file, checked,
formatted, run on the mock by `sw run`, read back by `sw report`.

The engine's semantics, case by case, are in test_exits_runtime.py; here, the pipeline."""

from __future__ import annotations

import json

from helpers import sw

# A paddle whose plant branches back to lift whenever the hip reaches -60 deg before the
# foot carries 300 N: on the mock it never does, so the loop cycles until its bound stops it.
PADDLE = """\
motion paddle
    rate 10 Hz
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    on F_lhip >= 900 raw for 0.4 s -> fail
    state lift:    lH-p := u step -2 deg until F_lfoot <= 0 N for 0.4 s within 30 s
    state plant:   lH-p := u step +2 deg
        until F_lfoot >= 300 N for 0.2 s  # the foot is down, hard
        until lH-p >= -60 deg -> lift
        within 20 s           -> retract
        at limit              -> stop
    state pull:    lK-p := u step +2 deg
        until (lK-p >= 88 deg or F_lfoot >= 30 N) and F_rfoot >= 0 N -> loop
    state retract: lH-p := u step -1 deg until lH-p <= -90 deg
end
"""

# A guard that holds all along, for longer than either state lasts (5 ticks at 5 Hz; each
# state 4): it fires only if its count goes on from state to state.
GUARDED = """\
motion guarded
    init K-p = 90 deg
    on F_lhip >= 0 raw for 1 s -> stop
    state a: K-p := u step -10 deg until lK-p <= 60 deg
    state b: K-p := u step +10 deg until lK-p >= 90 deg
end
"""


def test_the_canonical_form_of_exits_is_kept(tmp_path):
    (tmp_path / "paddle.sw").write_text(PADDLE)
    assert sw("lint", "paddle.sw", cwd=tmp_path)[0] == 0
    status, out, _ = sw("fmt", "paddle.sw", cwd=tmp_path)
    assert status == 0 and out == PADDLE
    assert sw("fmt", "--check", "paddle.sw", cwd=tmp_path)[0] == 0


def test_a_branch_that_cycles_is_stopped_by_the_loop_bound_and_reported(tmp_path):
    (tmp_path / "paddle.sw").write_text(PADDLE)
    status, out, err = sw("run", "paddle.sw", "--loops", "3", "--json", "--log", "p.jsonl",
                          cwd=tmp_path)
    result = json.loads(out)
    assert status == 1 and result["loops"] == 0, err
    assert result["faults"] == ["loop of `paddle` longer than its states' time bounds: "
                                "1704 ticks"]
    ticks = [json.loads(line) for line in (tmp_path / "p.jsonl").read_text().splitlines()[1:-1]]
    branches = [t for t in ticks if t.get("exit", {}).get("to") == "lift"]
    assert branches and all(t["state"] == "plant" for t in branches)
    assert {(t["exit"]["by"], t["exit"]["index"]) for t in branches} == {("until", 1)}
    status, report, _ = sw("report", "p.jsonl", cwd=tmp_path)
    assert status == 0 and f"paddle.plant: until #2 -> lift  x{len(branches)}" in report
    assert "(no complete loop)" in report


def test_a_guard_counts_its_dwell_across_states_and_stop_ends_the_motion(tmp_path):
    (tmp_path / "g.sw").write_text(GUARDED)
    status, out, err = sw("run", "g.sw", "--loops", "3", "--json", "--log", "g.jsonl",
                          cwd=tmp_path)
    result = json.loads(out)
    assert status == 0 and result["faults"] == [] and result["loops"] == 0, err
    ticks = [json.loads(line) for line in (tmp_path / "g.jsonl").read_text().splitlines()[1:-1]]
    fired = [t for t in ticks if "exit" in t and t["exit"]["by"] == "on"]
    assert [(t["state"], t["exit"]) for t in fired] == [
        ("b", {"by": "on", "index": 0, "to": "stop", "dwell": 5})]
    status, report, _ = sw("report", "g.jsonl", cwd=tmp_path)
    assert "guarded.b: on #1 -> stop  x1" in report and "(no complete loop)" in report


def test_a_log_whose_exit_is_not_what_the_engine_writes_is_refused(tmp_path):
    (tmp_path / "g.sw").write_text(GUARDED)
    sw("run", "g.sw", "--log", "g.jsonl", cwd=tmp_path)
    lines = (tmp_path / "g.jsonl").read_text().splitlines()
    number = next(i for i, line in enumerate(lines) if '"exit"' in line)
    for bad in ({"by": "jump", "index": 0, "to": "b", "dwell": 1},
                {"by": "on", "index": -1, "to": "b", "dwell": 1},
                {"by": "on", "index": 0, "to": "b", "dwell": True}, ["on"]):
        record = json.loads(lines[number])
        record["exit"] = bad
        (tmp_path / "bad.jsonl").write_text("\n".join(
            lines[:number] + [json.dumps(record)] + lines[number + 1:]) + "\n")
        status, _, err = sw("report", "bad.jsonl", cwd=tmp_path)
        assert status == 1 and f"bad.jsonl:{number + 1}: not a log written by sw run" in err \
            and "`exit`" in err, bad


def test_a_state_that_times_out_names_every_exit_it_waited_for(tmp_path):
    (tmp_path / "t.sw").write_text("""\
motion t
    init K-p = 90 deg
    state wait: K-p := u step -1 deg
        until F_lfoot >= 400 N
        until lK-p <= 10 deg for 0.4 s -> stop
        within 2 s
end
""")
    status, out, _ = sw("run", "t.sw", "--json", "--log", "t.jsonl", cwd=tmp_path)
    (fault,) = json.loads(out)["faults"]
    assert status == 1 and fault.startswith("state timeout: state `wait` of `t`")
    assert "exits `until F_lfoot >= 400 N`, `until lK-p <= 10 deg for 0.4 s`" in fault


# A posture state reached by a branch, and one that ends the loop by arriving: the first
# arrival leads on as the file goes (not a branch), the skip to `home` is one.
POSTURES = """\
motion postures
    rate 10 Hz
    init K-p = 90 deg
    state bend:  K-p := u step -3 deg until lK-p <= 81 deg -> home
    state never: go K-p = 60 deg
    state home:  go K-p = 90 deg in 1 s
end
"""


def test_a_posture_state_arrives_where_it_was_told_and_sw_report_shows_only_the_branch(
        tmp_path):
    (tmp_path / "m.sw").write_text(POSTURES)
    status, out, _ = sw("lint", "m.sw", cwd=tmp_path)
    assert status == 0 and "SW404" in out  # `never` is never entered: a warning
    status, out, err = sw("run", "m.sw", "--loops", "2", "--json", "--log", "m.jsonl",
                          cwd=tmp_path)
    assert status == 0 and json.loads(out)["loops"] == 2, err
    ticks = [json.loads(line) for line in (tmp_path / "m.jsonl").read_text().splitlines()[1:-1]]
    arrivals = [t for t in ticks if t.get("exit", {}).get("by") == "arrive"]
    assert [t["exit"]["to"] for t in arrivals] == ["loop", "loop"]
    home = [t for t in ticks if t["state"] == "home"]
    assert len(home) == 2 * 11  # 10 steps of 1 s at 10 Hz, and the tick it arrives on
    status, out, _ = sw("report", "m.jsonl", cwd=tmp_path)
    assert status == 0 and "postures.bend: until #1 -> home  x2" in out
    assert "arrive" not in out


def test_a_posture_of_a_group_moves_each_member_from_where_it_is(tmp_path):
    """`go K-p = 90 deg` after only lK-p moved: lK-p comes back in equal steps, rK-p (at
    90 deg already) stays; no member jumps to another's angle."""
    (tmp_path / "m.sw").write_text(
        "motion m\n    rate 10 Hz\n    balance buttock p 5.0 i 0.3\n    init K-p = 90 deg\n"
        "    state one:  lK-p := u step -3 deg until lK-p <= 60 deg\n"
        "    state back: go K-p = 90 deg in 3 s\nend\n")
    status, _, err = sw("run", "m.sw", "--log", "m.jsonl", cwd=tmp_path)
    assert status == 0, err
    ticks = [json.loads(line) for line in (tmp_path / "m.jsonl").read_text().splitlines()[1:-1]]
    back = [(t["joints"]["lK-p"], t["joints"]["rK-p"]) for t in ticks if t["state"] == "back"]
    assert [left for left, _ in back][:3] == [61.0, 62.0, 63.0] and back[-1] == (90.0, 90.0)
    assert {right for _, right in back} == {90.0}
