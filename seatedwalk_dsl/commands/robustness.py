"""The robustness study of `sw experiments --robot sim --randomize N`: the paper's four
motions, with the thresholds taught in the simulator, replayed in N scenes drawn around
the nominal one (the ranges of sim.yaml's `randomize`), in worker processes of this
machine or as Ray tasks (the module `runner`), and summed up beside the nominal scene.

The pieces, in the order they work: `draw` (scene i of a seed), `measure` (one task: a
motion in a scene, as plain data), `study` (every task run, the report as data), `table`
(the report as text).
"""

from __future__ import annotations

import contextlib
import copy
import itertools
import json
import math
import os
import re
from pathlib import Path

from ..usage import EXIT_ERRORS, EXIT_OK, UsageError
from .experiments import LOCAL_RAY, Progress, _Lab, same_order
from .runner import LocalPool, RayTasks

# each motion's progress per loop: (the loop result's field, the paper's figure, its unit)
PAPER = {"move_forward": ("dx", 0.20, "m"), "move_backward": ("dx", -0.15, "m"),
         "rotate_left": ("dyaw_deg", 23.0, "deg"), "rotate_right": ("dyaw_deg", -23.0, "deg")}
LOOPS = 3  # loops of each run, as in the experiments E1-E3
SPREAD = (10, 90)  # the percentiles that give the spread of the progress


# -- the scenes ---------------------------------------------------------------------------

def nominal(params: dict) -> dict:
    """The scene's own parameters: sim.yaml without its `randomize` section."""
    return {key: value for key, value in params.items() if key != "randomize"}


def ranges(params: dict) -> dict[str, tuple[float, float]]:
    """sim.yaml's `randomize`: each dotted path to a number of the scene -> its factor
    range (lo, hi), 0 < lo <= hi; a path the scene does not have is an error."""
    section = params.get("randomize")
    if not isinstance(section, dict) or not section:
        raise UsageError("sim.yaml has no `randomize` ranges to draw scenes from")
    found = {}
    for path, bounds in section.items():
        path = str(path)
        if not (isinstance(bounds, list) and len(bounds) == 2 and all(map(_number, bounds))
                and 0 < bounds[0] <= bounds[1]):
            raise UsageError(f"sim.yaml randomize `{path}`: a range is [lo, hi], two factors "
                             "with 0 < lo <= hi")
        _locate(nominal(params), path)
        found[path] = (float(bounds[0]), float(bounds[1]))
    return found


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def _locate(scene: dict, path: str):
    """(the mapping or list that holds the number at `path`, its key or index)."""
    node, parts = scene, path.split(".")
    for depth, part in enumerate(parts):
        if isinstance(node, dict) and part in node:
            key = part
        elif isinstance(node, list) and re.fullmatch(r"[0-9]+", part) and int(part) < len(node):
            key = int(part)
        else:
            where = ".".join(parts[:depth])
            has = (f" (`{where}` has {', '.join(map(str, node))})"
                   if depth and isinstance(node, dict) else "")
            raise UsageError(f"sim.yaml randomize `{path}`: the scene has no "
                             f"`{'.'.join(parts[:depth + 1])}`{has}")
        if depth < len(parts) - 1:
            node = node[key]
    if not _number(node[key]):
        raise UsageError(f"sim.yaml randomize `{path}`: not a number of the scene")
    return node, key


def _value(scene: dict, path: str):
    holder, key = _locate(scene, path)
    return holder[key]


def draw(params: dict, seed: int, index: int) -> tuple[dict, dict[str, float]]:
    """Scene `index` of `seed`: (a copy of the nominal scene with every `randomize` value
    times a factor drawn uniformly from its range, the factors by path).

    The factors come from `numpy.random.default_rng([seed, index])`, in the file's order,
    so scene i is the same however many scenes are drawn and wherever it runs. A whole
    number in the scene (a count) stays one, rounded."""
    import numpy

    rng = numpy.random.default_rng([seed, index])
    scene, factors = copy.deepcopy(nominal(params)), {}
    for path, (lo, hi) in ranges(params).items():
        holder, key = _locate(scene, path)
        factors[path] = factor = float(rng.uniform(lo, hi))
        value = holder[key] * factor
        holder[key] = round(value) if isinstance(holder[key], int) else value
    return scene, factors


# -- one task -----------------------------------------------------------------------------

def measure(program, motion: str, params: dict, loops: int = LOOPS) -> dict:
    """`motion` of `program` run for `loops` loops in the scene `params`, balancer on:
    its first fault (or None), the loops it completed, its mean progress per loop (dx in
    m or dyaw in deg, as PAPER says; None without a loop) and the mean |d| of the buttock
    imbalance d = F_lhip - F_rhip over its ticks (raw; None without a reading).

    A task: it runs in a worker process or a Ray worker, and returns plain data."""
    from ..runtime.session import Session

    robot = program.robots[program.motions[motion].robot]
    imbalance: list[float] = []

    def record(tick):
        sensors = tick["sensors"]
        if not math.isnan(sensors["F_lhip"]):
            imbalance.append(abs(sensors["F_lhip"] - sensors["F_rhip"]))

    with Session(robot, "sim", sim_params=params, balance=True) as session:
        session.attach(record)
        result = session.run(session.plan(program, motion, loops))
    if result.interrupted:
        raise KeyboardInterrupt  # not a result: the run was cut short
    per_loop = [getattr(loop, PAPER[motion][0]) for loop in result.per_loop]
    return {"fault": result.faults[0] if result.faults else None, "loops": result.loops,
            "progress": _mean(per_loop), "imbalance": _mean(imbalance)}


def _mean(values):
    return float(sum(values) / len(values)) if values else None


# -- the study ----------------------------------------------------------------------------

class StudyProgress(Progress):
    """One plain line on `stream` as the study starts and as each scene is done."""

    def start(self, scenes: int, runs: int, where: str) -> None:
        self.started = self.clock()
        self._say(f"the nominal scene and {scenes} drawn around it: {runs} runs {where} ...")

    def scene(self, index: int | None, succeeded: int, motions: int, done: int,
              total: int) -> None:
        name = "nominal scene" if index is None else f"scene {index}"
        self._say(f"{name}: {succeeded}/{motions} motions succeed ({done}/{total} scenes, "
                  f"{self.clock() - self.started:.1f} s)")


def study(folder: Path, scenes: int, seed: int, runner, *, motions=tuple(PAPER),
          loops: int = LOOPS, progress: StudyProgress | None = None) -> dict:
    """The report of `motions` (of `folder`, thresholds of `folder/sim/`) in the nominal
    scene and in scenes 0..scenes-1 of `seed`, their tasks run by `runner`: plain data,
    the same whichever runner ran them."""
    from ..runtime.backends.scene import load_params
    from ..runtime.session import SessionError

    lab = _Lab(folder, "sim")
    programs = {name: lab.program(name) for name in motions}
    params = load_params()
    spans = ranges(params)
    drawn: list[dict] = []
    _simulable(next(iter(programs.values())), params, seed, scenes)

    def calls():
        for name in motions:
            yield (None, name), (programs[name], name, nominal(params), loops)
        for index in range(scenes):
            scene, factors = draw(params, seed, index)
            values = {path: _value(scene, path) for path in spans}
            drawn.append({"scene": index, "factors": factors, "values": values, "motions": {}})
            for name in motions:
                yield (index, name), (programs[name], name, scene, loops)

    results: dict = {None: {}}
    count = itertools.count(1)

    def done(key, result):
        index, name = key
        entry = results[None] if index is None else drawn[index]["motions"]
        entry[name] = {**result, "success": _success(name, result)}
        if len(entry) == len(motions):
            succeeded = sum(r["success"] for r in entry.values())
            if progress:
                progress.scene(index, succeeded, len(motions), next(count), scenes + 1)

    try:
        with runner:
            if progress:
                progress.start(scenes, (scenes + 1) * len(motions), runner.where)
            runner.run(measure, calls(), done)
    except SessionError as err:
        raise UsageError(f"a scene cannot be simulated: {err}") from None
    for entry in [results[None]] + [d["motions"] for d in drawn]:  # in the motions' order
        entry.update({name: entry.pop(name) for name in motions})
    return {"study": {"scenes": scenes, "seed": seed, "loops": loops,
                      "ranges": {path: list(span) for path, span in spans.items()}},
            "nominal": results[None], "scenes": drawn,
            "summary": {name: _summary(name, results[None][name],
                                       [d["motions"][name] for d in drawn])
                        for name in motions}}


def _simulable(program, params: dict, seed: int, scenes: int) -> None:
    """Every scene to be drawn builds (the scene's own checks), or a usage error naming the
    first that does not, before anything runs."""
    from ..runtime.backends.scene import SceneError, scene_xml

    robot = next(iter(program.robots.values()))
    for index in range(scenes):
        scene, factors = draw(params, seed, index)
        try:
            scene_xml(robot, scene)
        except SceneError as err:
            drawn = ", ".join(f"{path} x{f:.3g}" for path, f in factors.items())
            raise UsageError(f"scene {index} of seed {seed} cannot be simulated: {err} "
                             f"(its factors: {drawn}); narrow sim.yaml's randomize ranges"
                             ) from None


def _success(motion: str, result: dict) -> bool:
    """No fault, and the mean progress per loop the paper's direction and order."""
    return result["fault"] is None and result["progress"] is not None \
        and same_order(result["progress"], PAPER[motion][1])


def _summary(motion: str, nominal_result: dict, drawn: list[dict]) -> dict:
    _, paper, unit = PAPER[motion]
    succeeded = sum(r["success"] for r in drawn)
    low, high = SPREAD
    return {"paper": paper, "unit": unit,
            "nominal": {"success": nominal_result["success"],
                        "progress": nominal_result["progress"]},
            "success": {"count": succeeded, "of": len(drawn), "rate": succeeded / len(drawn)},
            "progress": _percentiles([r["progress"] for r in drawn],
                                     {"median": 50, f"p{low}": low, f"p{high}": high}),
            "imbalance": _percentiles([r["imbalance"] for r in drawn],
                                      {"median": 50, "max": 100})}


def _percentiles(values: list, named: dict[str, float]) -> dict:
    """The percentiles `named` (name -> percentile) of the values that are not None, and
    how many those are (`of`)."""
    import numpy

    values = [v for v in values if v is not None]
    return {**{name: float(numpy.percentile(values, q)) if values else None
               for name, q in named.items()}, "of": len(values)}


# -- the report as text -------------------------------------------------------------------

def table(report: dict) -> str:
    """The report as text: what was drawn and how it is judged, then a row per motion."""
    import textwrap

    s = report["study"]
    low, high = SPREAD
    drawn = ", ".join(f"{path} x{lo:g}-{hi:g}" for path, (lo, hi) in s["ranges"].items())
    head = ["motion", "paper", "nominal", "ok", "success", "progress", f"{low}th-{high}th",
            "|d| median", "|d| max"]
    rows = []
    for name, m in report["summary"].items():
        unit, p, d, won = m["unit"], m["progress"], m["imbalance"], m["success"]
        spread = (f"{_figure(p[f'p{low}'], unit, False)} .. {_figure(p[f'p{high}'], unit)}"
                  if p["of"] else "-")
        fewer = f" ({p['of']} of {won['of']})" if 0 < p["of"] < won["of"] else ""
        rows.append([name, _paper(m["paper"], unit), _figure(m["nominal"]["progress"], unit),
                     "yes" if m["nominal"]["success"] else "NO",
                     f"{won['count']}/{won['of']} ({won['rate']:.0%})",
                     _figure(p["median"], unit) + fewer, spread, _raw(d["median"]),
                     _raw(d["max"])])
    widths = [max(len(c[k]) for c in [head] + rows) for k in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(line, widths)).rstrip()
             for line in [head] + rows]
    return "\n".join([
        f"robustness of the paper's motions, thresholds taught in the simulator: {s['loops']} "
        "loops each, balancer on,",
        f"in the nominal scene and in {s['scenes']} scenes drawn around it (seed {s['seed']}): "
        "in each, these values times",
        "a factor drawn uniformly from its range:",
        textwrap.fill(drawn, 96, initial_indent="  ", subsequent_indent="  "),
        "ok, success: no fault, and a mean progress per loop of the paper's direction, within "
        "5x of its size",
        f"progress: a run's mean per loop (dx, or yaw); its median and {low}th-{high}th "
        "percentile over the",
        "  scenes that completed a loop",
        "|d|: a run's mean buttock imbalance |F_lhip - F_rhip| (raw); over the scenes, the median "
        "and the max", ""] + lines)


def _paper(value: float, unit: str) -> str:
    return f"{value:+.2f} m" if unit == "m" else f"{value:+.0f} deg"


def _figure(value, unit: str, with_unit: bool = True) -> str:
    if value is None:
        return "-"
    text = f"{value:+.3f}" if unit == "m" else f"{value:+.1f}"
    return f"{text} {unit}" if with_unit else text


@contextlib.contextmanager
def _terminate_as_interrupt():
    """SIGTERM and SIGHUP (a terminal closed) stop a study as Ctrl-C does: the runs under way
    stop, the rest never start, the workers (or the local Ray instance) exit, exit 130."""
    import signal

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    before = {sig: signal.signal(sig, interrupt) for sig in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for sig, handler in before.items():
            signal.signal(sig, handler)


def _raw(value) -> str:
    return "-" if value is None else f"{value:.3f}"


# -- the command --------------------------------------------------------------------------

def run(args) -> int:
    """`sw experiments --robot sim --randomize N`: exit 0 once the study has run, 1 if a
    motion fails in the nominal scene itself (the taught thresholds do not fit it)."""
    import importlib.util

    if args.robot != "sim":
        raise UsageError("--randomize draws scenes of the simulator: give --robot sim too")
    if args.ray is not None and not re.fullmatch(r"[!-~]{1,300}", args.ray):
        raise UsageError("--ray ADDRESS: an address is printable ASCII without spaces (auto, "
                         "HOST:PORT, ray://HOST:PORT); without one, a local Ray instance")
    if args.jobs is not None and args.ray not in (None, LOCAL_RAY):
        raise UsageError("--jobs: on a Ray cluster its CPUs decide how many runs go at "
                         "once (--jobs is for this machine's workers or Ray instance)")
    if importlib.util.find_spec("mujoco") is None:
        raise UsageError("--robot sim needs MuJoCo: pip install 'seatedwalk_dsl[sim]'")
    jobs = args.jobs or os.cpu_count() or 1
    runner = LocalPool(jobs) if args.ray is None else \
        RayTasks(None if args.ray == LOCAL_RAY else args.ray, jobs)
    with _terminate_as_interrupt():
        report = study(Path(args.motions), args.randomize, args.seed or 0, runner,
                       progress=StudyProgress())
    print(json.dumps(report, indent=2) if args.json else table(report))
    return EXIT_OK if all(m["nominal"]["success"] for m in report["summary"].values()) \
        else EXIT_ERRORS
