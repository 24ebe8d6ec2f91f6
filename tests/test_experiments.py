"""The paper's experiments on the mock robot, as docs/experiments.md states them.

Each runs `sw run ... --robot mock --loops N --json`, the way a user would.
"""

from __future__ import annotations

import json

import pytest

from helpers import sw
from seatedwalk_dsl.runtime.telemetry import read_log


def run(tmp_path, file, *flags):
    log = tmp_path / "run.jsonl"
    status, out, err = sw("run", f"motions/{file}", "--robot", "mock", "--json", "--log", str(log),
                          *flags)
    assert "Traceback" not in err
    return status, json.loads(out), log


def mean(per_loop, key):
    return sum(loop[key] for loop in per_loop) / len(per_loop)


def test_e1_forward(tmp_path):
    status, result, _ = run(tmp_path, "move_forward.sw", "--loops", "3")
    assert status == 0 and result["faults"] == [] and result["loops"] == 3
    assert all(0.16 <= loop["dx"] <= 0.24 for loop in result["per_loop"])  # 0.20 m +-20%


def test_e2_backward(tmp_path):
    status, result, _ = run(tmp_path, "move_backward.sw", "--loops", "3")
    assert status == 0
    assert all(-0.18 <= loop["dx"] <= -0.12 for loop in result["per_loop"])  # -0.15 m +-20%


@pytest.mark.parametrize("file, sign", [("rotate_left.sw", +1), ("rotate_right.sw", -1)])
def test_e3_rotation(tmp_path, file, sign):
    status, result, _ = run(tmp_path, file, "--loops", "3")
    assert status == 0
    for loop in result["per_loop"]:
        assert 18.4 <= sign * loop["dyaw_deg"] <= 27.6  # 23 deg +-20%
        assert abs(loop["dx"]) < 0.02


def test_e4_feet_slip_with_a_low_threshold(tmp_path):
    status, result, _ = run(tmp_path, "move_forward.sw", "--loops", "3", "--set", "lean_fwd=38N")
    assert status == 0 and result["loops"] == 3
    assert all(abs(loop["dx"]) < 0.02 for loop in result["per_loop"])


def imbalance(log):
    _, ticks, _ = read_log(log)
    return [t["sensors"]["F_lhip"] - t["sensors"]["F_rhip"] for t in ticks
            if t["sensors"]["F_lhip"] is not None]


def test_e5_balancer(tmp_path):
    status, without, log = run(tmp_path, "move_forward.sw", "--loops", "3", "--no-balance")
    assert status == 1 and without["loops"] == 2  # the fall comes in the third loop
    (fault,) = without["faults"]
    assert fault.startswith("fall")
    grows = imbalance(log)
    assert abs(grows[-1]) > 4 * abs(grows[len(grows) // 4])

    status, with_balancer, log = run(tmp_path, "move_forward.sw", "--loops", "3")
    assert status == 0 and with_balancer["faults"] == []
    assert max(abs(d) for d in imbalance(log)) < 0.5  # bounded

    # rotation: no significant difference
    _, rot_on, log_on = run(tmp_path, "rotate_left.sw", "--loops", "3")
    _, rot_off, log_off = run(tmp_path, "rotate_left.sw", "--loops", "3", "--no-balance")
    assert rot_on["faults"] == rot_off["faults"] == []
    assert abs(mean(rot_on["per_loop"], "dyaw_deg") - mean(rot_off["per_loop"], "dyaw_deg")) < 1


def test_e7_carry_bag(tmp_path):
    status, result, _ = run(tmp_path, "carry_bag.sw")
    assert status == 0 and result["faults"] == [] and result["loops"] == 7
    assert result["final_pose"]["x"] == pytest.approx(1.14, abs=0.15)
    assert result["final_pose"]["y"] == pytest.approx(-0.18, abs=0.15)


def test_loop_time_is_the_papers(tmp_path):
    """Not a tolerance of docs/experiments.md, but a sign the model is right: ~17 s per forward
    loop."""
    _, result, _ = run(tmp_path, "move_forward.sw", "--loops", "2")
    assert 14 <= result["per_loop"][1]["ticks"] / 5.0 <= 20


def test_sw_experiments_table():
    status, out, err = sw("experiments", "--json")
    rows = json.loads(out)
    assert status == 0, err
    assert [r["id"] for r in rows] == ["E1", "E2", "E3", "E4", "E5", "E6", "E7"]
    assert all(r["ok"] for r in rows)
    status, text, _ = sw("experiments")
    assert status == 0 and "E7" in text and "x 1.14 m, y -0.18 m" in text


def test_no_internal_references_in_what_it_prints():
    status, text, _ = sw("experiments")
    assert status == 0 and "SPEC" not in text
    assert "'ok': E1-E3 within 20% of the paper's figure, E7 within 0.15 m" in text
    _, helptext, _ = sw("experiments", "--help")
    assert "SPEC" not in helptext and "stderr" in helptext


def test_progress_one_line_as_each_experiment_starts_and_ends(tmp_path):
    import io

    from helpers import MOTIONS
    from seatedwalk_dsl.commands.experiments import Progress, run_all

    stream, ticks = io.StringIO(), iter(range(100))
    rows = run_all(MOTIONS, "mock", tmp_path, Progress(stream, clock=lambda: next(ticks) * 0.5))
    lines = stream.getvalue().splitlines()
    assert len(lines) == 2 * len(rows) == 14
    for row, begun, ended in zip(rows, lines[::2], lines[1::2]):
        assert begun == f"sw experiments: mock {row['id']} {row['what']} ..."
        assert ended == f"sw experiments: mock {row['id']} {row['measured']}: ok (0.5 s)"


@pytest.mark.slow
@pytest.mark.sim
def test_sw_experiments_robot_sim_shows_progress_on_stderr_only():
    """About 15-25 s: the simulator's experiments, with a line on stderr for each."""
    pytest.importorskip("mujoco")
    status, out, err = sw("experiments", "--robot", "sim", "--json")
    tables = json.loads(out)  # stdout is the JSON alone
    assert "Traceback" not in err
    lines = err.splitlines()
    for backend in ("mock", "sim"):
        ids = [r["id"] for r in tables[backend]]
        assert [line.split()[3] for line in lines if line.split()[2] == backend] == \
            [eid for eid in ids for _ in (0, 1)]
    assert all(line.startswith("sw experiments: ") for line in lines)
    assert sum(line.endswith("...") for line in lines) == len(lines) // 2 == 14
