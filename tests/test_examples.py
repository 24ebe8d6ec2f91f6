"""The examples in motions/examples/ (docs/language.md, second edition).

- Every file lints clean and every motion and sequence in it runs on the mock without a
  fault; paddle_left is section 13's text as written (the shipped file is its canonical
  form).
- robust_forward, move_forward with dwell on its force exits and a guard on the buttock
  imbalance, makes fewer premature transitions (`seatedwalk_dsl.transitions`) than the
  paper's move_forward and travels no less a loop: on the mock with seeded sensor noise,
  at the shipped noise and with the noisy loadcells of motions/examples/mock-noisy.yaml
  (the comparison shown able to fail: the paper's motion is not better than itself); in
  the simulator (marked sim) robust_forward makes no more than the paper's and travels
  nearly as far.
- Without the balancer, robust_forward's guard stops it before the mock falls.
- The mock's per-leg foot loads are the paper's model of both feet together wherever the
  paper's motions go (knees together, no thigh pushed past level), and a leg's own knee
  and hip move its own foot's load.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import yaml

from helpers import MOTIONS, REPO, check_files
from seatedwalk_dsl import ir
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.logs import Log
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.backends.mock import MockRobot, load_params
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.session import Session
from seatedwalk_dsl.transitions import CONFIRMED, PREMATURE, UNJUDGED, judge, tally

EXAMPLES = MOTIONS / "examples"
FILES = sorted(EXAMPLES.glob("*.sw"))
NOISY = EXAMPLES / "mock-noisy.yaml"
SEEDS = (1, 2, 3)
LOOPS = 10


def _program(path: Path, thresholds: Path | None = None):
    cwd = os.getcwd()
    os.chdir(REPO)  # names of files as the commands give them, relative to the repository
    try:
        return Loader().program(path.relative_to(REPO), thresholds and
                                thresholds.relative_to(REPO))
    finally:
        os.chdir(cwd)


def _run(program, target, loops, backend="mock", **options):
    """(result, ticks) of `target` run in this process."""
    robot = next(iter(program.robots.values()))
    ticks: list[dict] = []
    with Session(robot, backend, **options) as session:
        session.attach(ticks.append)
        result = session.run(session.plan(program, target, loops=loops))
    return result, ticks


# -- every example -----------------------------------------------------------------------

@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_lints_clean(path):
    program, diagnostics = _program(path)
    assert program is not None and diagnostics == []


def _targets():
    for path in FILES:
        program, _ = _program(path)
        own = [name for name, m in program.motions.items()
               if "(" not in name and Path(m.file).name == path.name]
        own += [name for name, s in program.sequences.items() if Path(s.file).name == path.name]
        for name in own:
            yield pytest.param(path, name, id=f"{path.stem}:{name}")


@pytest.mark.parametrize("path, target", list(_targets()))
def test_runs_on_the_mock_without_a_fault(path, target):
    program, _ = _program(path)
    result, _ = _run(program, target, 3)
    assert result.faults == [] and result.loops >= 3
    assert all(loop.dx > 0 for loop in result.per_loop)  # each example makes headway


SPEC_PADDLE = """\
# motions/examples/paddle_left.sw — one-leg paddle with retries
motion paddle_left(knee = 60 deg, load = 5 N)    # parameters with defaults, units checked
    rate 10 Hz
    balance buttock p 5.0 i 0.03
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    sensor imbalance = F_lhip - F_rhip           # derived sensor: + - of one unit, abs(), k *
    on abs(imbalance) >= 3.0 raw for 0.4 s -> fail   # motion-level exit, checked in every state

    state lift:   lH-p := u step -2 deg until F_lfoot <= 0 N for 0.4 s within 30 s
    state extend: lK-p := u step -3 deg until lK-p <= knee
    state plant:  lH-p := u step +2 deg
        until F_lfoot >= C for 0.2 s                # first exit that holds wins
        until lH-p >= -60 deg -> lift               # a branch: lift again
        within 20 s -> retract                      # timeout branch instead of a fault
    state pull:   lK-p := u step +2 deg, lH-p := u step -1 deg   # two targets, one state
        until lK-p >= 88 deg and F_lfoot >= load -> loop
    state retract: go lK-p = 90 deg, lH-p = -90 deg in 3 s -> lift   # a posture (keyframe) state
end

sequence paddle_twice
    paddle_left(knee = 55 deg) x2
end
"""


def test_paddle_left_is_the_reference_text(tmp_path):
    """The shipped file is the reference text of the second edition, in canonical form."""
    (tmp_path / "paddle_left.sw").write_text(SPEC_PADDLE, encoding="utf-8")
    taught = (EXAMPLES / "paddle_left.thresholds.yaml").read_text(encoding="utf-8")
    (tmp_path / "paddle_left.thresholds.yaml").write_text(taught, encoding="utf-8")
    written, diagnostics = check_files(tmp_path, {}, "paddle_left.sw")
    assert [d.code for d in diagnostics] == ["SW704"]  # taught from the canonical text
    shipped, _ = _program(EXAMPLES / "paddle_left.sw")
    assert ir.comparable(written) == ir.comparable(shipped)


def test_the_noisy_profile_is_the_shipped_mock_but_its_loadcells():
    noisy, shipped = yaml.safe_load(NOISY.read_text()), load_params()
    assert noisy["noise"]["N"] > 5 * shipped["noise"]["N"]
    assert {**noisy, "noise": shipped["noise"]} == shipped


# -- what robust_forward buys --------------------------------------------------------------

def _figures(program, target, runs, noise_free=None):
    """(premature transitions, transitions made by noise alone, mean travel per loop, least
    travel of a loop) over the runs `runs` gives: an iterable of (result, ticks)."""
    premature = made = 0
    travel = []
    for result, ticks in runs:
        assert result.faults == [] and result.loops == LOOPS
        judged = judge(Log("run", {}, ticks, None), program, noise_free)
        premature += sum(j.verdict == PREMATURE for j in judged)
        made += sum(j.noise_free is False for j in judged)
        travel += [loop.dx for loop in result.per_loop]
    return premature, made, sum(travel) / len(travel), min(travel)


def _better(robust, paper) -> bool:
    """Fewer premature transitions, and no less travel a loop (to 0.1 mm)."""
    return robust[0] < paper[0] and robust[2] >= paper[2] - 1e-4


MOCK = builtin("musashi_olegs")


def _mock_figures(path, mock_params=None):
    program, _ = _program(path)
    name = next(iter(program.motions))
    noise_free = MockRobot(MOCK, SimulatedClock()).noise_free
    runs = (_run(program, name, LOOPS, seed=seed, mock_params=mock_params) for seed in SEEDS)
    return _figures(program, name, runs, noise_free)


def test_robust_forward_makes_fewer_premature_transitions_on_the_noisy_mock():
    paper = _mock_figures(MOTIONS / "move_forward.sw")
    robust = _mock_figures(EXAMPLES / "robust_forward.sw")
    # the paper's `F_foot <= 0 N` holds on one reading in four with the feet in the air:
    # its lean_back fires on a lucky reading the next one contradicts
    assert paper[0] >= 10 and robust[0] == 0
    assert paper[1] == robust[1] == 0  # no transition the noise-free reading would not make
    assert _better(robust, paper) and not _better(paper, paper)


def test_robust_forward_with_noisy_loadcells():
    paper = _mock_figures(MOTIONS / "move_forward.sw", NOISY)
    robust = _mock_figures(EXAMPLES / "robust_forward.sw", NOISY)
    assert paper[1] > 0 and robust[1] == 0  # noise made the paper's fire, never the robust
    assert robust[3] >= paper[3]  # the paper's worst loop is worse
    assert _better(robust, paper) and not _better(paper, paper)


@pytest.mark.sim
@pytest.mark.slow
def test_robust_forward_in_the_simulator():
    pytest.importorskip("mujoco")
    paper_program, _ = _program(MOTIONS / "move_forward.sw", MOTIONS / "sim")
    robust_program, _ = _program(EXAMPLES / "robust_forward.sw", EXAMPLES / "sim")
    paper = _figures(paper_program, "move_forward",
                     [_run(paper_program, "move_forward", LOOPS, "sim")])
    robust = _figures(robust_program, "robust_forward",
                      [_run(robust_program, "robust_forward", LOOPS, "sim")])
    # no noise to outwait there: the loads the measure finds lower on a second look are the
    # seat's foam settling after each step of the lean, which a dwell does not change; the
    # dwell costs little travel
    assert robust[0] <= paper[0]
    assert robust[2] >= 0.97 * paper[2] and robust[3] >= 0.8 * paper[3]


def test_the_guard_stops_robust_forward_before_the_fall():
    paper, _ = _program(MOTIONS / "move_forward.sw")
    robust, _ = _program(EXAMPLES / "robust_forward.sw")
    fell, _ = _run(paper, "move_forward", 3, balance=False)
    stopped, ticks = _run(robust, "robust_forward", 3, balance=False)
    assert fell.faults[0].startswith("fall") and fell.loops == 2
    (fault,) = stopped.faults
    assert "abs(imbalance)" in fault and "leads to fail" in fault and stopped.loops < 2
    last = [t for t in ticks if not t["fault"]][-1]["sensors"]
    assert 1.0 <= abs(last["F_lhip"] - last["F_rhip"]) < 1.7  # the mock falls past 1.7


# -- the judge -------------------------------------------------------------------------

KNEE = """\
motion m
    rate 5 Hz
    init K-p = 90 deg
    sensor imbalance = F_lhip - F_rhip
    on abs(imbalance) >= 1.0 raw -> stop
    state lean: T-p := u step +2 deg until F_foot >= 50 N for 0.4 s
    state bend: K-p := u step -1 deg until lK-p <= 88 deg
end
"""


def _tick(state, sensors, joints=None, exit_=None, fault=None):
    tick = {"motion": "m", "state": state, "item": 0, "loop": 1, "fault": fault,
            "sensors": dict(sensors), "joints": dict(joints or {"lK-p": 90.0})}
    if exit_:
        tick["exit"] = dict(zip(("by", "index", "to", "dwell"), exit_))
    return tick


def _feet(load, hips=1.0):
    return {"F_lfoot": load / 2, "F_rfoot": load / 2, "F_lhip": hips, "F_rhip": 1.0}


def test_a_transition_is_judged_by_the_next_reading_of_its_posture(tmp_path):
    program, _ = check_files(tmp_path, {"m.sw": KNEE})
    ticks = [_tick("lean", _feet(40)),
             _tick("lean", _feet(55)),
             _tick("lean", _feet(56), exit_=("until", 0, "bend", 2)),  # fired: 56 N
             _tick("bend", _feet(44), {"lK-p": 89.0}),  # held: 44 N, below 50: premature
             _tick("bend", _feet(44), {"lK-p": 88.0}),  # lK-p read as the tick before's
             _tick("bend", _feet(44), {"lK-p": 87.0}, exit_=("until", 0, "loop", 1)),
             _tick("lean", _feet(44), {"lK-p": 87.0})]
    judged = judge(Log("t", {}, ticks, None), program)
    assert [(j.state, j.verdict, j.fired, j.again) for j in judged] == [
        ("lean", PREMATURE, 56.0, 44.0), ("bend", CONFIRMED, 88.0, 87.0)]
    assert tally(judged) == {"lean": {PREMATURE: 1, CONFIRMED: 0, UNJUDGED: 0},
                             "bend": {PREMATURE: 0, CONFIRMED: 1, UNJUDGED: 0}}


def test_a_guard_is_judged_and_nothing_is_judged_without_a_second_reading(tmp_path):
    program, _ = check_files(tmp_path, {"m.sw": KNEE})
    ticks = [_tick("lean", _feet(40)),
             _tick("lean", _feet(40, hips=2.5), exit_=("on", 0, "stop", 1)),
             _tick("lean", _feet(40, hips=2.4)),  # the next item: |1.4| >= 1.0 still
             _tick("lean", _feet(40, hips=2.5), exit_=("on", 0, "stop", 1)),
             _tick("lean", _feet(40, hips=1.2)),  # |0.2|: it does not hold
             _tick("lean", _feet(40, hips=2.5), exit_=("on", 0, "stop", 1)),
             _tick("lean", {"F_lfoot": None, "F_rfoot": None, "F_lhip": None,
                            "F_rhip": None}, fault="stale")]
    judged = judge(Log("t", {}, ticks, None), program)
    assert [(j.by, j.verdict) for j in judged] == [
        ("on", CONFIRMED), ("on", PREMATURE), ("on", UNJUDGED)]
    assert judged[0].fired == pytest.approx(1.5)  # the first comparison's reading


def test_the_noise_free_reading_is_a_second_opinion(tmp_path):
    program, _ = check_files(tmp_path, {"m.sw": KNEE})
    ticks = [_tick("lean", _feet(40)),
             _tick("lean", _feet(52)),
             _tick("lean", _feet(51), exit_=("until", 0, "bend", 2)),
             _tick("bend", _feet(52))]
    (j,) = judge(Log("t", {}, ticks, None), program, lambda joints: _feet(45))
    assert j.verdict == CONFIRMED and j.noise_free is False  # noise made it, twice over


# -- the mock's feet --------------------------------------------------------------------

def _both_feet_together(p, cmd):
    """The mock's foot loads as they were before they were per leg (the knees averaged,
    no pressing): the model the paper's experiments were calibrated on."""
    f = p["feet"]
    total = f["load_n"] + f["lean_n_per_deg"] * cmd["T-p"]
    extension = (f["knee_ref_deg"] - cmd["lK-p"]) + (f["knee_ref_deg"] - cmd["rK-p"])
    total = max(0.0, total - f["knee_n_per_deg"] * extension / 2)
    contact = [min(1.0, max(0.0, 1.0 - max(0.0, f["thigh_level_deg"] - cmd[h])
                            / f["lift_range_deg"])) for h in ("lH-p", "rH-p")]
    both = sum(contact)
    if both == 0.0:
        return 0.0, 0.0
    carried = total * min(1.0, both)
    return carried * contact[0] / both, carried * contact[1] / both


def _loads(mock, **angles):
    cmd = {name: joint.default for name, joint in MOCK.joints.items()}
    cmd.update({k.replace("_", "-"): v for k, v in angles.items()})
    return mock.foot_loads([cmd[n] for n in mock.joint_names]), cmd


def test_both_feet_together_are_the_papers_model():
    mock = MockRobot(MOCK, SimulatedClock())
    postures = []
    for tp in range(-40, 41, 4):
        for hip in (-90.0, -92.0, -95.0, -99.0):
            # the knees together, the thighs together at or above level (move_forward, ...)
            postures += [dict(T_p=tp, lK_p=k, rK_p=k, lH_p=hip, rH_p=hip)
                         for k in range(40, 141, 7)]
            # one thigh raised with the knees at 90 deg (a rotation)
            postures += [dict(T_p=tp, lH_p=hip), dict(T_p=tp, rH_p=hip)]
    for posture in postures:
        got, cmd = _loads(mock, **{k: float(v) for k, v in posture.items()})
        assert got == _both_feet_together(mock.p, cmd), posture  # bit for bit


def test_a_leg_moves_its_own_foot():
    mock = MockRobot(MOCK, SimulatedClock())
    f = mock.p["feet"]
    (left, right), _ = _loads(mock)
    (l_ext, r_ext), _ = _loads(mock, lK_p=60.0)  # the left knee extended
    assert r_ext == right and l_ext == pytest.approx(left - f["knee_n_per_deg"] * 30 / 2)
    (l_up, r_up), _ = _loads(mock, lH_p=-100.0)  # the left thigh raised: its foot lifts
    assert l_up == 0 and r_up == pytest.approx(left + right)
    (l_down, r_down), _ = _loads(mock, lH_p=-84.0)  # pushed down 6 deg: pressed
    assert r_down == right and l_down == pytest.approx(left + 6 * f["press_n_per_deg"])
    (l_hard, _), _ = _loads(mock, lH_p=0.0)
    assert l_hard == pytest.approx(left + f["press_max_n"])
    assert mock.noise_free(_loads(mock, lH_p=-84.0)[1]) == {"F_lfoot": l_down,
                                                            "F_rfoot": r_down}


def test_the_module_prints_each_logs_verdicts_and_travel(tmp_path, capsys):
    from seatedwalk_dsl import transitions

    program, _ = _program(MOTIONS / "move_forward.sw")
    result, ticks = _run(program, "move_forward", 3, seed=1)
    log = tmp_path / "run.jsonl"
    lines = [{"run": {"plan": "move_forward", "file": str(MOTIONS / "move_forward.sw")}},
             *ticks, {"summary": {"loops": result.loops, "per_loop": [
                 {"loop": lp.loop, "dx": lp.dx, "dy": lp.dy, "dyaw_deg": lp.dyaw_deg,
                  "ticks": lp.ticks} for lp in result.per_loop]}}]
    log.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    assert transitions.main([str(log), str(log)]) == 0
    first, _, total = capsys.readouterr().out.splitlines()
    assert first.startswith(f"{log}: premature/judged lean_back ") and "+0.2014 m a loop" in first
    assert total.startswith("total: ") and "over 6" in total
    assert transitions.main([str(tmp_path / "none.jsonl")]) == 2
