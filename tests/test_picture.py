"""The plan's picture: a PNG of the map with the planned and driven paths, written only to a
path that can take it."""

from __future__ import annotations

import os

import numpy as np
import pytest
from matplotlib import image

from helpers import MOTIONS
from seatedwalk_dsl.navigation.geometry import Pose2
from seatedwalk_dsl.navigation.grid import load
from seatedwalk_dsl.navigation.picture import draw, render
from seatedwalk_dsl.paths import OutputError

START, GOAL = Pose2(0.0, 0.0, 0.0), Pose2(1.14, -0.18, -23.0)
PLAN = [START, Pose2(0.2, 0, 0), Pose2(0.4, 0, 0), Pose2(0.6, 0, 0), Pose2(0.8, 0, 0),
        Pose2(0.8, 0, -23), Pose2(0.98, -0.08, -23), GOAL]
REPLAN = [Pose2(0.2, 0.02, 0), Pose2(0.4, 0.03, 0), Pose2(0.75, 0.0, -23), GOAL]
DRIVEN = [START, Pose2(0.2, 0.02, 0)]


def pixels(path) -> np.ndarray:
    return image.imread(path)[..., :3]


def near(rgb: np.ndarray, colour, tol: float = 0.04) -> int:
    """How many pixels are within `tol` of `colour` (0..1 RGB)."""
    return int((np.abs(rgb - np.array(colour)) <= tol).all(axis=-1).sum())


def test_the_plan_over_the_lab_map(tmp_path):
    out = draw(tmp_path / "plan.png", load(MOTIONS / "maps" / "lab.yaml"), START, GOAL,
               [PLAN, REPLAN], DRIVEN, radius=0.4, title="carry_bag", tol_m=0.05)
    rgb = pixels(out)
    assert rgb.shape == (792, 1056, 3)
    assert near(rgb, (0, 0, 0)) > 5000  # the walls, the table, the cabinet, the pillar
    assert near(rgb, (0.62, 0.62, 0.62), 0.02) > 1000  # the unmapped alcove
    assert near(rgb, (1.0, 0.85, 0.85), 0.02) > 10000  # where the chair's centre may not go
    assert near(rgb, (0x1f / 255, 0x77 / 255, 0xb4 / 255), 0.05) > 100  # the plan, tab:blue
    assert near(rgb, (1.0, 0x7f / 255, 0x0e / 255), 0.05) > 20  # the path driven, tab:orange


def test_without_a_map_the_poses_in_a_plain_frame(tmp_path):
    out = draw(tmp_path / "plan.png", None, START, GOAL, [PLAN], None, radius=0.4)
    rgb = pixels(out)
    assert rgb.shape == (792, 1056, 3)
    assert near(rgb, (0, 0, 0)) < 5000  # axes and text only
    assert near(rgb, (0x1f / 255, 0x77 / 255, 0xb4 / 255), 0.05) > 100


def test_no_plan_yet_and_an_odd_title_still_draw():
    png = render(None, START, GOAL, [], None, title="a $b$ \x1b[31m title")
    assert png.startswith(b"\x89PNG")


def test_a_large_map_is_cropped_to_the_poses(tmp_path):
    from seatedwalk_dsl.navigation.grid import Grid

    occupied = np.zeros((800, 800), dtype=bool)  # 40 m x 40 m, empty
    occupied[::50] = True
    grid = Grid.from_array(occupied, 0.05, origin=(-20.0, -20.0, 0.0))
    out = draw(tmp_path / "big.png", grid, START, GOAL, [PLAN], None, radius=0.4)
    rgb = pixels(out)
    # a line every 2.5 m: the few in view, not 16 of them squeezed together
    assert near(rgb, (0, 0, 0)) < 20000


@pytest.mark.parametrize("kind", ["folder", "fifo", "missing folder"])
def test_the_output_is_checked_first(tmp_path, kind):
    out = tmp_path / "out.png"
    if kind == "folder":
        out.mkdir()
    elif kind == "fifo":
        os.mkfifo(out)
    else:
        out = tmp_path / "not" / "yet" / "out.png"
        assert draw(out, None, START, GOAL, [PLAN]).is_file()
        return
    with pytest.raises(OutputError, match="out.png: is"):
        draw(out, None, START, GOAL, [PLAN])
