"""`sw plan`: the fastest sequence of motion loops that reaches a pose, around a map's
obstacles, as a `.sw` file and a picture."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..paths import check_output, display_name
from ..render import printable
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError
from . import goal


def arguments(parser) -> None:
    parser.description = (
        "Compose the motions of a model (sw model) into a sequence of loops, each with its "
        "parameter's value, that reaches the goal pose within the tolerance, fastest first, "
        "with the chair's footprint (a disc) never touching an occupied or unknown cell of "
        "the map along the predicted path. Writes the sequence as a .sw file (--out; "
        "printed without), which sw run runs.")
    parser.epilog = ("example: sw plan --to 1.14 -0.18 -23 --map motions/maps/lab.yaml --out "
                     "runs/bag.sw --picture runs/bag.png. exit status: 0 planned, 1 no plan "
                     "(unreachable, off the map, in an obstacle), 2 usage")
    goal.arguments(parser)
    from ..runtime.backends import KINDS

    parser.add_argument("--robot", choices=KINDS, default="mock",
                        help="the backend whose model is the default (default: mock)")
    parser.add_argument("--out", metavar="FILE.sw", help="write the sequence here")
    parser.add_argument("--name", default="to_goal", metavar="NAME",
                        help="the sequence's name (default: to_goal)")


def run(args) -> int:
    from ..navigation.planner import PlanError, plan
    from ..navigation.write import sequence

    if args.out:
        if not args.out.endswith(".sw"):
            raise UsageError(f"--out {args.out}: the sequence is a .sw file (name it .sw)")
        try:
            check_output(args.out, "sequence")
        except OSError as err:
            raise UsageError(f"--out: {err}") from None
    if not args.name.isidentifier():
        raise UsageError(f"--name {args.name}: not a name (letters, digits, _)")
    goal.check_picture(args)
    found = goal.model(args, args.robot)
    grid = goal.grid(args)
    start, target = goal.poses(args)
    radius = goal.radius(args, found)
    try:
        made = plan(found.actions(), start, target, grid=grid, radius=radius + args.margin,
                    tol_m=args.tol[0], tol_deg=args.tol[1])
    except PlanError as err:
        print(printable(f"sw plan: error: {goal.plan_problem(err, radius, args.margin)}"),
              file=sys.stderr)
        return EXIT_ERRORS
    files = {name: found.motion_file(name) for name in found.data.motions}
    out = Path(args.out) if args.out else None
    text = None
    if made.steps:
        hint = f"sw run {display_name(out) if out else 'FILE.sw'}" + (
            f" --robot {found.data.backend}" if found.data.backend != "mock" else "") + (
            f" --thresholds {found.thresholds().resolve()}" if found.thresholds() else "")
        text = sequence(made, files, out, args.name, start, target, hint)
    if out is not None and text is not None:
        from ..atomic import write_atomic

        try:
            write_atomic(out, text)
        except OSError as err:
            raise UsageError(f"--out: cannot write {args.out}: {err.strerror or err}") from None
    if args.picture:
        _picture(args, grid, start, target, [made.poses], None, radius,
                 f"sw plan: {len(made.steps)} loops, {made.time_s:.0f} s predicted")
    if args.json:
        print(json.dumps({"goal": goal.pose_json(target), "start": goal.pose_json(start),
                          "model": display_name(found.path), "map": args.map,
                          "radius_m": radius, **goal.plan_json(made),
                          "out": args.out, "picture": args.picture}, indent=2))
        return EXIT_OK
    if text is None:
        print(f"already within {args.tol[0] * 100:g} cm and {args.tol[1]:g} deg of the goal: "
              "nothing to run" + (f"; {args.out} not written" if args.out else ""))
        return EXIT_OK
    if out is None:
        sys.stdout.write(text)
        return EXIT_OK
    end = made.poses[-1]
    print(f"{len(made.steps)} loops, {made.time_s:.0f} s predicted, ending at x {end.x:+.3f} m "
          f"y {end.y:+.3f} m yaw {end.yaw_deg:+.1f} deg: {display_name(out)}")
    if args.picture:
        print(f"  picture: {args.picture}")
    return EXIT_OK


def _picture(args, grid, start, target, planned, driven, radius, title: str = "") -> None:
    from ..navigation.picture import draw

    try:
        draw(Path(args.picture), grid, start, target, planned, driven, radius=radius,
             title=title, tol_m=args.tol[0])
    except OSError as err:
        raise UsageError(f"--picture: cannot write {args.picture}: {err.strerror or err}") \
            from None
