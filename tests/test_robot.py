"""The robot description: the built-in musashi_olegs and users' own files."""

from __future__ import annotations

import math

import pytest

from helpers import MOTION, codes
from seatedwalk_dsl.robot import RobotError, builtin, parse_robot

PAPER_JOINTS = "T-r T-p T-y lH-r lH-p lH-y lK-p lK-y rH-r rH-p rH-y rK-p rK-y".split()


@pytest.fixture(scope="module")
def robot():
    return builtin("musashi_olegs")


def test_joints_are_the_papers(robot):
    assert list(robot.joints) == PAPER_JOINTS
    for joint in robot.joints.values():
        assert joint.lower <= joint.default <= joint.upper
        assert joint.max_speed > 0


def test_groups(robot):
    assert robot.members("K-p") == (("lK-p", 1), ("rK-p", 1))
    assert robot.members("H-p") == (("lH-p", 1), ("rH-p", 1))
    assert robot.members("H-r") == (("lH-r", 1), ("rH-r", -1))  # mirrored


def test_sign_conventions_fit_the_papers_motions(robot):
    j = robot.joints
    assert j["lK-p"].default == 90 and j["lH-p"].default == -90  # seated
    # extending the knees to 46.8 deg and flexing back to 90 stays inside the limits
    assert j["lK-p"].lower < 46.8 and j["lK-p"].upper > 90
    # opening the legs: lH-r up to 30.4 deg, rH-r = -u down to -30.4 deg
    assert j["lH-r"].upper > 30.4 and j["rH-r"].lower < -30.4
    # the balancer's +-20 deg of torso roll fits T-r
    assert j["T-r"].lower <= -20 and j["T-r"].upper >= 20
    # leaning back (negative T-p) and raising a thigh (H-p below -90)
    assert j["T-p"].lower < -10 and j["lH-p"].lower < -100


def test_sensors_and_units(robot):
    units = {name: s.unit for name, s in robot.sensors.items()}
    assert units == {"F_lfoot": "N", "F_rfoot": "N", "F_lhip": "raw", "F_rhip": "raw"}
    assert robot.derived["F_foot"].sum == ("F_lfoot", "F_rfoot")
    assert all(s.channels == 4 for s in robot.sensors.values())
    assert robot.buttock.joint == "T-r"
    assert (robot.buttock.left, robot.buttock.right) == ("F_lhip", "F_rhip")


def test_fsr_normalisation(robot):
    """exp(A/100) divided by exp(1023/100): one FSR in (0, 1], a side's sum in (0, 4]."""
    assert robot.fsr.normalise(1023) == 1.0
    assert robot.fsr.normalise(0) == pytest.approx(math.exp(0) / math.exp(10.23))
    assert robot.fsr.normalise(500) == pytest.approx(math.exp(5.0) / math.exp(10.23))
    assert 4 * robot.fsr.normalise(1023) == robot.sensors["F_lhip"].range[1]


def test_safety_defaults(robot):
    assert robot.safety.state_timeout_s > 0 and robot.safety.stale_after_s > 0
    assert robot.safety.safe_joint_speed > 0


def test_every_joint_has_antagonist_muscles(robot):
    for joint in robot.joints:
        arms = [m.arms[joint] for m in robot.muscles if joint in m.arms]
        assert any(a > 0 for a in arms) and any(a < 0 for a in arms), joint


@pytest.mark.parametrize("text, fragment", [
    ("name: x\njoints: {}\nsafety: {state_timeout_s: 1, stale_after_s: 1, safe_joint_speed: 1}\n",
     "joints"),
    ("name: x\njoints:\n  a: {lower: 5, upper: 1, max_speed: 1, default: 2}\n"
     "safety: {state_timeout_s: 1, stale_after_s: 1, safe_joint_speed: 1}\n",
     "lower (5.0) must be below"),
    ("name: x\njoints:\n  a: {lower: 0, upper: 1, max_speed: 1, default: 0}\ngroups: {g: [b]}\n"
     "safety: {state_timeout_s: 1, stale_after_s: 1, safe_joint_speed: 1}\n", "unknown joint `b`"),
    ("- a list\n", "a YAML mapping"),
    ("name: [x\n", "not valid YAML"),
])
def test_invalid_descriptions(text, fragment):
    with pytest.raises(RobotError) as err:
        parse_robot(text, "r.yaml")
    assert fragment in err.value.message


def test_motion_on_a_users_robot(check):
    robot = builtin("musashi_olegs").model_dump_json()
    import json
    import yaml

    data = json.loads(robot)
    data["name"] = "my_robot"
    data["joints"]["lK-p"]["lower"] = 60  # a stiffer knee
    program, found = check(MOTION.replace("robot musashi_olegs", 'robot "robots/mine.yaml"'),
                           {"robots/mine.yaml": yaml.safe_dump(data)})
    assert "SW302" in codes(found)  # lK-p <= 51.3 deg is now out of reach


def test_broken_user_robot_is_a_diagnostic(check):
    _, found = check(MOTION.replace("robot musashi_olegs", 'robot "r.yaml"'),
                     {"r.yaml": "name: [oops\n"})
    (d,) = found
    assert d.code == "SW104" and "r.yaml:2:1" in d.message
    _, found = check(MOTION.replace("robot musashi_olegs", 'robot "missing.yaml"'))
    assert codes(found) == ["SW104"] and "cannot read" in found[0].message
