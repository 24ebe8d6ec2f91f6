"""Motion models (`sw sweep`, `sw model`): what a loop moves the chair, learned from logs."""

from __future__ import annotations

import json
import math

import pytest
import yaml

from helpers import MOTIONS, REPO
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.commands.sweep import sweep_range
from seatedwalk_dsl.navigation.geometry import Pose2, compose, relative
from seatedwalk_dsl.navigation.model import ModelError, load
from seatedwalk_dsl.usage import UsageError


def sweep(tmp_path, capsys, *extra, motion="move_forward", param="shorten=0..12:6deg"):
    status = main(["sweep", str(MOTIONS / f"{motion}.sw"), "--param", param, "--loops", "3",
                   "--seed", "3", "--out", str(tmp_path / "logs"), *extra])
    return status, capsys.readouterr()


def test_sweep_logs_each_value_and_the_model_holds_what_the_runs_measured(tmp_path, capsys):
    status, out = sweep(tmp_path, capsys, "--model", str(tmp_path / "m.yaml"))
    assert status == 0, out.err
    logs = sorted((tmp_path / "logs").glob("*.jsonl"))
    assert [p.name for p in logs] == ["move_forward-shorten=0deg.jsonl",
                                      "move_forward-shorten=12deg.jsonl",
                                      "move_forward-shorten=6deg.jsonl"]
    model = load(tmp_path / "m.yaml")
    m = model.data.motions["move_forward"]
    assert (m.param.name, m.param.unit, m.param.lower, m.param.upper) == \
        ("shorten", "deg", 0.0, 12.0)
    assert [s.value for s in m.samples] == [0.0, 6.0, 12.0]
    assert model.motion_file("move_forward").resolve() == (MOTIONS / "move_forward.sw").resolve()
    for sample in m.samples:  # each sample is its log's loops, as sw run's summary has them
        log = tmp_path / "logs" / f"move_forward-shorten={sample.value:g}deg.jsonl"
        per_loop = json.loads(log.read_text().splitlines()[-1])["summary"]["per_loop"]
        assert sample.loops == 3
        assert sample.mean[0] == pytest.approx(sum(lp["dx"] for lp in per_loop) / 3, abs=2e-3)
    dx = [s.mean[0] for s in m.samples]
    assert dx[0] > dx[1] > dx[2] > 0.1  # a shorter stride, a shorter loop
    fitted = model.predict("move_forward", 9.0).mean[0]
    assert dx[2] < fitted < dx[1]
    with pytest.raises(ValueError, match="outside the range measured"):
        model.predict("move_forward", 20.0)


def test_displacement_is_in_the_chair_frame_at_the_loops_start(tmp_path, capsys):
    """A loop moved in a turned chair is the same loop: rotated into the chair's frame."""
    start = Pose2(1.0, 2.0, 90.0)
    end = compose(start, 0.2, 0.05, 10.0)
    assert end.x == pytest.approx(1.0 - 0.05) and end.y == pytest.approx(2.2)
    assert relative(start, end) == pytest.approx((0.2, 0.05, 10.0))


def test_a_rotation_model_from_a_sweep_turns_less_with_narrow(tmp_path, capsys):
    status, out = sweep(tmp_path, capsys, motion="rotate_left", param="narrow=0..20:10deg")
    assert status == 0, out.err
    status = main(["model", *map(str, sorted((tmp_path / "logs").glob("*.jsonl"))),
                   "--out", str(tmp_path / "r.yaml")])
    assert status == 0
    samples = load(tmp_path / "r.yaml").data.motions["rotate_left"].samples
    turns = [s.mean[2] for s in samples]
    assert turns[0] > turns[1] > turns[2] > 0
    assert all(abs(s.mean[0]) < 1e-6 for s in samples)  # the mock's swivel: a turn in place
    assert all(s.cov[2][2] > 0 for s in samples)  # the first loop turns more: a spread


def test_the_shipped_models_load_and_cover_the_four_motions():
    for backend in ("mock", "sim"):
        model = load(MOTIONS / "models" / f"{backend}.yaml")
        assert model.data.backend == backend
        assert set(model.data.motions) == {"move_forward", "move_backward", "rotate_left",
                                           "rotate_right"}
        for name in model.data.motions:
            assert model.motion_file(name).is_file()
        forward = model.predict("move_forward", 0.0).mean[0]
        assert forward > 0.15 and model.predict("move_backward", 0.0).mean[0] < -0.1


@pytest.mark.parametrize("text,values,unit", [
    ("shorten=0..30:6deg", [0, 6, 12, 18, 24, 30], "deg"),
    ("shorten=0deg..9deg:3deg", [0, 3, 6, 9], "deg"),
    ("narrow=1..2:0.5 deg", [1, 1.5, 2], "deg"),
    ("k=0..10:4deg", [0, 4, 8], "deg"),
])
def test_sweep_ranges(text, values, unit):
    name, found, got_unit = sweep_range(text)
    assert found == pytest.approx(values) and got_unit == unit


@pytest.mark.parametrize("text,message", [
    ("shorten=0..30", "write P=A..B:STEP"),
    ("shorten=0..30:6", "give a unit"),
    ("shorten=30..0:6deg", "A <= B"),
    ("shorten=0..30:0deg", "STEP above 0"),
    ("shorten=0..30:-1deg", "STEP above 0"),
    ("shorten=0..1e9:1deg", "at most 1000"),
    ("shorten=0deg..30:6N", "do not convert"),
    ("shorten=0..30:6furlong", "unknown unit"),
    ("shorten=a..30:6deg", "not a number"),
    ("=0..30:6deg", "write P=A..B:STEP"),
])
def test_bad_sweep_ranges(text, message):
    with pytest.raises(UsageError, match=message):
        sweep_range(text)


def test_sweep_usage_errors(tmp_path, capsys):
    f = str(MOTIONS / "move_forward.sw")
    cases = [
        (["--param", "nope=0..3:1deg"], "has a parameter `nope` (parameters: shorten)"),
        ([], "give one --param"),
        (["--param", "shorten=0..3:1deg", "--param", "shorten=0..6:3deg"],
         "one parameter at a time"),
        (["--param", "shorten=0..3:1deg", "--model", str(tmp_path)], "is a folder"),
    ]
    for extra, message in cases:
        assert main(["sweep", f, *extra, "--out", str(tmp_path / "l")]) == 2
        assert message in capsys.readouterr().err
    # a value the motion refuses is found before anything moves
    assert main(["sweep", f, "--param", "shorten=0..200:100deg", "--out",
                 str(tmp_path / "l2")]) == 1
    assert not (tmp_path / "l2").exists()
    assert "shorten = 100 deg: the motion does not check" in capsys.readouterr().err


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_model_refuses_logs_that_cannot_teach_it(tmp_path, capsys):
    run = tmp_path / "run.jsonl"
    assert main(["run", str(MOTIONS / "move_forward.sw"), "--log", str(run), "--no-mcap"]) == 0
    teach = tmp_path / "teach.jsonl"
    assert main(["teach", str(MOTIONS / "move_forward.sw"), "--panel", "script", "--script",
                 str(MOTIONS / "teach" / "move_forward.yaml"), "--out",
                 str(tmp_path / "t.thresholds.yaml"), "--log", str(teach)]) == 0
    capsys.readouterr()
    lines = run.read_text().splitlines()
    no_pose = _write(tmp_path, "nopose.jsonl", "\n".join(
        [lines[0]] + [json.dumps({**json.loads(x), "pose": None}) for x in lines[1:-1]]) + "\n")
    cut = _write(tmp_path, "cut.jsonl", "\n".join(lines[:20]) + "\n")
    other = _write(tmp_path, "other.jsonl", lines[0].replace('"backend":"mock"',
                                                             '"backend":"sim"') + "\n"
                   + "\n".join(lines[1:]) + "\n")
    gone = _write(tmp_path, "gone.jsonl", lines[0].replace('"file":"', '"file":"nowhere/')
                  + "\n" + "\n".join(lines[1:]) + "\n")
    for logs, message in [([teach], "is a teaching session"),
                          ([gone], "is not there (a relative name is read from"),
                          ([no_pose], "has no chair pose"),
                          ([cut], "has no whole loop"),
                          ([run, other], "different robots or backends"),
                          ([_write(tmp_path, "junk.jsonl", "{]\n")], "not a log")]:
        assert main(["model", *map(str, logs)]) == 1, message
        assert message in capsys.readouterr().err


MODEL = {"format": 1, "backend": "mock", "robot": "musashi_olegs", "thresholds": None,
         "motions": {"move_forward": {
             "file": "move_forward.sw",
             "param": {"name": "shorten", "unit": "deg", "lower": 0.0, "upper": 6.0},
             "samples": [{"value": 0.0, "loops": 2, "mean": [0.2, 0, 0],
                          "cov": [[0, 0, 0], [0, 0, 0], [0, 0, 0]], "duration_s": 16},
                         {"value": 6.0, "loops": 2, "mean": [0.17, 0, 0],
                          "cov": [[0, 0, 0], [0, 0, 0], [0, 0, 0]], "duration_s": 15}]}}}


def _bad(change):
    data = json.loads(json.dumps(MODEL))
    change(data)
    return data


def _motion(data):
    return data["motions"]["move_forward"]


@pytest.mark.parametrize("change,message", [
    (lambda d: d.update(format=2), "format"),
    (lambda d: d.update(extra=1), "extra"),
    (lambda d: d.update(motions={}), "motions"),
    (lambda d: _motion(d)["samples"][0].update(mean=[float("nan"), 0, 0]), "finite"),
    (lambda d: _motion(d)["samples"][0].update(cov=[[-1, 0, 0], [0, 0, 0], [0, 0, 0]]),
     "not a covariance"),
    (lambda d: _motion(d)["samples"][0].update(cov=[[1, 2, 0], [0, 1, 0], [0, 0, 1]]),
     "not a covariance"),
    (lambda d: _motion(d)["samples"][0].update(duration_s=0), "duration_s"),
    (lambda d: _motion(d)["samples"][0].update(loops=0), "loops"),
    (lambda d: _motion(d)["samples"][1].update(value=0.0), "same value"),
    (lambda d: _motion(d)["samples"][1].update(value=9.0), "outside"),
    (lambda d: _motion(d).update(param=None), "without a parameter"),
    (lambda d: _motion(d)["param"].update(lower=9.0), "above upper"),
    # what the plan's .sw text is made of: names and units, never text to inject
    (lambda d: _motion(d)["param"].update(unit="deg) x1\n    rotate_left(narrow = 0 deg"),
     "not a unit"),
    (lambda d: _motion(d)["param"].update(name="a b"), "not a name"),
    (lambda d: d.update(motions={"move forward": _motion(d)}), "not a name"),
    (lambda d: _motion(d)["samples"][0].update(mean=[1e300, 0, 0]), "one loop's displacement"),
    (lambda d: _motion(d)["samples"][0].update(duration_s=1e9), "duration_s"),
])
def test_bad_model_files(tmp_path, change, message):
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(_bad(change)), encoding="utf-8")
    with pytest.raises(ModelError, match=message) as err:
        load(path)
    assert str(path) in str(err.value)


def test_model_files_that_are_not_files(tmp_path):
    import os

    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    for path, message in [(fifo, "not a regular file"), (tmp_path / "none.yaml", "No such"),
                          (_write(tmp_path, "alias.yaml", "a: &x [1]\nb: *x\n"), "alias")]:
        with pytest.raises(ModelError, match=message):
            load(path)


def test_the_shipped_model_is_what_regenerate_writes_for_the_mock(tmp_path):
    """motions/models/mock.yaml is the output of its script, not edited by hand."""
    script = (REPO / "motions" / "models" / "regenerate.sh").read_text()
    assert "sw model" in script or "$SW model" in script
    shipped = load(MOTIONS / "models" / "mock.yaml").data
    forward = shipped.motions["move_forward"]
    assert forward.param.name == "shorten" and len(forward.samples) >= 8
    assert math.isclose(forward.samples[0].mean[0], 0.2, abs_tol=0.01)
