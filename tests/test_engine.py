"""The engine's semantics (docs/language.md, a tick) against a scripted backend."""

from __future__ import annotations

import math

import pytest

from helpers import check_files
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.protocols import Pose, Snapshot
from seatedwalk_dsl.runtime.engine import Engine, EStop
from seatedwalk_dsl.runtime.program import plan as make_plan
from seatedwalk_dsl.runtime.session import Session

SENSORS = ("F_lfoot", "F_rfoot", "F_lhip", "F_rhip")


class Scripted:
    """A backend whose sensors are a function of (tick, commanded joints)."""

    name = "scripted"

    def __init__(self, robot, clock, sensors=None):
        self.robot = robot
        self.clock = clock
        self.fn = sensors or (lambda tick, cmd: [10.0, 10.0, 2.0, 2.0])
        self.cmd = [j.default for j in robot.joints.values()]
        self.writes: list[list[float]] = []
        self.reads = 0
        backend = self

        class S:
            names = SENSORS

            def read(self):
                backend.reads += 1
                values = backend.fn(backend.reads - 1, dict(zip(robot.joints, backend.cmd)))
                if isinstance(values, Snapshot):
                    return values
                return Snapshot(clock.now(), list(values))

        class A:
            joints = tuple(robot.joints)

            def write(self, angles):
                backend.cmd = list(angles)
                backend.writes.append(list(angles))

        self.sensors, self.actuators = S(), A()

    def pose(self):
        return Pose(0.0, 0.0, 0.0)

    def commanded(self):
        return list(self.cmd)

    def close(self):
        pass


def setup(tmp_path, text, name=None, loops=1, sensors=None, balance=True, thresholds=None):
    files = {"m.sw": text}
    if thresholds:
        files["m.thresholds.yaml"] = thresholds
    program, found = check_files(tmp_path, files, "m.sw")
    assert program is not None, found
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    backend = Scripted(robot, clock, sensors)
    records = []
    target = name or next(iter({**program.sequences, **program.motions}))
    with Session(robot, backend, clock=clock, balance=balance) as session:
        session.attach(records.append)
        result = session.run(session.plan(program, target, loops))
    return result, backend, records, robot


KNEE = """\
motion m
    init K-p = 90 deg
    state extend: K-p := u step -10 deg until lK-p <= 60 deg
    state bend:   K-p := u step +10 deg until lK-p >= 90 deg
end
"""


def test_steps_transitions_and_loops(tmp_path):
    result, backend, records, _ = setup(tmp_path, KNEE, loops=2)
    assert result.faults == []
    states = [(r["state"], r["u"], r["joints"]["lK-p"]) for r in records]
    # the ramp to p_init is one tick (already there); then 90 -> 60 in three steps,
    # the transition tick does not step, the next state starts from the command
    assert states[:9] == [
        ("p_init", None, 90.0),
        ("extend", 90.0, 80.0), ("extend", 80.0, 70.0), ("extend", 70.0, 60.0),
        ("extend", 60.0, 60.0),  # condition holds: transition, no step
        ("bend", 60.0, 70.0), ("bend", 70.0, 80.0), ("bend", 80.0, 90.0),
        ("bend", 90.0, 90.0),  # loop 1 ends
    ]
    assert [r["loop"] for r in records[1:9]] == [1] * 8
    assert records[9]["loop"] == 2 and result.loops == 2
    assert [(t.state, t.tick) for t in result.transitions] == [
        ("extend", 4), ("bend", 8), ("extend", 12), ("bend", 16)]
    assert len(records) == result.ticks == len(backend.writes) == 17
    # a transition tick's record says which exit fired and where it led; no other tick's does
    assert [(r["tick"], r["exit"]) for r in records if "exit" in r][:2] == [
        (4, {"by": "until", "index": 0, "to": "bend", "dwell": 1}),
        (8, {"by": "until", "index": 0, "to": "loop", "dwell": 1})]
    assert [t.to for t in result.transitions] == ["bend", "loop"] * 2


def test_group_members_follow_u_mirrored(tmp_path):
    text = "motion m\n    state open: H-r := u step +5 deg until lH-r >= 10 deg\nend\n"
    _, _, records, _ = setup(tmp_path, text)
    last = records[-1]["joints"]
    assert (last["lH-r"], last["rH-r"]) == (10.0, -10.0)


def test_clamped_at_limit_then_fault(tmp_path):
    # the condition needs more force than the scripted feet ever give: u runs into the limit
    text = "motion m\n    state lean: T-p := u step +10 deg until F_foot >= 100 N within 3 s\nend\n"
    result, backend, records, robot = setup(tmp_path, text)
    upper = robot.joints["T-p"].upper
    assert max(r["joints"]["T-p"] for r in records) == upper
    (fault,) = result.faults
    assert fault.startswith("limit reached before condition: state `lean`")
    assert backend.writes[-1] == backend.writes[-2]  # safe stop holds the posture
    assert records[-1]["state"] == "lean"


def test_state_timeout(tmp_path):
    text = ("motion m\n"
            "    state lean: T-p := u step +0.1 deg until F_foot >= 100 N within 2 s\nend\n")
    result, _, records, _ = setup(tmp_path, text)
    (fault,) = result.faults
    assert fault.startswith("state timeout: state `lean`")
    assert sum(r["state"] == "lean" for r in records) == 11  # 2 s at 5 Hz, then the fault tick


def test_robot_timeout_applies_without_within(tmp_path):
    text = "motion m\n    state lean: T-p := u step +0.01 deg until F_foot >= 100 N\nend\n"
    result, _, _, robot = setup(tmp_path, text)
    assert result.faults and result.duration_s == pytest.approx(robot.safety.state_timeout_s + 0.4,
                                                                abs=0.3)


def test_ramp_to_p_init_at_safe_speed(tmp_path):
    text = KNEE.replace("init K-p = 90 deg", "init K-p = 60 deg, T-p = 10 deg")
    _, _, records, robot = setup(tmp_path, text)
    ramp = [r for r in records if r["state"] == "p_init"]
    step = robot.safety.safe_joint_speed / 5.0
    assert len(ramp) == math.ceil(30 / step)
    knees = [90.0] + [r["joints"]["lK-p"] for r in ramp]
    assert all(abs(a - b) <= step + 1e-9 for a, b in zip(knees, knees[1:]))
    assert ramp[-1]["joints"]["lK-p"] == 60.0 and ramp[-1]["joints"]["T-p"] == 10.0


def test_balancer_equations(tmp_path):
    """d = F_lhip - F_rhip, D += d, T-r = p*d + i*D, clamped; D held while clamped."""
    text = ("motion m\n    balance buttock p 5.0 i 3\n"
            "    state s: K-p := u step -1 deg until lK-p <= 80 deg\nend\n")
    diffs = [0.5, 0.5, 1.0, 4.0, 4.0, -1.0] + [0.0] * 20
    result, _, records, _ = setup(tmp_path, text, sensors=lambda t, cmd: [10, 10, 2 + diffs[t] / 2,
                                                                             2 - diffs[t] / 2])
    got = [(r["balancer"]["d"], r["balancer"]["D"], r["balancer"]["out"]) for r in records]
    expected, D = [], 0.0
    for d in diffs[:len(got)]:
        out = 5.0 * d + 3.0 * (D + d)
        if out > 30:
            out = 30.0  # T-r upper limit: the integral is held
        else:
            D += d
        expected.append((d, D, out))
    assert [x for row in got for x in row] == pytest.approx([x for row in expected for x in row])
    assert [r["joints"]["T-r"] for r in records] == pytest.approx([e[2] for e in expected])
    assert (got[3], got[4]) == ((4.0, 2.0, 30.0), (4.0, 2.0, 30.0))  # clamped, D held


def test_no_balance_leaves_t_r_alone(tmp_path):
    text = ("motion m\n    balance buttock p 5.0 i 0.3\n"
            "    state s: K-p := u step -1 deg until lK-p <= 85 deg\nend\n")
    _, _, records, _ = setup(tmp_path, text, balance=False,
                             sensors=lambda t, cmd: [10, 10, 3.0, 1.0])
    assert {r["joints"]["T-r"] for r in records} == {0.0} and records[-1]["balancer"] is None


def test_sequences_with_repeats_and_nesting(tmp_path):
    text = (KNEE + KNEE.replace("motion m", "motion n") +
            "sequence inner\n    n x2\nend\nsequence outer\n    m x1\n    inner x2\n    m\nend\n")
    result, _, records, _ = setup(tmp_path, text, name="outer")
    runs = [(lp.motion, lp.loop) for lp in result.per_loop]
    assert runs == [("m", 1), ("n", 1), ("n", 2), ("n", 1), ("n", 2), ("m", 1)]
    assert result.faults == []
    assert sorted({r["item"] for r in records}) == [0, 1, 2, 3]


@pytest.mark.parametrize("kind, sensors, message", [
    ("stale", lambda t, cmd: Snapshot(-10.0, [10, 10, 2, 2]), "stale sensor data"),
    ("nan", lambda t, cmd: [10, math.nan if t == 3 else 10, 2, 2], "not finite: F_rfoot"),
    ("inf", lambda t, cmd: [math.inf if t == 3 else 10, 10, 2, 2], "not finite: F_lfoot"),
    ("board", lambda t, cmd: Snapshot(0.0, [10, 10, 2, 2], "FSR board: CRC errors") if t == 3
     else [10, 10, 2, 2], "FSR board: CRC errors"),
])
def test_sensor_faults_stop_safely(tmp_path, kind, sensors, message):
    result, backend, records, _ = setup(tmp_path, KNEE, sensors=sensors, loops=3)
    (fault,) = result.faults
    assert message in fault
    assert len(backend.writes) == 1 or backend.writes[-1] == backend.writes[-2]  # hold
    assert records[-1]["fault"] == fault  # the fault tick is logged too
    assert len(records) == result.ticks + 1  # every tick, and the one that found the fault


def test_estop_is_a_safe_stop(tmp_path):
    def sensors(t, cmd):
        if t == 5:
            raise EStop("operator")
        return [10, 10, 2, 2]

    result, backend, records, _ = setup(tmp_path, KNEE, sensors=sensors, loops=3)
    assert result.faults == ["e-stop: operator"] and result.interrupted
    assert backend.writes[-1] == backend.writes[-2]


def test_sensor_read_error_is_a_fault(tmp_path):
    def sensors(t, cmd):
        if t == 4:
            raise OSError("[Errno 5] Input/output error: /dev/ttyACM0")
        return [10, 10, 2, 2]

    result, backend, records, _ = setup(tmp_path, KNEE, sensors=sensors, loops=3)
    (fault,) = result.faults
    assert fault.startswith("sensor read failed: [Errno 5]")
    assert records[-1]["fault"] == fault and backend.writes[-1] == backend.writes[-2]


def test_actuator_write_error_is_a_fault(tmp_path):
    program, _ = check_files(tmp_path, {"m.sw": KNEE}, "m.sw")
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    backend = Scripted(robot, clock)
    calls = []

    def failing(angles):
        calls.append(list(angles))
        if len(calls) == 4:
            raise OSError("muscle board: write timeout")

    backend.actuators.write = failing
    records = []
    engine = Engine(robot, backend, clock)
    engine.attach(records.append)
    result = engine.run(make_plan(program, "m", SENSORS, 2))
    assert result.faults == ["actuator write failed: muscle board: write timeout"]
    assert len(calls) == 5 and calls[-1] == calls[-2]  # one more try to hold the posture
    assert records[-1]["fault"] == result.faults[0]


def test_a_write_that_fails_on_a_transition_tick_is_logged_under_the_state_it_ran(tmp_path):
    program, _ = check_files(tmp_path, {"m.sw": KNEE}, "m.sw")
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    backend = Scripted(robot, clock)
    calls = []

    def failing(angles):
        calls.append(list(angles))
        if len(calls) == 5:  # the p_init tick, three steps, then the transition tick
            raise OSError("muscle board: write timeout")

    backend.actuators.write = failing
    records = []
    engine = Engine(robot, backend, clock)
    engine.attach(records.append)
    result = engine.run(make_plan(program, "m", SENSORS, 2))
    assert result.faults == ["actuator write failed: muscle board: write timeout"]
    assert [(t.state, t.tick) for t in result.transitions] == [("extend", 4)]
    last = records[-1]
    assert (last["state"], last["loop"], last["u"], last["C"], last["fault"]) == (
        "extend", 1, 60.0, 60.0, result.faults[0])


def test_a_loops_result_is_read_before_its_last_ticks_write(tmp_path):
    """The chair moves when the joints are written (the mock, the simulator): a loop's
    pose is read on its last tick before that tick's write."""
    program, _ = check_files(tmp_path, {"m.sw": KNEE}, "m.sw")
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    backend = Scripted(robot, clock)
    backend.pose = lambda: Pose(float(len(backend.writes)), 0.0, 0.0)  # moves with each write
    result = Engine(robot, backend, clock).run(make_plan(program, "m", SENSORS, 2))
    assert result.faults == []
    # the p_init tick writes once; each loop is 8 ticks, its last write after its pose
    assert [(lp.dx, lp.ticks) for lp in result.per_loop] == [(7.0, 8), (8.0, 8)]
    assert result.final_pose.x == 17.0


def test_mock_noise_is_seeded(tmp_path):
    from seatedwalk_dsl.runtime.backends.mock import MockRobot

    program, _ = check_files(tmp_path, {"m.sw": KNEE}, "m.sw")
    robot = next(iter(program.robots.values()))
    a, b, c = (MockRobot(robot, SimulatedClock(), seed=seed) for seed in (7, 7, 8))
    quiet = MockRobot(robot, SimulatedClock())
    assert a.values() == b.values() != c.values()
    assert quiet.values() == MockRobot(robot, SimulatedClock()).values()
    assert abs(a.values()[0] - quiet.values()[0]) < 3  # noise of a fraction of a newton


def test_hold_that_cannot_be_written_is_reported_too(tmp_path):
    program, _ = check_files(tmp_path, {"m.sw": KNEE}, "m.sw")
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    backend = Scripted(robot, clock)

    def unplugged(angles):
        raise OSError("port vanished")

    backend.actuators.write = unplugged
    result = Engine(robot, backend, clock).run(make_plan(program, "m", SENSORS, 1))
    assert result.faults == ["actuator write failed: port vanished",
                             "could not write the hold posture: port vanished"]


@pytest.mark.parametrize("path", ["fast", "general"])
def test_the_ticks_fast_path_is_the_reference_steps(path):
    """`states` inlines the sensor value and the balancer for speed, on the fast path and
    the general one: over three mock loops of move_forward (balancer on), every tick's `s`
    and balancer output are exactly what the reference steps `sensor_value` and
    `balance_step` give for that tick's inputs."""
    from helpers import MOTIONS
    from seatedwalk_dsl.loader import Loader
    from seatedwalk_dsl.runtime.backends.mock import MockRobot

    program, _ = Loader().program(MOTIONS / "move_forward.sw")
    robot = program.robots["musashi_olegs"]
    clock = SimulatedClock()
    mock = MockRobot(robot, clock)
    engine = Engine(robot, mock, clock)
    records: list[dict] = []
    engine.attach(records.append)
    plan = make_plan(program, "move_forward", mock.sensors.names, 3)
    for state in plan.items[0][0].states:
        state.fast = path == "fast"
    assert engine.run(plan).loops == 3
    motion = plan.items[0][0]
    states = {s.name: s for s in motion.states}
    reference = Engine(robot, mock, clock)
    checked = 0
    for before, tick in zip(records, records[1:]):
        values = [tick["sensors"][n] for n in mock.sensors.names]
        cmd = [before["joints"][j] for j in robot.joints]  # the command the tick started from
        if tick["state"] in states:
            assert tick["s"] == reference.sensor_value(states[tick["state"]], values, cmd)
        reference.integral = before["balancer"]["D"]
        d, out = reference.balance_step(motion, values, list(cmd))
        assert (d, out, reference.integral) == (tick["balancer"]["d"], tick["balancer"]["out"],
                                                tick["balancer"]["D"])
        checked += 1
    assert checked == len(records) - 1 > 200


def test_listeners_hear_every_tick_in_order_and_a_failing_one_is_a_safe_stop(tmp_path):
    heard = []
    program, _ = check_files(tmp_path, {"m.sw": KNEE}, "m.sw")
    robot = next(iter(program.robots.values()))
    clock = SimulatedClock()
    engine = Engine(robot, Scripted(robot, clock), clock)
    engine.attach(lambda r: heard.append(("first", r["tick"])))
    engine.attach(lambda r: heard.append(("second", r["tick"])))
    assert engine.run(make_plan(program, "m", SENSORS, 1)).faults == []
    assert heard[:4] == [("first", 0), ("second", 0), ("first", 1), ("second", 1)]

    def broken(record):
        if record["tick"] == 3:
            raise RuntimeError("panel gone")

    clock = SimulatedClock()
    engine = Engine(robot, Scripted(robot, clock), clock)
    engine.attach(broken)
    assert engine.run(make_plan(program, "m", SENSORS, 1)).faults == \
        ["telemetry failed: panel gone"]
