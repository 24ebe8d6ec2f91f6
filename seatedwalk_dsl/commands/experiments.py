"""`sw experiments`: the paper's experiments next to the paper's figures.

Runs each experiment in this process, with the motions and teaching scripts of a motions
folder (default `motions/`). On the mock: the paper's thresholds, each result checked
against its tolerance (TOLERANCES). In the simulator (`--robot sim`): the thresholds
taught in the simulator (the profile `motions/sim/`, teaching scripts in
`motions/teach/sim/`), each result checked for direction and order of magnitude, printed
beside the mock's and the paper's. With `--robot sim` (seconds, not a blink) each
experiment says on stderr when it starts and what it gave, as plain lines.

With `--robot sim --randomize N` the command runs a robustness study instead (the module
`robustness`): the paper's motions over N scenes drawn around the nominal one.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from ..loader import Loader
from ..usage import EXIT_ERRORS, EXIT_OK, UsageError
from . import options

BAG = {"mass_kg": 2.0, "pos_m": [0.0, 0.2, 0.25]}  # E5 in physics: a bag on the torso's left
MAX_SCENES = 100_000  # --randomize N: at most
LOCAL_RAY = "local"  # `--ray` without an address: a Ray instance of this machine's own
TOLERANCES = ("E1-E3 within 20% of the paper's figure, E7 within 0.15 m; E4-E6 as the paper "
              "describes them")


class _Lab:
    """Runs and teaches the motions of a folder on one backend, in this process."""

    def __init__(self, folder: Path, backend: str, sim_params: dict | None = None):
        if backend not in ("mock", "sim"):
            raise UsageError(f"--robot {backend}: experiments run on the mock or the simulator")
        self.folder, self.backend, self.sim = folder, backend, backend == "sim"
        self.sim_params = sim_params  # the simulator's scene (None: sim.yaml's)
        self.profile = folder / "sim" if self.sim else None
        self.scripts = folder / "teach" / ("sim" if self.sim else "")
        self.loader = Loader()

    def program(self, name: str, thresholds: Path | None = None):
        path = self.folder / f"{name}.sw"
        if not path.is_file():
            raise UsageError(f"no {path}: give the folder of the paper's motions with --motions")
        program, diagnostics = self.loader.program(path, thresholds or self.profile,
                                                     missing_is_error=thresholds is None)
        if program is None:
            raise UsageError(f"{path}: {diagnostics[0].message}")
        return program

    def _session(self, robot, payload=None, balance: bool = True):
        """A session on this runner's backend, on a simulated clock."""
        from ..runtime.session import Session

        params = self.sim_params
        if payload is not None:
            from ..runtime.backends.scene import load_params
            params = {**(params or load_params()), "payload": payload}
        return Session(robot, self.backend, sim_params=params, balance=balance)

    def within(self, value: float, paper: float, tolerance: float) -> bool:
        """A figure's check: on the mock within `tolerance` of the paper's (a fraction of
        it), in the simulator the paper's direction and order of magnitude."""
        if self.sim:
            return same_order(value, paper)
        return abs(value - paper) <= abs(paper) * tolerance

    def threshold(self, name: str, state: str) -> float:
        motion = self.program(name).motions[name]
        return next(s.primary.threshold.value.value for s in motion.states if s.name == state)

    def run(self, name: str, loops: int | None = None, balance: bool = True, overrides=None,
            thresholds: Path | None = None, payload: dict | None = None):
        """(result, buttock imbalance F_lhip - F_rhip per tick) of a run.

        `self.ends` keeps, per state, the sensors of the last tick spent in it;
        `self.by_loop` the imbalance of each loop's ticks.
        """
        from ..runtime.session import SessionError

        program = self.program(name, thresholds)
        robot = next(iter(program.robots.values()))
        imbalance, self.ends, self.by_loop = [], {}, {}

        def record(tick):
            sensors = tick["sensors"]
            self.ends[tick["state"]] = sensors
            if not math.isnan(sensors["F_lhip"]):
                imbalance.append(sensors["F_lhip"] - sensors["F_rhip"])
                if tick["loop"] >= 1:  # not the move to `init` (loop 0)
                    self.by_loop.setdefault(tick["loop"], []).append(imbalance[-1])

        try:
            with self._session(robot, payload, balance) as session:
                session.attach(record)
                result = session.run(session.plan(program, name, loops, overrides))
        except SessionError as err:
            raise UsageError(str(err)) from None
        return result, imbalance

    def teach(self, name: str, out: Path):
        """The teaching result of the folder's script for `name`, its thresholds in `out`."""
        from ..runtime.program import compile_motion
        from ..runtime.session import SessionError
        from ..runtime.teaching.teacher import Teacher
        from ..runtime.teaching.view import view_for
        from ..panel.script import ScriptOperator
        from .. import thresholds

        program, _ = self.loader.program(self.folder / f"{name}.sw", with_thresholds=False)
        motion = program.motions[name]
        robot = program.robots[motion.robot]
        try:
            with self._session(robot) as session:
                code = compile_motion(motion, robot, session.backend.sensors.names,
                                      untaught_ok=True)
                view = view_for(code, motion, {})
                operator = ScriptOperator(self.scripts / f"{name}.yaml", view, robot,
                                          {n: s.unit for n, s in robot.sensors.items()})
                result = session.drive(Teacher(session.engine, code, operator, view).teach)
        except SessionError as err:
            raise UsageError(str(err)) from None
        # each taught value by its key (`STATE`, `STATE.C_name`), in its sensor's unit
        compared = {key: c for s in motion.states for key, c in s.taught().items()}
        values = {key: thresholds.Value(value=t.value, unit=compared[key].sensor.unit)
                  for key, t in result.taught.items()}
        thresholds.write(out, name, thresholds.MotionThresholds(robot=motion.robot,
                                                                thresholds=values))
        return result


def _mean(values):
    return sum(values) / len(values)


def _rms(values):
    return math.sqrt(_mean([v * v for v in values]))


def same_order(measured: float, paper: float) -> bool:
    """The simulator's criterion: the paper's sign, and within a factor of 5 of its size."""
    return measured * paper > 0 and 0.2 <= measured / paper <= 5.0


class Progress:
    """One plain line on `stream` as each experiment starts and as it ends."""

    def __init__(self, stream=None, clock=time.monotonic):
        self.stream, self.clock, self.started = stream or sys.stderr, clock, 0.0

    def start(self, backend: str, eid: str, what: str) -> None:
        self.started = self.clock()
        self._say(f"{backend} {eid} {what} ...")

    def done(self, backend: str, row: dict) -> None:
        verdict = ("holds" if row["ok"] else "does NOT hold") if backend == "sim" else \
            ("ok" if row["ok"] else "NOT ok")
        self._say(f"{backend} {row['id']} {row['measured']}: {verdict} "
                  f"({self.clock() - self.started:.1f} s)")

    def _say(self, text: str) -> None:
        print(f"sw experiments: {text}", file=self.stream, flush=True)


def run_all(folder: Path, backend: str, scratch: Path, progress: Progress | None = None
            ) -> list[dict]:
    """The experiments' rows on `backend`, in order (`scratch`: where E6 writes what it
    teaches)."""
    lab = _Lab(folder, backend)
    rows = []
    for eid, what, experiment in EXPERIMENTS:
        if eid == "E6" and not (lab.scripts / "move_forward.yaml").is_file():
            continue  # E6 teaches with the folder's script: no script, no E6
        if progress:
            progress.start(backend, eid, what)
        paper, measured, ok, note = experiment(lab, scratch)
        rows.append({"id": eid, "what": what, "paper": paper, "measured": measured,
                     "ok": bool(ok), "note": note})
        if progress:
            progress.done(backend, rows[-1])
    return rows


# Each experiment: (the paper's figure, the measured one, whether it holds, a note).
def _e1_forward(lab: _Lab, scratch: Path):
    r, _ = lab.run("move_forward", 3)
    dx = _mean([lp.dx for lp in r.per_loop])
    return "+0.20 m", f"{dx:+.3f} m", not r.faults and lab.within(dx, 0.20, 0.2), ""


def _e2_backward(lab: _Lab, scratch: Path):
    r, _ = lab.run("move_backward", 3)
    dx = _mean([lp.dx for lp in r.per_loop])
    return "-0.15 m", f"{dx:+.3f} m", not r.faults and lab.within(dx, -0.15, 0.2), ""


def _e3_rotation(lab: _Lab, scratch: Path):
    left, _ = lab.run("rotate_left", 3)
    right, _ = lab.run("rotate_right", 3)
    yl = _mean([lp.dyaw_deg for lp in left.per_loop])
    yr = _mean([lp.dyaw_deg for lp in right.per_loop])
    return ("+23 deg / symmetric", f"{yl:+.1f} / {yr:+.1f} deg",
            not left.faults and not right.faults and lab.within(yl, 23, 0.2)
            and lab.within(yr, -23, 0.2), "")


def _e4_low_threshold(lab: _Lab, scratch: Path):
    # The paper halves the taught C_3 (75.8 N -> 38 N); the simulator halves its own.
    low = lab.threshold("move_forward", "lean_fwd") / 2 if lab.sim else 38.0
    r, _ = lab.run("move_forward", 3, overrides={"lean_fwd": low})
    dx = max(abs(lp.dx) for lp in r.per_loop)
    note = ""
    if lab.sim and dx >= 0.02 and "bend_knees" in lab.ends:
        held = lab.ends["bend_knees"]["F_lfoot"] + lab.ends["bend_knees"]["F_rfoot"]
        note = f"the feet held the pull: it ended with {held:.0f} N on them"
    return ("38 N: feet slip, no progress", f"{low:.1f} N: |dx| <= {dx:.3f} m",
            not r.faults and dx < 0.02, note)


def _e5_balancer(lab: _Lab, scratch: Path):
    paper = "falls in loop 3 / roughly constant"
    if not lab.sim:
        off, _ = lab.run("move_forward", 3, balance=False)
        on, steady = lab.run("move_forward", 3)
        fell = bool(off.faults) and off.faults[0].startswith("fall") and off.loops == 2
        bounded = max(abs(d) for d in steady)
        return (paper, f"{'falls in loop 3' if fell else 'no fall in loop 3'} / |d| <= "
                f"{bounded:.2f} raw", fell and not on.faults and bounded < 0.5, "")
    # In physics the asymmetry is a bag on the torso's left (sim.yaml's `payload`); the
    # seat's foam creeps under the heavier side (sim.yaml's `cushion`).
    off, _ = lab.run("move_forward", 3, balance=False, payload=BAG)
    growth = [_mean(lab.by_loop[n]) for n in sorted(lab.by_loop)]
    on, steady = lab.run("move_forward", 3, payload=BAG)
    bounded = max(abs(d) for d in steady)
    fell = bool(off.faults) and off.faults[0].startswith("fall")
    grows = len(growth) >= 2 and all(abs(b) > abs(a) for a, b in zip(growth, growth[1:]))
    _, turn_off = lab.run("rotate_right", 2, balance=False)
    _, turn_on = lab.run("rotate_right", 2)
    where = f"falls in loop {off.loops + 1}" if fell else "no fall"
    return (paper,
            f"{where}, d {' -> '.join(f'{d:+.2f}' for d in growth)} / |d| <= {bounded:.2f} raw",
            fell and grows and not on.faults and on.loops == 3 and bounded < 0.5,
            "with a 2 kg bag on the torso's left: without the balancer the mean imbalance "
            "d = F_lhip - F_rhip (raw) of each loop grows as the seat's foam creeps under the "
            "heavier side, until the pelvis rolls to its stop; with it d stays near 0. "
            f"rotate_right: rms d {_rms(turn_off):.2f} off / {_rms(turn_on):.2f} on (the "
            "paper: no significant difference)")


def _e6_teaching(lab: _Lab, scratch: Path):
    profile = scratch / f"e6-{lab.backend}.thresholds.yaml"
    taught = lab.teach("move_forward", profile)
    replay, _ = lab.run("move_forward", 2, thresholds=profile)
    loop_s = replay.per_loop[-1].ticks / 5.0
    return ("47 s -> 17 s", f"{taught.duration_s:.1f} s -> {loop_s:.1f} s",
            taught.status == "complete" and taught.duration_s >= 40
            and loop_s < taught.duration_s / 2, "")


def _e7_carry_bag(lab: _Lab, scratch: Path):
    r, _ = lab.run("carry_bag")
    pose = r.final_pose
    close = (same_order(pose.x, 1.14) and same_order(pose.y, -0.18)) if lab.sim else \
        abs(pose.x - 1.14) <= 0.15 and abs(pose.y + 0.18) <= 0.15
    return ("x 1.14 m, y -0.18 m, 145 s",
            f"x {pose.x:.2f} m, y {pose.y:.2f} m, {r.duration_s:.0f} s", not r.faults and close,
            "")


EXPERIMENTS = (  # (id, what, how): the rows, in order
    ("E1", "move_forward, per loop", _e1_forward),
    ("E2", "move_backward, per loop", _e2_backward),
    ("E3", "rotate_left / rotate_right, per loop", _e3_rotation),
    ("E4", "move_forward with C_3 halved", _e4_low_threshold),
    ("E5", "3 forward loops, balancer off / on", _e5_balancer),
    ("E6", "teaching vs reproduction (move_forward)", _e6_teaching),
    ("E7", "carry_bag: forward x4, rotate_right x1, forward x2", _e7_carry_bag),
)


def table(rows: list[dict], sim_rows: list[dict] | None = None) -> str:
    """The rows as a text table; with `sim_rows`, the simulator's column and checks beside
    the mock's, matched by experiment (either side may lack one, e.g. E6 without a script)."""
    def yes(r):
        return "-" if r is None else "yes" if r["ok"] else "NO"

    mock = {r["id"]: r for r in rows}
    sim = {r["id"]: r for r in sim_rows or []}
    ids = list(dict.fromkeys([*mock, *sim]))
    head = ["id", "experiment", "paper", "mock", "ok"] + (["sim", "holds"] if sim_rows else [])
    cells = []
    for eid in ids:
        m, s = mock.get(eid), sim.get(eid)
        first = m or s
        line = [eid, first["what"], first["paper"], m["measured"] if m else "-", yes(m)]
        cells.append(line + ([s["measured"] if s else "-", yes(s)] if sim_rows else []))
    widths = [max(len(c[k]) for c in [head] + cells) for k in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(line, widths)).rstrip()
             for line in [head] + cells]
    notes = [f"{r['id']}: {r['note']}" for r in [*rows, *(sim_rows or [])] if r["note"]]
    return "\n".join(lines + ([""] + notes if notes else []))


def arguments(parser) -> None:
    parser.description = ("Run the paper's experiments E1-E7 and print them next "
                          "to the paper's figures. On the mock: the paper's thresholds, each "
                          "result checked against its tolerance (E1-E3 within 20% of the "
                          "paper's figure, E7 within 0.15 m, E4-E6 as the paper describes them). "
                          "With --robot sim also in the physics simulator, with the thresholds "
                          "taught there (DIR/sim/), each checked for the paper's direction and "
                          "order of magnitude; that takes a while, so each experiment prints a "
                          "plain line on stderr as it starts and as it ends (stdout keeps only "
                          "the table, or the JSON). Exit 1 if any check fails. "
                          "With --randomize N (and --robot sim) it runs a robustness study "
                          "instead (below).")
    parser.add_argument("--robot", choices=("mock", "sim"), default="mock",
                        help="mock (default), or sim: the mock and the simulator side by side")
    parser.add_argument("--motions", default="motions", metavar="DIR",
                        help="the paper's motions, thresholds and teaching scripts "
                        "(default: motions)")
    parser.add_argument("--json", action="store_true",
                        help="print the rows (or the study's report) as JSON")
    study = parser.add_argument_group(
        "robustness study (--robot sim --randomize N)",
        "move_forward, move_backward, rotate_left and rotate_right, 3 loops each with the "
        "thresholds of DIR/sim/, balancer on, run in the nominal scene and in N scenes drawn "
        "around it: each scene multiplies every value named in the `randomize` section of "
        "the simulator's sim.yaml (foot and caster friction, seat height, the foam's stiffness "
        "and creep, the skin, link masses) by a "
        "factor drawn uniformly from its range. A run succeeds with no fault and a mean "
        "progress per loop (dx, or yaw) of the paper's direction and within 5x of its size "
        "(+0.20 m, -0.15 m, +23 deg, -23 deg). Printed per motion: the nominal scene's "
        "progress and success; over the N scenes the success rate, the median progress per "
        "loop and its 10th-90th percentile, the median and max of a run's mean buttock "
        "imbalance |F_lhip - F_rhip|; --json adds every scene's drawn factors and values "
        "and each run. A line on stderr as each scene is done. Exit 0 once the study has "
        "run, whatever the drawn scenes' success, or 1 if a motion fails in the nominal "
        "scene itself (its thresholds do not fit the scene: re-teach them).")
    study.add_argument("--randomize", type=scenes, metavar="N",
                       help=f"run the study over N scenes (1 to {MAX_SCENES})")
    study.add_argument("--seed", type=options.seed, metavar="S",
                       help="which scenes: scene i of seed S is the same whatever N, --jobs "
                       "or --ray (default 0)")
    study.add_argument("--jobs", type=options.positive_int, metavar="N",
                       help="runs at once: worker processes of this machine, or the CPUs of a "
                       "local Ray instance (default: the machine's cores)")
    study.add_argument("--ray", nargs="?", const=LOCAL_RAY, metavar="ADDRESS",
                       help="run the scenes as Ray tasks (pip install 'seatedwalk_dsl[ray]'): "
                       "on a Ray instance started for the study, or with ADDRESS on that "
                       "cluster (e.g. auto, or ray://HEAD:10001; every node needs "
                       "'seatedwalk_dsl[sim,ray]' installed). On one machine the report is "
                       "that of the local run, to the last bit")


def scenes(text: str) -> int:
    return options.integer(text, 1, MAX_SCENES)


def run(args) -> int:
    import tempfile

    if args.randomize is not None:
        from .robustness import run as robustness

        return robustness(args)
    given = [flag for flag, value in (("--seed", args.seed), ("--jobs", args.jobs),
                                      ("--ray", args.ray)) if value is not None]
    if given:
        raise UsageError(f"{given[0]} goes with --randomize N (a robustness study)")
    folder = Path(args.motions)
    progress = Progress() if args.robot == "sim" else None  # the mock alone takes a second
    with tempfile.TemporaryDirectory() as scratch:
        mock = run_all(folder, "mock", Path(scratch), progress)
        sim = run_all(folder, "sim", Path(scratch), progress) if args.robot == "sim" else None
    checked = mock + (sim or [])
    if args.json:
        print(json.dumps({"mock": mock, "sim": sim} if sim else mock, indent=2))
    elif sim:
        print(f"experiments: the paper, the mock (the paper's thresholds; 'ok': {TOLERANCES})\n"
              "and the simulator (thresholds taught in it; 'holds': the paper's direction and "
              "order of magnitude, within 5x)\n")
        print(table(mock, sim))
    else:
        print(f"experiments on the mock robot, with the paper's thresholds\n('ok': "
              f"{TOLERANCES})\n")
        print(table(mock))
    return EXIT_OK if all(r["ok"] for r in checked) else EXIT_ERRORS
