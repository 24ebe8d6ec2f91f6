"""`sw go`: reach a pose closed loop. One loop at a time: read the chair's pose, plan from
it to the goal (`sw plan`'s search), run the plan's first loop, and again, until the chair
is within the tolerance of the goal."""

from __future__ import annotations

import json
import math
import sys
from datetime import datetime, timezone
from pathlib import Path

from ..paths import display_name
from ..render import printable, render
from ..usage import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, UsageError
from . import goal, live, moving, options


def arguments(parser) -> None:
    parser.description = (
        "Reach a goal pose by composing a model's motions, closed loop: read the chair's "
        "pose (the mock's and the simulator's own; on hardware the config's `odometry:` "
        "source), plan from it to the goal as sw plan does, run the plan's first loop, and "
        "plan again after every loop, until the chair is within the tolerance. Logs every "
        "tick as sw run does; --picture draws the plans against the path driven.")
    parser.epilog = ("example: sw go --to 1.14 -0.18 -23 --map motions/maps/lab.yaml. "
                     "exit status: 0 the goal reached within the tolerance, 1 not reached "
                     "(no plan, a fault, --max-loops run out, or a collision with the map), "
                     "2 usage, 130 interrupted (e-stop, Ctrl-C, SIGTERM)")
    goal.arguments(parser)
    moving.backend_arguments(parser, fast="simulated clock (default on mock and sim)",
                             realtime="wall clock (always on hardware)")
    parser.add_argument("--mock-params", metavar="FILE", help="mock: model parameters file")
    parser.add_argument("--rate", type=options.control_rate, metavar="HZ",
                        help="control rate instead of the motions' (as for sw run; the model's "
                        "loops were measured at their own rate)")
    parser.add_argument("--max-loops", type=options.positive_int, default=100, metavar="N",
                        help="give up after this many loops (default 100)")
    parser.add_argument("--max-miss", type=goal.tolerance, metavar="DIST,ANGLE",
                        help="stop when a loop ends this far from where its plan predicted: "
                        "a jump of the odometry, a chair held or pushed (default: farther "
                        "than the model's longest loop goes, plus 10 cm and 10 deg)")
    parser.add_argument("--open-loop", action="store_true",
                        help="plan once and run the whole plan without planning again (to "
                        "compare against closed loop); the pose is still read, to stop at the "
                        "goal, at an obstacle of the map or at a loop far from its prediction")
    moving.log_arguments(parser, "runs/go-<UTC time>.jsonl")


class _Loops:
    """The programs of the model's loops, each (motion, value) compiled once."""

    def __init__(self, found, args):
        self.found, self.args, self.cache = found, args, {}
        self.thresholds = found.thresholds()

    def program(self, step):
        key = (step.motion, step.value)
        if key not in self.cache:
            params = [] if step.param is None else [f"{step.param}={step.value!r}{step.unit}"]
            file = self.found.motion_file(step.motion)
            loader, program, diagnostics = options.load_program(
                str(file), str(self.thresholds) if self.thresholds else None,
                rate_hz=self.args.rate, params=params)
            if program is None:
                print(render(diagnostics, "full", loader.sources, 1), file=sys.stderr)
                raise UsageError(f"{step.label()} does not check ({display_name(file)})")
            if step.motion not in program.motions:
                raise UsageError(f"{display_name(file)} has no motion `{step.motion}` (the "
                                 "model names it)")
            self.cache[key] = program
        return self.cache[key]


def run(args) -> int:
    from ..navigation.geometry import Pose2, compose, error, relative
    from ..navigation.planner import PlanError, plan
    from ..runtime.engine import EStop
    from ..runtime.session import SessionError
    from .run import missing_thresholds, summary

    moving.check_backend_args(args)
    mock_params = options.input_path("--mock-params", args.mock_params)
    config = options.input_path("--config", args.config)
    goal.check_picture(args)
    found = goal.model(args, args.robot)
    grid = goal.grid(args)
    start, target = goal.poses(args)
    radius = goal.radius(args, found)
    robot = goal.robot(found)
    actions = found.actions()
    max_miss = args.max_miss or (
        max(math.hypot(a.mean[0], a.mean[1]) for a in actions) + 0.1,
        max(abs(a.mean[2]) for a in actions) + 10.0)
    loops = _Loops(found, args)
    for step in {(a.motion, a.value): a for a in actions}.values():
        program = loops.program(step)  # every loop checked before the first moves
        missing = missing_thresholds(program, [program.motions[step.motion]], {})
        if missing:
            where = found.data.thresholds or "beside each motion"
            raise UsageError(f"taught thresholds without a value: {', '.join(missing)} (the "
                             f"model's thresholds: {where})")
    stamp = datetime.now(timezone.utc).strftime("%Y%m%d-%H%M%S")
    log = moving.open_log(args.log, Path("runs") / f"go-{stamp}.jsonl")
    if not args.no_mcap:
        from ..paths import check_output

        try:
            check_output(log.path.with_suffix(".mcap"), "MCAP file")
        except OSError as err:
            log.discard()
            raise UsageError(f"--log: {err}") from None
    bag = moving.ros2_bag(args, log)
    tol_m, tol_deg = args.tol
    plans, driven, done = [], [start], []
    problem, reached = None, False
    result = None
    try:
        with moving.session_for(args, robot, mock_params, config) as session:
            origin = session.backend.pose()
            if origin is None:
                log.discard()
                raise UsageError("the chair's pose is unknown on this backend (on hardware, "
                                 "name an `odometry:` source in the config): sw go needs it")
            first = next(iter(loops.cache.values()))
            # absolute: `sw model` may read the log from another folder
            header = {"plan": "go", "file": str(found.motion_file(actions[0].motion).resolve()),
                      "files": {m: str(found.motion_file(m).resolve())
                                for m in found.data.motions},
                      "robot": robot.name, "backend": args.robot,
                      "clock": "simulated" if session.clock.simulated else "wall",
                      "balance": not args.no_balance,
                      "rates_hz": [first.motions[actions[0].motion].rate_hz], "items": [],
                      "states": _states(session, loops, actions),
                      "go": {"goal": list(target), "from": list(start), "tol": [tol_m, tol_deg],
                             "model": display_name(found.path), "map": args.map,
                             "open_loop": args.open_loop},
                      "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}
            if found.data.thresholds:
                header["thresholds"] = display_name(found.thresholds())
            try:
                log.start(header)
            except OSError as err:
                raise SessionError(str(err)) from None
            session.attach(log)
            shown = live.go_live(args, session, header)
            session.note_signals()
            if grid is not None:  # every tick: the footprint on the map, or a safe stop
                session.attach(_MapWatch(grid, radius, start))

            def pose_now() -> Pose2:
                p = session.backend.pose()
                return compose(start, *relative(Pose2(origin.x, origin.y, origin.yaw_deg),
                                                Pose2(p.x, p.y, p.yaw_deg)))

            queue, room = [], radius + args.margin
            stopped = None  # a signal between loops, while nothing moved
            while True:
                here = pose_now()
                dist, turn = error(here, target)
                if dist <= tol_m and turn <= tol_deg:
                    reached = True
                    break
                if len(done) >= args.max_loops:
                    problem = f"not reached after {len(done)} loops (--max-loops)"
                    break
                if queue and not args.open_loop and not _still_reaches(
                        queue, here, target, grid, room, tol_m, tol_deg):
                    queue = []  # the loops drifted from the plan: plan again from here
                if not queue:
                    if args.open_loop and plans:
                        problem = "the open-loop plan has run to its end"
                        break
                    try:
                        made, room = _plan_from(plan, actions, here, target, grid, radius,
                                                args.margin, tol_m, tol_deg)
                    except PlanError as err:
                        problem = goal.plan_problem(err, radius, args.margin)
                        if done:  # the start of this plan is where the last loop ended
                            problem = problem.replace("the start (", "the chair's pose after "
                                                      f"loop {len(done)} (")
                        break
                    plans.append(made)
                    queue = list(made.steps)
                step = queue.pop(0)
                try:  # a signal noted while planning is raised before the loop moves
                    result = _run(session, loops.program(step), step.motion, result)
                except (KeyboardInterrupt, EStop):
                    stopped = f"e-stop: {session.signalled} between loops"
                    break
                after = pose_now()
                done.append((step, here, after))
                driven.append(after)
                if result.faults:
                    break
                missed = _missed(compose(here, *step.mean), after, max_miss)
                if missed:
                    problem = missed
                    break
            final = pose_now()
            report = summary(result, "go", args.robot, display_name(log.path)) if result else \
                {"motion": "go", "robot": args.robot, "loops": 0, "ticks": 0, "duration_s": 0.0,
                 "final_pose": None, "per_loop": [], "faults": [],
                 "log": display_name(log.path)}
            dist, turn = error(final, target)
            report.update({
                "goal": goal.pose_json(target), "start": goal.pose_json(start),
                "final_pose": goal.pose_json(final),
                "error": {"dist_m": round(dist, 4), "yaw_deg": round(turn, 2)},
                "reached": reached, "problem": problem or stopped, "open_loop": args.open_loop,
                "items": [{"motion": s.motion, "loops": 1,
                           **({"params": {s.param: [s.value, s.unit]}} if s.param else {})}
                          for s, _, _ in done],
                "driven": [{"before": goal.pose_json(b), "after": goal.pose_json(a),
                            "predicted": goal.pose_json(compose(b, *s.mean))}
                           for s, b, a in done],
                "plans": [goal.plan_json(p) for p in plans]})
            log.close(report)
            shown.finish(report)
            # still in the session: a signal now is noted, it cannot cut the files short
            moving.write_outputs("go", args, log, bag, robot.angle_unit)
            if args.picture:
                from .plan import _picture

                verdict = "reached" if reached else "not reached"
                _picture(args, grid, start, target, [p.poses for p in plans], driven, radius,
                         f"sw go{' --open-loop' if args.open_loop else ''}: {verdict} in "
                         f"{_count(len(done), 'loop')}, {_count(len(plans), 'plan')}")
            if args.json:
                print(json.dumps(report, indent=2))
            else:
                _print_human(report)
            signalled = session.signalled
    except SessionError as err:
        log.discard()
        raise UsageError(str(err)) from None
    except KeyboardInterrupt:  # before the first loop (then a signal is noted): nothing moved
        log.discard()
        raise
    if stopped or signalled or (result is not None and result.interrupted):
        return EXIT_INTERRUPTED
    return EXIT_OK if reached else EXIT_ERRORS


def _plan_from(plan, actions, here, target, grid, radius, margin, tol_m, tol_deg):
    """(the plan from `here`, the room it keeps): `margin` beyond the footprint; from a pose
    already inside that band (a loop went a little wide) the footprint alone, so that the
    chair can come out of it rather than stop (and the plan is kept to the room it had)."""
    from ..navigation.planner import PlanError

    try:
        return plan(actions, here, target, grid=grid, radius=radius + margin, tol_m=tol_m,
                    tol_deg=tol_deg), radius + margin
    except PlanError:
        if grid is None or margin <= 0:
            raise
        cell = grid.cell(here.x, here.y)
        if cell is None or not grid.blocked(radius + margin)[cell] or \
                grid.blocked(radius)[cell]:
            raise  # not the band: the plan's own reason stands
        return plan(actions, here, target, grid=grid, radius=radius, tol_m=tol_m,
                    tol_deg=tol_deg), radius


def _still_reaches(steps, here, target, grid, radius, tol_m, tol_deg) -> bool:
    """Whether the rest of the plan, predicted again from where the chair is, still ends
    within the tolerance without touching an obstacle. Closed loop keeps such a plan: a
    new search from a pose a few mm or a degree off could choose another way of about the
    same time, and the chair would hesitate between them."""
    from ..navigation.geometry import compose, error
    from ..navigation.planner import path_points

    pose = here
    for step in steps:
        end = compose(pose, *step.mean)
        if grid is not None and not grid.free_path(radius, path_points(
                pose, step, grid.resolution / 2)):
            return False
        pose = end
    dist, turn = error(pose, target)
    return dist <= tol_m and turn <= tol_deg


def _states(session, loops, actions) -> dict:
    """The header's states of each motion (at its first value in the model)."""
    out = {}
    for a in actions:
        if a.motion in out:
            continue
        program = loops.program(a)
        plan = session.plan(program, a.motion, 1, {})
        out.update(moving.states_of(plan.items, moving.units_of(program)))
    return out


def _run(session, program, motion, before):
    """One loop of `motion`, on from the loops before (`before`: their result, merged)."""
    plan = session.plan(program, motion, 1, {})
    result = session.run(plan, resume=True)
    if before is None:
        return result
    before.ticks = result.ticks
    before.duration_s += result.duration_s
    before.faults += result.faults
    before.per_loop += result.per_loop
    before.transitions += result.transitions
    before.final_pose = result.final_pose
    before.late_ticks += result.late_ticks
    before.interrupted = before.interrupted or result.interrupted
    return before


class _MapWatch:
    """A listener that stops the robot on the tick its footprint touches an occupied or
    unknown cell of the map (the ticks' poses are in the run's frame, whose origin is the
    start)."""

    def __init__(self, grid, radius: float, start):
        self.grid, self.blocked, self.start = grid, grid.blocked(radius), start

    def __call__(self, record: dict) -> None:
        from ..navigation.geometry import compose
        from ..runtime.results import SafeStop

        p = record["pose"]
        if p is None:
            return
        at = compose(self.start, p["x"], p["y"], p["yaw_deg"])
        cell = self.grid.cell(at.x, at.y)
        if cell is None or self.blocked[cell]:
            raise SafeStop(f"collision: the chair's footprint reached an occupied or unknown "
                           f"cell of the map at x {at.x:+.2f} m, y {at.y:+.2f} m")


def _missed(predicted, after, bound) -> str | None:
    """Why a loop that ended far from its prediction stops `sw go`, or None."""
    from ..navigation.geometry import error

    dist, turn = error(after, predicted)
    if dist <= bound[0] and turn <= bound[1]:
        return None
    return (f"the loop ended {dist * 100:.0f} cm and {turn:.0f} deg from where its plan "
            f"predicted (--max-miss {bound[0] * 100:g}cm,{bound[1]:g}deg): a jump of the "
            "odometry, or a chair held or stuck; stopped")


def _count(n: int, what: str) -> str:
    return f"{n} {what}{'' if n == 1 else 's'}"


def _print_human(report: dict) -> None:
    g, e = report["goal"], report["error"]
    verdict = "reached" if report["reached"] else "NOT reached"
    print(f"go to x {g['x']:+.3f} m, y {g['y']:+.3f} m, yaw {g['yaw_deg']:+.1f} deg on "
          f"{report['robot']}: {verdict} in {_count(len(report['items']), 'loop')}, "
          f"{report['duration_s']:.1f} s; {e['dist_m'] * 100:.1f} cm and {e['yaw_deg']:.1f} deg "
          f"from the goal ({_count(len(report['plans']), 'plan')})")
    for number, (item, moved) in enumerate(zip(report["items"], report["driven"]), 1):
        label = item["motion"] + "".join(f"({k} = {v[0]:g} {v[1]})"
                                         for k, v in item.get("params", {}).items())
        a, p = moved["after"], moved["predicted"]
        print(f"  loop {number:>2} {label}: at x {a['x']:+.3f} y {a['y']:+.3f} yaw "
              f"{a['yaw_deg']:+.1f}  (predicted x {p['x']:+.3f} y {p['y']:+.3f} yaw "
              f"{p['yaw_deg']:+.1f})")
    if report.get("problem"):
        print(printable(f"  {report['problem']}"))
    for fault in report["faults"]:
        print(printable(f"  FAULT (safe stop): {fault}"))
    print(printable(f"  log: {report['log']}"))
