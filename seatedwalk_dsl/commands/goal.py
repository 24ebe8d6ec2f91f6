"""What `sw plan` and `sw go` share: the goal and the start, the model, the map, the
tolerance, the chair's footprint, and the plan's picture."""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

from ..paths import check_output, display_name
from ..usage import UsageError

REPO = Path(__file__).resolve().parents[2]  # a checkout's motions/ sit beside the package


def arguments(parser) -> None:
    parser.add_argument("--to", nargs=3, type=_number, required=True,
                        metavar=("X", "Y", "YAW_DEG"),
                        help="the goal pose in the map's frame: x, y (m), yaw (deg); without "
                        "--map and --from, x forward and y left of the chair's start")
    parser.add_argument("--from", dest="start", nargs=3, type=_number, default=[0.0, 0.0, 0.0],
                        metavar=("X", "Y", "YAW_DEG"),
                        help="where the chair is on the map (default 0 0 0)")
    parser.add_argument("--map", metavar="MAP.yaml",
                        help="occupancy grid in the ROS map_server format (YAML + PGM); "
                        "default: no obstacles")
    parser.add_argument("--model", metavar="FILE",
                        help="motion model (sw model; default motions/models/<backend>.yaml)")
    parser.add_argument("--tol", type=tolerance, default=(0.05, 5.0), metavar="DIST,ANGLE",
                        help="how close is reached, e.g. 5cm,5deg (the default)")
    parser.add_argument("--radius", type=_radius, metavar="M",
                        help="the chair's footprint, a disc (default: the robot "
                        "description's chair.radius_m)")
    parser.add_argument("--margin", type=_margin, default=0.05, metavar="M",
                        help="room the planned path keeps beyond the footprint, for loops that "
                        "do not go exactly as predicted (default 0.05 m)")
    parser.add_argument("--picture", metavar="PNG", help="draw the plan over the map")
    parser.add_argument("--json", action="store_true", help="print the result as one JSON object")


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value) or abs(value) > 1e6:
        raise argparse.ArgumentTypeError(f"not a finite number within 1e6: {text!r}")
    return value


def _radius(text: str) -> float:
    value = _number(text)
    if not 0 < value <= 5:
        raise argparse.ArgumentTypeError(f"a radius above 0 and at most 5 m, not {text}")
    return value


def _margin(text: str) -> float:
    value = _number(text)
    if not 0 <= value <= 1:
        raise argparse.ArgumentTypeError(f"a margin from 0 to 1 m, not {text}")
    return value


_TOL = re.compile(r"\s*([0-9]*\.?[0-9]+)\s*(m|cm|mm)\s*,\s*([0-9]*\.?[0-9]+)\s*(deg|rad)\s*")


def tolerance(text: str) -> tuple[float, float]:
    """`5cm,5deg` -> (0.05 m, 5.0 deg)."""
    match = _TOL.fullmatch(text)
    if not match:
        raise argparse.ArgumentTypeError(f"write a distance and an angle, e.g. 5cm,5deg, "
                                         f"not {text!r}")
    dist = float(match.group(1)) * {"m": 1.0, "cm": 0.01, "mm": 0.001}[match.group(2)]
    angle = float(match.group(3)) * (1.0 if match.group(4) == "deg" else 180 / math.pi)
    if not (0.005 <= dist <= 10 and 0.5 <= angle <= 180):  # finer: no loop repeats that well
        raise argparse.ArgumentTypeError(f"a distance from 5 mm to 10 m and an angle from "
                                         f"0.5 to 180 deg, not {text!r}")
    return dist, angle


def poses(args):
    from ..navigation.geometry import Pose2

    return Pose2(*args.start), Pose2(*args.to)


def model(args, backend: str):
    """The model `--model` names, or the one shipped for `backend`."""
    from ..navigation.model import ModelError, load

    if args.model:
        path = Path(args.model)
    else:
        here = Path("motions/models") / f"{backend}.yaml"
        path = here if here.is_file() else REPO / here
        if not path.is_file():
            raise UsageError(f"no model for --robot {backend} (motions/models/{backend}.yaml): "
                             f"build one with `sw sweep ... --robot {backend}` and `sw model "
                             "LOG... --out FILE`, and give it with --model FILE")
    try:
        found = load(path)
    except ModelError as err:
        raise UsageError(str(err)) from None
    if found.data.backend != backend and args.model is None:
        raise UsageError(f"{display_name(path)} is a model of the {found.data.backend} backend, "
                         f"not {backend}")
    for name in found.data.motions:
        file = found.motion_file(name)
        if not file.is_file():
            raise UsageError(f"{display_name(path)}: the file of `{name}`, {file}, is not there")
    return found


def grid(args):
    """The map `--map` names, or None."""
    if not args.map:
        return None
    from ..navigation.grid import MapError, load

    try:
        return load(Path(args.map))
    except MapError as err:
        raise UsageError(str(err)) from None


def radius(args, found) -> float:
    """`--radius`, or the chair's in the robot description the model's motions name."""
    if args.radius is not None:
        return args.radius
    return robot(found).chair.radius_m


def robot(found):
    """The robot description of the model's robot: a built-in one, or the one its first
    motion's file names."""
    from ..robot import BUILTIN, builtin

    if found.data.robot in BUILTIN:
        return builtin(found.data.robot)
    from ..loader import Loader

    first = next(iter(found.data.motions))
    program, _ = Loader().program(found.motion_file(first), with_thresholds=False)
    if program is None or not program.robots:
        raise UsageError(f"the robot of the model, {found.data.robot}, cannot be read")
    return next(iter(program.robots.values()))


def plan_problem(err, radius: float, margin: float) -> str:
    """A `PlanError` as the user reads it: the footprint the plan kept is the chair's and
    the margin, said apart."""
    return str(err).replace(f"footprint {radius + margin:.2f} m",
                            f"footprint {radius:.2f} m and --margin {margin:g} m")


def check_picture(args) -> None:
    if args.picture:
        if Path(args.picture).suffix.lower() != ".png":
            raise UsageError(f"--picture {args.picture}: a picture is a PNG (name it .png)")
        try:
            check_output(args.picture, "picture")
        except OSError as err:
            raise UsageError(f"--picture: {err}") from None


def pose_json(pose) -> dict:
    return {"x": round(pose.x, 4), "y": round(pose.y, 4), "yaw_deg": round(pose.yaw_deg, 2)}


def step_json(step) -> dict:
    return {"motion": step.motion,
            "params": {} if step.param is None else {step.param: [step.value, step.unit]},
            "predicted": {"dx": round(step.mean[0], 4), "dy": round(step.mean[1], 4),
                          "dyaw_deg": round(step.mean[2], 2),
                          "duration_s": round(step.duration_s, 2)}}


def plan_json(found_plan) -> dict:
    from ..navigation.write import items

    return {"items": [{"item": item, "loops": n} for item, n in items(found_plan.steps)],
            "steps": [step_json(s) for s in found_plan.steps],
            "poses": [pose_json(p) for p in found_plan.poses],
            "time_s": round(found_plan.time_s, 2)}
