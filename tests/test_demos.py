"""The shipped demonstrations (motions/demos/): free teaching validated end to end.

Each of the paper's four motions is demonstrated on the mock by a script an operator could
have followed (`sw record --panel script`: three repetitions at different speeds, pauses,
an overshoot corrected by moving back, seeded sensor noise), extracted with `sw extract`,
and must come out as the paper's motion: its states' targets and directions, its exits'
readings and directions, thresholds within 10% of the paper's (one at 0 within the
sensor's measured noise), lint clean, left unchanged by `sw fmt`, and replayed for 3 loops
on the mock with its extracted thresholds within the experiments' tolerances (E1-E3,
docs/experiments.md). Each script's comment gives the `sw record` command it is recorded
with; the tests run that command. The extracted program is an ordinary motion: `sw teach`
teaches it again. In the simulator, the demonstration of move_forward replays at least 80%
of the constrained-taught program's progress per loop.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
import shlex
from pathlib import Path

import pytest
import yaml

from helpers import REPO, reads
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.fmt import format_module
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.source import Source
from seatedwalk_dsl.syntax import parse

DEMOS = REPO / "motions" / "demos"
ROBOT = builtin("musashi_olegs")
# per motion: the progress per loop the mock must replay (docs/experiments.md, E1-E3)
PAPER = {"move_forward": ("dx", 0.20), "move_backward": ("dx", -0.15),
         "rotate_left": ("dyaw_deg", 23.0), "rotate_right": ("dyaw_deg", -23.0)}
TOLERANCE = 0.20


def sw_in_process(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(argv))
    return status, out.getvalue(), err.getvalue()


def record_command(script: Path) -> list[str]:
    """The `sw record` arguments the script's comment gives (after `sw`)."""
    for line in script.read_text().splitlines():
        match = re.match(r"#\s+sw (record .*)$", line)
        if match:
            return shlex.split(match.group(1))
    raise AssertionError(f"{script} names no `sw record` command in its comment")


def record_and_extract(script: Path, folder: Path) -> tuple[Path, str]:
    """Record `script` as its comment says (the log in `folder`), extract it: the .sw
    written and the report."""
    args = record_command(script)
    args[args.index(next(a for a in args if a.endswith(".yaml")))] = str(script)
    log = folder / f"{script.stem}.jsonl"
    status, _, err = sw_in_process(*args, "--log", str(log))
    assert status == 0, err
    out = folder / "out" / f"{script.stem}.sw"
    status, report, err = sw_in_process("extract", str(log), "--out", str(out))
    assert status == 0, err
    return out, report


def replay(out: Path, loops: int = 3, *extra: str) -> dict:
    status, said, err = sw_in_process("run", str(out), "--loops", str(loops), "--json",
                                      "--no-mcap", "--log",
                                      str(out.with_suffix(".replay.jsonl")), *extra)
    assert status == 0, err
    return json.loads(said)


def progress(summary: dict, key: str) -> float:
    loops = summary["per_loop"]
    return sum(loop[key] for loop in loops) / len(loops)


@pytest.fixture(scope="module", params=sorted(PAPER))
def demo(request, tmp_path_factory):
    """(motion, the paper's motion, the extracted .sw, its report)."""
    folder = tmp_path_factory.mktemp(f"demo-{request.param}")
    out, report = record_and_extract(DEMOS / f"{request.param}.yaml", folder)
    paper, found = Loader().program(REPO / "motions" / f"{request.param}.sw")
    assert not found
    return request.param, paper.motions[request.param], out, report


def _extracted(out: Path):
    program, found = Loader().program(out)
    assert found == []
    return list(program.motions.values())[0]


def test_every_motion_has_a_demonstration_with_its_command():
    assert sorted(p.stem for p in DEMOS.glob("*.yaml")) == sorted(PAPER)
    for script in DEMOS.glob("*.yaml"):
        args = record_command(script)
        assert args[:3] == ["record", "--panel", "script"] and "--seed" in args, script


def test_a_demonstration_extracts_to_the_papers_structure(demo):
    name, paper, out, report = demo
    mine = _extracted(out)
    assert len(mine.states) == len(paper.states), out.read_text()
    for theirs, ours in zip(paper.states, mine.states):
        assert [(t.name, q.value > 0) for t, q in ours.drives] == \
            [(t.name, q.value > 0) for t, q in theirs.drives], (ours.name, theirs.name)
        assert reads(ROBOT, ours.primary.sensor.name) == reads(ROBOT, theirs.primary.sensor.name), \
            (ours.name, theirs.name)
        assert ours.primary.op == theirs.primary.op
    assert "3 repetition(s)" in out.read_text()


def test_the_extracted_thresholds_are_within_10_percent_of_the_papers(demo):
    name, paper, out, _ = demo
    mine = _extracted(out)
    for theirs, ours in zip(paper.states, mine.states):
        want = theirs.primary.threshold.value.value
        got = ours.primary.threshold.value.value
        if want == 0:
            assert got == 0, (ours.name, got)  # the stops' mean within the noise: kept at 0
        else:
            assert abs(got - want) <= 0.1 * abs(want), (name, ours.name, got, want)


def test_the_extracted_motion_lints_clean_and_fmt_leaves_it_unchanged(demo):
    _, _, out, _ = demo
    text = out.read_text()
    module, errors = parse(Source(str(out), text))
    assert errors == [] and format_module(module, Source(str(out), text)) == text
    status, said, err = sw_in_process("lint", str(out))
    assert status == 0 and "All checks passed" in said, said + err
    status, _, err = sw_in_process("fmt", "--check", str(out))
    assert status == 0, err


def test_the_replay_meets_the_experiments_tolerance(demo):
    name, _, out, _ = demo
    key, want = PAPER[name]
    summary = replay(out, 3)
    assert summary["faults"] == [] and summary["loops"] == 3
    got = progress(summary, key)
    assert abs(got - want) <= TOLERANCE * abs(want), (name, got, want)


TEACH = """# re-teaching the extracted move_forward: its states are named by the extraction
motion: move_forward
states:
  T-p_down: {rate: -2 deg/s, until: F_foot <= 0 N, pause: 1 s}
  K-p_down: {rate: -4 deg/s, until: lK-p <= 51.3 deg, pause: 1 s}
  T-p_up:   {rate: +2 deg/s, until: F_foot >= 75.8 N, pause: 1 s}
  K-p_up:   {rate: +3 deg/s, until: lK-p >= 90 deg, pause: 1 s}
"""


def test_the_extracted_move_forward_can_be_taught_again(tmp_path):
    out, _ = record_and_extract(DEMOS / "move_forward.yaml", tmp_path)
    (tmp_path / "teach.yaml").write_text(TEACH)
    taught = tmp_path / "retaught.thresholds.yaml"
    status, _, err = sw_in_process("teach", str(out), "--panel", "script", "--script",
                                   str(tmp_path / "teach.yaml"), "--out", str(taught))
    assert status == 0, err
    values = {k: v["value"] for k, v in yaml.safe_load(taught.read_text())["thresholds"].items()}
    assert sorted(values) == ["K-p_down", "K-p_up", "T-p_down", "T-p_up"]
    assert values["T-p_down"] == 0 and abs(values["T-p_up"] - 75.8) < 10
    summary = replay(out, 2, "--thresholds", str(taught))
    assert summary["faults"] == [] and progress(summary, "dx") > 0.1


# -- in the simulator ------------------------------------------------------------------------

SIM = DEMOS / "sim"


@pytest.mark.sim
@pytest.mark.slow
def test_in_the_simulator_the_demonstration_replays_most_of_the_taught_progress(tmp_path):
    pytest.importorskip("mujoco")
    out, report = record_and_extract(SIM / "move_forward.yaml", tmp_path)
    ours = replay(out, 3, "--robot", "sim")
    theirs = replay_constrained(tmp_path)
    assert ours["faults"] == [] and theirs["faults"] == []
    assert progress(ours, "dx") >= 0.8 * progress(theirs, "dx") > 0, (ours, theirs)
    # the shipped result is this extraction (sh motions/demos/sim/regenerate.sh)
    shipped = (SIM / "move_forward.sw").read_text()
    assert _states(shipped) == _states(out.read_text())
    status, said, err = sw_in_process("lint", str(SIM / "move_forward.sw"))
    assert status == 0, said + err
    assert "chosen:" in (SIM / "move_forward.report.txt").read_text()


def replay_constrained(folder: Path) -> dict:
    status, said, err = sw_in_process(
        "run", str(REPO / "motions" / "move_forward.sw"), "--robot", "sim", "--thresholds",
        str(REPO / "motions" / "sim"), "--loops", "3", "--json", "--no-mcap", "--log",
        str(folder / "constrained.jsonl"))
    assert status == 0, err
    return json.loads(said)


def _states(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if line.strip().startswith("state ")]
