"""Navigation end to end (`sw plan`, `sw go`): goals on the lab's map reached closed loop,
never through an obstacle; the open-loop plan beside it; the paper's bag run as a goal."""

from __future__ import annotations

import importlib.util
import json
import math

import numpy as np
import pytest

from helpers import MOTIONS, REPO
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.logs import load as load_log
from seatedwalk_dsl.navigation.geometry import compose
from seatedwalk_dsl.navigation.grid import load as load_map
from seatedwalk_dsl.navigation.model import load as load_model

LAB = MOTIONS / "maps" / "lab.yaml"
RADIUS = 0.40
MARGIN = 0.05  # sw plan's and sw go's default


def goals(count: int, within: float, seed: int = 16):
    """`count` goals drawn within `within` m of the start, any yaw, where the chair fits:
    bench/goals.py's (the README's table)."""
    spec = importlib.util.spec_from_file_location("bench_goals", REPO / "bench" / "goals.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench.goals(count, within, seed, RADIUS + MARGIN)


def go(tmp_path, capsys, to, *extra, name="go"):
    log = tmp_path / f"{name}.jsonl"
    status = main(["go", "--to", *map(str, to), "--map", str(LAB), "--json", "--log", str(log),
                   "--no-mcap", *extra])
    out = capsys.readouterr()
    return status, json.loads(out.out), log


def collisions(log_path, grid, start=(0.0, 0.0, 0.0)):
    """Every tick's pose whose disc touches an occupied or unknown cell."""
    from seatedwalk_dsl.navigation.geometry import Pose2

    blocked = grid.blocked(RADIUS)
    bad = []
    for tick in load_log(str(log_path)).ticks:
        p = tick["pose"]
        at = compose(Pose2(*start), p["x"], p["y"], p["yaw_deg"])
        cell = grid.cell(at.x, at.y)
        if cell is None or blocked[cell]:
            bad.append((at.x, at.y))
    return bad


@pytest.mark.slow
def test_ten_goals_on_the_lab_map_are_reached_closed_loop_and_never_through_an_obstacle(
        tmp_path, capsys):
    grid = load_map(LAB)
    closed_errors, open_errors = [], []
    for i, to in enumerate(goals(10, 2.0)):
        status, report, log = go(tmp_path, capsys, to, "--seed", str(i), name=f"c{i}")
        assert status == 0 and report["reached"], (to, report["problem"], report["faults"])
        assert report["error"]["dist_m"] <= 0.05 and report["error"]["yaw_deg"] <= 5.0
        assert collisions(log, grid) == [], to
        # after each loop the rest of the plan is checked from the pose reached; a new plan
        # is made when it no longer reaches the goal
        assert 1 <= len(report["plans"]) <= len(report["items"])
        closed_errors.append(report["error"]["dist_m"])
        status, report, log = go(tmp_path, capsys, to, "--seed", str(i), "--open-loop",
                                 name=f"o{i}")
        open_errors.append(report["error"]["dist_m"] + report["error"]["yaw_deg"] / 100)
        assert len(report["plans"]) == 1
    # the model's mean loop is not every loop (the first turn turns more): open loop drifts
    assert np.mean(open_errors) > np.mean(closed_errors)


def test_the_papers_bag_run_as_a_goal(tmp_path, capsys):
    status, report, log = go(tmp_path, capsys, (1.14, -0.18, -23))
    assert status == 0 and report["reached"], report["problem"]
    motions = [item["motion"] for item in report["items"]]
    assert motions.count("move_forward") >= 5 and "rotate_right" in motions
    assert "move_backward" not in motions and "rotate_left" not in motions  # no detours
    summary = json.loads(log.read_text().splitlines()[-1])["summary"]
    assert summary["reached"] and summary["goal"] == {"x": 1.14, "y": -0.18, "yaw_deg": -23.0}
    # the log reads like a run's: sw report takes it, sw model learns from it
    assert main(["report", str(log)]) == 0
    assert main(["model", str(log), "--out", str(tmp_path / "again.yaml")]) == 0


def test_plan_writes_a_sequence_that_sw_run_runs_to_the_goal(tmp_path, capsys):
    out, picture = tmp_path / "bag.sw", tmp_path / "bag.png"
    assert main(["plan", "--to", "1.14", "-0.18", "-23", "--map", str(LAB), "--out", str(out),
                 "--picture", str(picture)]) == 0
    text = out.read_text()
    assert "sequence to_goal" in text and 'use "' in text
    assert main(["fmt", "--check", str(out)]) == 0 and main(["lint", str(out)]) == 0
    capsys.readouterr()
    assert main(["run", str(out), "--json", "--log", str(tmp_path / "r.jsonl"),
                 "--no-mcap"]) == 0
    final = json.loads(capsys.readouterr().out)["final_pose"]
    # open loop: near the goal, within what the plan's loops leave to chance
    assert math.hypot(final["x"] - 1.14, final["y"] + 0.18) < 0.15
    assert abs(final["yaw_deg"] + 23) < 6
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_json_and_errors(tmp_path, capsys):
    assert main(["plan", "--to", "0.6", "0", "0", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["items"][0]["item"].startswith("move_forward")
    end = plan["poses"][-1]
    assert abs(end["x"] - 0.6) <= 0.05 and abs(end["yaw_deg"]) <= 5
    assert plan["time_s"] == pytest.approx(sum(s["predicted"]["duration_s"]
                                               for s in plan["steps"]), abs=0.1)
    # at the goal already: nothing to run
    assert main(["plan", "--to", "0.01", "0", "1"]) == 0
    assert "nothing to run" in capsys.readouterr().out
    cases = [(["--to", "40", "0", "0", "--map", str(LAB)], 1, "off the map"),
             (["--to", "1", "0", "0", "--tol", "5", ], 2, "write a distance and an angle"),
             (["--to", "1", "0", "nan"], 2, "not a finite number"),
             (["--to", "1", "0", "0", "--model", str(tmp_path / "none.yaml")], 2, "No such"),
             (["--to", "1", "0", "0", "--robot", "hardware"], 2, "no model for --robot hardware"),
             (["--to", "1", "0", "0", "--out", str(tmp_path / "x.txt")], 2, "name it .sw"),
             (["--to", "1", "0", "0", "--picture", str(tmp_path / "x.jpg")], 2, "name it .png"),
             (["--to", "1", "0", "0", "--map", str(tmp_path)], 2, "")]
    for extra, status, message in cases:
        try:
            got = main(["plan", *extra])
        except SystemExit as exit_:  # argparse's own usage errors
            got = exit_.code
        assert got == status, extra
        assert message in capsys.readouterr().err, extra


def test_go_stops_when_the_goal_cannot_be_reached(tmp_path, capsys):
    status, report, log = go(tmp_path, capsys, (40, 0, 0))
    assert status == 1 and not report["reached"] and "off the map" in report["problem"]
    assert report["items"] == []
    status, report, _ = go(tmp_path, capsys, (1.5, 0, 0), "--max-loops", "2", name="few")
    assert status == 1 and len(report["items"]) == 2 and "--max-loops" in report["problem"]


@pytest.mark.sim
@pytest.mark.slow
def test_three_goals_in_the_simulator(tmp_path, capsys):
    for i, to in enumerate(goals(3, 1.5, seed=61)):
        status, report, log = go(tmp_path, capsys, to, "--robot", "sim", "--tol", "15cm,10deg",
                                 name=f"s{i}")
        assert status == 0 and report["reached"], (to, report["problem"], report["faults"])
        assert report["error"]["dist_m"] <= 0.15 and report["error"]["yaw_deg"] <= 10
        assert collisions(log, load_map(LAB)) == []


@pytest.fixture
def hardware(tmp_path):
    """Emulated boards and tracking camera (real pseudo-terminals, or a loopback socket)."""
    from seatedwalk_dsl.robot import builtin
    from seatedwalk_dsl.runtime.backends.emulated import EmulatedRobot
    from seatedwalk_dsl.runtime.clock import MonotonicClock

    started = []

    def start(odometry: str):
        robot = EmulatedRobot(builtin("musashi_olegs"), tmp_path / f"ports-{odometry}",
                              MonotonicClock(), odometry=odometry).start()
        started.append(robot)
        return robot, robot.write_config(tmp_path / f"hw-{odometry}.yaml")

    yield start
    for robot in started:
        robot.stop()


@pytest.mark.slow
@pytest.mark.parametrize("odometry", ["pty", "tcp"])
def test_go_on_the_hardware_reads_the_odometry_between_loops(hardware, tmp_path, capsys,
                                                             odometry):
    """On the hardware the pose comes from the config's `odometry:` source: here the
    emulated camera, 30 cm behind the chair's centre, streaming the mock chair's pose."""
    robot, config = hardware(odometry)
    # no model of the real robot is shipped: the emulated boards are the mock's
    status, report, log = go(tmp_path, capsys, (0, 0, 20), "--robot", "hardware", "--config",
                             str(config), "--rate", "25", "--model",
                             str(MOTIONS / "models" / "mock.yaml"), name=f"hw-{odometry}")
    assert status == 0 and report["reached"], (report["problem"], report["faults"])
    assert {i["motion"] for i in report["items"]} == {"rotate_left"}
    assert robot.mock.yaw == pytest.approx(report["final_pose"]["yaw_deg"], abs=1.0)
    assert abs(report["final_pose"]["yaw_deg"] - 20) <= 5
    header = json.loads(log.read_text().splitlines()[0])["run"]
    assert header["backend"] == "hardware" and header["clock"] == "wall"
    # the hardware's log knows the pose: a model of the hardware learns from it
    assert main(["model", str(log), "--out", str(tmp_path / f"hw-{odometry}.yaml")]) == 0
    learned = load_model(tmp_path / f"hw-{odometry}.yaml").data
    assert learned.backend == "hardware" and 10 < learned.motions["rotate_left"].samples[0].mean[2]


def test_go_needs_a_pose(hardware, tmp_path, capsys):
    _, config = hardware("none")
    assert main(["go", "--to", "0", "0", "20", "--robot", "hardware", "--config", str(config),
                 "--model", str(MOTIONS / "models" / "mock.yaml"),
                 "--log", str(tmp_path / "none.jsonl")]) == 2
    assert "the chair's pose is unknown" in capsys.readouterr().err
    assert not (tmp_path / "none.jsonl").exists()


def test_go_draws_the_plans_against_the_path_driven(tmp_path, capsys):
    import matplotlib.image

    picture = tmp_path / "go.png"
    status, report, _ = go(tmp_path, capsys, (0.6, -0.4, 45), "--picture", str(picture))
    assert status == 0 and report["reached"]
    image = matplotlib.image.imread(picture)
    assert image.shape[0] > 400 and image.shape[1] > 400 and image.std() > 0.05


def test_a_signal_between_loops_stops_go_as_an_e_stop(tmp_path, capsys, monkeypatch):
    """Between two loops nothing moves and the engine's handler only notes a signal: sw go
    must still stop there, exit 130, its log whole."""
    import os
    import signal

    from seatedwalk_dsl.commands import go as go_command

    keep = go_command._still_reaches

    def terminated(*args):
        os.kill(os.getpid(), signal.SIGTERM)  # while the rest of the plan is checked
        return keep(*args)

    monkeypatch.setattr(go_command, "_still_reaches", terminated)
    status, report, log = go(tmp_path, capsys, (0.6, 0, 0))
    assert status == 130 and len(report["items"]) == 1
    assert report["problem"] == "e-stop: SIGTERM between loops" and not report["reached"]
    assert json.loads(log.read_text().splitlines()[-1])["summary"]["problem"] == \
        report["problem"]


def test_the_map_stops_the_robot_on_the_tick_its_footprint_touches_an_obstacle(tmp_path,
                                                                             capsys):
    """Open loop the first plan drifts into the cabinet: stopped on that very tick."""
    status, report, log = go(tmp_path, capsys, (-0.71, -1.64, 70), "--open-loop")
    assert status == 1 and not report["reached"]
    assert report["faults"] and report["faults"][0].startswith("collision: the chair's footprint")
    hits = collisions(log, load_map(LAB))
    assert len(hits) == 2  # the tick that touched it, logged again with the fault: the last
    last = load_log(str(log)).ticks[-1]
    assert last["fault"] == report["faults"][0]


def test_a_chair_a_little_inside_the_plans_margin_plans_its_way_out(tmp_path, capsys):
    """(1.0, 0.16) is 0.44 m from the table: inside the 5 cm margin, clear of the 0.40 m
    footprint. The plan keeps what room is left rather than refuse to start."""
    status, report, _ = go(tmp_path, capsys, (0.6, -0.6, 0), "--from", "1.0", "0.16", "0")
    assert status == 0 and report["reached"], report["problem"]


def test_a_loop_far_from_its_prediction_stops_go(tmp_path, capsys, monkeypatch):
    """An odometry that jumps (a relocalisation) is not a loop: stop, do not chase it."""
    from seatedwalk_dsl.runtime.backends.mock import MockRobot
    from seatedwalk_dsl.runtime.protocols import Pose

    real = MockRobot.pose

    def jumping(self):
        p = real(self)
        return Pose(p.x - 0.45, p.y, p.yaw_deg + 40) if p.x > 0.5 else p

    monkeypatch.setattr(MockRobot, "pose", jumping)
    status, report, _ = go(tmp_path, capsys, (1.5, 0, 0))
    assert status == 1 and "from where its plan predicted" in report["problem"]
    assert len(report["items"]) == 3


def test_a_cut_off_go_log_does_not_teach_a_model(tmp_path, capsys):
    status, report, log = go(tmp_path, capsys, (0.6, -0.4, 45))
    assert status == 0
    torn = tmp_path / "torn.jsonl"
    torn.write_text("\n".join(log.read_text().splitlines()[:-1]) + "\n")
    assert main(["model", str(torn)]) == 1
    assert "a sw go log without its summary" in capsys.readouterr().err


def test_plans_have_a_bound(capsys):
    assert main(["plan", "--to", "1000", "0", "0"]) == 1
    assert "a plan has at most 1,000" in capsys.readouterr().err
    for tol in ("1mm,5deg", "5cm,0.1deg"):
        with pytest.raises(SystemExit):
            main(["plan", "--to", "1", "0", "0", "--tol", tol])
        assert "from 5 mm to 10 m" in capsys.readouterr().err
