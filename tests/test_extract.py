"""`sw extract`: states and thresholds written from demonstrations.

The demonstrations are mock runs of the paper's four motions (the logs an operator who did
those moves would leave): three recordings each, at different speeds (the motion's steps
scaled, and another `--rate`), with seeded sensor noise; the pauses are the still ticks
between states. The extracted program must have the paper's structure (each state's
targets and direction, its exit's reading and direction), thresholds near the paper's,
lint clean, be left unchanged by fmt and replay on the mock. The segmentation and the
alignment are also tested on synthetic command streams (hypothesis)."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from helpers import REPO, reads, sw
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.extraction import align, motion, recording, segment
from seatedwalk_dsl.fmt import format_module
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.logs import load
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.source import Source
from seatedwalk_dsl.syntax import parse

ROBOT = builtin("musashi_olegs")
# per motion: (step scale, seed, rate) of each recording, and the loops of each. Slow
# operators: a threshold lies between the last readings before the stops and the first
# past it, so each tick's change must be small against 10% of it (the rotations' 1.92 N
# and 5.24 N: steps of 0.1 deg).
DEMOS = {
    "move_forward": ([(0.5, 1, 5.0), (0.35, 2, 5.0), (0.25, 3, 10.0)], 3),
    "move_backward": ([(0.2, 1, 5.0), (0.15, 2, 5.0), (0.1, 3, 10.0)], 3),
    "rotate_left": ([(0.04, 1, 10.0), (0.03, 2, 15.0), (0.025, 3, 20.0)], 1),
    "rotate_right": ([(0.04, 1, 10.0), (0.03, 2, 15.0), (0.025, 3, 20.0)], 1),
}


def sw_in_process(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(argv))
    return status, out.getvalue(), err.getvalue()


def demonstrate(motion_name: str, folder: Path) -> list[Path]:
    """The mock's logs of `motion_name` at the speeds DEMOS gives."""
    specs, loops = DEMOS[motion_name]
    text = (REPO / "motions" / f"{motion_name}.sw").read_text()
    logs = []
    for scale, seed, rate in specs:
        scaled = re.sub(r"step ([+-]?\d+(?:\.\d+)?) deg",
                        lambda m: f"step {float(m.group(1)) * scale:+.4g} deg", text)
        sw = folder / f"{motion_name}-x{scale:g}.sw"
        sw.write_text(scaled)
        log = folder / f"{motion_name}-x{scale:g}.jsonl"
        status, _, err = sw_in_process(
            "run", str(sw), "--thresholds",
            str(REPO / "motions" / f"{motion_name}.thresholds.yaml"),
            "--seed", str(seed), "--rate", f"{rate:g}", "--loops", str(loops), "--no-mcap",
            "--json", "--log", str(log))
        assert status == 0, err
        logs.append(log)
    return logs


@pytest.fixture(scope="module", params=sorted(DEMOS))
def extracted(request, tmp_path_factory):
    """(motion, the paper's checked motion, the extraction, the .sw written, its report)."""
    folder = tmp_path_factory.mktemp(request.param)
    logs = demonstrate(request.param, folder)
    out = folder / "out" / f"{request.param}_extracted.sw"
    status, report, err = sw_in_process("extract", *map(str, logs), "--out", str(out))
    assert status == 0, err
    recs = [recording.from_log(load(str(p))) for p in logs]
    ex = motion.extract(recs, "x")
    paper, found = Loader().program(REPO / "motions" / f"{request.param}.sw")
    assert not found
    return request.param, paper.motions[request.param], ex, out, report


def test_the_extracted_program_has_the_papers_structure(extracted):
    name, paper, ex, out, _ = extracted
    program, found = Loader().program(out)
    assert found == []
    mine = list(program.motions.values())[0]
    assert len(mine.states) == len(paper.states)
    for theirs, ours in zip(paper.states, mine.states):
        assert [(t.name, q.value > 0) for t, q in ours.drives] == \
            [(t.name, q.value > 0) for t, q in theirs.drives], (ours.name, theirs.name)
        assert reads(ROBOT, ours.primary.sensor.name) == reads(ROBOT, theirs.primary.sensor.name)
        assert ours.primary.op == theirs.primary.op


def test_thresholds_are_near_the_papers(extracted):
    """Within 10% of the paper's; a threshold at 0 within the measured noise. The rotations'
    1.92 N and 5.24 N too, though 10% of them is below the loadcells' 0.5 N noise: the
    threshold is the middle of the bracket between the readings before the stops and the
    stops, not the mean of the stops (which a first reading past a level is above)."""
    name, paper, ex, out, _ = extracted
    program, _ = Loader().program(out)
    mine = list(program.motions.values())[0]
    for theirs, ours, state in zip(paper.states, mine.states, ex.states):
        want = theirs.primary.threshold.value.value
        got = ours.primary.threshold.value.value
        noise = state.exit.winner.noise or 0.0
        if want == 0:
            assert abs(got) <= noise, (ours.name, got)
        else:
            assert abs(got - want) <= 0.1 * abs(want), (ours.name, got, want)


def test_it_lints_clean_formats_unchanged_and_replays(extracted):
    name, paper, ex, out, report = extracted
    text = out.read_text()
    module, errors = parse(Source(str(out), text))
    assert errors == [] and format_module(module, Source(str(out), text)) == text
    assert "balance buttock p 5 i" in text
    status, said, err = sw_in_process("run", str(out), "--loops", "1", "--json", "--no-mcap",
                                      "--log", str(out.with_suffix(".replay.jsonl")))
    assert status == 0, err
    assert '"loops": 1' in said and '"faults": []' in said
    thresholds = out.with_name(out.name.removesuffix(".sw") + ".thresholds.yaml").read_text()
    reps = len(ex.alignment.repetitions)
    assert reps >= 3 and "extracted:" in thresholds and "spread:" in thresholds
    assert f"repetitions: {reps}" in thresholds
    assert "chosen:" in report and "early" in report


# -- segmentation of synthetic command streams ------------------------------------------------

NAMES = tuple(ROBOT.joints)
GROUPS = {g: tuple((NAMES.index(j), s) for j, s in ROBOT.members(g)) for g in ROBOT.groups}
MOVES = {  # what a move drives: (target, joint, ratio) per target
    "T-p": [("T-p", "T-p", 1.0)],
    "K-p": [("K-p", "lK-p", 1.0), ("K-p", "rK-p", 1.0)],
    "H-r": [("H-r", "lH-r", 1.0), ("H-r", "rH-r", -1.0)],
    "lH-p": [("lH-p", "lH-p", 1.0)],
    "T-p+lK-p": [("T-p", "T-p", 1.0), ("lK-p", "lK-p", -0.5)],
}


def _stream(moves):
    """Commands for `moves` [(kind, direction, speeds per tick, pause ticks after)]."""
    rows = [np.array([ROBOT.joints[j].default for j in NAMES])]
    expected = []
    for kind, direction, speeds, pause in moves:
        start = len(rows)
        for speed in speeds:
            row = rows[-1].copy()
            for _, joint, ratio in MOVES[kind]:
                row[NAMES.index(joint)] += direction * speed * ratio
            rows.append(row)
        expected.append((start, len(rows) - 1, kind, direction))
        rows += [rows[-1].copy() for _ in range(pause)]
    cmd = np.stack(rows)
    return cmd, np.arange(len(cmd)) / 5.0, expected


def _move():
    return st.tuples(st.sampled_from(sorted(MOVES)), st.sampled_from([-1, 1]),
                     st.lists(st.floats(0.05, 3.0), min_size=1, max_size=12),
                     st.integers(1, 12))


@settings(max_examples=150, deadline=None)
@given(st.lists(_move(), min_size=1, max_size=8))
def test_segments_of_a_command_stream_are_recovered_exactly(moves):
    # a reversal of the same target after a short pause is an overshoot (merged): keep
    # those apart by a long pause, as `test_an_overshoot_...` tests the merge
    fixed = []
    for move in moves:
        if fixed and fixed[-1][0] == move[0]:
            fixed[-1] = (*fixed[-1][:3], max(fixed[-1][3], 8))
        fixed.append(move)
    cmd, times, expected = _stream(fixed)
    found = segment.segments(cmd, times, GROUPS, NAMES)
    assert [(s.start, s.end) for s in found] == [(a, b) for a, b, _, _ in expected]
    for seg, (_, _, kind, direction) in zip(found, expected):
        assert seg.kind == "drive"
        first = {}  # a group by its first member
        for t, _, r in MOVES[kind]:
            first.setdefault(t, direction * r > 0)
        want = list(first.items())
        assert [(t.name, t.ratio > 0) for t in seg.targets] == want


def test_an_overshoot_corrected_by_moving_back_is_one_segment_ending_where_it_was_corrected():
    cmd, times, _ = _stream([("T-p", -1, [2.0] * 8, 2), ("T-p", 1, [1.0] * 2, 5),
                             ("K-p", -1, [3.0] * 5, 3)])
    found = segment.segments(cmd, times, GROUPS, NAMES)
    assert [(s.start, s.end, s.targets[0].name, s.targets[0].ratio < 0) for s in found] == \
        [(1, 12, "T-p", True), (18, 22, "K-p", True)]


def test_a_long_move_back_is_a_state_of_its_own():
    cmd, times, _ = _stream([("T-p", -1, [2.0] * 6, 2), ("T-p", 1, [2.0] * 5, 2)])
    assert len(segment.segments(cmd, times, GROUPS, NAMES)) == 2


def test_joints_in_a_changing_ratio_are_one_posture():
    rows = [np.array([ROBOT.joints[j].default for j in NAMES])]
    for k in range(8):  # T-p moves on every tick, lK-p faster and then not at all
        row = rows[-1].copy()
        row[NAMES.index("T-p")] += 1.0
        row[NAMES.index("lK-p")] -= 3.0 if k < 4 else 0.0
        rows.append(row)
    rows += [rows[-1].copy()] * 3
    cmd = np.stack(rows)
    found = segment.segments(cmd, np.arange(len(cmd)) / 5.0, GROUPS, NAMES)
    assert [(s.kind, s.start, s.end) for s in found] == [("go", 1, 8)]


def test_the_cycle_is_the_motions_own_and_a_first_loop_that_skipped_a_state_is_set_aside():
    def seg(name, up, start):
        return segment.Segment(start, start + 1, "drive", (segment.Target(name, ((0, 1),),
                                                                          1.0 if up else -1.0),))
    a, b, c, d = ("T-p", False), ("K-p", True), ("T-p", True), ("K-p", False)
    order = [a, c, d] + [a, b, c, d] * 2
    per_rec = [[seg(n, u, 3 * i + 1) for i, (n, u) in enumerate(order)] for _ in range(3)]
    found = align.align(per_rec, [np.zeros(40, dtype=bool)] * 3)
    assert [s[1] for s in found.cycle] == [x for x in ((a, b, c, d))] or \
        [sig[1][0] for sig in found.cycle] == [a, b, c, d]
    assert len(found.repetitions) == 6 and len(found.skipped) == 9


def test_a_threshold_is_the_middle_of_the_bracket_between_the_readings_and_the_stops():
    """The operator stops at the first reading that meets the condition: every reading
    before a stop is below C (for >=), every stop at or above it."""
    from seatedwalk_dsl.extraction import exits

    before = [np.array([0.0, 1.0, 1.8]), np.array([0.4, 1.9])]
    assert exits._bracketed(">=", np.array([2.6, 2.0]), before) == pytest.approx(1.95)
    assert exits._bracketed("<=", np.array([0.5, 0.3]), [np.array([3.0, 0.9])]) == \
        pytest.approx(0.7)
    # no bracket (a reading before a stop already past one of them): the stops' mean
    assert exits._bracketed(">=", np.array([2.0, 3.0]), [np.array([2.5])]) == 2.5


def test_the_step_is_the_pace_of_the_travel_not_of_the_slow_last_ticks():
    from seatedwalk_dsl.extraction import exits

    assert exits._pace(np.array([2.0] * 5 + [0.2] * 10)) == 2.0
    assert exits._pace(np.array([1.0, 1.0, 1.0])) == 1.0


def test_marks_only_around_the_whole_demonstration_bound_it_and_the_cycle_is_found():
    def seg(name, up, start):
        return segment.Segment(start, start + 1, "drive", (segment.Target(name, ((0, 1),),
                                                                          1.0 if up else -1.0),))
    order = [("K-p", False)] + [("T-p", False), ("K-p", True), ("T-p", True),
                                ("K-p", False)] * 3
    segs = [seg(n, u, 3 * i + 1) for i, (n, u) in enumerate(order)]
    marks = np.zeros(45, dtype=bool)
    marks[[3, 40]] = True  # the script's: where it starts (after going to init), its end
    found = align.align([segs], [marks])
    assert [sig[1][0] for sig in found.cycle] == [("T-p", False), ("K-p", True),
                                                  ("T-p", True), ("K-p", False)]
    assert len(found.repetitions) == 3 and [s.start for _, s in found.skipped] == [1]


def test_marks_start_repetitions():
    segs = [segment.Segment(k, k + 1, "drive", (segment.Target("T-p", ((0, 1),), 1.0),))
            for k in (2, 6, 10)]
    marks = np.zeros(14, dtype=bool)
    marks[[1, 5, 9]] = True
    found = align.align([segs], [marks])
    assert len(found.repetitions) == 3 and len(found.cycle) == 1


# -- bad input ---------------------------------------------------------------------------------

def _header_only(path: Path, robot: str = "musashi_olegs") -> Path:
    path.write_text('{"run": {"plan": "m", "robot": "%s", "rates_hz": [5.0]}}\n' % robot)
    return path


def test_a_log_without_ticks_is_a_clear_error(tmp_path):
    status, _, err = sw_in_process("extract", str(_header_only(tmp_path / "h.jsonl")),
                                   "--out", str(tmp_path / "o.sw"))
    assert status == 1 and "no ticks" in err and not (tmp_path / "o.sw").exists()


def test_logs_of_different_robots_are_a_clear_error(tmp_path):
    log = tmp_path / "a.jsonl"
    status, _, err = sw_in_process("run", "motions/move_forward.sw", "--no-mcap", "--json",
                                   "--log", str(log))
    assert status == 0, err
    other = (REPO / "seatedwalk_dsl" / "robots" / "musashi_olegs.yaml").read_text()
    (tmp_path / "other.yaml").write_text(other.replace("name: musashi_olegs", "name: other"))
    second = tmp_path / "b.jsonl"
    second.write_text(log.read_text().replace('"robot":"musashi_olegs"',
                                              f'"robot":"{tmp_path / "other.yaml"}"', 1))
    status, _, err = sw_in_process("extract", str(log), str(second), "--out",
                                   str(tmp_path / "o.sw"))
    assert status == 1 and "different robots" in err, err
    assert not (tmp_path / "o.sw").exists()


def test_an_out_that_is_not_a_motion_file_is_a_usage_error(tmp_path):
    status, _, err = sw_in_process("extract", str(_header_only(tmp_path / "h.jsonl")),
                                   "--out", str(tmp_path / "o.txt"))
    assert status == 2 and ".sw" in err


POSTURE = """motion home
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    state lean_back: T-p := u step -2 deg until F_foot <= 0 N
    state extend:    K-p := u step -3 deg until lK-p <= 60 deg
    state home:      go T-p = 0 deg, K-p = 90 deg
end
"""


def _eased(log: Path) -> Path:
    """The run's log with the knees of `home` eased in (their share of the way is the
    square root of the torso's): an operator bringing both home in a changing ratio."""
    lines = log.read_text().splitlines()
    out, start, previous = [], None, {}
    for line in lines:
        record = json.loads(line)
        if record.get("state") == "home":
            joints = record["joints"]
            if start is None:
                start = dict(previous)
            share = (joints["T-p"] - start["T-p"]) / (0 - start["T-p"])
            for knee in ("lK-p", "rK-p"):
                joints[knee] = start[knee] + (90 - start[knee]) * share ** 0.5
        elif "joints" in record:
            start = None
        previous = record.get("joints", {})
        out.append(json.dumps(record))
    eased = log.with_name("eased.jsonl")
    eased.write_text("\n".join(out) + "\n")
    return eased


def test_a_posture_the_joints_reach_in_a_changing_ratio_is_extracted_as_go(tmp_path):
    (tmp_path / "home.sw").write_text(POSTURE)
    log = tmp_path / "home.jsonl"
    status, _, err = sw_in_process("run", str(tmp_path / "home.sw"), "--loops", "3", "--seed",
                                   "4", "--no-mcap", "--json", "--log", str(log))
    assert status == 0, err
    out = tmp_path / "x" / "home_extracted.sw"
    status, report, err = sw_in_process("extract", str(_eased(log)), "--out", str(out),
                                        "--plots", str(tmp_path / "plots"))
    assert status == 0, err
    text = out.read_text()
    assert "state T-p_down: T-p := u step -2 deg until F_foot <= C" in text
    assert "state K-p_down: K-p := u step -3 deg until lK-p <= C" in text
    assert re.search(r"state posture: +go T-p = 0 deg, K-p = 90 deg in [\d.]+ s", text), text
    assert "a posture" in report
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == \
        ["state-01-T-p_down.png", "state-02-K-p_down.png", "state-03-posture.png"]
    status, _, err = sw_in_process("run", str(out), "--loops", "2", "--no-mcap", "--json",
                                   "--log", str(tmp_path / "replay.jsonl"))
    assert status == 0, err


def test_a_log_in_which_nothing_moved_is_a_clear_error(tmp_path):
    log = tmp_path / "a.jsonl"
    status, _, err = sw_in_process("run", "motions/move_forward.sw", "--no-mcap", "--json",
                                   "--log", str(log))
    assert status == 0, err
    still = tmp_path / "still.jsonl"
    still.write_text("".join(log.read_text().splitlines(keepends=True)[:2]))  # p_init only
    status, _, err = sw_in_process("extract", str(still), "--out", str(tmp_path / "o.sw"))
    assert status == 1 and "nothing moved" in err, err


DEMONSTRATION = """init: {T-p: 0 deg, K-p: 90 deg, H-p: -90 deg}
moves:
  - {move: T-p, rate: -3 deg/s, until: F_foot <= 0 N, pause: 2 s}
  - {move: K-p, rate: -4 deg/s, until: lK-p <= 51.3 deg, pause: 1 s}
  - {move: T-p, rate: +2 deg/s, until: F_foot >= 75.8 N, pause: 2 s}
  - {move: K-p, rate: +3 deg/s, until: lK-p >= 90 deg, pause: 2 s}
repeat: 3
"""


def test_a_recording_with_marks_and_pauses_makes_move_forward(tmp_path):
    """Free teaching's log (`sw record`, a scripted operator with pauses, marks at each
    repetition's start): the marks align the repetitions, the pauses measure the noise."""
    (tmp_path / "demo.yaml").write_text(DEMONSTRATION)
    log = tmp_path / "rec.jsonl"
    status, _, err = sw_in_process("record", "--panel", "script", "--script",
                                   str(tmp_path / "demo.yaml"), "--seed", "3", "--balance",
                                   "5,0.3", "--log", str(log))
    assert status == 0, err
    recs = [recording.from_log(load(str(log)))]
    assert recs[0].marks.sum() >= 3
    ex = motion.extract(recs, "forward")
    assert len(ex.alignment.repetitions) == 3 and not ex.alignment.skipped
    assert [(s.steps[0][0], s.steps[0][1] > 0, s.exit.winner.reading, s.exit.winner.op)
            for s in ex.states] == [("T-p", False, "F_foot", "<="), ("K-p", False, "lK-p", "<="),
                                    ("T-p", True, "F_foot", ">="), ("K-p", True, "lK-p", ">=")]
    assert ex.noise["F_lfoot"][1] > 50  # pairs of readings over the pauses
    assert ex.balance == (5.0, 0.3)


def test_extract_never_writes_over_what_it_should_keep(tmp_path):
    """A report given the motion's (or its thresholds') path is refused before anything is
    written; a motion already at --out is kept as a numbered backup, as a thresholds file is."""
    status, _, err = sw("run", str(REPO / "motions" / "move_forward.sw"), "--loops", "2",
                        "--no-mcap", "--log", str(tmp_path / "r.jsonl"))
    assert status == 0, err
    mine = (REPO / "motions" / "move_forward.sw").read_text()
    (tmp_path / "m.sw").write_text(mine)
    for report in ("m.sw", "m.thresholds.yaml"):
        status, _, err = sw("extract", "r.jsonl", "--out", "m.sw", "--report", report,
                            cwd=tmp_path)
        assert status == 2 and "give the report a file of its own" in err, err
        assert (tmp_path / "m.sw").read_text() == mine
    status, _, err = sw("extract", "r.jsonl", "--out", "m.sw", cwd=tmp_path)
    assert status == 0 and "kept the old m.sw as" in err, err
    assert (tmp_path / "m.sw.~1~").read_text() == mine
