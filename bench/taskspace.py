"""The paper's joint-space move_forward beside its task-space version, forward_taskspace.

Prints one JSON object: for each backend (the mock, and the simulator with and without
E5's 2 kg bag on the torso's left) and each motion, the chair's travel per loop (mean and
least), the time a loop takes, and the buttock imbalance d = F_lhip - F_rhip (mean |d|,
largest |d|), over `--loops` loops; faults, if any. Thresholds: on the mock the paper's
(`motions/move_forward.thresholds.yaml`) and the example's taught there; in the simulator
each taught in it (`motions/sim/`, `motions/examples/sim/`). The runs are deterministic
(the simulated clock): the figures are the same on any machine; only `wall_s` is not.

Usage: python bench/taskspace.py [--loops N] [--no-sim]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from seatedwalk_dsl.commands.experiments import BAG
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.runtime.session import Session

REPO = Path(__file__).resolve().parent.parent
MOTIONS = REPO / "motions"
RUNS = {  # motion: (file, its thresholds on the mock, in the simulator)
    "move_forward": (MOTIONS / "move_forward.sw", None, MOTIONS / "sim"),
    "forward_taskspace": (MOTIONS / "examples" / "forward_taskspace.sw", None,
                          MOTIONS / "examples" / "sim"),
}


def figures(name: str, backend: str, loops: int, payload: dict | None = None) -> dict:
    path, on_mock, in_sim = RUNS[name]
    program, diagnostics = Loader().program(path, on_mock if backend == "mock" else in_sim,
                                            missing_is_error=True)
    if program is None:
        raise SystemExit(f"{path}: {diagnostics[0].message}")
    robot = program.robots["musashi_olegs"]
    params = None
    if payload is not None:
        from seatedwalk_dsl.runtime.backends.scene import load_params

        params = {**load_params(), "payload": payload}
    ticks: list[dict] = []
    with Session(robot, backend, sim_params=params) as session:
        session.attach(lambda record: ticks.append(record) if record["state"] != "p_init"
                       else None)
        start = time.perf_counter()
        result = session.run(session.plan(program, name, loops))
        wall = time.perf_counter() - start
    rate = program.motions[name].rate_hz
    travel = [loop.dx for loop in result.per_loop]
    d = [abs(t["sensors"]["F_lhip"] - t["sensors"]["F_rhip"]) for t in ticks if not t["fault"]]
    return {
        "loops": len(travel),
        "dx_per_loop_m": {"mean": round(statistics.mean(travel), 4),
                          "least": round(min(travel), 4)} if travel else None,
        "s_per_loop": round(statistics.mean(loop.ticks for loop in result.per_loop) / rate, 2)
        if travel else None,
        "imbalance_raw": {"mean": round(statistics.mean(d), 3), "max": round(max(d), 3)},
        "faults": result.faults,
        "wall_s": round(wall, 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=10)
    parser.add_argument("--no-sim", action="store_true", help="the mock alone (no MuJoCo)")
    args = parser.parse_args()
    out: dict = {"bench": "taskspace", "loops": args.loops, "runs": {}}
    setups = [("mock", "mock", None)]
    if not args.no_sim:
        setups += [("sim", "sim", None), ("sim with E5's bag", "sim", BAG)]
    for label, backend, payload in setups:
        out["runs"][label] = {name: figures(name, backend, args.loops, payload)
                              for name in RUNS}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
