"""The kinematic model (`seatedwalk_dsl/kinematics.py`): it is the simulator's scene (the
same link origins, named points and centre of mass as MuJoCo on random postures), its
Jacobians are the derivatives of its positions, its IK solver keeps the promises a motion
relies on, and a robot description with a bad named point is refused saying what is wrong.

The MuJoCo tests are marked `sim` (and skip without MuJoCo); the rest need nothing.
"""

from __future__ import annotations

import copy
import json
import math
import os
from importlib import resources

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings, strategies as st

from seatedwalk_dsl import kinematics as kin
from seatedwalk_dsl.robot import RobotError, builtin, parse_robot

ROBOT = builtin("musashi_olegs")
MODEL = kin.model(ROBOT)
JOINTS = list(ROBOT.joints.values())
# every target a motion can write: POINT.AXIS for each axis its chain controls
TARGETS = [(name, axis) for name, point in MODEL.points.items() for axis in point.axes]

# As tests/test_properties.py: the same examples every run in CI, new ones locally.
SETTINGS = settings(max_examples=int(os.environ.get("SW_EXAMPLES", "150")), deadline=None,
                    derandomize=bool(os.environ.get("CI")),
                    suppress_health_check=[HealthCheck.too_slow])


def random_posture(rng) -> list[float]:
    return [float(rng.uniform(j.lower, j.upper)) for j in JOINTS]


# -- the model is the scene ---------------------------------------------------------------

@pytest.fixture(scope="module")
def mujoco():
    from seatedwalk_dsl.runtime.backends.frames import use_offscreen_gl

    use_offscreen_gl()  # as the sim backend does, before MuJoCo is imported
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def scene(mujoco):
    from seatedwalk_dsl.runtime.backends.scene import load_params, scene_xml

    params = {**load_params(), "payload": None}  # the model carries no bag
    model = mujoco.MjModel.from_xml_string(scene_xml(ROBOT, params))
    return model, mujoco.MjData(model)


def place(mujoco, scene, q, rng):
    """Put the scene at posture `q` (description angles), the chair somewhere on the floor
    and the seat swivelled; the pelvis's passive joints at zero, as the model has them.
    Returns a function from a MuJoCo world point to the seat's frame."""
    model, data = scene
    data.qpos[:] = model.qpos0
    free = model.joint("chair_free").qposadr[0]
    yaw = rng.uniform(-math.pi, math.pi)
    data.qpos[free:free + 2] = rng.uniform(-2, 2, 2)
    data.qpos[free + 3:free + 7] = (math.cos(yaw / 2), 0, 0, math.sin(yaw / 2))
    data.qpos[model.joint("swivel").qposadr[0]] = rng.uniform(-math.pi, math.pi)
    for name, angle in zip(MODEL.joints, q):
        zero = ROBOT.body.zero.get(name, 0.0)
        data.qpos[model.joint(name).qposadr[0]] = (angle - zero) * MODEL.unit
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)  # subtree_com
    seat = model.body("seat").id
    rotation, origin = data.xmat[seat].reshape(3, 3), data.xpos[seat].copy()
    return lambda point: rotation.T @ (np.asarray(point) - origin), rotation


@pytest.mark.sim
def test_scene_has_the_models_bodies_masses_and_point_sites(scene):
    model, _ = scene
    for link in MODEL.links:
        body = model.body(link.name)
        parent = model.body_parentid[body.id]
        assert model.body(parent).name == (MODEL.links[link.parent].name if link.parent >= 0
                                           else "seat"), link.name
        assert tuple(model.body_pos[body.id]) == link.pos, link.name
        assert model.body_mass[body.id] == pytest.approx(sum(w for _, w in link.masses),
                                                         abs=1e-12), link.name
        joints = [model.joint(j).name for j in range(model.njnt)
                  if model.jnt_bodyid[j] == body.id]
        assert joints == ([link.joint] if link.joint else
                          ["pelvis_z", "pelvis_pitch", "pelvis_roll"] if link.parent < 0 else [])
    robot_bodies = [b for b in range(model.nbody) if model.body(b).name in MODEL.lindex]
    assert len(robot_bodies) == len(MODEL.links)
    assert sum(model.body_mass[b] for b in robot_bodies) == pytest.approx(MODEL.mass, abs=1e-12)
    for name, point in MODEL.points.items():
        if point.link == "com":
            assert f"point_{name}" not in [model.site(s).name for s in range(model.nsite)]
            continue
        site = model.site(f"point_{name}")
        assert model.body(model.site_bodyid[site.id]).name == point.link
        assert tuple(model.site_pos[site.id]) == point.at


@pytest.mark.sim
def test_model_agrees_with_mujoco_on_1000_random_postures(mujoco, scene):
    """Every link's origin and axes, every named point and the centre of mass, in the seat's
    frame, within 1 mm (they agree to about 1e-15 m: the same tree, the same numbers)."""
    model, data = scene
    rng = np.random.default_rng(20261215)
    pelvis = model.body("pelvis").id
    bodies = [model.body(link.name).id for link in MODEL.links]
    worst = {"link origin": 0.0, "link axes": 0.0, "point": 0.0, "com": 0.0}
    for _ in range(1000):
        q = random_posture(rng)
        local, seat = place(mujoco, scene, q, rng)
        frames = MODEL.frames(q)
        for (columns, origin), body in zip(frames, bodies):
            worst["link origin"] = max(worst["link origin"], float(np.abs(
                np.array(origin) - local(data.xpos[body])).max()))
            axes = seat.T @ data.xmat[body].reshape(3, 3)  # its columns: the body's axes
            worst["link axes"] = max(worst["link axes"],
                                     float(np.abs(np.array(columns).T - axes).max()))
        for name, point in MODEL.points.items():
            mine = MODEL.position(name, q)
            if point.link == "com":
                theirs = local(data.subtree_com[pelvis])
                worst["com"] = max(worst["com"], float(np.abs(mine - theirs).max()))
            else:
                theirs = local(data.site_xpos[model.site(f"point_{name}").id])
                worst["point"] = max(worst["point"], float(np.abs(mine - theirs).max()))
    assert all(error < 1e-3 for error in worst.values()), worst  # metres (axes: unitless)
    assert all(error < 1e-9 for error in worst.values()), worst  # in fact: rounding only


@pytest.mark.sim
def test_seated_points_are_where_the_robot_sits(mujoco, scene):
    """At the seated posture the soles are under the knees and the torso's top above the
    seat: the points mean what their names say, in the scene too."""
    q = [j.default for j in JOINTS]
    local, _ = place(mujoco, scene, q, np.random.default_rng(0))
    model, data = scene
    for foot, side in (("lfoot", 1), ("rfoot", -1)):
        x, y, z = local(data.site_xpos[model.site(f"point_{foot}").id])
        knee = local(data.xpos[model.body(f"{'l' if side > 0 else 'r'}_knee").id])
        assert x == pytest.approx(knee[0] + 0.04) and side * y > 0 and z < -0.4
    x, y, z = local(data.site_xpos[model.site("point_torso").id])
    assert (x, y) == pytest.approx((0, 0)) and z > 0.7


# -- Jacobians -----------------------------------------------------------------------------

def test_jacobian_is_the_derivative_of_position():
    """Per chain joint, metres per angle unit, against central differences of `position`."""
    rng = np.random.default_rng(7)
    h = 1e-3  # degrees
    for _ in range(200):
        q = random_posture(rng)
        for name, point in MODEL.points.items():
            jac = MODEL.jacobian(name, q)
            assert jac.shape == (3, len(point.chain))
            for k, joint in enumerate(point.chain):
                j = MODEL.jindex[joint]
                up, down = list(q), list(q)
                up[j] += h
                down[j] -= h
                numeric = (MODEL.position(name, up) - MODEL.position(name, down)) / (2 * h)
                assert np.abs(jac[:, k] - numeric).max() < 1e-9, (name, joint, q)


def test_jacobian_of_the_seated_foot_has_the_conventions_signs():
    """Seated, raising the thigh (H-p more negative) lifts the foot; extending the knee
    (K-p smaller) swings it forward, in the leg's plane."""
    q = [j.default for j in JOINTS]
    jac = MODEL.jacobian("lfoot", q)
    hip, knee = MODEL.points["lfoot"].chain.index("lH-p"), MODEL.points["lfoot"].chain.index(
        "lK-p")
    assert jac[2, hip] < 0  # dz/dH-p: H-p down (more negative) raises the foot
    assert jac[0, knee] < 0 and abs(jac[1, knee]) < 1e-12  # extending the knee: forward


# -- IK ------------------------------------------------------------------------------------

postures = st.tuples(*(st.floats(j.lower, j.upper, allow_nan=False) for j in JOINTS)).map(list)
targets = st.sampled_from(TARGETS)
moves = st.floats(-0.1, 0.1, allow_nan=False)  # metres from where the point is


def ask(solver, q, move):
    """A target `move` metres from the point's value at `q`, its other axes held: what a
    state's `POINT.AXIS := u step ...` asks of a tick."""
    start = solver.position(q)
    return solver.value(q) + move, solver.held(start)


def hexes(values) -> list[str]:
    return [float(v).hex() for v in values]


@SETTINGS
@given(postures, targets, moves, st.none() | st.floats(0.01, 20))
def test_solve_is_deterministic(q, target, move, max_step):
    """The same posture and target give the same posture back, bit for bit: from a fresh
    model, and from a solver that has solved something else before."""
    name, axis = target
    results = []
    for model in (kin.Model(ROBOT), kin.Model(ROBOT)):
        solver = model.solver(name, axis)
        value, hold = ask(solver, q, move)
        steps = None if max_step is None else (max_step,) * len(solver.chain)
        for _ in range(2):
            cmd = list(q)
            results.append((solver.solve(cmd, value, hold, steps), hexes(cmd)))
            other = [j.default for j in JOINTS]
            solver.solve(other, solver.value(other) + 0.03, solver.held(solver.position(other)))
    assert all(result == results[0] for result in results), results


@SETTINGS
@given(postures, targets, moves, st.none() | st.floats(0.01, 20))
def test_solve_stays_within_the_joint_limits_and_moves_only_its_chain(q, target, move,
                                                                      max_step):
    name, axis = target
    solver = MODEL.solver(name, axis)
    value, hold = ask(solver, q, move)
    cmd = list(q)
    solver.solve(cmd, value, hold, None if max_step is None else (max_step,) * len(solver.chain))
    chain = set(MODEL.points[name].chain)
    for joint, after in zip(JOINTS, cmd):
        assert joint.lower <= after <= joint.upper
    assert [a for n, a in zip(MODEL.joints, cmd) if n not in chain] == \
        [b for n, b in zip(MODEL.joints, q) if n not in chain]


@SETTINGS
@given(postures, targets, moves)
def test_a_solved_target_is_reached_and_the_other_axes_held(q, target, move):
    """When `solve` says it is done, the point's axis is at the target and its other
    controlled axes where they were, each within 1 mm; when not, the posture is untouched."""
    name, axis = target
    solver = MODEL.solver(name, axis)
    value, hold = ask(solver, q, move)
    cmd = list(q)
    why = solver.solve(cmd, value, hold)
    if why is None:
        at = solver.position(cmd)
        assert abs(at[kin.AXES.index(axis)] - value) <= 1e-3
        for a, held in zip(solver.task[1:], hold):
            assert abs(at[a] - held) <= 1e-3
    else:
        assert why == "out of reach" and hexes(cmd) == hexes(q)


@SETTINGS
@given(postures, st.sampled_from(["lfoot", "rfoot"]), st.sampled_from(["x", "z"]),
       st.integers(1, 40), st.sampled_from([-1, 1]))
def test_a_stream_of_1_cm_steps_stays_on_target(q, name, axis, steps, sign):
    """As a motion runs a target: 1 cm a tick, each solve warm-started from the last
    posture, until one says "out of reach" (then the posture stays the last one reached)."""
    solver = MODEL.solver(name, axis)
    cmd = list(q)
    value, hold = ask(solver, cmd, 0.0)
    for _ in range(steps):
        value += sign * 0.01
        before = list(cmd)
        why = solver.solve(cmd, value, hold)
        if why is not None:
            assert hexes(cmd) == hexes(before)
            break
        at = solver.position(cmd)
        assert abs(solver.value(cmd) - value) <= 1e-3
        assert all(abs(at[a] - h) <= 1e-3 for a, h in zip(solver.task[1:], hold))


@settings(SETTINGS, max_examples=max(10, SETTINGS.max_examples // 5))
@given(postures, targets, st.sampled_from([-1, 1]))
def test_beyond_reach_a_motion_stops_out_of_reach_and_keeps_its_posture(q, target, sign):
    """`Model.reach` says how far a target can travel from a posture; a motion streaming it
    there 1 cm a tick (each solve warm-started) is told "out of reach" before it passes
    that (by more than the 5 mm resolution and the 1 mm tolerance), and that solve leaves
    the posture as it was."""
    name, axis = target
    solver = MODEL.solver(name, axis)
    lower, upper = MODEL.reach(name, axis, q)
    now = solver.value(q)
    assert lower <= now + 1e-12 and now <= upper + 1e-12
    edge = upper if sign > 0 else lower
    cmd, value, hold = list(q), now, solver.held(solver.position(q))
    for _ in range(int(abs(edge - now) / 0.01) + 3):
        value += sign * 0.01
        before = list(cmd)
        why = solver.solve(cmd, value, hold)
        if why is not None:
            assert why == "out of reach" and hexes(cmd) == hexes(before)
            break
        assert sign * (solver.value(cmd) - edge) <= 0.005 + 1e-3
    else:
        raise AssertionError(f"{name}.{axis} went on past its reach {edge:.3f} m to {value:.3f}")


@pytest.mark.parametrize("target", TARGETS, ids=[f"{p}.{a}" for p, a in TARGETS])
def test_beyond_reach_of_the_seated_posture_is_out_of_reach(target):
    """From the seated posture (where a motion starts), any target beyond the reach either
    way is refused in one solve, and the posture kept."""
    name, axis = target
    q = [j.default for j in JOINTS]
    solver = MODEL.solver(name, axis)
    lower, upper = MODEL.reach(name, axis, q)
    assert lower < solver.value(q) < upper
    hold = solver.held(solver.position(q))
    for beyond in (0.006, 0.01, 0.05, 0.2, 1.0, 10.0):
        for goal in (upper + beyond, lower - beyond):
            cmd = list(q)
            assert solver.solve(cmd, goal, hold) == "out of reach", (goal, lower, upper)
            assert hexes(cmd) == hexes(q)


@SETTINGS
@given(postures, targets, moves,
       st.lists(st.floats(0.001, 5), min_size=2, max_size=2).map(tuple))
def test_max_step_bounds_each_joints_move(q, target, move, max_step):
    """With `max_step` (a tick's worth of each joint's speed) no chain joint moves further,
    the point getting part of the way along its axis; a solve that needs less than that is
    the same as without it."""
    name, axis = target
    solver = MODEL.solver(name, axis)
    bounds = max_step[:len(solver.chain)]
    value, hold = ask(solver, q, move)
    capped, free = list(q), list(q)
    why = solver.solve(capped, value, hold, bounds)
    assert why == solver.solve(free, value, hold)
    for j, bound in zip(solver.chain, bounds):
        assert abs(capped[j] - q[j]) <= bound + 1e-9
    if why is None and all(abs(free[j] - q[j]) <= bound for j, bound in zip(solver.chain,
                                                                           bounds)):
        assert capped == pytest.approx(free, abs=1e-9)
    elif why is None:  # part of the way: the axis between where it was and the value,
        # to the solver's tolerance (a step that arrives may end that far either side)
        a = kin.AXES.index(axis)
        was, got = solver.position(q)[a], solver.position(capped)[a]
        assert min(was, value) - kin.TOLERANCE <= got <= max(was, value) + kin.TOLERANCE


def test_a_target_on_a_point_the_robot_lacks_says_so():
    solver = MODEL.solver("torso", "x")
    assert solver.chain == (MODEL.jindex["T-p"],)
    with pytest.raises(kin.KinematicsError, match="no point `nose`"):
        MODEL.solver("nose", "x")
    with pytest.raises(kin.KinematicsError, match="an axis is x, y or z"):
        MODEL.solver("lfoot", "w")


# -- robot descriptions with bad points ---------------------------------------------------

DESCRIPTION = yaml.safe_load(resources.files("seatedwalk_dsl.robots")
                             .joinpath("musashi_olegs.yaml").read_text("utf-8"))


def described(points) -> str:
    """The built-in description with `body.points` replaced (None: without the section)."""
    data = copy.deepcopy(DESCRIPTION)
    data["name"] = "mine"
    if points is None:
        del data["body"]["points"]
    else:
        data["body"]["points"] = json.loads(json.dumps(points))  # no shared parts: no aliases
    return yaml.safe_dump(data)


def test_a_description_without_points_parses_but_has_no_point_targets():
    robot = parse_robot(described(None), "mine.yaml")
    model = kin.Model(robot)
    assert model.points == {}
    with pytest.raises(kin.KinematicsError) as err:
        model.solver("lfoot", "x")
    assert str(err.value) == "robot `mine` has no point `lfoot`"


def test_a_description_without_a_body_has_no_kinematic_model():
    data = copy.deepcopy(DESCRIPTION)
    del data["body"]
    robot = parse_robot(yaml.safe_dump(data), "mine.yaml")
    with pytest.raises(kin.KinematicsError, match="no `body` section"):
        kin.Model(robot)


FOOT = {"link": "l_foot", "at": [0.04, 0, -0.055], "chain": ["lH-p", "lK-p"], "axes": ["x"]}


@pytest.mark.parametrize("points, says", [
    ({"lfoot": {**FOOT, "link": "l_fot"}}, ["point `lfoot`", "no link `l_fot`", "l_foot"]),
    ({"lfoot": {**FOOT, "chain": ["lH-p", "rK-p"]}},
     ["point `lfoot`", "joint `rK-p`", "does not move link `l_foot`"]),
    ({"lfoot": {**FOOT, "chain": ["T-p"]}}, ["point `lfoot`", "joint `T-p`", "does not move"]),
    ({"knee": {**FOOT, "link": "l_knee", "chain": ["lK-p", "lK-y"]}},  # below the knee
     ["point `knee`", "joint `lK-y`", "does not move link `l_knee`"]),
    ({"lfoot": {**FOOT, "chain": ["lH-p", "lK-x"]}},
     ["point `lfoot`", "unknown joint `lK-x`", "chain"]),
    ({"1foot": FOOT}, ["point `1foot`", "a point's name is a letter or `_`"]),
    ({"l-foot": FOOT}, ["point `l-foot`", "a point's name"]),
    ({"F_foot": FOOT}, ["point `F_foot`", "name of a joint, group or sensor"]),
    ({"K_p": FOOT, "K-p": FOOT}, ["point `K-p`"]),
    ({"lfoot": {**FOOT, "chain": ["lK-p", "lK-p"]}}, ["point `lfoot`", "twice"]),
    ({"lfoot": {**FOOT, "axes": ["w"]}}, ["body.points.lfoot.axes", "'x', 'y' or 'z'"]),
    ({"lfoot": {**FOOT, "chain": []}}, ["body.points.lfoot.chain", "at least 1"]),
    ({"lfoot": {**FOOT, "at": [0.04, 0]}}, ["body.points.lfoot.at"]),
])
def test_a_bad_point_is_refused_saying_what_is_wrong(points, says):
    with pytest.raises(RobotError) as err:
        parse_robot(described(points), "mine.yaml")
    message = err.value.message
    assert message.startswith("invalid robot description"), message
    for fragment in says:
        assert fragment in message, message
    # one line a person reads: no Python reprs, no pydantic URLs
    assert "\n" not in message and "pydantic" not in message and "Traceback" not in message


def test_a_good_point_of_ones_own_is_accepted_and_solvable():
    points = {"knee": {"link": "l_knee", "chain": ["lH-p"], "axes": ["z"]},
              "sole": {**FOOT, "axes": ["x", "z"]}}
    robot = parse_robot(described(points), "mine.yaml")
    model = kin.Model(robot)
    q = [j.default for j in robot.joints.values()]
    knee = model.solver("knee", "z")
    cmd = list(q)
    assert knee.solve(cmd, knee.value(q) + 0.02, ()) is None
    assert knee.value(cmd) == pytest.approx(knee.value(q) + 0.02, abs=1e-3)
    assert cmd[model.jindex["lH-p"]] < q[model.jindex["lH-p"]]  # the thigh raised


def test_a_pull_from_a_nearly_straight_knee_is_solved():
    """At knee 5 deg the sole's x is near its fold: the linear guess of one step barely
    moves it, yet a pull of 1 to 5 cm with the height held exists (the knee bends, the
    thigh rises); the solver finds it."""
    q = [j.default for j in ROBOT.joints.values()]
    q[MODEL.jindex["lK-p"]] = 5.0
    solver = MODEL.solver("lfoot", "x")
    start = solver.position(q)
    for pull in (0.01, 0.02, 0.05):
        cmd = list(q)
        assert solver.solve(cmd, start[0] - pull, solver.held(start)) is None, pull
        x, _, z = solver.position(cmd)
        assert abs(x - (start[0] - pull)) < 1e-3 and abs(z - start[2]) < 1e-3
