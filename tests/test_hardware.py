"""The hardware backend over real pseudo-terminals: emulated boards, the real drivers.

`EmulatedRobot` runs the FSR, loadcell and muscle boards (driven by the mock model) in
this process; `sw run --robot hardware` runs as a user would run it, in another.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

from helpers import REPO, lines_in, sw, wait_until
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.clock import MonotonicClock
from seatedwalk_dsl.runtime.backends.emulated import EmulatedRobot
from seatedwalk_dsl.runtime.boards.muscles import MomentArmModel
from seatedwalk_dsl.runtime.telemetry import read_log

ROBOT = builtin("musashi_olegs")


@pytest.fixture
def emulated(tmp_path):
    robot = EmulatedRobot(ROBOT, tmp_path / "ports", MonotonicClock()).start()
    robot.write_config(tmp_path / "hw.yaml")
    yield robot, tmp_path / "hw.yaml"
    robot.stop()


def test_moment_arm_model_round_trip():
    model = MomentArmModel(ROBOT)
    angles = [j.default for j in ROBOT.joints.values()]
    assert model.lengths(angles) == pytest.approx([m.rest_length_m for m in ROBOT.muscles])
    angles[list(ROBOT.joints).index("lK-p")] = 60.0  # extend the left knee
    lengths = model.lengths(angles)
    vastus, hamstrings = model.names.index("l_vastus"), model.names.index("l_hamstrings")
    assert lengths[vastus] < ROBOT.muscles[vastus].rest_length_m  # the extensor shortens
    assert lengths[hamstrings] > ROBOT.muscles[hamstrings].rest_length_m  # the flexor lengthens
    assert model.angles(lengths) == pytest.approx(angles, abs=1e-6)


@pytest.mark.slow
def test_a_motion_runs_end_to_end_on_emulated_hardware(emulated, tmp_path):
    robot, config = emulated
    status, out, err = sw("run", "motions/move_forward.sw", "--robot", "hardware", "--config",
                          str(config), "--rate", "12", "--json", "--log", str(tmp_path / "r.jsonl"))
    assert status == 0, err
    result = json.loads(out)
    assert result["loops"] == 1 and result["faults"] == []
    assert result["final_pose"]["x"] == pytest.approx(robot.mock.x, abs=0.02)
    assert robot.mock.x == pytest.approx(0.2, abs=0.04)  # the emulated chair did move
    _, ticks, _ = read_log(tmp_path / "r.jsonl")
    assert "muscle board.frames" in ticks[-1]["health"]


def test_sensors_readout(emulated):
    _, config = emulated
    status, out, _ = sw("sensors", "--config", str(config), "--once")
    assert status == 0 and "F_lfoot" in out and "F_rhip" in out and "FSR board.frames" in out


def _start(config, tmp_path):
    log = tmp_path / "live.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "run",
                             "motions/move_forward.sw", "--robot", "hardware", "--config",
                             str(config), "--rate", "10", "--loops", "5", "--json", "--log",
                             str(log)],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_until(lambda: lines_in(log) > 8, 60, "the run on the emulated boards ticking", proc=proc)
    return proc, log


FAULTS = {
    "port vanishes": (lambda r: r.fsr.vanish(), "FSR board", "port vanished"),
    "garbage bytes": (lambda r: r.fsr.inject("garbage"), "FSR board", "garbage byte"),
    "bad CRC": (lambda r: r.loadcells.inject("bad_crc"), "loadcell board", "CRC mismatch"),
    "truncated frame": (lambda r: r.fsr.inject("truncate"), "FSR board", "CRC mismatch"),
    "sequence gap": (lambda r: r.loadcells.inject("gap"), "loadcell board", "sequence gap"),
    "stalled board": (lambda r: r.fsr.stall(), "FSR board", "stale"),
    "out-of-range value": (lambda r: r.fsr.inject("out_of_range"), "FSR board", "out-of-range"),
    "muscle board stops answering": (lambda r: r.muscles.stall(), "muscle board", "stale"),
    "over-temperature": (lambda r: r.overheat(3), "muscle board", "over temperature"),
    "over-tension": (lambda r: r.overload(5), "muscle board", "over tension"),
}


@pytest.mark.parametrize("name", list(FAULTS))
@pytest.mark.slow
def test_fault_matrix(emulated, tmp_path, name):
    robot, config = emulated
    inject, board, message = FAULTS[name]
    proc, log = _start(config, tmp_path)
    injected = time.monotonic()
    inject(robot)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 1, err
    result = json.loads(out)
    (fault,) = result["faults"]
    assert fault.startswith(board) and message in fault, fault
    _, ticks, summary = read_log(log)
    assert summary == result and [t["tick"] for t in ticks] == list(range(len(ticks)))
    assert ticks[-1]["fault"] == fault  # the tick that found it is logged
    # a safe stop within one tick of the fault being visible (stale: once stale_after passed)
    assert time.monotonic() - injected < 3.0
    if board == "muscle board" and "over" in message:
        assert robot.relaxed  # the modules were told to let go
    if name == "port vanishes":
        robot.fsr.come_back()


@pytest.mark.slow
def test_tare_and_muscle_status_logged(emulated, tmp_path):
    robot, config = emulated
    status, out, _ = sw("sensors", "--config", str(config), "--tare")
    assert status == 0
    # the emulated feet carry 20 N each: their counts are the offset plus the load
    offsets = [float(x) for x in out.split("[")[1].split("]")[0].split(",")]
    assert offsets == [8000 + 500] * 8
    status, out, err = sw("run", "motions/move_forward.sw", "--robot", "hardware", "--config",
                          str(config), "--rate", "12", "--log", str(tmp_path / "r.jsonl"))
    _, ticks, _ = read_log(tmp_path / "r.jsonl")
    health = ticks[-1]["health"]
    assert {"l_vastus.c", "l_vastus.f", "l_vastus.l"} <= set(health)
    assert health["l_vastus.l"] < ROBOT.muscles[
        [m.name for m in ROBOT.muscles].index("l_vastus")].rest_length_m + 0.1


@pytest.mark.slow
def test_sw_emulate_then_run(tmp_path):
    config = tmp_path / "emulated.yaml"
    emulate = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "emulate", "--config",
                                str(config), "--odometry", "none"], cwd=REPO,
                               stdout=subprocess.PIPE, text=True)
    try:
        wait_until(config.exists, 60, "sw emulate writing its config", proc=emulate)
        status, out, err = sw("run", "motions/move_forward.sw", "--robot", "hardware", "--config",
                              str(config), "--rate", "12", "--json", "--log",
                              str(tmp_path / "r.jsonl"))
        assert status == 0, err
        result = json.loads(out)
        assert result["loops"] == 1
        # no odometry on hardware: the pose is unknown, never a made-up zero
        assert result["final_pose"] is None
        assert [loop["dx"] for loop in result["per_loop"]] == [None]
    finally:
        emulate.terminate()
        emulate.wait(timeout=10)
    assert emulate.returncode == 0


def test_bad_config_is_a_usage_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("fsr: {port: /dev/nothing}\n")
    status, _, err = sw("run", "motions/move_forward.sw", "--robot", "hardware", "--config",
                        str(bad))
    assert status == 2 and "fsr.left" in err
    status, _, err = sw("run", "motions/move_forward.sw", "--robot", "hardware")
    assert status == 2 and "needs --config" in err
