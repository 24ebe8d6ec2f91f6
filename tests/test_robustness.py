"""The robustness study, `sw experiments --robot sim --randomize N`: the scenes drawn around
the nominal one, the study's report (with a stand-in for the simulator), its usage errors,
and a small study in the simulator, in worker processes and as Ray tasks, which must agree
to the last bit."""

from __future__ import annotations

import copy
import json
import os
import signal
import socket
import subprocess
import sys
import threading

import numpy
import pytest

from helpers import MOTIONS, REPO, sw, wait_until
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.commands.robustness import (PAPER, StudyProgress, draw, nominal, ranges,
                                                study, table)
from seatedwalk_dsl.commands.runner import LocalPool, RayTasks
from seatedwalk_dsl.runtime.backends.scene import load_params
from seatedwalk_dsl.usage import UsageError

PARAMS = load_params()


def _at(scene: dict, path: str):
    for part in path.split("."):
        scene = scene[int(part)] if isinstance(scene, list) else scene[part]
    return scene


def _with_ranges(spans: dict) -> dict:
    return {**copy.deepcopy(PARAMS), "randomize": spans}


# -- the scenes ---------------------------------------------------------------------------

def test_a_scene_is_drawn_from_its_seed_and_index_alone():
    scene, factors = draw(PARAMS, 7, 3)
    assert draw(PARAMS, 7, 3) == (scene, factors)
    assert draw(PARAMS, 7, 4)[1] != factors and draw(PARAMS, 8, 3)[1] != factors
    rng = numpy.random.default_rng([7, 3])  # the documented stream, in the file's order
    assert list(factors.values()) == [rng.uniform(lo, hi) for lo, hi in ranges(PARAMS).values()]


def test_every_factor_in_its_range_and_nothing_else_changed():
    spans = ranges(PARAMS)
    assert set(spans) == set(PARAMS["randomize"]) and spans
    for index in range(200):
        scene, factors = draw(PARAMS, 1, index)
        assert list(factors) == list(spans)
        for path, (lo, hi) in spans.items():
            assert lo <= factors[path] <= hi
            assert _at(scene, path) == pytest.approx(_at(PARAMS, path) * factors[path])
        rest = copy.deepcopy(scene)
        for path in spans:
            *parents, last = path.split(".")
            _at(rest, ".".join(parents))[last] = _at(PARAMS, path)
        assert rest == nominal(PARAMS)
    assert "randomize" not in scene and PARAMS == load_params()  # the nominal left as it was


def test_any_dotted_path_to_a_number_is_drawn():
    params = _with_ranges({"payload.pos_m.1": [2.0, 3.0], "chair.casters": [1.0, 1.3],
                           "gains.hip.kp": [0.5, 0.5]})
    scene, _ = draw(params, 0, 0)
    assert 0.4 <= scene["payload"]["pos_m"][1] <= 0.6
    assert isinstance(scene["chair"]["casters"], int) and 5 <= scene["chair"]["casters"] <= 7
    assert scene["gains"]["hip"]["kp"] == PARAMS["gains"]["hip"]["kp"] * 0.5


@pytest.mark.parametrize("path, said", [
    ("chair.seat_hight", "the scene has no `chair.seat_hight` (`chair` has "),
    ("no_such_part.stiffness", "the scene has no `no_such_part`"),
    ("friction", "not a number of the scene"),
    ("payload.pos_m.3", "the scene has no `payload.pos_m.3`"),
    ("randomize.friction.foot", "the scene has no `randomize`"),
])
def test_a_path_the_scene_does_not_have_is_a_clear_error(path, said):
    with pytest.raises(UsageError, match=f"sim.yaml randomize `{path}`: ") as err:
        ranges(_with_ranges({path: [0.9, 1.1]}))
    assert said in str(err.value)


@pytest.mark.parametrize("bounds", [[1.1, 0.9], [0, 1], [-1, 1], [1], ["a", 1], 1.0,
                                    [float("nan"), 1], [True, 1]])
def test_a_range_is_two_factors_lo_hi(bounds):
    with pytest.raises(UsageError, match="a range is \\[lo, hi\\]"):
        ranges(_with_ranges({"friction.foot": bounds}))


def test_no_ranges_no_scenes():
    for params in (nominal(PARAMS), _with_ranges({})):
        with pytest.raises(UsageError, match="no `randomize` ranges"):
            ranges(params)


# -- the report, with a stand-in for the simulator ----------------------------------------

class InProcess:
    """A runner that runs a stand-in for `measure`: each motion progresses by the paper's
    figure times the foot friction's factor; scene 1's rotate_left faults."""

    where = "in this process"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        pass

    def run(self, task, calls, done):
        for (index, motion), (program, name, scene, loops) in calls:
            factor = scene["friction"]["foot"] / PARAMS["friction"]["foot"]
            fault = "fall" if (index, motion) == (1, "rotate_left") else None
            done((index, motion), {"fault": fault, "loops": loops,
                                   "progress": PAPER[motion][1] * factor,
                                   "imbalance": factor - 0.5})


def test_the_report_sums_up_every_scene_beside_the_nominal_one():
    import io

    stream, ticks = io.StringIO(), iter(range(100))
    report = study(MOTIONS, 5, 3, InProcess(), loops=2,
                   progress=StudyProgress(stream, clock=lambda: next(ticks) * 1.0))
    assert report["study"] == {"scenes": 5, "seed": 3, "loops": 2,
                               "ranges": {k: list(v) for k, v in ranges(PARAMS).items()}}
    assert [s["scene"] for s in report["scenes"]] == list(range(5))
    for entry in report["scenes"]:
        assert (entry["factors"], entry["values"]) == (
            draw(PARAMS, 3, entry["scene"])[1],
            {p: _at(draw(PARAMS, 3, entry["scene"])[0], p) for p in ranges(PARAMS)})
        assert list(entry["motions"]) == list(PAPER)
    forward = report["summary"]["move_forward"]
    progress = [s["motions"]["move_forward"]["progress"] for s in report["scenes"]]
    assert forward["nominal"] == {"success": True, "progress": 0.20}
    assert forward["success"] == {"count": 5, "of": 5, "rate": 1.0}
    assert forward["progress"] == {"median": numpy.median(progress),
                                   "p10": numpy.percentile(progress, 10),
                                   "p90": numpy.percentile(progress, 90), "of": 5}
    assert forward["imbalance"]["max"] == pytest.approx(max(p / 0.20 - 0.5 for p in progress))
    assert report["summary"]["rotate_left"]["success"] == {"count": 4, "of": 5, "rate": 0.8}
    text = table(report)
    assert "move_forward   +0.20 m  +0.200 m   yes  5/5 (100%)" in text
    assert "rotate_left    +23 deg  +23.0 deg  yes  4/5 (80%)" in text
    lines = stream.getvalue().splitlines()
    assert lines[0] == ("sw experiments: the nominal scene and 5 drawn around it: 24 runs in "
                        "this process ...")
    assert lines[1] == "sw experiments: nominal scene: 4/4 motions succeed (1/6 scenes, 1.0 s)"
    assert lines[3] == "sw experiments: scene 1: 3/4 motions succeed (3/6 scenes, 3.0 s)"
    assert len(lines) == 7


def test_scene_i_is_the_same_however_many_scenes_are_drawn():
    two = study(MOTIONS, 2, 9, InProcess(), motions=("move_forward",))
    five = study(MOTIONS, 5, 9, InProcess(), motions=("move_forward",))
    assert five["scenes"][:2] == two["scenes"]


# -- the command's usage errors -----------------------------------------------------------

def _sw(capsys, *argv):
    try:
        status = main(["experiments", *argv])
    except SystemExit as done:  # argparse's own errors
        status = done.code
    return status, capsys.readouterr().err


@pytest.mark.parametrize("argv, said", [
    (["--randomize", "2"], "give --robot sim too"),
    (["--robot", "mock", "--randomize", "2"], "give --robot sim too"),
    (["--robot", "sim", "--randomize", "0"], "--randomize: must be at least 1"),
    (["--robot", "sim", "--randomize", "100001"], "--randomize: must be at most 100000"),
    (["--robot", "sim", "--randomize", "2.5"], "--randomize: not a whole number"),
    (["--robot", "sim", "--randomize", "2", "--seed", "-1"], "--seed: must be at least 0"),
    (["--robot", "sim", "--randomize", "2", "--seed", "x"], "--seed: not a whole number"),
    (["--robot", "sim", "--randomize", "2", "--jobs", "0"], "--jobs: must be at least 1"),
    (["--robot", "sim", "--seed", "3"], "--seed goes with --randomize N"),
    (["--jobs", "2"], "--jobs goes with --randomize N"),
    (["--ray"], "--ray goes with --randomize N"),
    (["--robot", "sim", "--randomize", "2", "--ray", "auto", "--jobs", "2"],
     "--jobs: on a Ray cluster its CPUs decide"),
    (["--robot", "sim", "--randomize", "2", "--ray", ""], "--ray ADDRESS: an address is"),
    (["--robot", "sim", "--randomize", "2", "--ray", "a b"], "--ray ADDRESS: an address is"),
])
def test_usage_errors(capsys, argv, said):
    status, err = _sw(capsys, *argv)
    assert status == 2 and said in err, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("sw experiments: error: ")


def test_without_ray_installed_ray_is_a_usage_error(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    status, err = _sw(capsys, "--robot", "sim", "--randomize", "1", "--ray")
    assert status == 2
    assert err == "sw experiments: error: --ray needs Ray: pip install 'seatedwalk_dsl[ray]'\n"


def test_a_ray_address_nobody_answers_is_a_usage_error_at_once(capsys):
    pytest.importorskip("ray")
    with socket.socket() as free:  # a port that was free a moment ago: nobody listens
        free.bind(("127.0.0.1", 0))
        port = free.getsockname()[1]
    status, err = _sw(capsys, "--robot", "sim", "--randomize", "1", "--ray", f"127.0.0.1:{port}")
    assert status == 2 and f"--ray 127.0.0.1:{port}: no Ray cluster answers there" in err, err
    assert len(err.strip().splitlines()) == 1  # said before the study starts


# -- a small study in the simulator ---------------------------------------------------------

SMALL = dict(motions=("move_forward", "rotate_left"), loops=1)


@pytest.fixture(scope="module")
def local_report():
    pytest.importorskip("mujoco")
    return study(MOTIONS, 2, 11, LocalPool(2), **SMALL)


@pytest.mark.slow
@pytest.mark.sim
@pytest.mark.subprocess
def test_a_small_study_in_worker_processes(local_report):
    """About 2 s: 2 scenes and the nominal one, two motions, one loop each."""
    from seatedwalk_dsl.commands.experiments import _Lab

    assert [s["scene"] for s in local_report["scenes"]] == [0, 1]
    for entry in [local_report["nominal"]] + [s["motions"] for s in local_report["scenes"]]:
        assert list(entry) == list(SMALL["motions"])
        for run in entry.values():
            assert set(run) == {"fault", "loops", "progress", "imbalance", "success"}
            assert run["imbalance"] is not None and run["imbalance"] >= 0
    # the nominal scene is the one `sw experiments --robot sim` runs E1 in
    result, _ = _Lab(MOTIONS, "sim").run("move_forward", 1)
    nominal_run = local_report["nominal"]["move_forward"]
    assert nominal_run["loops"] == result.loops == 1  # the taught thresholds fit the scene
    assert nominal_run["progress"] == result.per_loop[0].dx
    assert json.loads(json.dumps(local_report)) == local_report  # plain data


@pytest.mark.slow
@pytest.mark.sim
@pytest.mark.subprocess
def test_the_same_study_as_ray_tasks_gives_the_same_report(local_report):
    """About 7 s: a local Ray instance started, the same scenes, bit for bit."""
    pytest.importorskip("ray")
    assert study(MOTIONS, 2, 11, RayTasks(None, 2), **SMALL) == local_report


@pytest.mark.slow
@pytest.mark.sim
def test_sw_experiments_randomize_prints_the_report_and_says_each_scene_on_stderr():
    """About 4 s: the command itself, 1 scene around the nominal one."""
    pytest.importorskip("mujoco")
    status, out, err = sw("experiments", "--robot", "sim", "--randomize", "1", "--seed", "4",
                          "--json")
    report = json.loads(out)  # stdout is the JSON alone
    assert "Traceback" not in err
    # the nominal scene is the shipped one, whose taught motions all succeed: exit 0
    assert status == 0 and all(m["nominal"]["success"] for m in report["summary"].values())
    assert list(report["summary"]) == list(PAPER) and report["study"]["loops"] == 3
    assert report["scenes"][0]["factors"] == draw(PARAMS, 4, 0)[1]
    lines = err.splitlines()
    assert lines[0].startswith("sw experiments: the nominal scene and 1 drawn around it: "
                               "8 runs in ")
    assert sorted(line.split(":")[1] for line in lines[1:]) == [" nominal scene", " scene 0"]


@pytest.mark.slow
@pytest.mark.sim
@pytest.mark.parametrize("how", ["ctrl-c", "sigterm-to-the-command", "sighup-to-the-command"])
def test_ctrl_c_stops_the_study_and_its_workers(how):
    """About 4 s each: Ctrl-C to the terminal's process group, or SIGTERM (a `timeout`, a
    service manager) or SIGHUP (the terminal closed) to the command alone, once the
    workers are running: exit 130, and no worker left behind."""
    pytest.importorskip("mujoco")
    if not os.path.isdir("/proc/self"):
        pytest.skip("reads the process group's members from /proc")
    proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "experiments", "--robot",
                             "sim", "--randomize", "50"], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)
    lines: list[bytes] = []

    def read():
        for line in proc.stderr:
            lines.append(line)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        wait_until(lambda: len(lines) >= 2, 60, "the nominal scene's line on stderr", proc=proc)
        if how == "ctrl-c":
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.send_signal(signal.SIGTERM if how.startswith("sigterm") else signal.SIGHUP)
        assert proc.wait(timeout=30) == 130
        wait_until(lambda: not _running_in_group(proc.pid), 10, "the workers' exit")
    finally:
        if proc.poll() is None or _running_in_group(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    reader.join(timeout=10)
    assert b"Traceback" not in b"".join(lines) and proc.stdout.read() == b""


def _running_in_group(group: int) -> bool:
    """Whether a process of the process group `group` is still running (not a zombie)."""
    for stat in os.listdir("/proc"):
        try:
            with open(f"/proc/{stat}/stat", "rb") as f:
                fields = f.read().rsplit(b")", 1)[1].split()
        except (OSError, IndexError):
            continue  # not a process, or gone
        if int(fields[2]) == group and fields[0] != b"Z":
            return True
    return False


# -- where the tasks run ------------------------------------------------------------------

@pytest.mark.subprocess
def test_a_worker_that_dies_is_a_clear_error_not_a_traceback():
    """About 1 s: a task that ends its worker process (os._exit) on the spot."""
    with pytest.raises(UsageError, match="a worker process died .* with 1 task under way"):
        with LocalPool(1) as pool:
            pool.run(os._exit, [("k", (3,))], lambda key, result: None)


def test_a_drawn_scene_the_simulator_refuses_stops_the_study_before_any_run(monkeypatch):
    """A range that draws a nonsense scene (here a foam thicker than the scene allows) is a
    usage error naming the scene and its factors, before a single run is spent."""
    import seatedwalk_dsl.runtime.backends.scene as scene

    wide = copy.deepcopy(PARAMS)
    wide["randomize"] = {"cushion.depth_m": [4.0, 5.0]}  # 0.24-0.30 m: more than 0.2
    monkeypatch.setattr(scene, "load_params", lambda path=None: wide)

    class Refusing:
        where = "nowhere"

        def __enter__(self):
            raise AssertionError("a run was started")

        def __exit__(self, *exc):
            pass

    with pytest.raises(UsageError, match=r"scene 0 of seed 3 cannot be simulated: sim.yaml "
                       r"`cushion.depth_m`: .* \(its factors: cushion.depth_m x4"):
        study(MOTIONS, 2, 3, Refusing(), motions=("move_forward",), loops=1)
