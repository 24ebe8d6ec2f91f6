"""How the feet take the robot's weight in the simulator, and whether they hold the pull.

Teaches move_forward in each scene with the simulator's teaching script
(`motions/teach/sim/move_forward.yaml`), then runs it (`--loops`, balancer on) twice: with
the `lean_fwd` threshold C_3 taught there and with C_3 halved (the paper's E4). At every
tick of `lean_fwd` it records the commanded torso pitch `T-p`, the torso's and the
pelvis's pitch in the world, the feet's height (the lowest sole pad above the floor), the
feet's load (the loadcells, N), and what the seat carries: the load of every contact on the
seat's top or its cushion (N) and its centre of pressure along the seat (x, forward, in the
seat's frame); at every tick of `bend_knees` (the pull) the feet's load and how far the
left sole slid on the floor. Prints one JSON object: per scene, run and loop, where the feet
touched down, the largest rise of their load in one tick, the load the pull began with and
its least, how far the soles slid, and the chair's travel; then the ticks themselves.

`--set PATH=VALUE` changes one value of sim.yaml (a dotted path, VALUE in YAML, e.g.
`friction.caster=0.02` or `seat.thigh_rest_m=[]`); each `--compare LABEL:PATH=VALUE,...`
adds a scene, the first with those values set; `--plot PNG` draws the first two. The
figures are the simulated clock's: the same on any machine.

Usage: python bench/loading.py [--loops N] [--set P=V ...] [--compare LABEL:P=V,... ...]
                               [--plot PNG]
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import tempfile
from pathlib import Path

import yaml

from seatedwalk_dsl.commands.experiments import _Lab
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.runtime.backends.scene import load_params
from seatedwalk_dsl.runtime.session import Session

REPO = Path(__file__).resolve().parent.parent


def changed(params: dict, settings: list[str]) -> dict:
    """`params` with each `PATH=VALUE` of `settings` set."""
    out = copy.deepcopy(params)
    for setting in settings:
        path, _, value = setting.partition("=")
        *parents, leaf = path.split(".")
        node = out
        for key in parents:
            node = node.get(key) if isinstance(node, dict) else None
            if node is None:
                raise SystemExit(f"{setting}: sim.yaml has no `{path}`")
        if leaf not in node:
            raise SystemExit(f"{setting}: sim.yaml has no `{path}`")
        node[leaf] = yaml.safe_load(value)
    return out


def _seat_contacts(model, data, mujoco, seat: int, under: set[int]):
    """(load N, centre of pressure x in the seat's frame m) of the contacts on the seat's
    top or its cushion (the geoms `under`)."""
    import numpy as np

    force = np.zeros(6)
    total = moment = 0.0
    origin, frame = data.geom_xpos[seat], data.geom_xmat[seat].reshape(3, 3)
    for i in range(data.ncon):
        contact = data.contact[i]
        if contact.geom1 not in under and contact.geom2 not in under:
            continue
        mujoco.mj_contactForce(model, data, i, force)
        total += abs(force[0])
        moment += abs(force[0]) * float(frame[:, 0] @ (contact.pos - origin))
    return total, (moment / total if total else math.nan)


def measure(params: dict, loops: int, halved: bool, profile: Path) -> dict:
    """One run of move_forward in the scene `params`, with the thresholds of the folder
    `profile` (C_3 halved if `halved`)."""
    program, diagnostics = Loader().program(REPO / "motions" / "move_forward.sw", profile,
                                            missing_is_error=True)
    if program is None:
        raise SystemExit(diagnostics[0].message)
    robot = program.robots["musashi_olegs"]
    motion = program.motions["move_forward"]
    taught = next(s.primary.threshold.value.value for s in motion.states
                  if s.name == "lean_fwd")
    c3 = taught / 2 if halved else taught
    ticks: list[dict] = []
    with Session(robot, "sim", sim_params=params) as session:
        sim = session.backend
        mujoco, model, data = sim.mujoco, sim.model, sim.data
        seat = model.geom("seat_top").id
        under = {seat} | {g for g in range(model.ngeom)
                          if (model.geom(g).name or "").startswith(("l_cushion", "r_cushion"))}
        pads = [model.geom(f"{s}_pad{i}").id for s in "lr" for i in range(4)]
        radius = model.geom_size[pads[0]][0]
        torso = model.body("torso").id
        pitch_adr = model.joint("pelvis_pitch").qposadr[0]

        def pitch(body: int) -> float:  # forward lean of a body's z axis, degrees
            r = data.xmat[body].reshape(3, 3)
            return math.degrees(math.atan2(r[0, 2], r[2, 2]))

        def record(tick):
            if tick["state"] not in ("lean_fwd", "bend_knees"):
                return
            sensors = tick["sensors"]
            row = {"loop": tick["loop"], "state": tick["state"], "t_s": round(tick["time"], 2),
                   "u": round(tick["u"], 2),
                   "foot_load_n": round(sensors["F_lfoot"] + sensors["F_rfoot"], 1),
                   "sole_x_mm": round(1000 * float(data.geom_xpos[pads[0]][0]), 1),
                   "chair_x_mm": round(1000 * tick["pose"]["x"], 1)}
            if tick["state"] == "lean_fwd":
                load, cop = _seat_contacts(model, data, mujoco, seat, under)
                row.update({
                    "torso_pitch_deg": round(pitch(torso), 2),
                    "pelvis_pitch_deg": round(math.degrees(data.qpos[pitch_adr]), 2),
                    "foot_height_mm": round(1000 * (min(data.geom_xpos[p][2] for p in pads)
                                                    - radius), 1),
                    "seat_load_n": round(load, 1), "seat_cop_x_mm": round(1000 * cop, 1)})
            ticks.append(row)

        session.attach(record)
        result = session.run(session.plan(program, "move_forward", loops, {"lean_fwd": c3}))
    return {"C_3_n": round(c3, 1), "per_loop_dx_m": [round(lp.dx, 4) for lp in result.per_loop],
            "faults": result.faults, "loops": summary(ticks), "ticks": ticks}


def summary(ticks: list[dict]) -> list[dict]:
    """Per loop: the touchdown, the largest rise of the feet's load in one tick of
    lean_fwd, the load the pull began with and its least, the soles' slide, the travel."""
    out = []
    for n in sorted({t["loop"] for t in ticks}):
        lean = [t for t in ticks if t["loop"] == n and t["state"] == "lean_fwd"]
        pull = [t for t in ticks if t["loop"] == n and t["state"] == "bend_knees"]
        down = next((t for t in lean if t["foot_load_n"] > 1.0), None)
        rises = [b["foot_load_n"] - a["foot_load_n"] for a, b in zip(lean, lean[1:])]
        row = {"loop": n, "touchdown_T_p_deg": down and down["u"],
               "touchdown_load_n": down and down["foot_load_n"],
               "largest_rise_n_per_tick": round(max(rises), 1) if rises else None}
        if pull:
            row.update({"pull_start_load_n": pull[0]["foot_load_n"],
                        "pull_least_load_n": min(t["foot_load_n"] for t in pull),
                        "soles_slid_mm": round(pull[-1]["sole_x_mm"] - pull[0]["sole_x_mm"], 1),
                        "chair_moved_mm": round(pull[-1]["chair_x_mm"] - pull[0]["chair_x_mm"],
                                                1)})
        out.append(row)
    return out


def plot(scenes: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    styles = ("-o", "--s")
    for k, ((label, runs), style) in enumerate(zip(list(scenes.items())[:2], styles)):
        color = f"C{k}"
        lean = [t for t in runs["taught"]["ticks"] if t["loop"] == 1 and t["state"] == "lean_fwd"]
        x = [t["u"] for t in lean]
        axes[0, 0].plot(x, [t["foot_load_n"] for t in lean], style, color=color, ms=3,
                        label=label)
        axes[1, 0].plot(x, [t["foot_height_mm"] for t in lean], style, color=color, ms=3,
                        label=label)
        axes[0, 1].plot(x, [t["seat_cop_x_mm"] for t in lean], style, color=color, ms=3,
                        label=f"{label}: centre of pressure")
        axes[0, 1].plot(x, [t["pelvis_pitch_deg"] * 10 for t in lean], ":", color=color,
                        label=f"{label}: pelvis pitch x10 (deg)")
        for key, alpha in (("taught", 1.0), ("halved", 0.45)):
            run = runs[key]
            pull = [t for t in run["ticks"] if t["loop"] == 1 and t["state"] == "bend_knees"]
            axes[1, 1].plot([t["u"] for t in pull], [t["foot_load_n"] for t in pull], style,
                            color=color, ms=3, alpha=alpha, label=f"{label}, C_3 "
                            f"{run['C_3_n']} N: {run['per_loop_dx_m'][0]:+.3f} m")
    axes[0, 0].set_ylabel("feet's load (N)")
    axes[1, 0].set_ylabel("lowest sole above the floor (mm)")
    axes[0, 1].set_ylabel("mm forward on the seat; deg x10")
    axes[1, 1].set_ylabel("feet's load in the pull (N)")
    for ax in (axes[0, 0], axes[1, 0], axes[0, 1]):
        ax.set_xlabel("commanded torso pitch T-p (deg), lean_fwd, loop 1")
    axes[1, 1].set_xlabel("commanded knee K-p (deg), bend_knees, loop 1")
    for ax in axes.flat:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("move_forward in the simulator: how the feet take the weight, and hold the pull")
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=3)
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    parser.add_argument("--compare", action="append", default=[],
                        metavar="LABEL:PATH=VALUE,...",
                        help="another scene: the first with these values set (repeatable)")
    parser.add_argument("--plot", type=Path, metavar="PNG")
    args = parser.parse_args()
    params = changed(load_params(), args.set)
    scenes = {"sim.yaml" + ("".join(f", {s}" for s in args.set)): params}
    for compare in args.compare:
        label, _, settings = compare.partition(":")
        scenes[label] = changed(params, settings.split(","))
    out = {}
    with tempfile.TemporaryDirectory() as scratch:
        for k, (label, scene) in enumerate(scenes.items()):
            profile = Path(scratch) / str(k)
            profile.mkdir()
            lab = _Lab(REPO / "motions", "sim", scene)
            lab.teach("move_forward", profile / "move_forward.thresholds.yaml")
            out[label] = {"taught": measure(scene, args.loops, False, profile),
                          "halved": measure(scene, args.loops, True, profile)}
    if args.plot:
        plot(out, args.plot)
    print(json.dumps({"bench": "loading", "scenes": out}, indent=1))


if __name__ == "__main__":
    main()
