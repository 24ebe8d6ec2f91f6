"""Boards across the network: `sw bridge` beside the (emulated, pseudo-terminal) boards, the
robot's hardware backend reading them as `zenoh:KEY` ports, and the fault matrix over
Zenoh — the bridge killed or frozen, the router between gone, a board's own faults
through the bridge — each a safe stop with the board named."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml

from helpers import REPO, lines_in, wait_until
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.backends.emulated import EmulatedRobot
from seatedwalk_dsl.runtime import signed
from seatedwalk_dsl.runtime.boards.bridge import BoardBridge, ZenohLink
from seatedwalk_dsl.runtime.clock import MonotonicClock
from seatedwalk_dsl.runtime.network import Endpoints, Network
from seatedwalk_dsl.runtime.telemetry import read_log
from test_zenoh import SECRET, free_endpoint, said, start, stop

ROBOT = builtin("musashi_olegs")
ROLES = ("fsr", "loadcells", "muscles", "odometry")


@pytest.fixture
def networks(monkeypatch):
    """Two sessions on loopback: the boards' side (listening) and the robot's."""
    monkeypatch.setenv("SW_ZENOH_SECRET", SECRET)
    endpoint = free_endpoint()
    boards = Network(Endpoints(listen=(endpoint,)), "musashi_olegs")
    robot = Network(Endpoints(connect=(endpoint,)), "musashi_olegs")
    yield boards, robot
    robot.close()
    boards.close()


@pytest.fixture
def pty_pair():
    leader, follower = os.openpty()
    yield leader, os.ttyname(follower)
    os.close(leader)
    os.close(follower)


def _read(link, size: int, timeout: float = 5.0) -> bytes:
    got, deadline = b"", time.monotonic() + timeout
    while len(got) < size and time.monotonic() < deadline:
        got += link.read(size - len(got))
    return got


def test_bytes_cross_both_ways_signed_and_nothing_forged_or_replayed_gets_through(
        networks, pty_pair):
    import zenoh

    boards, robot = networks
    leader, port = pty_pair
    bridge = BoardBridge(boards, "fsr", port, 115200).start()
    link = ZenohLink(robot, "fsr", wait=5)
    rogue = zenoh.open(_plain_config(boards.endpoints.listen[0]))
    captured = []
    tx = "sw/musashi_olegs/boards/fsr/tx"
    sniffer = rogue.declare_subscriber(tx, lambda s: captured.append(
        (bytes(s.payload.to_bytes()), bytes(s.attachment.to_bytes()))))
    try:
        os.write(leader, b"\x55frame-from-the-board")
        assert _read(link, 21) == b"\x55frame-from-the-board"
        wait_until(lambda: bridge.reads_out >= 1, 5, "the bridge reading")
        link.write(b"command-to-the-board")
        assert _read_fd(leader, 20) == b"command-to-the-board"
        wait_until(lambda: captured, 5, "the command seen on the network")
        # a peer that does not know the secret: forged bytes are dropped, both ways, and a
        # signed command it recorded, played again, is dropped too
        rogue.put("sw/musashi_olegs/boards/fsr/rx", b"forged sensor frame")
        rogue.put(tx, b"forged muscle command", attachment=b"0" * 40)
        payload, attachment = captured[0]
        rogue.put(tx, payload, attachment=attachment)
        wait_until(lambda: link.unsigned >= 1 and bridge.unsigned >= 2, 5,
                   "the forged and replayed bytes arriving")
        assert link.in_waiting == 0 and not _ready(leader)
    finally:
        sniffer.undeclare()
        rogue.close()
        bridge.close()
    with pytest.raises(OSError, match="the bridge of zenoh:fsr is gone"):
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:
            link.read(1)
    link.close()


def test_bytes_of_a_link_gone_drive_nothing(networks, pty_pair):
    """A frame sealed in a session whose link went away (never delivered, recorded) is not
    written when it comes later: the bridge takes only what a session pinging it sends,
    and a new session ends the old one."""
    import zenoh

    boards, robot = networks
    leader, port = pty_pair
    bridge = BoardBridge(boards, "fsr", port, 115200).start()
    link = ZenohLink(robot, "fsr", wait=5)
    tx = "sw/musashi_olegs/boards/fsr/tx"
    try:
        wait_until(lambda: bridge._live(signed.derived(link.session.id, "tx")), 5,
                   "the link's pings heard")
        held = b"MOVE-LATER"
        attachment = link.session.stream("tx").seal(tx, held)  # sealed, never sent
        link.close()
        time.sleep(ROBOT.safety.stale_after_s + 0.2)  # (the condition: no ping since)
        rogue = zenoh.open(_plain_config(boards.endpoints.listen[0]))
        try:
            refused = bridge.unsigned
            rogue.put(tx, held, attachment=attachment)
            wait_until(lambda: bridge.unsigned > refused, 5, "the late frame arriving")
        finally:
            rogue.close()
        assert not _ready(leader)
        second = ZenohLink(robot, "fsr", wait=5)  # a new session: the old one is over
        second.close()
    finally:
        bridge.close()


def test_a_bridge_that_answers_pings_late_is_the_link_lost(networks, pty_pair, monkeypatch):
    """Frames may still flow while the network between is too slow: the pings, answered
    later than `stale_after`, find it."""
    boards, robot = networks
    leader, port = pty_pair
    heard = BoardBridge._heard  # (called before each answer, in Zenoh's thread)
    monkeypatch.setattr(BoardBridge, "_heard",
                        lambda self, ident: (time.sleep(0.7), heard(self, ident))[1])
    bridge = BoardBridge(boards, "fsr", port, 115200).start()
    link = ZenohLink(robot, "fsr", wait=5)
    try:
        started = time.monotonic()
        with pytest.raises(OSError, match=r"answered no ping for .* \(stale_after 0.5 s\)"):
            while time.monotonic() - started < 5:
                os.write(leader, b"x")
                link.read(1)
        assert time.monotonic() - started < 0.5 + 0.5
    finally:
        link.close()
        bridge.close()


def test_a_bridge_with_another_secret_is_refused_by_name(networks, pty_pair, monkeypatch):
    boards, _ = networks
    _, port = pty_pair
    bridge = BoardBridge(boards, "fsr", port, 115200).start()
    monkeypatch.setenv("SW_ZENOH_SECRET", "another-secret-0123456789")
    other = Network(Endpoints(connect=(boards.endpoints.listen[0],)), "musashi_olegs")
    try:
        with pytest.raises(OSError, match="not signed with this SW_ZENOH_SECRET"):
            wait_until(lambda: _link_or_none(other), 10, "an answer from the bridge")
    finally:
        other.close()
        bridge.close()


def _link_or_none(network):
    try:
        return ZenohLink(network, "fsr")
    except OSError as err:
        if "not signed" in str(err) or "stale_after" in str(err):
            raise
        return None


def test_no_bridge_is_a_clear_error(networks):
    _, robot = networks
    with pytest.raises(OSError, match="no bridge serves zenoh:fsr"):
        ZenohLink(robot, "fsr", wait=0.3)


def _plain_config(endpoint: str):
    import zenoh

    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("connect/endpoints", json.dumps([endpoint]))
    config.insert_json5("scouting/multicast/enabled", "false")
    return config


def _ready(fd) -> bool:
    import select

    return bool(select.select([fd], [], [], 0.3)[0])


def _read_fd(fd, size: int, timeout: float = 5.0) -> bytes:
    import select

    got, deadline = b"", time.monotonic() + timeout
    while len(got) < size and time.monotonic() < deadline:
        if select.select([fd], [], [], 0.05)[0]:
            got += os.read(fd, size - len(got))
    return got


# -- end to end: the emulated boards, `sw bridge`, `sw run --robot hardware` -------------------

ROUTER = """
import json, sys, time, zenoh
c = zenoh.Config()
c.insert_json5("mode", '"router"')
c.insert_json5("listen/endpoints", json.dumps([sys.argv[1]]))
c.insert_json5("scouting/multicast/enabled", "false")
with zenoh.open(c):
    print("routing", flush=True)
    time.sleep(600)
"""


class Bridged:
    """Emulated boards here, `sw bridge` serving them, and the robot's config naming them
    `zenoh:KEY`; with `router`, both reach each other through a Zenoh router process."""

    def __init__(self, tmp_path, router: bool = False):
        self.tmp = tmp_path
        self.router = self.bridge = None
        self.boards = EmulatedRobot(ROBOT, tmp_path / "ports", MonotonicClock()).start()
        try:
            self._start(router)
        except BaseException:  # nothing it started outlives a failed start
            self.close()
            raise

    def _start(self, router: bool) -> None:
        tmp_path = self.tmp
        self.boards.write_config(tmp_path / "boards.yaml")
        config = yaml.safe_load((tmp_path / "boards.yaml").read_text())
        for role in ROLES:
            if config.get(role) and config[role].get("port"):
                config[role]["port"] = f"zenoh:{role}"
        (tmp_path / "robot.yaml").write_text(yaml.safe_dump(config))
        self.endpoint = free_endpoint()
        if router:
            self.router = subprocess.Popen([sys.executable, "-c", ROUTER, self.endpoint],
                                           cwd=REPO, stdout=subprocess.PIPE, text=True)
            assert self.router.stdout.readline() == "routing\n"
        # through a router, both are its clients: everything goes through it
        self.way = ["--zenoh-connect", self.endpoint, "--zenoh-mode", "client"] if router \
            else ["--zenoh-listen", self.endpoint]
        self.bridge = start(tmp_path, "bridge", "--zenoh", "--config",
                            str(tmp_path / "boards.yaml"), *self.way, name="bridge")
        wait_until(lambda: "serving" in said(self.bridge), 30, "the bridge serving",
                   proc=self.bridge)

    def run(self, *more, json_out: bool = True):
        self.log = self.tmp / "r.jsonl"
        client = ["--zenoh-mode", "client"] if self.router else []
        return start(self.tmp, "run", "motions/move_forward.sw", "--robot", "hardware",
                     "--config", str(self.tmp / "robot.yaml"), "--zenoh-connect", self.endpoint,
                     *client, "--no-mcap", "--log", str(self.log),
                     *(["--json"] if json_out else []), *more, name="robot")

    def close(self):
        for proc in (self.bridge, self.router):
            if proc is not None:
                if proc.poll() is None:
                    os.kill(proc.pid, signal.SIGCONT)
                    proc.terminate()
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
        self.boards.stop()


@pytest.fixture
def bridged(tmp_path):
    b = Bridged(tmp_path)
    yield b
    b.close()


@pytest.mark.slow
def test_a_motion_runs_on_bridged_boards(bridged):
    proc = bridged.run("--rate", "12")
    assert stop(proc, 90) == 0, said(proc)
    result = json.loads(bridged.tmp.joinpath("robot.out").read_text())
    assert result["loops"] == 1 and result["faults"] == []
    assert result["final_pose"]["x"] == pytest.approx(bridged.boards.mock.x, abs=0.02)
    assert bridged.boards.mock.x == pytest.approx(0.2, abs=0.04)  # the muscles were driven
    _, ticks, _ = read_log(bridged.log)
    assert ticks[-1]["health"]["muscle board.frames"] > 0
    assert ticks[-1]["health"]["muscle board.crc_errors"] == 0


FAULTS = {
    # the bridge process killed: its session closes, the token with it
    "bridge killed": (lambda b: b.bridge.kill(), "is gone"),
    # the bridge frozen (its machine hangs, a cable pulled): frames stop, and the transport's
    # lease (half of stale_after) or the boards' staleness finds it
    "bridge frozen": (lambda b: os.kill(b.bridge.pid, signal.SIGSTOP), ("is gone", "stale")),
    # a board's own faults reach the driver through the bridge, unchanged
    "bad CRC through the bridge": (lambda b: b.boards.loadcells.inject("bad_crc"),
                                   "CRC mismatch"),
    "stalled board behind the bridge": (lambda b: b.boards.fsr.stall(), "stale"),
    "port vanishes beside the bridge": (lambda b: b.boards.fsr.vanish(), "is gone"),
}


def _live_run(b):
    proc = b.run("--rate", "10", "--loops", "5")
    wait_until(lambda: lines_in(b.log) > 8, 60, "the run on the bridged boards ticking",
               proc=proc)
    return proc


def _safe_stop(b, proc, injected: float, message) -> str:
    assert stop(proc, 30) == 1, said(proc)
    result = json.loads(b.tmp.joinpath("robot.out").read_text())
    fault, *after = result["faults"]
    # the link being gone, the hold posture may not reach the muscles either: said after it
    assert all(a.startswith("could not write the hold posture") for a in after), after
    assert any(fault.startswith(board) for board in (
        "FSR board (zenoh:fsr)", "loadcell board (zenoh:loadcells)",
        "muscle board (zenoh:muscles)", "odometry (zenoh:odometry)")), fault
    assert any(m in fault for m in ((message,) if isinstance(message, str) else message)), fault
    _, ticks, summary = read_log(b.log)
    assert summary == result and ticks[-1]["fault"] == fault
    assert time.monotonic() - injected < 3.0  # within about one tick of it being visible
    return fault


@pytest.mark.parametrize("name", list(FAULTS))
@pytest.mark.slow
def test_fault_matrix_over_zenoh(bridged, name):
    inject, message = FAULTS[name]
    proc = _live_run(bridged)
    injected = time.monotonic()
    inject(bridged)
    fault = _safe_stop(bridged, proc, injected, message)
    if name == "port vanishes beside the bridge":
        assert fault.startswith("FSR board (zenoh:fsr)")
        bridged.boards.fsr.come_back()


@pytest.mark.slow
def test_the_router_going_away_is_a_safe_stop(tmp_path):
    b = Bridged(tmp_path, router=True)
    try:
        proc = _live_run(b)
        injected = time.monotonic()
        b.router.kill()
        _safe_stop(b, proc, injected, "is gone")
    finally:
        b.close()


def test_a_bridged_config_needs_a_zenoh_session(bridged):
    proc = start(bridged.tmp, "run", "motions/move_forward.sw", "--robot", "hardware",
                 "--config", str(bridged.tmp / "robot.yaml"), "--log",
                 str(bridged.tmp / "x.jsonl"), name="nozenoh")
    assert stop(proc) == 2
    assert "a bridged board is reached over Zenoh" in said(proc)
    assert not (bridged.tmp / "x.jsonl").exists()


def test_the_bridge_refuses_a_config_of_bridged_ports(bridged):
    proc = start(bridged.tmp, "bridge", "--config", str(bridged.tmp / "robot.yaml"),
                 "--zenoh-listen", free_endpoint(), name="again")
    assert stop(proc) == 2
    assert "already a zenoh: port" in said(proc)




def test_a_robot_with_another_secret_says_so_before_anything_moves(bridged):
    env = {**os.environ, "SW_ZENOH_SECRET": "not-the-bridges-secret-0123"}
    proc = start(bridged.tmp, "run", "motions/move_forward.sw", "--robot", "hardware",
                 "--config", str(bridged.tmp / "robot.yaml"), "--zenoh-connect",
                 bridged.endpoint, "--log", str(bridged.tmp / "x.jsonl"), env=env, name="other")
    assert stop(proc, 60) == 2
    assert "not signed with this SW_ZENOH_SECRET" in said(proc)
    assert not (bridged.tmp / "x.jsonl").exists()


def test_a_bridge_for_another_stale_after_is_refused_by_name(networks, pty_pair, monkeypatch):
    boards, _ = networks
    _, port = pty_pair
    bridge = BoardBridge(boards, "fsr", port, 115200).start()
    other = Network(Endpoints(connect=(boards.endpoints.listen[0],)), "musashi_olegs",
                    stale_after=0.3)
    try:
        with pytest.raises(OSError, match=r"holds the robot to stale_after 0.5 s, this robot's "
                                          r"is 0.3 s"):
            wait_until(lambda: _link_or_none(other), 10, "an answer from the bridge")
    finally:
        other.close()
        bridge.close()
