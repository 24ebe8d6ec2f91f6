"""`sw record`: free teaching, logged like a run.

A demonstration script on the mock gives a log with a mark where each repetition starts and
where the last ends, the joints moving as scripted; no tick moves a joint faster than the
safe speed allows nor past its limits, whatever the script asks (a hypothesis property); a
move past a limit is clamped, and says so; `sw report` reads the recording. The web panel:
Chromium drags a slider, marks, stops and e-stops; raw clients from another Host or Origin,
or without the token, are refused as the teaching panel refuses them.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from helpers import CHROMIUM, REPO, receive, sw, wait_until

from seatedwalk_dsl import logs
from seatedwalk_dsl.commands import main
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.telemetry import read_log

ROBOT = builtin("musashi_olegs")
RATE_HZ = 5.0
SPEC_SCRIPT = """\
robot: musashi_olegs
init: {T-p: 0 deg, K-p: 90 deg, H-p: -90 deg}
moves:
  - {move: T-p, rate: -2 deg/s, until: F_foot <= 0 N, pause: 2 s}
  - {move: K-p, rate: -3 deg/s, until: lK-p <= 51 deg}
  - {go: {T-p: 10 deg, lK-p: 60 deg}, in: 3 s}
repeat: 3
"""


def record(tmp_path: Path, script: str, *args: str, name: str = "demo.yaml"):
    """`sw record --panel script` in this process: (status, stdout, stderr, the log read)."""
    path = tmp_path / name
    path.write_text(script)
    log = tmp_path / "rec.jsonl"
    status = main(["record", "--panel", "script", "--script", str(path), "--log", str(log),
                   *args])
    return status, (logs.load(str(log)) if log.exists() else None)


def raw(tmp_path: Path) -> list[dict]:
    """The recording's ticks as written (`logs` keeps what a report reads)."""
    return read_log(tmp_path / "rec.jsonl")[1]


def repetitions(log) -> dict[int, list[dict]]:
    """The ticks of each repetition: from one mark to the next."""
    marks = [i for i, t in enumerate(log.ticks) if t.get("mark")]
    return {k + 1: log.ticks[a:b] for k, (a, b) in enumerate(zip(marks, marks[1:]))}


# -- a scripted demonstration --------------------------------------------------------------


def test_a_scripted_demonstration_is_logged_like_a_run_with_its_marks(tmp_path, capsys):
    status, log = record(tmp_path, SPEC_SCRIPT, "--seed", "3")
    out = capsys.readouterr().out
    assert status == 0 and "recorded 3 repetitions (4 marks)" in out, out
    assert log.recording and log.run["record"] == "demo" and log.run["backend"] == "mock"
    assert log.run["script"].endswith("demo.yaml") and log.run["repeat"] == 3
    assert log.run["p_init"]["lK-p"] == 90 and log.run["p_init"]["rH-p"] == -90
    assert [t["tick"] for t in raw(tmp_path)] == list(range(len(log.ticks)))
    for tick in log.ticks:  # every tick as runs write them
        assert set(tick) >= {"joints", "sensors", "pose", "fault", "loop", "state"}
    assert sum(1 for t in log.ticks if t.get("mark")) == 4
    reps = repetitions(log)
    assert sorted(reps) == [1, 2, 3]
    for k, ticks in reps.items():
        assert {t["loop"] for t in ticks} == {k}
        states = list(dict.fromkeys(t["state"] for t in ticks))
        assert states == ["1:T-p", "2:K-p", "3:go"]
        lean = [t for t in ticks if t["state"] == "1:T-p"]
        pitch = [t["joints"]["T-p"] for t in lean]
        assert all(b <= a + 1e-9 for a, b in zip(pitch, pitch[1:]))  # leaning back only
        held = next(i for i, t in enumerate(lean) if t["s"] <= t["C"] == 0)  # F_foot <= 0 N
        assert lean[held]["s"] == lean[held]["sensors"]["F_lfoot"] + \
            lean[held]["sensors"]["F_rfoot"]
        assert len({t["joints"]["T-p"] for t in lean[held + 1:]}) == 1  # the pause: still
        assert len(lean) - held == 2 * RATE_HZ  # 2 s later the next move starts
        knees = [t for t in ticks if t["state"] == "2:K-p"]
        assert min(t["joints"]["lK-p"] for t in knees) <= 51 + 1e-9
        assert all(t["joints"]["lK-p"] == t["joints"]["rK-p"] for t in knees[1:] if k == 1)
        last = ticks[-1]["joints"]
        assert last["T-p"] == pytest.approx(10) and last["lK-p"] == pytest.approx(60)
    assert log.summary["loops"] == 3
    assert log.summary["recording"] == {"status": "done", "marks": 4, "repetitions": 3,
                                        "notes": []}


def test_report_reads_a_recording_and_plots_it(tmp_path, capsys):
    status, _ = record(tmp_path, SPEC_SCRIPT)
    assert status == 0
    capsys.readouterr()
    assert main(["report", str(tmp_path / "rec.jsonl"), "--plots", str(tmp_path / "p")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("recording demo on musashi_olegs (mock, script ")
    rows = [line for line in out.splitlines() if re.match(r"\s+\d+\s+demo\s", line)]
    assert len(rows) == 3, out
    assert "4 marks: each loop above is a repetition" in out
    for name in ("imbalance.png", "trajectory.png", "states.png"):
        assert (tmp_path / "p" / name).stat().st_size > 1000


def test_a_for_move_past_a_limit_is_clamped_and_says_so(tmp_path, capsys):
    status, log = record(tmp_path, "moves:\n  - {move: T-p, rate: +8 deg/s, for: 7 s}\n"
                         "  - {move: T-p, rate: -8 deg/s, for: 1 s}\n")
    err = capsys.readouterr().err
    assert status == 0
    assert "note: T-p clamped to its upper limit, 40 deg" in err
    assert log.summary["recording"]["notes"] == ["T-p clamped to its upper limit, 40 deg"]
    pitch = [t["joints"]["T-p"] for t in log.ticks]
    assert max(pitch) == 40 and pitch[-1] == pytest.approx(32)


def test_an_until_move_that_reaches_a_limit_first_is_a_safe_stop(tmp_path, capsys):
    status, log = record(tmp_path, "moves:\n  - {move: T-p, rate: +10 deg/s, pause: 1 s,\n"
                         "     until: F_foot <= -5 N}\n")
    err = capsys.readouterr().err
    assert status == 1
    assert re.search(r"demo\.yaml:2: T-p reached its upper limit, 40 deg, before "
                     r"`F_foot <= -5 N` held", err), err
    assert log.summary["recording"]["status"] == "fault"
    assert max(t["joints"]["T-p"] for t in log.ticks) == 40


def test_a_rate_above_the_safe_speed_is_slowed_and_says_so(tmp_path, capsys):
    status, log = record(tmp_path, "moves:\n  - {move: K-p, rate: -60 deg/s, for: 2 s}\n")
    err = capsys.readouterr().err
    assert status == 0
    assert "demo.yaml:2: rate `-60 deg/s` is faster than the safe joint speed: K-p moves at " \
           "10 deg/s" in err, err
    knee = [t["joints"]["lK-p"] for t in log.ticks]
    assert min(knee) == pytest.approx(90 - 10 * 2, abs=2.01)


def test_a_go_too_fast_for_the_safe_speed_takes_longer_and_says_so(tmp_path, capsys):
    status, log = record(tmp_path, "moves:\n  - {go: {H-p: -60 deg, T-p: 0.1 rad}, in: 1 s}\n"
                         "  - {go: {H-p: -90 deg}}\n")
    err = capsys.readouterr().err
    assert status == 0
    assert "demo.yaml:2: `go` in 1 s would be faster than the safe joint speed: it takes 3 s" \
        in err, err
    ticks = [t for t in log.ticks if t["state"] == "1:go"]
    assert ticks[-1]["joints"]["lH-p"] == ticks[-1]["joints"]["rH-p"] == -60
    assert ticks[-1]["joints"]["T-p"] == pytest.approx(5.729578, abs=1e-5)  # 0.1 rad
    assert len(ticks) == 3 * RATE_HZ + 1
    assert log.ticks[-1]["joints"]["lH-p"] == -90  # the second `go`: at the safe speed


def test_the_balancer_holds_t_r_and_the_script_may_not_move_it(tmp_path, capsys):
    status, log = record(tmp_path, "moves:\n  - {move: T-p, rate: +2 deg/s, for: 2 s}\n",
                         "--balance", "5.0,0.3")
    assert status == 0
    assert log.run["balancer"] == {"kind": "buttock", "p": 5.0, "i": 0.3}
    assert all(t["balancer"] is not None for t in raw(tmp_path))
    status, _ = record(tmp_path, "moves:\n  - {move: T-r, rate: +2 deg/s, for: 2 s}\n",
                       "--balance", "5,0.3")
    assert status == 2
    assert "demo.yaml:2: move: `T-r` moves T-r, which the buttock balancer drives" in \
        capsys.readouterr().err


# -- safety: a property over scripts --------------------------------------------------------

NAMES = list(ROBOT.joints) + list(ROBOT.groups)


def _range(name):
    return ROBOT.u_range(ROBOT.members(name)) if name in ROBOT.groups else \
        (ROBOT.joints[name].lower, ROBOT.joints[name].upper)


@st.composite
def scripts(draw) -> str:
    moves = []
    for _ in range(draw(st.integers(1, 4))):
        name = draw(st.sampled_from(NAMES))
        if draw(st.booleans()):
            rate = draw(st.floats(-80, 80).filter(lambda r: abs(r) > 0.05))
            moves.append(f"  - {{move: {name}, rate: {rate:.3f} deg/s, "
                         f"for: {draw(st.floats(0.2, 4)):.2f} s}}")
        else:
            lower, upper = _range(name)
            angle = draw(st.floats(lower, upper))
            moves.append(f"  - {{go: {{{name}: {angle:.3f} deg}}, "
                         f"in: {draw(st.floats(0.2, 3)):.2f} s}}")
    return "moves:\n" + "\n".join(moves) + f"\nrepeat: {draw(st.integers(1, 2))}\n"


@settings(max_examples=int(os.environ.get("SW_EXAMPLES", "40")), deadline=None,
          derandomize=bool(os.environ.get("CI")),
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(script=scripts())
def test_no_tick_moves_a_joint_too_fast_or_past_its_limits(tmp_path, capsys, script):
    status, log = record(tmp_path, script)
    capsys.readouterr()
    assert status in (0, 1)  # 1: the mock fell off the chair (a safe stop), never a crash
    speeds = {n: min(ROBOT.safety.safe_joint_speed, j.max_speed) / RATE_HZ
              for n, j in ROBOT.joints.items()}
    for a, b in zip(log.ticks, log.ticks[1:]):
        for name, joint in ROBOT.joints.items():
            assert joint.lower <= b["joints"][name] <= joint.upper
            assert abs(b["joints"][name] - a["joints"][name]) <= speeds[name] + 1e-9, \
                (name, a["tick"], script)


# -- the web panel --------------------------------------------------------------------------


class RecordPanel:
    """`sw record --panel web` in a subprocess, and the address it printed."""

    def __init__(self, tmp_path, *args):
        self.log = tmp_path / "rec.jsonl"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "seatedwalk_dsl", "record", "--log", str(self.log), *args],
            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        match = re.search(r"http://([^/]+)/\?token=(\S+)$", line)
        assert match and line.startswith("recording panel: "), line + self.proc.stderr.read()
        self.url = match.group(0)
        self.host, self.token = match.groups()
        self.port = int(self.host.rsplit(":", 1)[1])

    def ws(self, query=None, origin=None, host=None):
        import socket

        from websockets.sync.client import connect

        query = f"?token={self.token}" if query is None else query
        sock = socket.create_connection(("127.0.0.1", self.port), timeout=10)
        return connect(f"ws://{host or self.host}/ws{query}", sock=sock, origin=origin,
                       proxy=None, open_timeout=10)

    def close(self, wait: float = 20.0):
        try:
            self.proc.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            self.proc.terminate()
        out, err = self.proc.communicate(timeout=20)
        return self.proc.returncode, out, err


def _view(ws, predicate, timeout: float, what: str) -> dict:
    deadline = time.monotonic() + timeout
    view = None
    while time.monotonic() < deadline:
        message = json.loads(ws.recv(timeout=timeout))
        if message["type"] == "view":
            view = message
            if predicate(view):
                return view
    raise AssertionError(f"{what}: not within {timeout} s (last view: {view})")


def _chromium(playwright):
    return playwright.chromium.launch(executable_path=str(CHROMIUM), args=[
        "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"])


@pytest.mark.slow
@pytest.mark.parametrize("button,status", [("stop", 0), ("estop", 130)])
def test_the_web_panel_in_chromium_moves_marks_and_stops(tmp_path, button, status):
    from playwright.sync_api import sync_playwright

    panel = RecordPanel(tmp_path)
    try:
        with sync_playwright() as p:
            browser = _chromium(p)
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.goto(panel.url)
            page.wait_for_function("() => document.getElementById('phase').textContent"
                                   " === 'recording'")
            page.click("#mark")
            page.wait_for_function("() => document.getElementById('marks').textContent === '1'")
            # the knees' group slider: its members follow it together
            page.eval_on_selector("#slider-K-p", "(s) => { s.value = '80'; "
                                  "s.dispatchEvent(new Event('change')); }")
            page.wait_for_function("() => document.getElementById('value-rK-p').textContent"
                                   ".startsWith('80.0')", timeout=15000)
            page.click("#mark")
            page.wait_for_function("() => document.getElementById('repetitions').textContent"
                                   " === '1'")
            page.click(f"#{button}")
            page.wait_for_function("() => ['done', 'e-stop'].includes("
                                   "document.getElementById('phase').textContent)")
            browser.close()
    finally:
        code, out, err = panel.close()
    assert code == status, out + err
    assert "Traceback" not in err
    log = logs.load(str(panel.log))
    assert log.run["panel"] == "web" and log.run["clock"] == "wall"
    assert sum(1 for t in log.ticks if t.get("mark")) == 2
    knees = [(t["joints"]["lK-p"], t["joints"]["rK-p"]) for t in log.ticks]
    assert knees[-1] == (80, 80) and all(a == b for a, b in knees)
    assert log.summary["recording"]["status"] == {"stop": "done", "estop": "e-stop"}[button]


@pytest.fixture(scope="module")
def panel(tmp_path_factory):
    """One panel for the refusals (nothing they do moves the robot)."""
    p = RecordPanel(tmp_path_factory.mktemp("record-panel"))
    yield p
    p.proc.send_signal(signal.SIGTERM)
    code, _, err = p.close()
    assert code == 130 and "Traceback" not in err and "Exception in ASGI" not in err, err
    log = logs.load(str(p.log))  # SIGTERM is an e-stop: the log is whole, nothing moved
    assert log.summary["recording"]["status"] == "e-stop"
    assert all(t["joints"] == log.ticks[0]["joints"] for t in log.ticks)


def _refused(panel, **kw) -> str:
    from websockets.exceptions import InvalidStatus

    with pytest.raises(InvalidStatus) as err:
        panel.ws(**kw).recv(timeout=5)
    assert err.value.response.status_code == 403
    return err.value.response.body.decode()


@pytest.mark.parametrize("query", ["", "?token=", "?token=wrong", "?token={t}&token={t}"])
def test_the_recording_panel_needs_its_token(panel, query):
    assert "token is needed" in _refused(panel, query=query.format(t=panel.token))


@pytest.mark.parametrize("host", ["evil.example:{port}", "127.0.0.1:1", "localhost.evil:{port}"])
def test_a_foreign_host_is_refused(panel, host):
    assert "Host refused" in _refused(panel, host=host.format(port=panel.port))


@pytest.mark.parametrize("origin", ["http://evil.example", "http://127.0.0.1:1",
                                    "null", "https://{host}"])
def test_a_foreign_origin_is_refused(panel, origin):
    assert "Origin is not the panel's own" in _refused(panel, origin=origin.format(
        host=panel.host))


def test_the_page_has_its_policy_and_needs_the_token(panel):
    import urllib.error
    import urllib.request

    with pytest.raises(urllib.error.HTTPError) as err:
        urllib.request.urlopen(f"http://{panel.host}/", timeout=10)
    assert err.value.code == 403
    with urllib.request.urlopen(panel.url, timeout=10) as response:
        policy = response.headers["Content-Security-Policy"]
        page = response.read().decode()
    assert "sw record" in page and "frame-ancestors 'none'" in policy
    assert re.search(r"script-src 'sha256-[^']+';", policy)


@pytest.mark.parametrize("message,said", [
    ({"type": "set", "name": "T-p", "value": "5"}, "valid number"),
    ({"type": "set", "name": "T-p", "value": True}, "valid number"),
    ({"type": "set", "name": "T-p", "value": 41.0}, "outside [-40, 40]"),
    ({"type": "set", "name": "K-p", "value": -1.0}, "outside [0, 140]"),
    ({"type": "set", "name": "nope", "value": 1.0}, "no joint or group `nope`"),
    ({"type": "set", "name": "T-p"}, "Field required"),
    ({"type": "next"}, "invalid message"),
    ({"type": "mark", "extra": 1}, "Extra inputs"),
])
def test_bad_messages_are_answered_and_move_nothing(panel, message, said):
    with panel.ws() as ws:
        hello = receive(ws, "hello")
        assert {t["name"] for t in hello["targets"]} == set(NAMES)
        ws.send(json.dumps(message))
        reply = receive(ws, "error")
        assert said in reply["message"], reply
        view = _view(ws, lambda v: v["phase"] == "recording", 10, "recording")
    assert view["marks"] == 0 and view["targets"] == {}


def test_oversized_and_binary_messages_are_refused(panel):
    with panel.ws() as ws:
        receive(ws, "hello")
        ws.send(json.dumps({"type": "mark", "pad": "x" * 2000}))
        assert "too long" in receive(ws, "error")["message"]
        ws.send(b"\x00\x01")
        assert "binary" in receive(ws, "error")["message"]


def test_sigterm_while_waiting_is_an_e_stop_and_the_log_is_whole(tmp_path):
    panel = RecordPanel(tmp_path)
    wait_until(lambda: panel.log.exists() and panel.log.stat().st_size > 0, 10, "a log")
    panel.proc.send_signal(signal.SIGTERM)
    code, out, err = panel.close()
    assert code == 130 and "recording e-stop" in err, out + err
    assert logs.load(str(panel.log)).summary["faults"] == ["e-stop: SIGTERM"]


# -- the other backends ---------------------------------------------------------------------


@pytest.mark.sim
def test_a_scripted_demonstration_in_the_simulator_with_the_balancer(tmp_path, capsys):
    pytest.importorskip("mujoco")
    status, log = record(tmp_path, SPEC_SCRIPT, "--robot", "sim", "--balance", "5.0,0.3")
    assert status == 0, capsys.readouterr().err
    assert log.run["backend"] == "sim" and log.run["balance"] is True
    assert sorted(repetitions(log)) == [1, 2, 3]
    assert all(abs(t["joints"]["T-r"]) < 30 for t in log.ticks)  # the balancer's, held in range


@pytest.mark.slow
def test_a_scripted_demonstration_on_emulated_hardware(tmp_path):
    from seatedwalk_dsl.runtime.backends.emulated import EmulatedRobot
    from seatedwalk_dsl.runtime.clock import MonotonicClock

    (tmp_path / "demo.yaml").write_text("moves:\n  - {move: K-p, rate: -5 deg/s, for: 2 s}\n"
                                        "repeat: 2\n")
    robot = EmulatedRobot(ROBOT, tmp_path / "ports", MonotonicClock(), odometry="none").start()
    try:
        robot.write_config(tmp_path / "hw.yaml")
        done = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", "record", "--robot",
                               "hardware", "--config", str(tmp_path / "hw.yaml"), "--panel",
                               "script", "--script", str(tmp_path / "demo.yaml"), "--log",
                               str(tmp_path / "rec.jsonl")], cwd=REPO, capture_output=True,
                              text=True, timeout=120)
    finally:
        robot.stop()
    assert done.returncode == 0 and "recorded 2 repetitions (3 marks)" in done.stdout, \
        done.stdout + done.stderr
    log = logs.load(str(tmp_path / "rec.jsonl"))
    assert log.run["backend"] == "hardware" and log.run["clock"] == "wall"
    assert log.pose_known is False  # no odometry: null, never zeros
    assert min(t["joints"]["lK-p"] for t in log.ticks) == pytest.approx(70, abs=3)  # wall clock


class _EStopAt:
    """An operator that presses e-stop at its `n`-th poll, and records the phases it saw."""

    def __init__(self, n: int):
        self.n, self.phases = n, []

    def poll(self, view):
        self.phases.append(view.phase)
        return [("estop",)] if len(self.phases) == self.n else []


def test_e_stop_is_heard_while_going_to_the_initial_posture(tmp_path):
    from seatedwalk_dsl.runtime.session import Session
    from seatedwalk_dsl.runtime.teaching.recorder import Recorder, RecordView

    ticks = []
    with Session(ROBOT, "mock") as session:
        start = list(session.backend.commanded())
        start[list(ROBOT.joints).index("T-p")] = 30.0  # 3 s from the seated posture
        session.backend.actuators.write(start)
        session.attach(ticks.append)
        operator = _EStopAt(4)
        p_init = [j.default for j in ROBOT.joints.values()]
        result = session.drive(Recorder(session.engine, ROBOT, operator, RecordView("r"),
                                        RATE_HZ, p_init).record)
    assert result.status == "e-stop" and result.faults == ["e-stop: operator"]
    assert operator.phases == ["p_init"] * 4
    assert [t["state"] for t in ticks] == ["p_init"] * 3  # the e-stop's tick moves nothing
    assert [t["joints"]["T-p"] for t in ticks] == [28.0, 26.0, 24.0]


def test_the_balancer_too_is_followed_at_the_safe_speed(tmp_path):
    """Huge gains ask T-r for tens of degrees in one tick; it moves at most the safe step."""
    (tmp_path / "lean.yaml").write_text(
        "moves:\n  - {move: T-p, rate: -2 deg/s, for: 4 s}\n"
        "  - {move: T-p, rate: 2 deg/s, for: 4 s}\n")
    status, _, err = sw("record", "--panel", "script", "--script", "lean.yaml", "--balance",
                        "100,0", "--seed", "1", "--log", "r.jsonl", cwd=tmp_path)
    assert status == 0, err
    rows = [json.loads(line) for line in (tmp_path / "r.jsonl").read_text().splitlines()]
    roll = [r["joints"]["T-r"] for r in rows if r.get("joints")]
    steps = [abs(b - a) for a, b in zip(roll, roll[1:])]
    assert len(roll) > 30 and max(steps) <= 2.0 + 1e-9 and max(steps) > 1.0  # 10 deg/s at 5 Hz
