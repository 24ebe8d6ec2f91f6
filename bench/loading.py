"""How the feet take the robot's weight in the simulator while move_forward leans forward.

Runs move_forward (`--loops`, balancer on, the thresholds taught in the simulator,
`motions/sim/`) and records, at every tick of its `lean_fwd` state: the commanded torso
pitch `T-p`, the torso's and the pelvis's pitch in the world, the feet's height (the lowest
sole pad above the floor), the feet's load (the loadcells, N), and what the seat carries:
the load of every contact on the seat's top (N) and its centre of pressure along the seat
(x, forward, in the seat's frame). Prints one JSON object: per loop, where the feet touched
down and the largest rise of their load in one tick, then the ticks themselves.

`--set PATH=VALUE` changes one value of sim.yaml for the run (a dotted path, e.g.
`friction.caster=0.02`); `--compare PATH=VALUE,...` runs a second scene beside it, and
`--plot PNG` draws both, load and height against the lean. The figures are the simulated
clock's: the same on any machine.

Usage: python bench/loading.py [--loops N] [--set P=V ...] [--compare P=V,...] [--plot PNG]
"""

from __future__ import annotations

import argparse
import copy
import json
import math
from pathlib import Path

from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.runtime.backends.scene import load_params
from seatedwalk_dsl.runtime.session import Session

REPO = Path(__file__).resolve().parent.parent
STATE = "lean_fwd"


def changed(params: dict, settings: list[str]) -> dict:
    """`params` with each `PATH=VALUE` of `settings` set (VALUE a number)."""
    out = copy.deepcopy(params)
    for setting in settings:
        path, _, value = setting.partition("=")
        *parents, leaf = path.split(".")
        node = out
        for key in parents:
            node = node[key]
        if leaf not in node:
            raise SystemExit(f"--set {setting}: sim.yaml has no `{path}`")
        node[leaf] = float(value)
    return out


def _seat_contacts(model, data, mujoco, seat: int):
    """(load N, centre of pressure x in the seat's frame m) of the contacts on the seat."""
    import numpy as np

    force = np.zeros(6)
    total = moment = 0.0
    origin, frame = data.geom_xpos[seat], data.geom_xmat[seat].reshape(3, 3)
    for i in range(data.ncon):
        contact = data.contact[i]
        if seat not in (contact.geom1, contact.geom2):
            continue
        mujoco.mj_contactForce(model, data, i, force)
        normal = abs(force[0])
        total += normal
        moment += normal * float(frame[:, 0] @ (contact.pos - origin))
    return total, (moment / total if total else math.nan)


def measure(params: dict, loops: int) -> dict:
    program, diagnostics = Loader().program(REPO / "motions" / "move_forward.sw",
                                            REPO / "motions" / "sim", missing_is_error=True)
    if program is None:
        raise SystemExit(diagnostics[0].message)
    robot = program.robots["musashi_olegs"]
    ticks: list[dict] = []
    with Session(robot, "sim", sim_params=params) as session:
        sim = session.backend
        mujoco, model, data = sim.mujoco, sim.model, sim.data
        seat = model.geom("seat_top").id
        pads = [model.geom(f"{s}_pad{i}").id for s in "lr" for i in range(4)]
        radius = model.geom_size[pads[0]][0]
        torso = model.body("torso").id
        pitch_adr = model.joint("pelvis_pitch").qposadr[0]

        def pitch(body: int) -> float:  # forward lean of a body's z axis, degrees
            r = data.xmat[body].reshape(3, 3)
            return math.degrees(math.atan2(r[0, 2], r[2, 2]))

        def record(tick):
            if tick["state"] != STATE:
                return
            load, cop = _seat_contacts(model, data, mujoco, seat)
            sensors = tick["sensors"]
            ticks.append({
                "loop": tick["loop"], "t_s": round(tick["time"], 2),
                "T_p_deg": round(tick["u"], 2),
                "torso_pitch_deg": round(pitch(torso), 2),
                "pelvis_pitch_deg": round(math.degrees(data.qpos[pitch_adr]), 2),
                "foot_height_mm": round(1000 * (min(data.geom_xpos[p][2] for p in pads)
                                                - radius), 1),
                "foot_load_n": round(sensors["F_lfoot"] + sensors["F_rfoot"], 1),
                "seat_load_n": round(load, 1),
                "seat_cop_x_mm": round(1000 * cop, 1),
            })

        session.attach(record)
        result = session.run(session.plan(program, "move_forward", loops))
    return {"per_loop_dx_m": [round(lp.dx, 4) for lp in result.per_loop],
            "faults": result.faults, "loops": summary(ticks), "ticks": ticks}


def summary(ticks: list[dict]) -> list[dict]:
    """Per loop: where the feet touched down, and the largest rise of their load in a tick."""
    out = []
    for n in sorted({t["loop"] for t in ticks}):
        mine = [t for t in ticks if t["loop"] == n]
        down = next((t for t in mine if t["foot_load_n"] > 1.0), None)
        rises = [(b["foot_load_n"] - a["foot_load_n"], b) for a, b in zip(mine, mine[1:])]
        rise, at = max(rises, key=lambda r: r[0]) if rises else (0.0, mine[0])
        out.append({"loop": n, "touchdown_T_p_deg": down and down["T_p_deg"],
                    "touchdown_load_n": down and down["foot_load_n"],
                    "largest_rise_n_per_tick": round(rise, 1), "at_T_p_deg": at["T_p_deg"],
                    "end_load_n": mine[-1]["foot_load_n"]})
    return out


def plot(runs: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for (label, run), style in zip(runs.items(), ("-o", "--s")):
        first = [t for t in run["ticks"] if t["loop"] == 1]
        x = [t["T_p_deg"] for t in first]
        axes[0].plot(x, [t["foot_load_n"] for t in first], style, ms=3, label=label)
        axes[1].plot(x, [t["foot_height_mm"] for t in first], style, ms=3, label=label)
        axes[2].plot(x, [t["seat_cop_x_mm"] for t in first], style, ms=3,
                     label=f"{label}: seat's centre of pressure")
        axes[2].plot(x, [t["pelvis_pitch_deg"] * 10 for t in first], style, ms=2, alpha=0.5,
                     label=f"{label}: pelvis pitch x10 (deg)")
    axes[0].set_ylabel("feet's load (N)")
    axes[1].set_ylabel("lowest sole above floor (mm)")
    axes[2].set_ylabel("mm (seat frame, + forward)")
    axes[2].set_xlabel("commanded torso pitch T-p (deg), lean_fwd of the first loop")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("move_forward in the simulator: the feet take the weight during lean_fwd")
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=3)
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--compare", metavar="PATH=VALUE,...",
                        help="a second scene: the first with these values set")
    parser.add_argument("--plot", type=Path, metavar="PNG")
    args = parser.parse_args()
    params = changed(load_params(), args.set)
    runs = {"shipped" if not args.set else "with " + ", ".join(args.set):
            measure(params, args.loops)}
    if args.compare:
        runs["with " + args.compare] = measure(changed(params, args.compare.split(",")),
                                               args.loops)
    if args.plot:
        plot(runs, args.plot)
    print(json.dumps({"bench": "loading", "runs": runs}, indent=1))


if __name__ == "__main__":
    main()
