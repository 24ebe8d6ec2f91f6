"""The MuJoCo scene and the `sim` backend (`pip install .[sim]`; the test extra has it)."""

from __future__ import annotations

import json
import math

import pytest
import yaml

from helpers import REPO, sw
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.backends.frames import use_offscreen_gl

use_offscreen_gl()  # as the sim backend does, before MuJoCo is imported
mujoco = pytest.importorskip("mujoco")
from seatedwalk_dsl.runtime.backends.scene import scene_xml  # noqa: E402
from seatedwalk_dsl.runtime.backends.sim import SimBackend  # noqa: E402

ROBOT = builtin("musashi_olegs")


def test_scene_is_generated_from_the_robot_description():
    model = mujoco.MjModel.from_xml_string(scene_xml(ROBOT))
    assert (sorted(model.actuator(i).name for i in range(model.nu))
            == sorted(f"a_{j}" for j in ROBOT.joints))
    assert model.nsensor == 16  # 4 loadcells a foot, 4 FSRs a buttock
    knee = model.joint("lK-p")
    lower, upper = ROBOT.joints["lK-p"].lower - 90, ROBOT.joints["lK-p"].upper - 90
    assert tuple(knee.range) == pytest.approx((math.radians(lower), math.radians(upper)), abs=1e-5)


@pytest.fixture
def sim():
    clock = SimulatedClock()
    return SimBackend(ROBOT, clock), clock


def test_seated_robot_weighs_on_its_sensors(sim):
    backend, _ = sim
    total = float(sum(backend.data.sensordata))
    assert total == pytest.approx(backend.weight_n(), rel=0.02)  # everything rests on them
    values = backend.values()
    assert (values["F_lfoot"] == pytest.approx(values["F_rfoot"], rel=0.01)
            and values["F_lfoot"] > 10)
    assert (0 < values["F_lhip"] <= 4
            and values["F_lhip"] == pytest.approx(values["F_rhip"], rel=0.01))


def settle(backend, clock, angles, seconds=1.5):
    backend.command(angles)
    clock.sleep_until(clock.now() + seconds)
    return dict(zip(backend.sensor_names, backend.snapshot().values))


def test_sign_conventions_hold_in_physics(sim):
    backend, clock = sim
    joints = list(ROBOT.joints)
    base = dict(zip(backend.sensor_names, backend.snapshot().values))
    forward = backend.commanded()
    forward[joints.index("T-p")] = 20.0  # lean forward: the feet take more load
    leaning = settle(backend, clock, forward)
    assert leaning["F_lfoot"] + leaning["F_rfoot"] > base["F_lfoot"] + base["F_rfoot"] + 10
    lifted = backend.commanded()
    lifted[joints.index("T-p")] = 0.0
    lifted[joints.index("lH-p")] = -110.0  # raise the left thigh: its foot leaves the floor
    one_foot = settle(backend, clock, lifted)
    assert one_foot["F_lfoot"] < 1 and one_foot["F_rfoot"] > base["F_rfoot"]
    rolled = backend.commanded()
    rolled[joints.index("lH-p")] = -90.0
    rolled[joints.index("T-r")] = 15.0  # raise the left side of the torso: weight to the right
    roll = settle(backend, clock, rolled)
    assert roll["F_rhip"] > roll["F_lhip"]


def test_sw_run_on_the_simulator(tmp_path):
    (tmp_path / "lean.sw").write_text(
        "motion lean\n    state fwd: T-p := u step +2 deg until F_foot >= 90 N\n"
        "    state back: T-p := u step -2 deg until T-p <= 0 deg\nend\n")
    status, out, err = sw("run", str(tmp_path / "lean.sw"), "--robot", "sim", "--loops", "2",
                          "--json", "--log", str(tmp_path / "sim.jsonl"))
    assert status == 0, err
    result = json.loads(out)
    assert result["loops"] == 2 and result["faults"] == [] and result["final_pose"] is not None


@pytest.mark.slow
def test_the_papers_motions_in_physics(tmp_path):
    """`sw experiments --robot sim`: thresholds taught in the simulator (motions/sim/), each
    experiment beside the mock's and the paper's; directions and orders of magnitude."""
    status, out, err = sw("experiments", "--robot", "sim", "--json")
    assert "Traceback" not in err
    tables = json.loads(out)
    sim = {r["id"]: r for r in tables["sim"]}
    assert [r["id"] for r in tables["mock"]] == list(sim) == ["E1", "E2", "E3", "E4", "E5", "E6",
                                                              "E7"]
    assert all(r["ok"] for r in tables["mock"])
    for eid in ("E1", "E2", "E3", "E5", "E6", "E7"):
        assert sim[eid]["ok"], sim[eid]
    # The README says so: in physics the feet grip even with C_3 halved (E4 does not hold),
    # and the balancer removes a bag's imbalance but nothing makes the robot fall (E5).
    assert not sim["E4"]["ok"] and sim["E4"]["note"]
    assert "no fall" in sim["E5"]["measured"]
    assert status == 1  # E4 differs, and the exit status says so


@pytest.mark.parametrize("motion, key, sign", [("move_forward", "dx", +1),
                                               ("move_backward", "dx", -1),
                                               ("rotate_left", "dyaw_deg", +1),
                                               ("rotate_right", "dyaw_deg", -1)])
@pytest.mark.slow
def test_each_motion_moves_the_chair_its_way(tmp_path, motion, key, sign):
    status, out, err = sw("run", f"motions/{motion}.sw", "--robot", "sim", "--thresholds",
                          "motions/sim", "--loops", "2", "--json", "--log",
                          str(tmp_path / "r.jsonl"))
    assert status == 0, err
    result = json.loads(out)
    assert result["faults"] == []
    threshold = 0.05 if key == "dx" else 5.0  # metres, degrees per loop
    assert all(sign * loop[key] > threshold for loop in result["per_loop"]), result["per_loop"]


@pytest.mark.slow
def test_web_panel_teaches_on_the_simulator(tmp_path):
    """The operator's panel drives the physics in real time: lean back until the feet are
    off the floor, press next, and the simulated F_foot at that moment is taught."""
    from helpers import Panel, latest_view, receive, view_until

    panel = Panel(tmp_path, "--robot", "sim")
    try:
        with panel.ws() as ws:
            assert receive(ws, "hello")["motion"] == "move_forward"
            seated = latest_view(ws)["sensors"]
            assert seated["F_lfoot"] > 10 and seated["F_rfoot"] > 10  # the feet carry the legs
            ws.send(json.dumps({"type": "set_u", "value": -40}))
            view_until(ws, lambda v: (v["phase"] == "teaching" and v["s"] is not None
                                      and v["s"] <= 0.5),
                       60, "the simulated foot load never fell to 0.5 N")
            ws.send(json.dumps({"type": "next"}))
            view_until(ws, lambda v: v["index"] == 1, 30, "`next` never moved to the second state")
            ws.send(json.dumps({"type": "stop"}))
        status, _, err = panel.close(wait=20)
    finally:
        panel.close()
    assert status == 0, err
    partial = yaml.safe_load(panel.out.with_name(panel.out.name + ".partial").read_text())
    taught = partial["thresholds"]["lean_back"]
    assert taught["value"] <= 0.5 and -40 <= taught["u"] < -20  # leaned well back, feet off


@pytest.mark.slow
def test_key_frames_and_report_plots_of_a_sim_run(tmp_path):
    from matplotlib.image import imread

    status, out, err = sw("run", "motions/move_forward.sw", "--robot", "sim", "--thresholds",
                          "motions/sim", "--json", "--frames", str(tmp_path / "frames"),
                          "--log", str(tmp_path / "run.jsonl"))
    assert status == 0, err
    frames = json.loads(out)["frames"]
    names = [f.rsplit("/", 1)[1] for f in frames]
    assert names == ["00-start.png", "01-move_forward-lean_back.png", "02-move_forward-extend.png",
                     "03-move_forward-lean_fwd.png", "04-end.png"]
    start, extended = imread(frames[0]), imread(frames[2])
    assert start.shape[:2] == (360, 480) and start.std() > 0.05  # a picture, not a blank
    assert abs(start - extended).mean() > 0.005  # the robot moved between them
    status, _, err = sw("report", str(tmp_path / "run.jsonl"), "--plots", str(tmp_path / "plots"))
    assert status == 0, err
    assert sorted(p.name for p in (tmp_path / "plots").iterdir()) == \
        ["imbalance.png", "states.png", "trajectory.png"]


def test_frames_need_the_simulator(tmp_path):
    status, _, err = sw("run", "motions/move_forward.sw", "--frames", str(tmp_path / "f"))
    assert status == 2 and "--robot sim" in err and not (tmp_path / "f").exists()


@pytest.mark.parametrize("motion", ["move_forward", "move_backward", "rotate_left", "rotate_right"])
def test_sim_profiles_are_what_the_scripts_teach(tmp_path, motion):
    """motions/sim/ holds what motions/teach/sim/ teaches on today's scene: a change to the
    scene or the robot's body that moves a taught value fails here until it is re-taught."""
    out = tmp_path / f"{motion}.thresholds.yaml"
    status, _, err = sw("teach", f"motions/{motion}.sw", "--robot", "sim", "--panel", "script",
                        "--script", f"motions/teach/sim/{motion}.yaml", "--out", str(out),
                        "--log", str(tmp_path / "t.jsonl"))
    assert status == 0, err
    taught = yaml.safe_load(out.read_text())["thresholds"]
    shipped = yaml.safe_load((REPO / "motions" / "sim" / f"{motion}.thresholds.yaml").read_text())
    assert shipped["taught"]["backend"] == "sim"
    for state, entry in shipped["thresholds"].items():
        assert taught[state]["value"] == pytest.approx(entry["value"], rel=1e-3, abs=1e-3), state


def test_teaching_in_the_simulator_keeps_the_robots_profile(tmp_path):
    """Without --out, `sw teach --robot sim` writes the sim/ profile, never the file beside
    the motion (the real robot's thresholds)."""
    import shutil

    shutil.copy(REPO / "motions" / "move_forward.sw", tmp_path)
    paper = (REPO / "motions" / "move_forward.thresholds.yaml").read_text()
    (tmp_path / "move_forward.thresholds.yaml").write_text(paper)
    status, _, err = sw("teach", "move_forward.sw", "--robot", "sim", "--panel", "script",
                        "--script", str(REPO / "motions" / "teach" / "sim" / "move_forward.yaml"),
                        "--log", "t.jsonl", cwd=tmp_path)
    assert status == 0, err
    assert (tmp_path / "move_forward.thresholds.yaml").read_text() == paper
    taught = yaml.safe_load((tmp_path / "sim" / "move_forward.thresholds.yaml").read_text())
    assert taught["taught"]["backend"] == "sim" and set(taught["thresholds"]) == \
        {"lean_back", "extend", "lean_fwd", "bend_knees"}


@pytest.mark.slow
def test_missing_thresholds_on_the_simulator_say_how_to_teach_and_run(tmp_path):
    """The hint names the teaching command and the profile folder it writes, and following
    it works."""
    import re
    import shutil

    shutil.copy(REPO / "motions" / "move_forward.sw", tmp_path)
    status, _, err = sw("run", "move_forward.sw", "--robot", "sim", cwd=tmp_path)
    assert status == 1 and "sw teach move_forward.sw --motion move_forward --robot sim" in err
    run_flags = re.search(r"then run with `(--thresholds \S+)`", err).group(1).split()
    status, _, err = sw("teach", "move_forward.sw", "--robot", "sim", "--panel", "script",
                        "--script", str(REPO / "motions" / "teach" / "sim" / "move_forward.yaml"),
                        "--log", "t.jsonl", cwd=tmp_path)
    assert status == 0, err
    status, out, err = sw("run", "move_forward.sw", "--robot", "sim", *run_flags, "--json",
                          "--log", "r.jsonl", cwd=tmp_path)
    assert status == 0, err
    assert json.loads(out)["per_loop"][0]["dx"] > 0.05


def test_a_frame_that_cannot_be_written_does_not_stop_the_run(tmp_path, sim):
    from pathlib import Path

    from seatedwalk_dsl.runtime.backends.frames import KeyFrames

    backend, _ = sim
    frames = KeyFrames(backend, tmp_path / "frames")
    frames.folder = Path(tmp_path / "gone" / "frames")  # removed under the run
    frames({"item": 0, "motion": "m", "state": "p_init", "loop": 0})  # never raises
    frames({"item": 0, "motion": "m", "state": "a", "loop": 1})
    assert frames.failed and "No such file" in frames.failed and frames.close() == []
