"""`plan()` on a 10 m x 10 m map at 5 cm (200 x 200 cells), beside the same search without
its obstacle map (target: a plan under 0.5 s, everything included).

Prints one JSON object. The map is made in memory (`Grid.from_array`): walls round it, a
wall across the middle (x 4.9..5.1 m, y 2..8 m) with a way round each end, a box left of it
and a box right of it; the chair is a disc of 0.40 m; the loops are the shipped mock model's
(motions/models/mock.yaml: the paper's four motions at 13-14 parameter values each). From
(1, 5) facing +x, each goal is 7-9 m away behind the wall.

- `planner`: `plan()` per goal, the grid made afresh each round so that `Grid.blocked`
  (the disc's dilation), the wavefront and the search are all timed: the plan's time,
  steps and expansions, and the seconds per plan (median, min, max over `--repeats`);
- `peer`: the same search with the wavefront replaced by the straight line to the goal (the
  heuristic blind to the wall), capped at `--peer-expansions`; what it found, in turn with
  the planner each round;
- `ratios`: the planner's seconds over the peer's, per goal (a peer that gave up ran its
  whole cap: the ratio then says at most).

Usage: python bench/plan.py [--repeats N] [--peer-expansions N] [--quick]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(REPO))
if str(BENCH) not in sys.path:
    sys.path.insert(0, str(BENCH))

from ik import machine, summary  # noqa: E402  bench/ik.py: the machine, median/min/max

from seatedwalk_dsl.navigation import model, planner, wavefront  # noqa: E402
from seatedwalk_dsl.navigation.geometry import Pose2  # noqa: E402
from seatedwalk_dsl.navigation.grid import Grid  # noqa: E402

TARGET_S = 0.5
RESOLUTION = 0.05
RADIUS = 0.40
START = Pose2(1.0, 5.0, 0.0)
GOALS = (Pose2(9.0, 5.0, 0.0), Pose2(9.0, 9.0, 90.0), Pose2(8.5, 3.2, 180.0),
         Pose2(8.0, 8.0, -90.0))


def occupancy() -> np.ndarray:
    """The 10 m x 10 m map's occupied cells, row 0 at y = 0."""
    occ = np.zeros((200, 200), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[40:160, 98:102] = True  # the wall across the middle: x 4.9..5.1, y 2..8
    occ[100:120, 40:60] = True  # a box left of it
    occ[30:50, 140:170] = True  # a box right of it
    return occ


def run(actions, goal: Pose2, max_expansions: int) -> tuple[float, dict]:
    """Seconds for one plan on a fresh grid, and what it found."""
    grid = Grid.from_array(occupancy(), RESOLUTION, name="bench")
    t0 = time.perf_counter()
    try:
        made = planner.plan(actions, START, goal, grid=grid, radius=RADIUS,
                            max_expansions=max_expansions)
    except planner.PlanError as err:
        return time.perf_counter() - t0, {"found": False, "why": str(err)}
    spent = time.perf_counter() - t0
    return spent, {"found": True, "time_s": round(made.time_s, 1), "steps": len(made.steps),
                   "expansions": made.expansions}


def straight_line(free, gx, gy):
    """The peer's heuristic map: no distance beyond the straight line, no way to face."""
    k = max(1, -(-max(free.rows, free.cols) // wavefront.COARSE_SIDE))
    cells = (-(-free.rows // k)) * (-(-free.cols // k))
    return [0.0] * cells, [float("nan")] * cells, k, -(-free.cols // k)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="rounds; figures are medians")
    parser.add_argument("--peer-expansions", type=int, default=20_000,
                        help="the peer's max_expansions")
    parser.add_argument("--quick", action="store_true",
                        help="1 round, the peer capped at 2,000 (checks the bench runs)")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats, args.peer_expansions = 1, 2_000

    actions = model.load(REPO / "motions" / "models" / "mock.yaml").actions()
    field = planner.distance_field
    goals = []
    for goal in GOALS:
        ours, peers, found, peer_found = [], [], None, None
        for _ in range(args.repeats):  # the two in turn, each round
            spent, found = run(actions, goal, 200_000)
            ours.append(spent)
            planner.distance_field = straight_line
            try:
                spent, peer_found = run(actions, goal, args.peer_expansions)
            finally:
                planner.distance_field = field
            peers.append(spent)
        goals.append({
            "goal": list(goal),
            "straight_line_m": round(float(np.hypot(goal.x - START.x, goal.y - START.y)), 2),
            "planner": {**found, "seconds": summary(ours)},
            "peer": {**peer_found, "seconds": summary(peers)},
            "ratio": summary([a / b for a, b in zip(ours, peers)]),
            "meets": statistics.median(ours) < TARGET_S,
        })
    result = {
        "bench": "plan",
        "machine": machine(),
        "repeats": args.repeats,
        "map": {"size_m": [10.0, 10.0], "resolution_m": RESOLUTION, "cells": [200, 200],
                "radius_m": RADIUS, "start": list(START)},
        "actions": {"model": "motions/models/mock.yaml", "loops": len(actions)},
        "peer": ("the same search, its heuristic the straight line to the goal (no "
                 f"wavefront), max_expansions {args.peer_expansions:,}"),
        "goals": goals,
        "target_s": TARGET_S,
        "meets": all(g["meets"] for g in goals),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
