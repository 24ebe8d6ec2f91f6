"""The simulator's real-time factor under the engine (targets: at least 20x, and at least
0.8x MuJoCo's raw stepping of the same scene, measured beside it).

Prints one JSON object: simulated seconds per wall second of the paper's move_forward
(balancer on, the thresholds taught in the simulator, `motions/sim/`) on `--robot sim`,
beside MuJoCo's raw stepping speed for the same scene (a Python loop of `mj_step`, the
servos holding the seated posture), and their ratio.

Usage: python bench/sim.py [--loops N]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import mujoco

from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.runtime.backends.scene import scene_xml
from seatedwalk_dsl.runtime.session import Session

REPO = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=4, help="move_forward loops (about 17 s each)")
    args = parser.parse_args()
    program, _ = Loader().program(REPO / "motions" / "move_forward.sw", REPO / "motions" / "sim",
                                    missing_is_error=True)
    robot = program.robots["musashi_olegs"]
    with Session(robot, "sim") as session:
        run_plan = session.plan(program, "move_forward", args.loops)
        start = time.perf_counter()
        result = session.run(run_plan)
        wall = time.perf_counter() - start
        physics_steps = session.backend.steps

    model = mujoco.MjModel.from_xml_string(scene_xml(robot))
    data = mujoco.MjData(model)
    steps = 20_000
    t0 = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    raw = steps * model.opt.timestep / (time.perf_counter() - t0)
    print(json.dumps({
        "bench": "sim",
        "simulated_s": round(result.duration_s, 2),
        "wall_s": round(wall, 3),
        "real_time_factor": round(result.duration_s / wall, 1),
        "raw_mujoco_real_time_factor": round(raw, 1),
        "physics_steps": physics_steps,
        "ticks": result.ticks,
        "loops": result.loops,
        "vs_raw": round(result.duration_s / wall / raw, 2),
        "target_real_time_factor": 20,
        "target_vs_raw": 0.8,
        "meets": result.duration_s / wall >= 20 and result.duration_s / wall / raw >= 0.8,
    }, indent=2))


if __name__ == "__main__":
    main()
