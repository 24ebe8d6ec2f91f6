"""The planner: plans that reach the goal, never touch an obstacle, are the fastest way
there, and clear errors when there is none."""

from __future__ import annotations

import math
import re
from collections import Counter

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings, strategies as st

from helpers import REPO
from seatedwalk_dsl.navigation import model
from seatedwalk_dsl.navigation.geometry import Pose2, compose, error
from seatedwalk_dsl.navigation.grid import Grid
from seatedwalk_dsl.navigation.model import Action
from seatedwalk_dsl.navigation.planner import PlanError, path_points, plan

MOCK = model.load(REPO / "motions" / "models" / "mock.yaml").actions()
RADIUS = 0.40
ORIGIN = Pose2(0.0, 0.0, 0.0)


def action(motion, value, mean, duration, var=1e-6):
    cov = ((var, 0.0, 0.0), (0.0, var, 0.0), (0.0, 0.0, var * 1e4))
    return Action(motion, "p", "deg", value, tuple(mean), cov, duration)


def sim_like() -> list[Action]:
    """Forward 0.28 m and turns of 54 deg that also move the chair a few cm; uneven values."""
    out = []
    for v, k in ((0.0, 1.0), (4.0, 0.8), (11.0, 0.5), (15.0, 0.3), (20.0, 0.12)):
        out.append(action("move_forward", v, (0.28 * k, 0.004 * k, 0.6 * k), 6 + 8 * k))
        out.append(action("move_backward", v, (-0.2 * k, 0.0, 0.0), 5 + 7 * k))
        out.append(action("rotate_left", v, (0.03 * k, 0.02 * k, 54 * k), 4 + 6 * k))
        out.append(action("rotate_right", v, (0.03 * k, -0.02 * k, -54 * k), 4 + 6 * k))
    return out


def room(*boxes, size=4.0, name="room.yaml") -> Grid:
    """A walled square room from (0, 0), `boxes` (x0, x1, y0, y1 in m) occupied."""
    n = round(size / 0.05)
    occ = np.zeros((n, n), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    for x0, x1, y0, y1 in boxes:
        occ[round(y0 / 0.05):round(y1 / 0.05), round(x0 / 0.05):round(x1 / 0.05)] = True
    return Grid.from_array(occ, 0.05, name=name)


def end_of(start: Pose2, steps) -> Pose2:
    pose = start
    for step in steps:
        pose = compose(pose, *step.mean)
    return pose


def assert_reaches(made, start, goal, grid=None, tol_m=0.05, tol_deg=5.0):
    dist, dyaw = error(end_of(start, made.steps), goal)
    assert dist <= tol_m and dyaw <= tol_deg
    assert made.time_s == pytest.approx(sum(s.duration_s for s in made.steps))
    assert len(made.poses) == len(made.steps) + 1 and made.poses[0][:2] == start[:2]
    if grid is not None:
        pose = start
        for step in made.steps:
            assert grid.free_path(RADIUS, path_points(pose, step, grid.resolution))
            pose = compose(pose, *step.mean)


def test_a_goal_straight_ahead_is_reached_with_forward_loops_only():
    goal = Pose2(1.5, 0.0, 0.0)
    made = plan(MOCK, ORIGIN, goal, grid=None, radius=RADIUS)
    assert_reaches(made, ORIGIN, goal)
    assert {s.motion for s in made.steps} == {"move_forward"}


def test_a_goal_behind_is_reached_backwards_rather_than_by_turning_round():
    goal = Pose2(-1.0, 0.0, 0.0)
    made = plan(MOCK, ORIGIN, goal, grid=None, radius=RADIUS)
    assert_reaches(made, ORIGIN, goal)
    assert {s.motion for s in made.steps} == {"move_backward"}


def test_a_turn_on_the_spot_is_turns_the_short_way():
    made = plan(MOCK, ORIGIN, Pose2(0.0, 0.0, -100.0), grid=None, radius=RADIUS)
    assert_reaches(made, ORIGIN, Pose2(0.0, 0.0, -100.0))
    assert {s.motion for s in made.steps} == {"rotate_right"}
    assert made.time_s < 45


def test_at_the_goal_already_the_plan_is_empty():
    made = plan(MOCK, Pose2(1.0, 1.0, 10.0), Pose2(1.03, 0.98, 14.0), grid=room(),
                radius=RADIUS)
    assert made.steps == () and made.time_s == 0 and len(made.poses) == 1


def test_a_detour_round_a_wall_never_touches_it():
    grid = room((1.9, 2.1, 0.0, 3.0))  # a wall from the bottom, a way round at the top
    start, goal = Pose2(1.0, 1.0, 0.0), Pose2(3.0, 1.0, 0.0)
    made = plan(MOCK, start, goal, grid=grid, radius=RADIUS)
    assert_reaches(made, start, goal, grid)
    assert max(p.y for p in made.poses) > 3.0 + RADIUS - 0.05  # it went round the end
    assert made.expansions > 0


def test_plans_are_deterministic():
    grid = room((1.9, 2.1, 0.0, 3.0))
    a = plan(MOCK, Pose2(1.0, 1.0, 30.0), Pose2(3.2, 1.4, -60.0), grid=grid, radius=RADIUS)
    b = plan(MOCK, Pose2(1.0, 1.0, 30.0), Pose2(3.2, 1.4, -60.0), grid=room((1.9, 2.1, 0, 3)),
             radius=RADIUS)
    assert (a.steps, a.poses, a.time_s, a.cov) == (b.steps, b.poses, b.time_s, b.cov)


def test_loops_that_also_move_while_turning_still_land_within_tolerance():
    actions = sim_like()
    for goal in (Pose2(2.0, 1.3, 75.0), Pose2(-0.7, 0.4, 170.0), Pose2(0.1, -1.9, -90.0)):
        made = plan(actions, ORIGIN, goal, grid=None, radius=RADIUS)
        assert_reaches(made, ORIGIN, goal)


def test_the_final_covariance_grows_along_the_plan_and_turns_with_the_chair():
    fwd = action("move_forward", 0.0, (0.2, 0.0, 0.0), 10.0, var=1e-4)
    turn = action("rotate_left", 0.0, (0.0, 0.0, 90.0), 5.0, var=1e-6)
    made = plan([fwd, turn], ORIGIN, Pose2(0.0, 0.4, 90.0), grid=None, radius=RADIUS)
    assert [s.motion for s in made.steps] == ["rotate_left", "move_forward", "move_forward"]
    cov = np.array(made.cov)
    assert np.allclose(cov, cov.T) and np.all(np.linalg.eigvalsh(cov) >= -1e-12)
    # the drives run along world y: their dx variance lands on y, their dy variance on x,
    # and the yaw variance before each drive spreads sideways (world x) as the chair drives
    assert cov[1, 1] == pytest.approx(1e-6 + 2e-4, rel=1e-6)
    assert cov[2, 2] == pytest.approx(1e-2 + 2.0, rel=1e-6)
    assert cov[0, 0] > 1e-6 + 2e-4 + (0.2 * math.pi / 180) ** 2 * 1e-2


def test_path_points_are_at_most_the_spacing_apart_from_start_to_end():
    fwd = action("move_forward", 0.0, (0.2, 0.05, 30.0), 10.0)
    start = Pose2(1.0, 2.0, 90.0)
    pts = path_points(start, fwd, 0.05)
    end = compose(start, *fwd.mean)
    assert np.allclose(pts[0], start[:2]) and np.allclose(pts[-1], end[:2])
    assert np.all(np.hypot(*np.diff(pts, axis=0).T) <= 0.05 + 1e-12)
    assert len(path_points(start, action("r", 0, (0.0, 0.0, 20.0), 5.0), 0.05)) == 2


@pytest.mark.parametrize("start, goal, says", [
    (Pose2(1.0, 1.0, 0), Pose2(4.2, 1.0, 0), "the goal (4.20, 1.00) is off the map room.yaml, "
     "which covers x 0.00..4.00, y 0.00..4.00"),
    (Pose2(-1.0, 1.0, 0), Pose2(1.0, 1.0, 0), "the start (-1.00, 1.00) is off the map"),
    (Pose2(1.0, 1.0, 0), Pose2(2.0, 2.0, 0), "the goal (2.00, 2.00) is inside an obstacle"),
    (Pose2(2.0, 2.0, 0), Pose2(1.0, 1.0, 0), "the start (2.00, 2.00) is inside an obstacle"),
    (Pose2(1.0, 1.0, 0), Pose2(2.0, 2.45, 0), "is closer than the chair's footprint 0.40 m"),
    (Pose2(1.0, 1.0, 0), Pose2(0.2, 1.0, 0), "is closer than the chair's footprint 0.40 m"),
])
def test_a_start_or_goal_off_the_map_or_in_an_obstacle_is_refused_saying_where(start, goal,
                                                                               says):
    with pytest.raises(PlanError, match=re.escape(says)):
        plan(MOCK, start, goal, grid=room((1.8, 2.2, 1.8, 2.2)), radius=RADIUS)


def test_a_goal_walled_off_is_refused_at_once():
    grid = room((1.9, 2.1, 0.0, 4.0))  # a wall right across
    with pytest.raises(PlanError, match=r"no sequence of loops reaches the goal within 5 cm "
                       r"and 5 deg: obstacles wall the goal off from the start \(searched 0"):
        plan(MOCK, Pose2(1.0, 1.0, 0), Pose2(3.0, 1.0, 0), grid=grid, radius=RADIUS)


def test_a_goal_the_loops_cannot_reach_is_refused_after_the_search():
    only_forward = [a for a in MOCK if a.motion == "move_forward"]
    with pytest.raises(PlanError, match=r"no loop turns the chair"):
        plan(only_forward, ORIGIN, Pose2(1.0, 0.0, 90.0), grid=None, radius=RADIUS)
    with pytest.raises(PlanError, match=r"reaches the goal within 5 cm and 5 deg: .*"
                       r"\(searched [\d,]+ poses\)"):
        plan(only_forward, Pose2(1.0, 1.0, 0), Pose2(1.0, 2.0, 0), grid=room(), radius=RADIUS,
             max_expansions=2_000)


def test_faster_loops_are_preferred_over_slower_ones_of_the_same_kind():
    slow = action("move_forward", 0.0, (0.2, 0.0, 0.0), 20.0)
    fast = action("move_forward", 5.0, (0.1, 0.0, 0.0), 5.0)
    made = plan([slow, fast], ORIGIN, Pose2(0.6, 0.0, 0.0), grid=None, radius=RADIUS)
    assert Counter(s.value for s in made.steps) == {5.0: 6} and made.time_s == 30.0


@st.composite
def scenes(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    occ = np.zeros((80, 80), dtype=bool)  # 4 m x 4 m
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    for _ in range(draw(st.integers(0, 5))):
        r, c = rng.integers(0, 76, size=2)
        h, w = rng.integers(1, 8, size=2)
        occ[r:r + h, c:c + w] = True
    start = Pose2(draw(st.floats(0.5, 3.5)), draw(st.floats(0.5, 3.5)),
                  draw(st.floats(-180, 180)))
    angle, reach = draw(st.floats(-math.pi, math.pi)), draw(st.floats(0.0, 2.0))
    goal = Pose2(start.x + reach * math.cos(angle), start.y + reach * math.sin(angle),
                 draw(st.floats(-180, 180)))
    return Grid.from_array(occ, 0.05, name="random.yaml"), start, goal


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_any_plan_lands_within_tolerance_and_touches_nothing(scene):
    grid, start, goal = scene
    try:
        made = plan(MOCK, start, goal, grid=grid, radius=RADIUS, max_expansions=3_000)
    except PlanError as err:
        assert str(err).startswith(("the start", "the goal", "no sequence of loops"))
        event(str(err).split(" (")[0].split(":")[0][:40])
        return
    event("planned")
    assert_reaches(made, start, goal, grid)
