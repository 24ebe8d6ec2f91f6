"""`sw report`: the per-loop table and the plots, from a run's log, as a user sees them."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from helpers import REPO, sw, wait_until

PNG = b"\x89PNG\r\n\x1a\n"
ERROR = re.compile(r"^sw report: error: \S+:\d+: not a log written by sw run or sw teach: .+$")


def rows_of(text: str) -> list[list[str]]:
    """The table's rows: lines that start with a loop number."""
    return [line.split() for line in text.splitlines() if line[:6].strip().isdigit()]


def mock_run(tmp_path, name="run", *flags):
    log = tmp_path / f"{name}.jsonl"
    status, out, err = sw("run", "motions/move_forward.sw", "--no-mcap", "--json", "--log",
                          str(log), *flags)
    assert "Traceback" not in err
    return log, json.loads(out)


def test_table_and_plots(tmp_path):
    log = tmp_path / "carry.jsonl"
    _, out, _ = sw("run", "motions/carry_bag.sw", "--json", "--log", str(log))
    result = json.loads(out)
    status, text, err = sw("report", str(log), "--plots", str(tmp_path / "plots"))
    assert status == 0, err
    rows = rows_of(text)
    assert [r[1] for r in rows] == ["move_forward"] * 4 + ["rotate_right"] + ["move_forward"] * 2
    assert [float(r[2]) for r in rows] == [round(loop["dx"], 3) for loop in result["per_loop"]]
    assert [float(r[4]) for r in rows] == [round(loop["dyaw_deg"], 1)
                                           for loop in result["per_loop"]]
    assert f"final pose: x {result['final_pose']['x']:+.3f} m" in text
    for name in ("imbalance.png", "trajectory.png", "states.png"):
        png = (tmp_path / "plots" / name).read_bytes()
        assert png[:8] == PNG and len(png) > 20_000
        assert f"wrote {tmp_path / 'plots' / name}" in text


def test_report_of_a_faulted_run(tmp_path):
    log, result = mock_run(tmp_path, "fall", "--loops", "3", "--no-balance")
    status, text, _ = sw("report", str(log))
    assert status == 0 and "FAULT: fall" in text
    assert len(rows_of(text)) == result["loops"] == 2  # the fall comes in the third loop
    assert "not a loop: move_forward loop 3 stopped in" in text


# -- loops counted as sw run counts them ---------------------------------------------------

def _ticks(log) -> list[dict]:
    return [r for r in map(json.loads, log.read_text().splitlines()) if "state" in r]


@pytest.mark.slow
def test_ctrl_c_loops_agree_with_sw_run(tmp_path):
    """Ctrl-C in the middle of loop 2: sw run says 1 loop; so does sw report."""
    log = tmp_path / "cut.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "run",
                             "motions/move_forward.sw", "--loops", "3", "--realtime", "--rate",
                             "25", "--no-mcap", "--json", "--log", str(log)],
                            cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        wait_until(lambda: log.exists() and sum(t["loop"] == 2 for t in _ticks_so_far(log)) > 5,
                   60, "the run into loop 2, past its first few ticks", proc=proc)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    result = json.loads(out)
    assert result["loops"] == 1 and result["faults"] == ["e-stop"]
    status, text, err = sw("report", str(log))
    assert status == 0, err
    assert len(rows_of(text)) == result["loops"]
    assert int(rows_of(text)[0][5]) == result["per_loop"][0]["ticks"]
    assert "not a loop: move_forward loop 2 stopped in" in text and "FAULT: e-stop" in text


def _ticks_so_far(log) -> list[dict]:
    ticks = []
    for line in log.read_text().splitlines():
        try:
            record = json.loads(line)
        except ValueError:
            break  # being written
        if "state" in record:
            ticks.append(record)
    return ticks


def _cut(log, out, keep: int) -> None:
    """The log as a kill -9 leaves it: the header and the first `keep` ticks, no summary."""
    lines = log.read_text().splitlines()
    out.write_text("\n".join(lines[:1 + keep]) + "\n")


@pytest.mark.parametrize("where, loops", [("at the tick that completes loop 1", 1),
                                          ("one tick before it", 0),
                                          ("in the middle of loop 2", 1)])
def test_killed_run_counts_complete_loops_only(tmp_path, where, loops):
    log, result = mock_run(tmp_path, "whole", "--loops", "2")
    ticks = _ticks(log)
    done = next(i for i, (a, b) in enumerate(zip(ticks, ticks[1:]))
                if a["loop"] == 1 and b["loop"] == 2)
    keep = {"at the tick that completes loop 1": done + 1, "one tick before it": done,
            "in the middle of loop 2": done + 40}[where]
    cut = tmp_path / "killed.jsonl"
    _cut(log, cut, keep)
    status, text, err = sw("report", str(cut))
    assert status == 0, err
    rows = rows_of(text)
    assert len(rows) == loops
    if loops:
        assert int(rows[0][5]) == result["per_loop"][0]["ticks"]
    assert ("not a loop:" in text) == (where != "at the tick that completes loop 1")
    assert "did not end by itself" in text


def test_report_of_a_killed_run_with_a_torn_last_line(tmp_path):
    log, _ = mock_run(tmp_path, "whole", "--loops", "2")
    lines = log.read_text().splitlines()
    log.write_text("\n".join(lines[:100]) + "\n" + lines[100][:20])  # no summary, a torn line
    status, text, err = sw("report", str(log))
    assert status == 0 and err == ""
    assert "did not end by itself" in text and "line 101 is cut off" in text


# -- no odometry: the hardware ---------------------------------------------------------------

@pytest.fixture(scope="module")
def hardware_log(tmp_path_factory):
    """A real run on the emulated boards (`sw emulate`, then `sw run --robot hardware`)."""
    folder = tmp_path_factory.mktemp("hardware")
    config, log = folder / "emulated.yaml", folder / "hw.jsonl"
    emulate = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "emulate", "--config",
                                str(config), "--odometry", "none"], cwd=REPO,
                               stdout=subprocess.DEVNULL)
    try:
        wait_until(config.exists, 60, "sw emulate writing its config", proc=emulate)
        status, out, err = sw("run", "motions/move_forward.sw", "--robot", "hardware", "--config",
                              str(config), "--rate", "12", "--no-mcap", "--json", "--log", str(log))
        assert status == 0, err
    finally:
        emulate.terminate()
        emulate.wait(timeout=10)
    return log, json.loads(out)


@pytest.mark.slow
def test_without_odometry_the_pose_is_unknown(hardware_log, tmp_path):
    log, result = hardware_log
    assert result["final_pose"] is None
    status, text, err = sw("report", str(log), "--plots", str(tmp_path / "plots"))
    assert status == 0, err
    assert "pose unknown (the hardware has no odometry)" in text
    assert "final pose: unknown" in text
    assert "dx [m]" not in text and "+0.000" not in text  # no made-up displacement
    rows = rows_of(text)
    assert len(rows) == result["loops"] == 1
    assert int(rows[0][2]) == result["per_loop"][0]["ticks"]
    assert not (tmp_path / "plots" / "trajectory.png").exists()
    assert "no trajectory.png in" in text and "pose unknown" in text.split("no trajectory.png")[1]
    for name in ("imbalance.png", "states.png"):
        assert (tmp_path / "plots" / name).read_bytes()[:8] == PNG


# -- teaching logs ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def teaching_log(tmp_path_factory):
    folder = tmp_path_factory.mktemp("teach")
    log = folder / "teach.jsonl"
    status, _, err = sw("teach", "motions/move_forward.sw", "--panel", "script", "--script",
                        "motions/teach/move_forward.yaml", "--out", str(folder / "t.yaml"),
                        "--log", str(log))
    assert status == 0, err
    return log


def test_teaching_log_with_plots(teaching_log, tmp_path):
    status, text, err = sw("report", str(teaching_log), "--plots", str(tmp_path / "plots"))
    assert status == 0, err
    taught = re.findall(r"^ (\w+) +[\d.]+ s  C = (\S+) (\S+)$", text, re.M)
    assert [(state, unit) for state, _, unit in taught] == [
        ("lean_back", "N"), ("extend", "deg"), ("lean_fwd", "N"), ("bend_knees", "deg")]
    for name in ("states.png", "imbalance.png"):
        assert (tmp_path / "plots" / name).read_bytes()[:8] == PNG
        assert f"wrote {tmp_path / 'plots' / name}" in text
    assert not (tmp_path / "plots" / "trajectory.png").exists()
    assert "no trajectory.png in" in text


@pytest.mark.slow
def test_teaching_and_run_logs_together(teaching_log, tmp_path):
    log, _ = mock_run(tmp_path, "run", "--loops", "2")
    status, text, err = sw("report", str(teaching_log), str(log), "--plots", str(tmp_path / "p"))
    assert status == 0, err
    assert re.search(r"teaching 57\.\d s -> reproduction 1\d\.\d s per loop", text)
    assert (tmp_path / "p" / "teach" / "states.png").exists()
    assert (tmp_path / "p" / "run" / "trajectory.png").exists()


def test_a_teaching_log_without_its_summary(teaching_log, good_log, tmp_path):
    """Killed before its summary: nothing taught, no teaching time to compare with."""
    path = _edited(tmp_path, teaching_log, lambda records: records.pop(), "teach")
    status, text, err = sw("report", path, str(good_log))
    assert status == 0, err
    taught = re.findall(r"^ (\w+) +[\d.]+ s  (.+)$", text, re.M)
    assert taught and {what for _, what in taught} == {"not taught"}
    assert " (the session did not end by itself: no summary in the log)" in text
    assert re.search(r"^ reproduction \d+\.\d s per loop \(the teaching time is unknown: "
                     r"the session has no summary\)$", text, re.M), text


# -- what is printed ---------------------------------------------------------------------------

def test_no_negative_zero():
    from seatedwalk_dsl.report import num

    assert num(-0.0001, "+7.3f") == " +0.000" and num(-0.04, "+.1f") == "+0.0"
    assert num(-0.0, ".4g") == "0" and num(-0.002, "+.3f") == "-0.002"


@pytest.mark.sim
def test_no_negative_zero_in_a_simulator_run(tmp_path):
    """In physics the chair drifts by nanometres: y = -1.6e-08 m is printed +0.000."""
    pytest.importorskip("mujoco")
    log = tmp_path / "sim.jsonl"
    status, _, err = sw("run", "motions/move_forward.sw", "--robot", "sim", "--thresholds",
                        "motions/sim", "--no-mcap", "--log", str(log))
    assert status == 0, err
    status, text, err = sw("report", str(log))
    assert status == 0, err
    assert rows_of(text) and not re.search(r"-0\.0+(?!\d)", text)


def test_states_plot_shows_units_and_thresholds(tmp_path):
    """One colour per state, a unit on every axis, each C dashed in its state's colour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seatedwalk_dsl import logs, plots

    log, _ = mock_run(tmp_path, "run", "--loops", "2")
    cwd = os.getcwd()
    os.chdir(REPO)  # the header names the motion file relative to where sw run ran
    try:
        fig = plots._states(plt, logs.load(str(log)), [])
    finally:
        os.chdir(cwd)
    axes = fig.axes
    assert [ax.get_ylabel() for ax in axes] == ["u [deg]", "s [N]", "s [deg]"]
    assert axes[-1].get_xlabel() == "time [s]"
    legend = [t.get_text() for t in axes[0].get_legend().get_texts()]
    assert legend == ["lean_back: C = 0 N", "extend: C = 51.3 deg", "lean_fwd: C = 75.8 N",
                      "bend_knees: C = 90 deg"]
    colours = [tuple(line.get_color()) for line in axes[0].get_lines()]
    assert len(set(colours)) == 4
    dashed = [c for ax in axes[1:] for c in ax.collections if c.get_linestyle()[0][1]]
    assert {tuple(c.get_colors()[0]) for c in dashed} == set(colours)
    labels = [t.get_text() for ax in axes[1:] for t in ax.texts]
    assert "C = 75.8 N" in labels and "C = 51.3 deg" in labels
    plt.close(fig)


# -- what is not a log -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def good_log(tmp_path_factory):
    log, _ = mock_run(tmp_path_factory.mktemp("good"), "good")
    return log


def _bad(tmp_path, kind: str, good) -> str:
    lines = good.read_text().splitlines()
    path = tmp_path / (re.sub(r"\W+", "-", kind) + ".jsonl")
    content = {
        "empty": b"",
        "blank": b"\n  \n\n",
        "garbage": b"hello\nworld\n",
        "binary": bytes(range(256)) * 16,
        "not an object": ("\n".join(lines[:10] + ["[1, 2, 3]"] + lines[10:20]) + "\n").encode(),
        "a number": b"42\n",
        "another program's": b'{"level": "info", "msg": "started"}\n{"level": "info"}\n',
        "two logs in one": ("\n".join(lines[:20] + lines) + "\n").encode(),
        "a torn header": lines[0][:30].encode(),
        "NaN": ("\n".join(lines[:3]) + '\n{"time": NaN}\n').encode(),
        "a tick without fields": ("\n".join(lines[:3]) + '\n{"time": 1.0}\n').encode(),
        "garbage in the middle": ("\n".join(lines[:10] + ["}{"] + lines[10:]) + "\n").encode(),
    }[kind]
    path.write_bytes(content)
    return str(path)


@pytest.mark.parametrize("kind", ["empty", "blank", "garbage", "binary", "not an object",
                                  "a number", "another program's", "two logs in one",
                                  "a torn header", "NaN",
                                  "a tick without fields", "garbage in the middle"])
def test_not_a_log_is_one_error_line(tmp_path, good_log, kind):
    path = _bad(tmp_path, kind, good_log)
    status, out, err = sw("report", path, "--plots", str(tmp_path / "plots"))
    assert status == 1 and out == ""
    assert "Traceback" not in err and len(err.splitlines()) == 1
    assert err.startswith(f"sw report: error: {path}:")
    if kind != "two logs in one":
        assert ERROR.match(err.strip()), err


def test_error_names_the_line(tmp_path, good_log):
    _, _, err = sw("report", _bad(tmp_path, "not an object", good_log))
    assert ":11: " in err and "a JSON array, not an object" in err


@pytest.mark.parametrize("kind", ["missing", "directory", "fifo", "/dev/null", "/dev/zero"])
def test_not_a_file_is_a_usage_error(tmp_path, kind):
    path = {"missing": str(tmp_path / "missing.jsonl"), "directory": str(tmp_path)}.get(kind, kind)
    if kind == "fifo":
        path = str(tmp_path / "fifo")
        os.mkfifo(path)
    started = time.monotonic()
    status, out, err = sw("report", path)
    assert status == 2 and out == "" and "Traceback" not in err
    assert len(err.splitlines()) == 1 and err.startswith(f"sw report: error: {path}: ")
    assert time.monotonic() - started < 20  # a FIFO or a device is never read


def test_plots_into_something_that_is_not_a_folder(tmp_path, good_log):
    (tmp_path / "file").write_text("x")
    status, out, err = sw("report", str(good_log), "--plots", str(tmp_path / "file"))
    assert status == 2 and out == "" and "not a directory" in err and "Traceback" not in err


# -- what a log holds is checked, all of it, before anything is printed or drawn ------------

def _edited(tmp_path, good, edit, name="edited") -> str:
    """A copy of `good` with `edit(records)` applied to its parsed records."""
    records = [json.loads(line) for line in good.read_text().splitlines()]
    edit(records)
    path = tmp_path / f"{name}.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in records))
    return str(path)


def _state0(records):
    return records[0]["run"]["states"]["move_forward"][0]


HEADERS = {
    "a list as a state's name": lambda r: _state0(r).update(name=[]),
    "a number as a unit": lambda r: _state0(r).update(unit=5),
    "an op that is not <= or >=": lambda r: _state0(r).update(op="<"),
    "a string as a threshold": lambda r: _state0(r).update(threshold="0"),
    "a boolean as a threshold": lambda r: _state0(r).update(threshold=True),
    "states not an object": lambda r: r[0]["run"].update(states=[1]),
    "a motion's states not a list": lambda r: r[0]["run"]["states"].update(move_forward={}),
    "a state not an object": lambda r: r[0]["run"]["states"].update(move_forward=[3]),
    "teach not a name": lambda r: r[0]["run"].update(teach=["m"]),
}


@pytest.mark.parametrize("kind", list(HEADERS))
def test_a_bad_header_is_one_error_line(tmp_path, good_log, kind):
    path = _edited(tmp_path, good_log, HEADERS[kind])
    status, out, err = sw("report", path, "--plots", str(tmp_path / "plots"))
    assert status == 1 and out == "" and "Traceback" not in err, err
    assert ERROR.match(err.strip()) and err.startswith(f"sw report: error: {path}:1: "), err
    assert not (tmp_path / "plots").exists()


def test_the_attackers_header(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_text('{"run":{"states":{"m":[{"name":[],"unit":"N"}]}}}\n')
    status, out, err = sw("report", str(path))
    assert status == 1 and "Traceback" not in err and ERROR.match(err.strip()), err


HUGE = "9" * 400


def _set(line: int, key: str, value):
    def edit(records):
        target = records[line - 1]
        if key == "pose.x":
            target["pose"]["x"] = value
        else:
            target[key] = value
    return edit


NUMBERS = {
    "a 400-digit s": (3, "s", "HUGE"), "a 400-digit time": (3, "time", "HUGE"),
    "a 400-digit pose.x": (3, "pose.x", "HUGE"), "1e400 as s": (3, "s", "1e400"),
    "a boolean s": (3, "s", True), "a boolean time": (3, "time", False),
    "-1e308 as pose.x": (3, "pose.x", -1e308), "a string as the loop count": (-1, "summary", "x"),
}


@pytest.mark.parametrize("kind", list(NUMBERS))
def test_numbers_are_finite_floats_and_nothing_is_drawn_otherwise(tmp_path, good_log, kind):
    """An int too large for a float (or a boolean, or 1e400) is FILE:LINE, exit 1, before any
    plot is written: it was an OverflowError with imbalance.png and trajectory.png left."""
    line, key, value = NUMBERS[kind]
    if key == "summary":
        path = _edited(tmp_path, good_log, lambda r: r[-1]["summary"].update(loops=value))
        line = len(good_log.read_text().splitlines())
    else:
        path = _edited(tmp_path, good_log, _set(line, key, value if not isinstance(value, str)
                                                else f"@{value}@"))
        text = open(path).read().replace('"@HUGE@"', HUGE).replace('"@1e400@"', "1e400")
        open(path, "w").write(text)
    plots = tmp_path / "plots"
    for flags in ([], ["--plots", str(plots)]):
        status, out, err = sw("report", path, *flags)
        assert status == 1 and out == "" and "Traceback" not in err, err
        assert ERROR.match(err.strip()) and f"{path}:{line}: " in err, err
        assert len(err) < 300  # the number is not echoed whole
    assert not plots.exists()


def test_a_bad_teaching_summary_is_an_error(tmp_path, teaching_log):
    for edit in ({"duration_s": "soon"}, {"status": 3}, {"faults": [{"x": 1}]},
                 {"taught": {"lean_back": "x"}}, {"duration_s": None}):
        path = _edited(tmp_path, teaching_log,
                       lambda r: r[-1]["summary"]["teaching"].update(edit))
        status, out, err = sw("report", path)
        assert status == 1 and out == "" and "Traceback" not in err, (edit, err)
        assert ERROR.match(err.strip()), err


ATTACK = "\u001b]0;PWN\u0007"


@pytest.mark.slow
def test_control_characters_are_shown_escaped(tmp_path, good_log):
    """A motion, a state, a plan or a fault that holds a terminal escape is printed as
    `\\x1b...`, never sent raw; so are the bidi overrides and C1 controls."""
    def edit(records):
        records[0]["run"]["plan"] = f"plan{ATTACK}"
        records[0]["run"]["robot"] = "robot\u202e"
        for record in records[1:-1]:
            record["motion"] = f"m{ATTACK}\u009b"
            if record["state"] == "extend":
                record["state"] = f"ext{ATTACK}"
        records[-2]["fault"] = f"fall{ATTACK}"
        records[-1]["summary"]["faults"] = [f"fall{ATTACK}\n FAKE LINE"]
    path = _edited(tmp_path, good_log, edit)
    status, out, err = sw("report", path, "--plots", str(tmp_path / "plots"))
    assert status == 0, err
    said = out + err
    for raw in ("\u001b", "\u0007", "\u202e", "\u009b"):
        assert raw not in said
    assert "plan\\x1b]0;PWN\\x07 on robot\\u202e" in out
    assert "m\\x1b]0;PWN\\x07\\x9b" in out
    assert " FAULT: fall\\x1b]0;PWN\\x07\\x0a FAKE LINE" in out
    # the cut loop's state, when the log ends in it
    lines = good_log.read_text().splitlines()
    cut = tmp_path / f"cut{ATTACK}.jsonl"
    records = [json.loads(line) for line in lines[:-1]]
    edit(records + [{"summary": {}}])
    last = max(i for i, r in enumerate(records) if r.get("state") == f"ext{ATTACK}")
    cut.write_text("".join(json.dumps(r) + "\n" for r in records[:last]))  # before it holds
    status, out, err = sw("report", str(cut))
    assert status == 0 and "\u001b" not in out
    assert "stopped in `ext\\x1b]0;PWN\\x07`" in out, out


@pytest.mark.slow
def test_control_characters_in_a_file_name_are_shown_escaped(tmp_path, good_log):
    path = tmp_path / f"x{ATTACK}.jsonl"
    path.write_text("hello\n")
    status, out, err = sw("report", str(path))
    assert status == 1 and "\u001b" not in err and "x\\x1b]0;PWN\\x07.jsonl:1: " in err
    status, out, err = sw("report", str(tmp_path / f"missing{ATTACK}.jsonl"))
    assert status == 2 and "\u001b" not in err and "missing\\x1b]0;PWN\\x07.jsonl" in err
    plots = tmp_path / f"plots{ATTACK}"
    status, out, err = sw("report", str(good_log), "--plots", str(plots))
    assert status == 0 and "\u001b" not in out and "plots\\x1b]0;PWN\\x07" in out


def test_a_log_is_looked_at_before_it_is_opened(tmp_path, monkeypatch):
    """A FIFO or a device is refused on its stat: opening one can block, or act."""
    from seatedwalk_dsl import logs
    from seatedwalk_dsl.usage import UsageError

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    opened = []
    real = os.open
    monkeypatch.setattr(os, "open", lambda *a, **k: opened.append(a[0]) or real(*a, **k))
    for path in (str(fifo), "/dev/null", str(tmp_path)):
        with pytest.raises(UsageError, match="not a regular file|a directory"):
            logs._open(path)
    assert opened == []


def test_plots_folder_writability_is_proved_not_asked(tmp_path, monkeypatch):
    """os.access says yes to root, even where nothing can be written: a probe file says."""
    import errno
    import tempfile

    from seatedwalk_dsl import plots
    from seatedwalk_dsl.usage import UsageError

    def refuse(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")
    monkeypatch.setattr(os, "access", lambda *a, **k: True)
    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(UsageError, match=r"--plots .*plots: cannot write the plots there: "
                                         "Read-only file system"):
        plots.make_folder(tmp_path / "plots")


def test_a_fifo_where_a_plot_goes_is_refused_and_nothing_written(tmp_path, good_log):
    """Before, savefig opened the FIFO for writing and hung; now every plot's path is checked
    before any plot is written."""
    plots = tmp_path / "plots"
    plots.mkdir()
    os.mkfifo(plots / "states.png")
    status, out, err = sw("report", str(good_log), "--plots", str(plots))
    assert status == 2 and "Traceback" not in err and "states.png" in err, err
    assert len(err.splitlines()) == 1 and "not a regular file" in err
    assert sorted(p.name for p in plots.iterdir()) == ["states.png"]


def test_a_dollar_in_a_name_is_not_a_formula(tmp_path, good_log):
    """matplotlib would parse `$\\frac$` as mathtext, and fail drawing it."""
    def edit(records):
        records[0]["run"]["plan"] = "p$\\frac$"
        for record in records[1:-1]:
            if record["state"] == "extend":
                record["state"] = "e$\\frac{$"
    path = _edited(tmp_path, good_log, edit)
    status, out, err = sw("report", path, "--plots", str(tmp_path / "plots"))
    assert status == 0 and "Traceback" not in err, err
    assert (tmp_path / "plots" / "states.png").read_bytes()[:8] == PNG
