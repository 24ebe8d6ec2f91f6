"""The simulator's real-time factor under the engine (SPEC section 11: at least 20x).

Prints one JSON object: simulated seconds per wall second for a motion that keeps the
physics busy (leaning and knee bending, balancer on) on `--robot sim`, beside MuJoCo's
raw stepping speed for the same scene.

Usage: python bench/sim.py [--seconds S]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import mujoco

from seatedwalk_dsl.compiler import Compiler
from seatedwalk_dsl.runtime.clock import SimulatedClock
from seatedwalk_dsl.runtime.engine import Engine
from seatedwalk_dsl.runtime.program import plan
from seatedwalk_dsl.runtime.scene import scene_xml
from seatedwalk_dsl.runtime.sim import SimBackend

MOTION = """\
motion busy
    balance buttock p 5.0 i 0.3
    state fwd:  T-p := u step +2 deg until F_foot >= 90 N
    state bend: K-p := u step -3 deg until lK-p <= 70 deg
    state back: T-p := u step -2 deg until T-p <= 0 deg
    state up:   K-p := u step +3 deg until lK-p >= 90 deg
end
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds to run")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "busy.sw"
        path.write_text(MOTION)
        program, _ = Compiler().program(path)
    robot = program.robots["musashi_olegs"]
    clock = SimulatedClock()
    sim = SimBackend(robot, clock)
    loops = 1000
    p = plan(program, "busy", sim.sensors.names, loops)
    engine = Engine(robot, sim, clock)
    start = time.perf_counter()

    original = sim.snapshot

    def bounded():
        if clock.now() >= args.seconds:
            raise KeyboardInterrupt  # stop after the simulated seconds asked for
        return original()

    sim.snapshot = bounded
    result = engine.run(p)
    wall = time.perf_counter() - start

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
        "physics_steps": sim.steps,
        "ticks": result.ticks,
        "loops": result.loops,
        "target_real_time_factor": 20,
        "meets": result.duration_s / wall >= 20,
    }, indent=2))


if __name__ == "__main__":
    main()
