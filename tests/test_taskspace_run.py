"""Task space running: point targets solved by IK each tick, on the mock, in the simulator
and on (emulated) hardware; teaching a point; motions/examples/forward_taskspace.sw.

- A point target moves its point by its step a tick along its axis, holding its other
  axes where they were when the state began, its joints no faster than their speeds.
- A target IK cannot reach is a safe stop, "IK: out of reach" naming the point, the axis
  and the value, on every backend; with `at limit -> T` the state leaves by it instead.
- In the simulator a commanded foot point and the physical foot agree within 1 cm while
  the foot is in the air.
- Teaching: the slider of a point moves in metres, bounded by what the chain reaches; a
  slider asking for more leaves the robot where it is (no fault).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import MOTIONS, REPO, check_files, sw
from seatedwalk_dsl import kinematics
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.backends.mock import MockRobot
from seatedwalk_dsl.runtime.clock import MonotonicClock, SimulatedClock
from seatedwalk_dsl.runtime.engine import Engine
from seatedwalk_dsl.runtime.program import compile_motion
from seatedwalk_dsl.runtime.session import Session
from seatedwalk_dsl.runtime.teaching.teacher import Teacher
from seatedwalk_dsl.runtime.teaching.view import view_for

ROBOT = builtin("musashi_olegs")
MODEL = kinematics.model(ROBOT)
EXAMPLE = MOTIONS / "examples" / "forward_taskspace.sw"

REACH = """\
motion reach
    rate 5 Hz
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    state lean_back: T-p := u step -2 deg until F_foot <= 0 N
    state reach: lfoot.x := u step +2 cm until lfoot.x >= {goal}
end
"""

# lint accepts 0.72 m (IK reaches 0.75 m from init, the sole at its seated height), but
# with the sole pressed 12 cm lower first it reaches only 0.64 m
OUT = """\
motion reach
    rate 5 Hz
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    state press: lfoot.z := u step -1 cm until lfoot.z <= -0.57 m
    state reach: lfoot.x := u step +2 cm until lfoot.x >= 0.72 m{more}
end
"""


def _run(program, name, backend="mock", loops=1, **options):
    ticks: list[dict] = []
    with Session(ROBOT, backend, **options) as session:
        session.attach(ticks.append)
        result = session.run(session.plan(program, name, loops=loops))
    return result, ticks


def _sole(record, point="lfoot"):
    return MODEL.position(point, MODEL.vector(record["joints"]))


def test_a_point_moves_by_its_step_and_holds_its_other_axes(tmp_path):
    program, diagnostics = check_files(tmp_path, {"m.sw": REACH.format(goal="0.6 m")})
    assert diagnostics == []
    result, ticks = _run(program, "reach")
    assert result.faults == [] and result.loops == 1
    reach = [t for t in ticks if t["state"] == "reach"]
    start = _sole(reach[0])
    xs = [_sole(t)[0] for t in reach[:-1]]  # the last tick takes the exit: no step
    assert np.diff(xs) == pytest.approx(0.02, abs=1e-4)  # 2 cm a tick, straight forward
    for t in reach:  # the sole's height and side held, the other leg untouched
        assert abs(_sole(t)[2] - start[2]) < 1e-4 and abs(_sole(t)[1] - start[1]) < 1e-9
        assert (t["joints"]["rH-p"], t["joints"]["rK-p"]) == (-90.0, 90.0)
    assert reach[-1]["s"] >= 0.6 and reach[-1]["exit"]["to"] == "loop"
    speed = [abs(b["joints"][j] - a["joints"][j]) * 5 for a, b in zip(reach, reach[1:])
             for j in ("lH-p", "lK-p")]
    assert max(speed) <= 40 + 1e-9  # within the joints' max_speed


def test_out_of_reach_is_a_safe_stop_naming_the_point(tmp_path):
    """The engine stops the robot where IK gave up, holding it, and logs the tick."""
    program, diagnostics = check_files(tmp_path, {"m.sw": OUT.format(more="")})
    assert diagnostics == []
    result, ticks = _run(program, "reach")
    (fault,) = result.faults
    assert fault.startswith("IK: out of reach: lfoot.x = 0.6") and "state `reach`" in fault
    last = ticks[-1]
    assert last["fault"] == fault
    held = [t for t in ticks if t["state"] == "reach"][-2]
    assert 0.6 < _sole(last)[0] < 0.72 and last["joints"] == held["joints"]


def test_out_of_reach_with_at_limit_leaves_by_it(tmp_path):
    program, _ = check_files(tmp_path, {"m.sw": OUT.format(more=" at limit -> stop")})
    result, _ = _run(program, "reach")
    assert result.faults == [] and result.transitions[-1].by == "at limit"


def test_out_of_reach_holds_what_was_last_written_with_a_joint_target_beside(tmp_path):
    """A joint target stepped ahead of the point on the failing tick is put back too: the
    hold writes the posture of the last tick that moved, never a step more."""
    text = OUT.format(more="").replace("lfoot.x := u step +2 cm", "T-p := u step -1 deg, "
                                       "lfoot.x := u step +2 cm")
    program, diagnostics = check_files(tmp_path, {"m.sw": text})
    assert [d.code for d in diagnostics] == []
    result, ticks = _run(program, "reach", balance=False)
    assert result.faults[0].startswith("IK: out of reach: lfoot.x")
    moved, fault = [t for t in ticks if t["state"] == "reach"][-2:]
    assert fault["joints"] == moved["joints"]


def test_a_point_near_the_end_of_its_reach_gets_there_in_part_steps(tmp_path):
    """5 cm steps towards 0.74 m, which IK reaches (0.75 m from init) but not by a whole
    step from 0.72 m: the last step goes as far as the chain does, as a joint stops at its
    limit."""
    text = REACH.format(goal="0.74 m").replace("step +2 cm", "step +5 cm")
    program, _ = check_files(tmp_path, {"m.sw": text})
    result, ticks = _run(program, "reach")
    assert result.faults == [] and ticks[-1]["s"] >= 0.74


def test_a_point_pulled_from_a_straight_knee(tmp_path):
    """Near a straight leg the first linear guess of IK points nowhere: the solver starts
    again nearer the middle of the joints' ranges, and the pull goes on."""
    text = ("motion m\n    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg\n"
            "    state ext: lK-p := u step -5 deg until lK-p <= 5 deg\n"
            "    state pull: lfoot.x := u step -1 cm until lfoot.x <= 0.85 m\nend\n")
    program, _ = check_files(tmp_path, {"m.sw": text})
    result, ticks = _run(program, "m")
    assert result.faults == [] and ticks[-1]["s"] <= 0.85


@pytest.mark.sim
def test_out_of_reach_in_the_simulator(tmp_path):
    """In physics the foot reaches in the air, the balancer on: one sole pressed into the
    floor (OUT's `press`) tips the robot off the seat's foam, a fall (another safe stop)."""
    pytest.importorskip("mujoco")
    air = OUT.format(more="").replace(
        "state press: lfoot.z := u step -1 cm until lfoot.z <= -0.57 m",
        "state lift: lfoot.z := u step +1 cm until lfoot.z >= -0.50 m").replace(
        "lfoot.x >= 0.72 m", "lfoot.x >= 0.80 m").replace(
        "    rate 5 Hz\n", "    rate 5 Hz\n    balance buttock p 5.0 i 0.3\n")
    program, _ = check_files(tmp_path, {"m.sw": air})
    result, ticks = _run(program, "reach", "sim")
    assert result.faults[0].startswith("IK: out of reach: lfoot.x = 0.7"), result.faults
    assert ticks[-1]["joints"] == ticks[-2]["joints"]  # the posture last written, held


@pytest.mark.slow
def test_out_of_reach_on_emulated_hardware(tmp_path):
    from seatedwalk_dsl.runtime.backends.emulated import EmulatedRobot

    (tmp_path / "m.sw").write_text(OUT.format(more=""))
    robot = EmulatedRobot(ROBOT, tmp_path / "ports", MonotonicClock()).start()
    try:
        robot.write_config(tmp_path / "hw.yaml")
        status, out, err = sw("run", str(tmp_path / "m.sw"), "--robot", "hardware",
                              "--config", str(tmp_path / "hw.yaml"), "--rate", "12", "--json",
                              "--log", str(tmp_path / "r.jsonl"))
    finally:
        robot.stop()
    assert status == 1, err
    (fault,) = json.loads(out)["faults"]
    assert fault.startswith("IK: out of reach: lfoot.x = 0.6")


# -- the simulator: where the foot is -------------------------------------------------

def _physical(backend, point):
    """The point's site in the pelvis's frame, as the kinematic model's seat frame has it
    (the pelvis resting on the seat)."""
    model, data = backend.model, backend.data
    pelvis = model.body("pelvis").id
    rotation = data.xmat[pelvis].reshape(3, 3)
    local = rotation.T @ (data.site(f"point_{point}").xpos - data.xpos[pelvis])
    return local + np.array([0.0, 0.0, kinematics.PELVIS_Z])


@pytest.mark.sim
def test_in_the_simulator_a_foot_in_the_air_is_where_it_was_commanded():
    """forward_taskspace, 3 loops: each tick's snapshot shows the physics the last command
    brought about, so a foot off the floor is compared with the point the previous tick
    commanded."""
    pytest.importorskip("mujoco")
    program, _ = Loader().program(EXAMPLE, MOTIONS / "examples" / "sim")
    worst, airborne = {"lfoot": 0.0, "rfoot": 0.0}, 0
    with Session(ROBOT, "sim") as session:
        last: dict = {}

        def compare(record):
            nonlocal airborne
            for point, sensor in (("lfoot", "F_lfoot"), ("rfoot", "F_rfoot")):
                if point in last and record["sensors"][sensor] == 0.0:
                    error = np.abs(_physical(session.backend, point) - last[point]).max()
                    worst[point] = max(worst[point], error)
                    airborne += 1
            last.update({p: _sole(record, p) for p in ("lfoot", "rfoot")})

        session.attach(compare)
        result = session.run(session.plan(program, "forward_taskspace", loops=3))
    assert result.faults == [] and airborne > 100
    assert max(worst.values()) < 0.01, worst


# -- teaching --------------------------------------------------------------------------

def _teach(tmp_path, rate: str):
    """`REACH` taught by a script driving `reach` at `rate`: (status, stderr, thresholds)."""
    (tmp_path / "m.sw").write_text(REACH.format(goal="C"))
    (tmp_path / "t.yaml").write_text(
        "states:\n  lean_back: {rate: -2 deg/s, until: F_foot <= 0 N}\n"
        f"  reach: {{rate: {rate}, until: lfoot.x >= 55 cm}}\n")
    out = tmp_path / "m.thresholds.yaml"
    status, _, err = sw("teach", str(tmp_path / "m.sw"), "--panel", "script", "--script",
                        str(tmp_path / "t.yaml"), "--out", str(out),
                        "--log", str(tmp_path / "t.jsonl"))
    return status, err, yaml.safe_load(out.read_text())["thresholds"] if status == 0 else None


def test_teaching_a_point_by_script(tmp_path):
    """The script drives `lfoot.x` in cm/s; the taught value is the sole's x, in m."""
    status, err, taught = _teach(tmp_path, "+5 cm/s")
    assert status == 0, err
    assert taught["reach"]["unit"] == "m" and 0.55 <= taught["reach"]["value"] < 0.57


def test_a_point_rate_in_degrees_is_refused(tmp_path):
    status, err, _ = _teach(tmp_path, "+5 deg/s")
    assert status == 2 and "`lfoot.x` is a point's coordinate: give it in m/s" in err
    assert not (tmp_path / "m.thresholds.yaml").exists()


def _teacher(tmp_path, text: str, operator):
    """A teacher of the one motion of `text` on the mock: (teacher, its engine)."""
    program, _ = check_files(tmp_path, {"m.sw": text}, "m.sw", with_thresholds=False)
    (motion,) = program.motions.values()
    clock = SimulatedClock()
    mock = MockRobot(ROBOT, clock)
    code = compile_motion(motion, ROBOT, mock.sensors.names, untaught_ok=True)
    engine = Engine(ROBOT, mock, clock)
    return Teacher(engine, code, operator, view_for(code, motion, {})), engine


def test_the_teaching_slider_stops_where_the_chain_does(tmp_path):
    """A point's slider is in metres, over what IK reaches from where its state began
    (here the sole pressed 12 cm down first: less than from init); asking for more goes
    as far as the chain does, and teaching goes on, no fault."""
    text = OUT.format(more="").replace("<= -0.57 m", "<= C").replace(">= 0.72 m", ">= C")
    seen = []

    class Operator:
        def poll(self, view):
            seen.append((view.index, view.phase, view.u, view.message, view.upper))
            if view.phase != "teaching":
                return []
            if view.index == 0:  # the sole down to -0.57 m, then next
                return [("next",)] if view.u <= -0.569 or len(seen) > 200 else [("u", -0.57)]
            return [("stop",)] if len(seen) > 300 else [("u", 5.0)]  # far beyond reach

    teacher, _ = _teacher(tmp_path, text, Operator())
    reach = teacher.view.states[1]
    assert reach["target_unit"] == "m" and reach["upper"] == pytest.approx(0.75, abs=0.006)
    result = teacher.teach()
    assert result.status == "stopped" and result.faults == []
    taught = [(u, upper) for index, phase, u, _, upper in seen
              if index == 1 and phase == "teaching"]
    upper = taught[0][1]
    assert upper == pytest.approx(0.64, abs=0.006)  # the pressed leg's reach, not init's
    assert max(u for u, _ in taught) == pytest.approx(upper, abs=0.006)  # and it got there
    assert not any(m.startswith("IK") for *_, m, _ in seen if m)


def test_teaching_a_point_with_a_joint_beside_keeps_the_joint_to_the_safe_speed(tmp_path):
    """`lfoot.x := u step +1 cm, T-p := u step -5 deg`: the slider moves the point at most
    its step a tick, and the joint, by its ratio, no faster than the safe joint speed."""
    text = ("motion m\n    rate 5 Hz\n    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg\n"
            "    state mix: lfoot.x := u step +1 cm, T-p := u step -5 deg "
            "until lfoot.x >= C\nend\n")
    records = []

    class Operator:
        def poll(self, view):
            if view.phase != "teaching":
                return []
            return [("stop",)] if len(records) > 60 else [("u", 0.6)]

    teacher, engine = _teacher(tmp_path, text, Operator())
    engine.attach(records.append)
    teacher.teach()
    tp = [r["joints"]["T-p"] for r in records if r["state"] == "mix"]
    steps = [abs(b - a) for a, b in zip(tp, tp[1:])]
    assert max(steps) <= ROBOT.safety.safe_joint_speed / 5 + 1e-9 and min(tp) < -5


def test_the_mock_takes_a_robot_whose_sole_point_sits_at_the_hip(tmp_path):
    """A description of its own may put `lfoot` anywhere: the mock's pressing model does
    not divide by the leg it does not have."""
    from importlib import resources

    text = resources.files("seatedwalk_dsl.robots").joinpath("musashi_olegs.yaml").read_text()
    for side in "lr":
        text = text.replace(f"{side}foot: {{link: {side}_foot, at: [0.04, 0, -0.055], chain: "
                            f"[{side}H-p, {side}K-p], axes: [x, z]}}",
                            f"{side}foot: {{link: {side}_thigh, chain: [{side}H-p], axes: [x]}}")
    (tmp_path / "r.yaml").write_text(text)
    program, _ = check_files(tmp_path, {"m.sw": 'motion m\n    robot "r.yaml"\n'
                                        "    init H-p = -90 deg\n"
                                        "    state down: H-p := u step +2 deg until H-p >= -80 deg"
                                        "\nend\n"})
    robot = next(iter(program.robots.values()))
    with Session(robot, "mock") as session:
        result = session.run(session.plan(program, "m"))
    assert result.faults == []


# -- the example -----------------------------------------------------------------------

def test_the_example_travels_on_the_mock():
    program, diagnostics = Loader().program(EXAMPLE)
    assert diagnostics == []
    result, _ = _run(program, "forward_taskspace", loops=5)
    assert result.faults == [] and min(loop.dx for loop in result.per_loop) > 0.25


@pytest.mark.sim
def test_the_example_goes_further_a_loop_than_the_papers_in_the_simulator():
    """The README's comparison: the soles reach straight forward and pull back along the
    floor at their height; the paper's knee swings them on an arc."""
    pytest.importorskip("mujoco")
    task, _ = Loader().program(EXAMPLE, MOTIONS / "examples" / "sim")
    joint, _ = Loader().program(MOTIONS / "move_forward.sw", MOTIONS / "sim")
    t, _ = _run(task, "forward_taskspace", "sim", loops=4)
    j, _ = _run(joint, "move_forward", "sim", loops=4)
    assert t.faults == j.faults == []
    assert min(loop.dx for loop in t.per_loop) > max(loop.dx for loop in j.per_loop)


def test_the_shipped_example_profiles_name_the_example():
    for folder in (MOTIONS / "examples", MOTIONS / "examples" / "sim"):
        data = yaml.safe_load((folder / "forward_taskspace.thresholds.yaml").read_text())
        assert data["motion"] == "forward_taskspace"
        assert data["thresholds"]["reach"]["unit"] == "m"
    assert (REPO / "motions" / "teach" / "examples" / "forward_taskspace.yaml").is_file()


# -- the engine's invariants with a point target ------------------------------------------

POINT_STATE = """\
motion m
    rate {rate} Hz
    init T-p = 0 deg, K-p = {knee} deg, H-p = {hip} deg, H-r = 0 deg
    state s: {point}.{axis} := u step {step} mm until {point}.{axis} {op} {goal} m within 3 s
end
"""


@settings(max_examples=40, deadline=None)
@given(point=st.sampled_from(["lfoot", "rfoot"]), axis=st.sampled_from(["x", "z"]),
       step=st.integers(-80, 80).filter(lambda s: s != 0), rate=st.sampled_from([5, 10, 20]),
       knee=st.sampled_from([30, 60, 90, 120]), hip=st.sampled_from([-110, -90, -70]),
       goal=st.floats(-1.0, 1.0))
def test_a_point_target_keeps_every_joint_within_its_limits_and_speed(
        tmp_path_factory, point, axis, step, rate, knee, hip, goal):
    """Whatever the step, the start and the goal: every commanded angle within its joint's
    limits, the chain's joints no faster than their speed, the point's other axis held
    while it moves, and a run that ends in a fault holds the posture it last wrote."""
    text = POINT_STATE.format(rate=rate, knee=knee, hip=hip, point=point, axis=axis,
                              step=f"{step:+d}", op=">=" if step > 0 else "<=",
                              goal=f"{goal:.3f}")
    program, _ = check_files(tmp_path_factory.mktemp("p"), {"m.sw": text})
    if program is None:  # the checker refused it (SW302, SW304 in the first state)
        return
    result, ticks = _run(program, "m")
    moving = [t for t in ticks if t["state"] == "s"]
    for t in ticks:
        for name, value in t["joints"].items():
            joint = ROBOT.joints[name]
            assert joint.lower - 1e-9 <= value <= joint.upper + 1e-9, (name, value)
    chain = MODEL.points[point].chain
    for a, b in zip(moving, moving[1:]):
        for name in chain:
            assert abs(b["joints"][name] - a["joints"][name]) <= \
                ROBOT.joints[name].max_speed / rate + 1e-9
    held = "z" if axis == "x" else "x"
    k = "xyz".index(held)
    if moving:
        start = _sole(moving[0], point)[k]
        assert all(abs(_sole(t, point)[k] - start) < 1e-3 for t in moving if not t["fault"])
    if result.faults and len(moving) > 1:
        assert moving[-1]["joints"] == moving[-2]["joints"]  # the hold: nothing moved
