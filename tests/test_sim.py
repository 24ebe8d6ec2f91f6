"""The MuJoCo scene and the `sim` backend (`pip install .[sim]`; the test extra has it)."""

from __future__ import annotations

import copy
import json
import math
import re
import statistics

import pytest
import yaml

from helpers import MOTIONS, REPO, sw
from seatedwalk_dsl.commands.experiments import BAG
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.backends.frames import use_offscreen_gl
from seatedwalk_dsl.runtime.session import Session, SessionError

use_offscreen_gl()  # as the sim backend does, before MuJoCo is imported
mujoco = pytest.importorskip("mujoco")
import numpy as np  # noqa: E402  (MuJoCo's own dependency)
from seatedwalk_dsl.runtime.backends.scene import SceneError, load_params, scene_xml  # noqa: E402
from seatedwalk_dsl.runtime.backends.sim import SimBackend  # noqa: E402

ROBOT = builtin("musashi_olegs")
# the seat before the robot sat on its thighs: no thigh rest, no cushion, rigid skin and
# soles, the soles' and casters' friction of then
RIGID = {"seat.skin_s": 0, "seat.sole_s": 0, "seat.thigh_rest_m": [],
         "cushion.stiffness_n_per_m": 0, "friction.foot": 1.0, "friction.caster": 0.02}


def scene(changes: dict | None = None) -> dict:
    """sim.yaml with each dotted path of `changes` set to its value."""
    params = copy.deepcopy(load_params())
    for path, value in (changes or {}).items():
        *parents, leaf = path.split(".")
        node = params
        for key in parents:
            node = node[key]
        assert leaf in node, path  # a change to a value sim.yaml has
        node[leaf] = value
    return params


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


def thigh_loads(backend) -> dict[str, float]:
    """Per side ("l", "r"), the normal force of the contacts of its thigh's rest (the
    `<side>_thigh<i>` geoms) on the seat or its cushion (N)."""
    model, data = backend.model, backend.data
    side = {g: model.geom(g).name[0] for g in range(model.ngeom)
            if re.fullmatch(r"[lr]_thigh\d+", model.geom(g).name or "")}
    loads, force = dict.fromkeys(sorted(set(side.values())), 0.0), np.zeros(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        for geom in {contact.geom1, contact.geom2} & set(side):
            mujoco.mj_contactForce(model, data, i, force)
            loads[side[geom]] += float(force[0])
    return loads


def sits_symmetrically(values: dict) -> None:
    """Both feet carry the legs alike, both buttocks read alike and little (raw)."""
    assert (values["F_lfoot"] == pytest.approx(values["F_rfoot"], rel=0.01)
            and values["F_lfoot"] > 10)
    assert (0 < values["F_lhip"] <= 4
            and values["F_lhip"] == pytest.approx(values["F_rhip"], rel=0.01))


def test_seated_robot_weighs_on_its_sensors_and_thighs(sim):
    """On the shipped seat the thighs rest on the cushion as well as the buttocks: the
    loadcells, the buttock FSRs and the thighs' contacts carry the robot's weight."""
    backend, _ = sim
    weight, sensors = backend.weight_n(), float(sum(backend.data.sensordata))
    thighs = thigh_loads(backend)
    assert set(thighs) == {"l", "r"} and thighs["l"] == pytest.approx(thighs["r"], rel=0.01)
    assert sum(thighs.values()) > 0.1 * weight  # their share (about 19%) ...
    assert sensors + sum(thighs.values()) == pytest.approx(weight, rel=0.02)  # ... the rest
    sits_symmetrically(backend.values())


def test_without_thigh_rest_or_cushion_the_sensors_alone_carry_the_robot():
    backend = SimBackend(ROBOT, SimulatedClock(),
                         scene({"seat.thigh_rest_m": [], "cushion.stiffness_n_per_m": 0}))
    assert thigh_loads(backend) == {}  # no thigh rests in the scene
    assert "l_cushion0" not in {backend.model.geom(g).name for g in range(backend.model.ngeom)}
    total = float(sum(backend.data.sensordata))
    assert total == pytest.approx(backend.weight_n(), rel=0.02)  # everything rests on them
    sits_symmetrically(backend.values())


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
    for eid in sim:
        assert sim[eid]["ok"], sim[eid]
    # On the thigh-resting, cushioned seat the feet slip with C_3 halved (E4), and with a
    # bag on the torso's left the robot falls without the balancer (E5).
    assert sim["E4"]["note"] == ""  # a note says what the feet held when they did not slip
    assert sim["E5"]["measured"].startswith("falls in loop")
    assert status == 0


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


# -- what the seat does to a walk (move_forward, thresholds taught in motions/sim/) ------------


@pytest.fixture(scope="module")
def forward():
    program, diagnostics = Loader().program(MOTIONS / "move_forward.sw", MOTIONS / "sim",
                                            missing_is_error=True)
    assert program is not None, diagnostics
    return program


def taught_c3(program) -> float:
    """lean_fwd's threshold C_3 as taught in the simulator (N)."""
    return next(s.primary.threshold.value.value for s in program.motions["move_forward"].states
                if s.name == "lean_fwd")


def walk(program, changes: dict | None = None, loops: int = 2, lean_fwd: float | None = None,
         balance: bool = True):
    """(result, ticks, writes) of move_forward in the scene `changes` makes of sim.yaml
    (`lean_fwd`: C_3 in N instead of the taught one). Each tick's record carries the
    physics beside it: `sole_mm`, the lowest sole pad above the floor, and `sole_x_m`, the
    left front sole pad's place along the floor; `writes` are the joint commands sent."""
    ticks, writes = [], []
    overrides = None if lean_fwd is None else {"lean_fwd": lean_fwd}
    with Session(ROBOT, "sim", sim_params=scene(changes), balance=balance) as session:
        sim = session.backend
        model, data = sim.model, sim.data
        pads = [model.geom(f"{side}_pad{i}").id for side in "lr" for i in range(4)]
        radius = float(model.geom_size[pads[0]][0])
        write = sim.actuators.write

        def sent(cmd):
            writes.append(list(cmd))
            write(cmd)

        sim.actuators.write = sent
        session.attach(lambda tick: ticks.append({
            **tick, "sole_mm": 1000 * (min(data.geom_xpos[p][2] for p in pads) - radius),
            "sole_x_m": float(data.geom_xpos[pads[0]][0])}))
        result = session.run(session.plan(program, "move_forward", loops, overrides))
    return result, ticks, writes


@pytest.fixture(scope="module")
def taught_walk(forward):
    """2 loops of move_forward in the shipped scene, as taught."""
    return walk(forward)


def descents(ticks) -> list[list[float]]:
    """Per loop, the lowest sole's height (mm) at each tick of lean_fwd, up to the tick the
    feet touch down (the loadcells feel more than 1 N)."""
    heights: dict[int, list[float]] = {}
    landed = set()
    for t in ticks:
        if t["state"] == "lean_fwd" and t["loop"] not in landed:
            heights.setdefault(t["loop"], []).append(t["sole_mm"])
            if t["sensors"]["F_lfoot"] + t["sensors"]["F_rfoot"] > 1.0:
                landed.add(t["loop"])
    assert sorted(landed) == sorted(heights) == [1, 2]  # each loop's lean put them down
    return [heights[n] for n in sorted(heights)]


def test_the_soles_come_down_over_several_ticks_of_lean_fwd(forward, taught_walk):
    """The cushion and the thigh rests let the body rock forward slowly: the soles come down
    through the last 60 mm over 5 ticks, at most 19 mm a tick (measured); on the old rigid
    seat the robot tips off its buttocks and they drop 38-44 mm in one tick."""
    for name, changes, soft in (("shipped", None, True), ("rigid", RIGID, False)):
        result, ticks, _ = taught_walk if soft else walk(forward, changes)
        assert result.faults == [], name
        for loop, heights in enumerate(descents(ticks), 1):
            where = f"{name}, loop {loop}: {[round(h, 1) for h in heights]}"
            assert heights[0] > 60 and heights[-1] < 1, where  # from the air to the floor
            above = [max(h, 0.0) for h in heights]  # not the soft sole's give on the floor
            drops = [a - b for a, b in zip(above, above[1:])]
            below = len(heights) - 1 - next(i for i, h in enumerate(heights) if h <= 60)
            if soft:
                assert max(drops) <= 20 and below >= 4, where
            else:
                assert max(drops) >= 30 and below <= 3, where


def pull_slides(ticks) -> list[float]:
    """Per loop, how far the soles slid along the floor during bend_knees (m, + forward)."""
    pulls: dict[int, list[float]] = {}
    for t in ticks:
        if t["state"] == "bend_knees":
            pulls.setdefault(t["loop"], []).append(t["sole_x_m"])
    return [pulls[n][-1] - pulls[n][0] for n in sorted(pulls)]


def test_e4_with_c3_halved_the_soles_slide_back_and_the_chair_stays(forward, taught_walk):
    """E4 in physics: as taught, the soles hold the floor while the knees bend and the
    chair travels (0.28 m a loop measured, the soles slid 18 mm); with C_3 halved the pull
    starts on too little load, the soles slide back to the chair (250 mm) and it stays."""
    c3 = taught_c3(forward)
    result, ticks, _ = taught_walk
    assert result.faults == [] and len(result.per_loop) == 2
    assert all(loop.dx > 0.1 for loop in result.per_loop), result.per_loop
    assert all(abs(slid) < 0.05 for slid in pull_slides(ticks))
    halved, ticks, _ = walk(forward, lean_fwd=c3 / 2)
    assert halved.faults == [] and len(halved.per_loop) == 2
    leans = [t.s for t in halved.transitions if t.state == "lean_fwd"]
    assert len(leans) == 2 and all(c3 / 2 <= s < c3 for s in leans)  # the pull began lighter
    assert all(abs(loop.dx) < 0.02 for loop in halved.per_loop), halved.per_loop
    slides = pull_slides(ticks)
    assert len(slides) == 2 and all(slid < -0.15 for slid in slides), slides


def loop_imbalance(ticks) -> list[float]:
    """Per loop, the mean buttock imbalance d = F_lhip - F_rhip (raw) of its ticks."""
    by_loop: dict[int, list[float]] = {}
    for t in ticks:
        d = t["sensors"]["F_lhip"] - t["sensors"]["F_rhip"]
        if t["loop"] >= 1 and not math.isnan(d):  # not the move to init, nor a fault's tick
            by_loop.setdefault(t["loop"], []).append(d)
    return [statistics.mean(by_loop[n]) for n in sorted(by_loop)]


def test_e5_a_bag_tips_the_robot_off_the_foam_without_the_balancer(forward):
    """E5 in physics, 2 kg on the torso's left: without the balancer the foam creeps under
    the heavier side, d grows loop over loop (+0.42 -> +0.49 measured) until the pelvis
    rolls to its stop, and the run stops safely there; with the balancer, no fault."""
    off, ticks, writes = walk(forward, {"payload": BAG}, loops=3, balance=False)
    (fault,) = off.faults
    assert re.fullmatch(r"fall: the pelvis rolled [+-]\d+\.\d deg on the seat, to its stop "
                        r"\(the robot tipped off the chair\)", fault), fault
    assert off.loops < 3
    grows = loop_imbalance(ticks)
    assert len(grows) >= 2 and all(b > a for a, b in zip(grows, grows[1:])), grows
    assert grows[-1] > 1.1 * grows[0] > 0, grows  # +0.42 -> +0.49 measured, then the fall
    # the safe stop: the fault's tick is logged, the posture last written is held
    assert ticks[-1]["fault"] == fault and ticks[-1]["loop"] == off.loops + 1
    assert writes[-1] == writes[-2] == list(ticks[-1]["joints"].values())
    on, ticks, _ = walk(forward, {"payload": BAG}, loops=3)
    assert on.faults == [] and on.loops == 3
    steady = [t["sensors"]["F_lhip"] - t["sensors"]["F_rhip"] for t in ticks if t["loop"] >= 1]
    assert max(abs(d) for d in steady) < 0.5  # 0.26 measured


def test_e5_without_the_foam_the_bag_does_not_tip_the_robot(forward):
    """On the seat without its cushion the bag's imbalance stays as it was (+0.25 raw a
    loop measured): no fall in 3 loops without the balancer. The creep is what tips it."""
    result, ticks, _ = walk(forward, {"payload": BAG, "cushion.stiffness_n_per_m": 0},
                            loops=3, balance=False)
    assert result.faults == [] and result.loops == 3
    imbalance = loop_imbalance(ticks)
    assert len(imbalance) == 3 and all(d > 0.1 for d in imbalance), imbalance  # the bag weighs
    assert max(imbalance) - min(imbalance) < 0.1, imbalance


# -- a seat or cushion that makes no physical sense ----------------------------------------

NONSENSE = [
    ({"seat.skin_s": -0.1}, "seat.skin_s"),
    ({"seat.skin_s": math.inf}, "seat.skin_s"),
    ({"seat.sole_s": math.nan}, "seat.sole_s"),
    ({"seat.sole_s": "soft"}, "seat.sole_s"),
    ({"seat.thigh_rest_m": [0.06, 0.25]}, "seat.thigh_rest_m"),  # past the seat's front edge
    ({"seat.thigh_rest_m": [-0.02]}, "seat.thigh_rest_m"),
    ({"seat.thigh_rest_m": [math.nan]}, "seat.thigh_rest_m"),
    ({"seat.thigh_rest_m": 0.06}, "seat.thigh_rest_m"),  # not a list
    ({"cushion.stiffness_n_per_m": -10000.0}, "cushion.stiffness_n_per_m"),
    ({"cushion.creep_s": math.nan}, "cushion.creep_s"),
    ({"cushion.depth_m": -0.06}, "cushion.depth_m"),
    ({"cushion.depth_m": 0}, "cushion.depth_m"),  # a foam with stiffness but no thickness
    ({"cushion.depth_m": 0.5}, "cushion.depth_m"),
    ({"seat.skin_s": True}, "seat.skin_s"),  # a YAML `true` is not a time
    ({"mass_scale.torso": 0}, "mass_scale.torso"),
    ({"mass_scale.foot": math.nan}, "mass_scale.foot"),
    ({"payload.mass_kg": -2.0}, "payload.mass_kg"),
]


@pytest.mark.parametrize("changes, key", NONSENSE, ids=[f"{k}={v!r}" for (c, k) in NONSENSE
                                                         for v in c.values()])
def test_a_nonsense_seat_is_refused_naming_its_key(changes, key):
    with pytest.raises(SceneError, match=re.escape(f"sim.yaml `{key}`: ")) as refused:
        scene_xml(ROBOT, scene(changes))
    entered = []
    with pytest.raises(SessionError) as err:
        with Session(ROBOT, "sim", sim_params=scene(changes)) as session:
            entered.append(session)  # never: nothing moves
    assert str(err.value) == str(refused.value) and entered == []


def test_a_mass_scale_of_a_link_the_robot_lacks_is_refused():
    """A factor on no link would silently scale nothing."""
    params = scene()
    params["mass_scale"]["knee"] = 1.1  # the knee is a joint's small body, not a link mass
    with pytest.raises(SceneError, match=r"sim.yaml `mass_scale.knee`: the robot has no link"):
        scene_xml(ROBOT, params)


@pytest.mark.parametrize("changes", [{}, {"cushion.stiffness_n_per_m": 0, "cushion.depth_m": 0},
                                     {"seat.thigh_rest_m": [0.0, 0.2]},
                                     {"seat.skin_s": 0, "seat.sole_s": 0}])
def test_an_unusual_seat_is_not_refused(changes):
    """The edges of what makes sense build a scene: no cushion at all, thigh rests from the
    hip to the seat's front edge, rigid skin."""
    model = mujoco.MjModel.from_xml_string(scene_xml(ROBOT, scene(changes)))
    assert model.nsensor == 16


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
    # leaned well back, feet off (from about -17 deg: the thighs rest on the seat too)
    assert taught["value"] <= 0.5 and -40 <= taught["u"] < -12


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
