"""I/O problems of `sw run` and `sw teach`: a clear line and exit 2 before anything moves,
or, mid-run, a safe stop with the fault in what remains of the log and in --json.

The disks are real: small and read-only tmpfs mounts (tests/disks.py)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from mcap.reader import make_reader

from helpers import REPO, sw
from disks import fill, tmpfs
from seatedwalk_dsl.runtime.telemetry import read_log

RUN = ("run", "motions/move_forward.sw")


def one_line_error(err: str, command: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sw {command}: error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.mark.parametrize("kind", ["folder/", "existing folder", "device", "fifo"])
def test_log_that_is_not_a_file(tmp_path, kind):
    log = {"folder/": f"{tmp_path}/logs/", "existing folder": str(tmp_path),
           "device": "/dev/full", "fifo": str(tmp_path / "fifo")}[kind]
    if kind == "fifo":
        os.mkfifo(log)
    status, out, err = sw(*RUN, "--log", log)
    assert status == 2 and out == ""
    assert "--log" in one_line_error(err, "run")
    assert not list(tmp_path.rglob("*.jsonl")) and not (tmp_path / "logs").exists()


def test_read_only_log_folder(tmp_path):
    with tmpfs(tmp_path / "ro", read_only=True) as folder:
        status, out, err = sw(*RUN, "--log", str(folder / "run.jsonl"))
    assert status == 2 and out == ""
    assert "Read-only file system" in one_line_error(err, "run")


@pytest.mark.parametrize("flag", ["--mock-params", "--thresholds"])
def test_missing_input_file(tmp_path, flag):
    status, out, err = sw(*RUN, flag, str(tmp_path / "nothing.yaml"), "--log",
                          str(tmp_path / "r.jsonl"))
    assert status == 2 and out == ""
    assert f"{flag} " in one_line_error(err, "run") and "no such file" in err
    assert not (tmp_path / "r.jsonl").exists()


def test_disk_full_mid_run_is_a_safe_stop(tmp_path):
    """The disk fills while the robot moves: it stops, holding its posture; the log keeps
    every whole line, ends with the summary naming the fault; no truncated MCAP."""
    with tmpfs(tmp_path / "small", size="512k") as folder:
        log = folder / "run.jsonl"
        status, out, err = sw(*RUN, "--loops", "40", "--json", "--log", str(log))
        assert status == 1, err
        result = json.loads(out)
        (fault,) = result["faults"]
        assert fault.startswith("log write failed") and "No space left" in fault
        _, ticks, summary = read_log(log)
        assert summary == result
        assert [t["tick"] for t in ticks] == list(range(len(ticks))) and len(ticks) > 20
        assert "Traceback" not in err
        left = sorted(p.name for p in folder.iterdir())  # no temp or reserve file stays
        if "run.mcap" in left:  # it fitted in what the reserve freed: then it is whole
            with open(folder / "run.mcap", "rb") as handle:
                assert sum(1 for _ in make_reader(handle).iter_messages(
                    topics=["/seatedwalk/tick"])) == len(ticks)
        else:
            assert "run.mcap not written" in err
        assert set(left) <= {"run.jsonl", "run.mcap"}, left


def test_teach_out_that_cannot_be_written(tmp_path):
    teach = ("teach", "motions/move_forward.sw", "--panel", "script", "--script",
             "motions/teach/move_forward.yaml")
    status, out, err = sw(*teach, "--out", f"{tmp_path}/profile/", "--log",
                          str(tmp_path / "t.jsonl"))
    assert status == 2 and out == "" and "--out" in one_line_error(err, "teach")
    with tmpfs(tmp_path / "ro", read_only=True) as folder:
        status, out, err = sw(*teach, "--out", str(folder / "p.thresholds.yaml"), "--log",
                              str(tmp_path / "t.jsonl"))
    assert status == 2 and out == "" and "Read-only" in one_line_error(err, "teach")
    assert not (tmp_path / "t.jsonl").exists()  # nothing moved, nothing logged


def test_teach_disk_full_at_next_keeps_what_was_taught(tmp_path):
    with tmpfs(tmp_path / "full", size="64k") as folder:
        fill(folder)
        status, out, err = sw("teach", "motions/move_forward.sw", "--panel", "script",
                              "--script", "motions/teach/move_forward.yaml", "--out",
                              str(folder / "p.thresholds.yaml"), "--log", str(tmp_path / "t.jsonl"))
    assert status == 1, err
    assert "could not save the taught state `lean_back`" in err and "Traceback" not in err
    assert "lean_back: {value: " in err  # printed, to keep
    _, _, summary = read_log(tmp_path / "t.jsonl")
    assert summary["teaching"]["taught"]["lean_back"] is not None


def _live_run(tmp_path):
    log = tmp_path / "live.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", *RUN, "--loops", "50",
                             "--realtime", "--rate", "50", "--json", "--log", str(log)],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not (log.exists() and log.read_bytes().count(b"\n") > 5):  # ticking
        assert time.monotonic() < deadline and proc.poll() is None, "the run never started"
        time.sleep(0.02)
    return proc, log


def test_sighup_is_an_estop(tmp_path):
    proc, log = _live_run(tmp_path)
    proc.send_signal(signal.SIGHUP)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    result = json.loads(out)
    assert result["faults"] == ["e-stop: SIGHUP"]
    assert read_log(log)[2] == result


@pytest.mark.parametrize("inherited", ["default", "ignored"])
@pytest.mark.slow
def test_ctrl_c_while_loading_exits_quietly(tmp_path, inherited):
    """Ctrl-C at any moment of start-up: exit 130 (or killed before Python could catch
    it), never a traceback; also for `sw` started in the background by a shell, which
    starts it with SIGINT ignored (`ignored`)."""
    ignore = (lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)) if inherited == "ignored" \
        else None
    # the interpreter itself starts first (a Ctrl-C inside Python's own start-up is
    # Python's to report); then `sw` as its entry point runs it, and the signal comes
    # while its modules load
    start = ("import sys, seatedwalk_dsl; sys.argv = ['sw', *sys.argv[1:]]; "
             "print('ready', flush=True); sys.exit(seatedwalk_dsl.main())")
    # (ignored: a signal before `sw`'s own first line is lost, as for any program started so)
    delays = (0.005, 0.01) * (inherited == "default") + (0.03, 0.06, 0.1, 0.15, 0.2, 0.3)
    for delay in delays:
        proc = subprocess.Popen([sys.executable, "-c", start, *RUN, "--realtime",
                                 "--log", str(tmp_path / "c.jsonl")], preexec_fn=ignore,
                                cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        assert proc.stdout.readline() == b"ready\n"
        time.sleep(delay)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
        assert proc.returncode == 130, (delay, err)
        assert b"Traceback" not in err, (delay, err.decode())


def test_tare_needs_the_hardware():
    for robot in ("mock", "sim"):
        status, out, err = sw("sensors", "--robot", robot, "--tare")
        assert status == 2 and "--tare" in one_line_error(err, "sensors")


def test_a_usage_error_leaves_an_existing_log_file_as_it_was(tmp_path):
    """A log is only emptied when the run starts: a usage error found after the log was
    opened (the backend's flags, the panel's) leaves the user's file as it was."""
    old = tmp_path / "old.jsonl"
    old.write_text('{"precious": 1}\n')
    status, _, err = sw(*RUN, "--log", str(old), "--robot", "sim", "--seed", "1")
    assert status == 2 and "--seed" in one_line_error(err, "run")
    status, _, err = sw("teach", "motions/move_forward.sw", "--panel", "script", "--log", str(old))
    assert status == 2 and "--script" in one_line_error(err, "teach")
    status, _, err = sw(*RUN, "--log", str(old), "--robot", "hardware", "--config", str(old))
    assert status == 2 and one_line_error(err, "run")
    assert old.read_text() == '{"precious": 1}\n'


@pytest.mark.parametrize("name", ["m.sw", "m.thresholds.yaml"])
def test_a_log_named_like_another_kind_of_file_is_refused(tmp_path, name):
    status, _, err = sw(*RUN, "--log", str(tmp_path / name))
    assert status == 2 and ".jsonl" in one_line_error(err, "run")
    assert not (tmp_path / name).exists()


def test_a_disk_too_full_to_start_a_log_leaves_nothing(tmp_path):
    with tmpfs(tmp_path / "full", size="64k") as folder:
        fill(folder, leave=8192)
        status, out, err = sw(*RUN, "--log", str(folder / "x.jsonl"))
        assert status == 2 and out == "" and "--log" in one_line_error(err, "run")
        assert sorted(p.name for p in folder.iterdir()) == ["filler"]


def test_signals_during_the_safe_stop_do_not_cut_it_short(tmp_path):
    """A second and third signal while the first one's safe stop runs are ignored: the
    run still ends with its summary, exit 130, no traceback."""
    proc, log = _live_run(tmp_path)
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        proc.send_signal(sig)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and b"Traceback" not in err, err
    result = json.loads(out)
    (fault,) = result["faults"]  # the first signal to arrive stops; the others are ignored
    assert fault.startswith("e-stop") and read_log(log)[2] == result


def test_steps_faster_than_the_joints_are_refused_on_the_hardware(tmp_path):
    config = tmp_path / "hw.yaml"
    config.write_text("not read: the motion is refused first\n")
    status, out, err = sw(*RUN, "--robot", "hardware", "--config", str(config), "--rate", "50",
                          "--log", str(tmp_path / "r.jsonl"))
    assert status == 1 and "SW303" in err and "on the hardware" in err and out == ""
    assert not (tmp_path / "r.jsonl").exists()


@pytest.mark.parametrize("name", ["m.thresholds.yaml", "m.sw"])
def test_emulate_never_writes_its_config_over_another_kind_of_file(tmp_path, name):
    target = tmp_path / name
    target.write_text("motion: move_forward\nthresholds: {}\n")
    status, out, err = sw("emulate", "--config", str(target))
    assert status == 2 and "--config" in one_line_error(err, "emulate") and out == ""
    assert target.read_text() == "motion: move_forward\nthresholds: {}\n"
