"""Across machines over Zenoh: what `sw run` (and `sw teach`, `sw record`) publish, the
commands they take and refuse, and the safe stop when a remote operator is lost.

Every peer is on a loopback endpoint with multicast scouting off (the product's sessions,
and `zenoh_peer` here), and every process a test starts is stopped by it.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest

from helpers import REPO, wait_until
from seatedwalk_dsl.runtime.network import Endpoints, Network
from seatedwalk_dsl.runtime.remote import Commander
from seatedwalk_dsl.runtime.signed import Refused
from seatedwalk_dsl.runtime.telemetry import read_log

SECRET = "test-secret-0123456789-abcdef"
ENV = {**os.environ, "SW_ZENOH_SECRET": SECRET}
ROBOT = "musashi_olegs"


def free_endpoint() -> str:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


def start(tmp_path, *args, env=ENV, name="sw"):
    """`sw ARGS` in a subprocess, its output in files (never a full pipe)."""
    out, err = open(tmp_path / f"{name}.out", "w"), open(tmp_path / f"{name}.err", "w")
    with out, err:  # the child has its own copies; the files are read by name
        proc = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", *args], cwd=REPO,
                                env=env, stdout=out, stderr=err, stdin=subprocess.DEVNULL)
    proc.files = (tmp_path / f"{name}.out", tmp_path / f"{name}.err")
    return proc


def said(proc) -> str:
    return "".join(path.read_text() for path in proc.files)


def stop(proc, timeout: float = 20) -> int:
    """Wait for `proc` (terminate it when it does not end); its exit status."""
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.terminate()
        try:
            return proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            return proc.wait()


JSON_KEYS = ("run", "telemetry", "state", "fault", "summary")


class Watcher:
    """A peer on the robot's keys: everything published as JSON, by key, as it came; and
    an operator's commands (`operator`), or raw queries (`raw`) as a stranger would send."""

    def __init__(self, endpoint: str, listen: bool = False, secret: str = SECRET):
        os.environ["SW_ZENOH_SECRET"] = secret
        try:
            where = Endpoints(listen=(endpoint,)) if listen else Endpoints(connect=(endpoint,))
            self.network = Network(where, ROBOT, make_secret=False)
        finally:
            del os.environ["SW_ZENOH_SECRET"]
        self.samples: list[tuple[str, dict]] = []
        self.commanders: list = []

        def take(sample):
            key = str(sample.key_expr)
            if key.rpartition("/")[2] in JSON_KEYS:
                self.samples.append((key, json.loads(sample.payload.to_bytes())))

        self._sub = self.network.session.declare_subscriber(f"sw/{ROBOT}/*", take)

    def on(self, name: str) -> list[dict]:
        return [data for key, data in list(self.samples) if key == f"sw/{ROBOT}/{name}"]

    def operator(self, name: str = "op1"):
        """A signed session with the robot's command (`runtime.remote.Commander`): the
        robot watches it from now on."""
        commander = wait_until(lambda: _try(Commander, self.network, name), 20,
                               "a session with the robot")
        self.commanders.append(commander)
        return commander

    def raw(self, payload: bytes, attachment=None, key: str = "command") -> list[dict]:
        """A query as any peer can send it; the answers' payloads."""
        kw = {} if attachment is None else {"attachment": attachment}
        return [json.loads(r.ok.payload.to_bytes()) for r in self.network.session.get(
            f"sw/{ROBOT}/{key}", payload=payload, timeout=2.0, **kw) if r.ok is not None]

    def close(self):
        for commander in self.commanders:
            commander.close()
        self._sub.undeclare()
        self.network.close()


def _try(make, *args, **kw):
    """`make(...)`, or None while nobody answers (a secret that differs raises)."""
    try:
        return make(*args, **kw)
    except Refused as err:
        if "not signed" in str(err):
            raise
        return None


@pytest.fixture
def watcher():
    made = []

    def make(*args, **kw):
        made.append(Watcher(*args, **kw))
        return made[-1]

    yield make
    for w in made:
        w.close()


def _run_args(tmp_path, endpoint, *more):
    return ["run", "motions/move_forward.sw", "--zenoh-connect", endpoint, "--no-mcap",
            "--log", str(tmp_path / "r.jsonl"), *more]


def test_a_run_publishes_its_log_under_the_documented_keys(tmp_path, watcher):
    endpoint = free_endpoint()
    w = watcher(endpoint, listen=True)
    proc = start(tmp_path, *_run_args(tmp_path, endpoint, "--realtime", "--rate", "25"))
    assert stop(proc, 60) == 0, said(proc)
    run, ticks, summary = read_log(tmp_path / "r.jsonl")
    wait_until(lambda: w.on("summary"), 5, "the summary published")
    assert w.on("run") == [{"run": run}]
    assert w.on("summary") == [{"summary": summary}]
    telemetry = w.on("telemetry")
    assert telemetry == ticks[len(ticks) - len(telemetry):]  # each tick as logged, in order
    assert len(telemetry) >= len(ticks) - 3  # (the first may go before the peer is known)
    # a transition for every state entered, with the exit the state before took
    where = [(t["item"], t["motion"], t["state"]) for t in ticks]
    entered = [w[1:] for i, w in enumerate(where) if i == 0 or w != where[i - 1]]
    states = w.on("state")
    assert [(s["motion"], s["state"]) for s in states] == entered[len(entered) - len(states):]
    fired = [s for s in states if s["exit"]]
    assert fired and all(s["exit"]["to"] == s["state"] for s in fired)
    assert w.on("fault") == []


@pytest.fixture
def running(tmp_path, watcher):
    """`sw run` on the wall clock, three loops, publishing; the watcher sees it tick."""
    endpoint = free_endpoint()
    w = watcher(endpoint, listen=True)
    proc = start(tmp_path, *_run_args(tmp_path, endpoint, "--realtime", "--loops", "3"))
    try:
        wait_until(lambda: len(w.on("telemetry")) > 3, 30, "telemetry over Zenoh", proc=proc)
        yield proc, w
    finally:
        stop(proc, 1)


def test_a_remote_e_stop_stops_the_run(tmp_path, running):
    proc, w = running
    assert w.operator().command({"type": "estop"}) is None  # taken
    assert stop(proc) == 130, said(proc)
    _, ticks, summary = read_log(tmp_path / "r.jsonl")
    assert summary["faults"] == ["e-stop: remote operator (Zenoh)"]
    assert "e-stop from a remote operator" in said(proc)


def test_commands_not_signed_played_again_or_not_valid_are_refused(tmp_path, running,
                                                                     watcher):
    proc, w = running
    endpoint = w.network.endpoints.listen[0]
    estop = b'{"type": "estop"}'
    unsigned = w.raw(estop)
    assert [a["ok"] for a in unsigned] == [False] and "not authorised" in unsigned[0]["error"]
    # a flood of hellos without the secret costs the robot nothing kept: sessions still open
    for _ in range(400):
        w.network.session.put(f"sw/{ROBOT}/command/hello", b"0" * 32)
    w.raw(b"0" * 32, key="command/hello")
    # a peer with another secret cannot even open a session
    stranger = watcher(endpoint, secret="another-secret-not-the-robots")
    with pytest.raises(Refused, match="not signed with this SW_ZENOH_SECRET"):
        wait_until(lambda: _try(Commander, stranger.network, "stranger"), 20, "an answer")
    # a signed command played again is refused: its counter has passed
    op = w.operator()
    key = f"sw/{ROBOT}/command"
    stamp = json.dumps({"type": "set_u", "value": 1.0}).encode()
    attachment = op.session.stream("command").seal(key, stamp)
    first, again = w.raw(stamp, attachment), w.raw(stamp, attachment)
    assert first[0]["ok"] is False and "only takes the e-stop" in first[0]["error"]
    assert again[0]["ok"] is False and "not authorised" in again[0]["error"]
    for raw, why in [(b"x" * 2000, "too long"), (b"\xff\xfe not utf-8", "not JSON"),
                     (b'{"type": "estop"', "not JSON"),
                     (json.dumps({"type": "set_u", "value": 5.0}).encode(),
                      "only takes the e-stop"),
                     (json.dumps({"type": "estop", "extra": 1}).encode(),
                      "only takes the e-stop")]:
        problem = op.command(raw)
        assert problem and why in problem, (raw[:30], problem)
    ticked = len(w.on("telemetry"))
    wait_until(lambda: len(w.on("telemetry")) > ticked + 2, 10, "the run going on", proc=proc)
    assert proc.poll() is None
    assert "refused a message without a valid signature" in said(proc)
    # a stranger answering in the robot's stead does not swallow the e-stop
    fake = stranger.network.session.declare_queryable(
        key, lambda q: q.reply(q.key_expr, b'{"for": 1, "ok": true}'), complete=True)
    try:
        assert op.command({"type": "estop"}) is None
        assert stop(proc) == 130
    finally:
        fake.undeclare()


OPERATOR = """
import os, sys, time
from seatedwalk_dsl.runtime.network import Endpoints, Network
from seatedwalk_dsl.runtime.remote import Commander
# lease: stale_after 20 s gives Zenoh's own 10 s, as a peer not made by sw would have
net = Network(Endpoints(connect=(sys.argv[1],)), "musashi_olegs", stale_after=float(sys.argv[2]),
              make_secret=False)
while True:  # until the robot's command answers
    try:
        commander = Commander(net, "op1")
        break
    except OSError:
        time.sleep(0.1)
token = net.session.liveliness().declare_token("sw/musashi_olegs/alive/operator/op1")
print("there", flush=True)
time.sleep(600)
"""

HOLDER = """
import sys, time, zenoh
c = zenoh.Config()
c.insert_json5("connect/endpoints", '["' + sys.argv[1] + '"]')
c.insert_json5("scouting/multicast/enabled", "false")
z = zenoh.open(c)
token = z.liveliness().declare_token("sw/musashi_olegs/alive/operator/op1")
print("there", flush=True)
time.sleep(600)
"""

LOSSES = {
    # its session closes: the token goes at once
    "killed": (signal.SIGKILL, 0.5, False),
    # silent (a pulled cable, a frozen machine): the lease (half of stale_after) ends it
    "frozen": (signal.SIGSTOP, 0.5, False),
    # silent, and its Zenoh lease the default 10 s: it stops answering pings, enough
    "frozen, a long lease": (signal.SIGSTOP, 20.0, False),
    # killed while a peer without the secret holds the same token: the pings again
    "killed, its token held by another": (signal.SIGKILL, 20.0, True),
}


@pytest.mark.parametrize("how", list(LOSSES))
@pytest.mark.slow
def test_a_lost_remote_operator_is_a_safe_stop_within_stale_after(tmp_path, watcher, how):
    from seatedwalk_dsl.robot import builtin

    kill, lease_from, held = LOSSES[how]
    stale = builtin(ROBOT).safety.stale_after_s
    endpoint = free_endpoint()
    w = watcher(endpoint, listen=True)
    started = []
    try:
        proc = start(tmp_path, *_run_args(tmp_path, endpoint, "--realtime", "--loops", "3"))
        started.append(proc)
        for script, args in [(OPERATOR, [endpoint, str(lease_from)])] + (
                [(HOLDER, [endpoint])] if held else []):
            peer = subprocess.Popen([sys.executable, "-c", script, *args], cwd=REPO, env=ENV,
                                    stdout=subprocess.PIPE, text=True)
            started.append(peer)
            assert peer.stdout.readline() == "there\n"
        operator = started[1]
        wait_until(lambda: "remote operator op1 connected" in said(proc), 20,
                   "the robot seeing the operator", proc=proc)
        wait_until(lambda: len(w.on("telemetry")) > 3, 20, "telemetry", proc=proc)
        before = w.on("telemetry")[-1]["time"]
        os.kill(operator.pid, kill)
        assert stop(proc) == 1, said(proc)
    finally:
        for peer in started[1:]:
            peer.kill()
            peer.wait()
        stop(started[0], 1) if started else None
    _, ticks, summary = read_log(tmp_path / "r.jsonl")
    (fault,) = summary["faults"]
    assert fault.startswith("remote operator op1 lost"), fault
    assert ticks[-1]["fault"] == fault
    rate = 5.0  # the motion's
    assert ticks[-1]["time"] - before <= stale + 2 / rate, (ticks[-1]["time"], before)


def test_a_token_of_no_session_neither_stops_nor_fools_the_robot(tmp_path, running):
    proc, w = running
    z = w.network.session
    for name in ("evil", "x\x1b[2J\nfake line"):
        try:
            z.liveliness().declare_token(f"sw/{ROBOT}/alive/operator/{name}").undeclare()
        except Exception:  # (Zenoh may refuse the key itself)
            pass
    ticked = len(w.on("telemetry"))
    wait_until(lambda: len(w.on("telemetry")) > ticked + 3, 10, "the run going on", proc=proc)
    assert proc.poll() is None and "\x1b" not in said(proc)
    assert w.operator().command({"type": "estop"}) is None
    assert stop(proc) == 130


def test_a_session_that_cannot_listen_says_why(tmp_path, watcher):
    endpoint = free_endpoint()
    watcher(endpoint, listen=True)  # the port is taken
    log = tmp_path / "r.jsonl"
    proc = start(tmp_path, "run", "motions/move_forward.sw", "--zenoh-listen", endpoint,
                 "--log", str(log))
    assert stop(proc) == 2
    err = said(proc)
    assert "sw run: error: zenoh:" in err and "Traceback" not in err and ".rs:" not in err
    assert not log.exists()


def test_the_secret_is_made_and_printed_when_none_is_given(tmp_path, watcher):
    endpoint = free_endpoint()
    env = {k: v for k, v in os.environ.items() if k != "SW_ZENOH_SECRET"}
    proc = start(tmp_path, *_run_args(tmp_path, endpoint, "--loops", "1"), env=env)
    assert stop(proc, 60) == 0, said(proc)
    printed = [line for line in said(proc).splitlines() if "SW_ZENOH_SECRET=" in line]
    assert len(printed) == 1 and len(printed[0].split("SW_ZENOH_SECRET=")[1]) >= 16


@pytest.mark.parametrize("command", [
    ["go", "--to", "0.4", "0", "0"],
    ["teach", "motions/move_forward.sw", "--panel", "script", "--script",
     "motions/teach/move_forward.yaml", "--out", "{tmp}/t.thresholds.yaml"],
    ["record", "--panel", "script", "--script", "{tmp}/demo.yaml"],
])
def test_go_teach_and_record_publish_too(tmp_path, watcher, command):
    """Every command that moves the robot publishes its log's lines the same way."""
    (tmp_path / "demo.yaml").write_text("moves:\n  - {move: T-p, rate: -2 deg/s, for: 1 s}\n")
    endpoint = free_endpoint()
    w = watcher(endpoint, listen=True)
    args = [a.replace("{tmp}", str(tmp_path)) for a in command]
    proc = start(tmp_path, *args, "--zenoh-connect", endpoint, "--log", str(tmp_path / "r.jsonl"))
    assert stop(proc, 90) == 0, said(proc)
    run, ticks, summary = read_log(tmp_path / "r.jsonl")
    wait_until(lambda: w.on("summary"), 5, "the summary published")
    assert w.on("run") == [{"run": run}]
    last = w.on("summary")[0]
    assert last == {"summary": summary}
    telemetry = w.on("telemetry")
    assert telemetry and telemetry == ticks[len(ticks) - len(telemetry):]
    assert w.on("state")
