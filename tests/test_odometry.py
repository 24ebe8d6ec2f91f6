"""The chair's odometry on the hardware backend: POSE frames over real pseudo-terminals and
real loopback sockets, from the emulated tracking camera (runtime/backends/emulated.py) to
the real driver (runtime/boards/odometry.py).

Runs go through a `Session` in this process (one loop at 12 Hz is a few seconds); one test
runs `sw emulate` and `sw run` as a user would.
"""

from __future__ import annotations

import json
import math
import re
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from helpers import MOTIONS, REPO, sw, wait_until
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.backends import BackendUnavailable, make_backend
from seatedwalk_dsl.runtime.backends.emulated import CAMERA_OFFSET, EmulatedRobot
from seatedwalk_dsl.runtime.backends.hardware import load_config
from seatedwalk_dsl.runtime.boards import wire
from seatedwalk_dsl.runtime.boards.odometry import (
    POSE, Odometry, camera_pose, chair_pose, parse_address, payload)
from seatedwalk_dsl.runtime.clock import MonotonicClock
from seatedwalk_dsl.runtime.session import Session, SessionError

ROBOT = builtin("musashi_olegs")
STALE = ROBOT.safety.stale_after_s
RATE = 12.0  # Hz: a loop of move_forward in about 7 s of wall clock


def _ours() -> list[str]:
    """The threads this project's links start, still alive."""
    return [t.name for t in threading.enumerate()
            if t.name.endswith(" reader") or t.name.startswith("odometry emulator")]


@pytest.fixture(autouse=True)
def no_thread_left():
    before = set(_ours())
    yield
    wait_until(lambda: set(_ours()) <= before, 5, "every reader and emulator thread ending")


@pytest.fixture
def emulate(tmp_path):
    """emulate(odometry="pty", **config changes) -> (EmulatedRobot, config path); stopped
    at the end, its ptys and sockets closed."""
    started = []

    def start(odometry="pty", **changes):
        robot = EmulatedRobot(ROBOT, tmp_path / f"ports{len(started)}", MonotonicClock(),
                              odometry=odometry).start()
        started.append(robot)
        config = robot.config()
        config.update(changes)
        path = tmp_path / f"hw{len(started)}.yaml"
        path.write_text(yaml.safe_dump(config), encoding="utf-8")
        return robot, path

    yield start
    for robot in started:
        robot.stop()


def _program(name: str):
    program, diagnostics = Loader(rate_hz=RATE).program(MOTIONS / f"{name}.sw")
    assert program is not None, diagnostics
    return program


def _run(config: Path, motion="move_forward", loops=1, inject=None, at_ticks=(8,)):
    """Run `motion` on the hardware backend in this process: (result, records, when the
    fault was injected, when the tick that found a fault was recorded). `inject()` is
    called on each tick of `at_ticks`."""
    records, times = [], {}

    def listen(record):
        records.append(record)
        if record["fault"] and "fault" not in times:
            times["fault"] = time.monotonic()
        if inject is not None and record["tick"] in at_ticks:
            times.setdefault("injected", time.monotonic())
            inject()

    with Session(ROBOT, "hardware", realtime=True, config=config) as session:
        session.attach(listen)
        result = session.run(session.plan(_program(motion), motion, loops=loops))
    return result, records, times.get("injected"), times.get("fault")


# -- the pose, end to end ----------------------------------------------------------------

@pytest.mark.slow
def test_a_run_logs_the_chairs_pose_every_tick(emulate):
    """move_forward, one loop: the chair went +0.20 m (the mock's travel), every tick has
    the pose, the odometry's health is logged; two bad frames within max_errors are
    counted, not a stop."""
    robot, config = emulate("pty", max_errors=8)
    result, records, _, _ = _run(config, inject=lambda: robot.odometry.inject("bad_crc"),
                                 at_ticks=(10, 20))
    assert result.faults == [] and result.loops == 1
    (loop,) = result.per_loop
    assert loop.dx == pytest.approx(0.20, abs=0.04)
    assert loop.dy == pytest.approx(0.0, abs=1e-3) and loop.dyaw_deg == pytest.approx(0.0, abs=0.1)
    assert loop.dx == pytest.approx(robot.mock.x, abs=0.02)  # the pose the mock has
    assert all(r["pose"] is not None for r in records)
    xs = [r["pose"]["x"] for r in records]
    assert xs[0] == pytest.approx(0.0) and max(xs) > 0.15  # the run's frame, then travel
    health = records[-1]["health"]
    assert health["odometry.crc_errors"] == 2 and health["odometry.gaps"] == 2
    assert health["odometry.confidence"] == 3
    assert health["odometry.frames"] > 100 and 0 <= health["odometry.age_s"] < STALE
    assert result.final_pose.x == pytest.approx(loop.dx, abs=0.01)


@pytest.mark.slow
def test_over_tcp_a_rotation_turns_the_chair_about_its_centre(emulate):
    """rotate_left over loopback TCP: the camera 30 cm behind the centre swings on a
    circle, the chair's centre does not move (the offset is taken off)."""
    assert CAMERA_OFFSET[0] == -0.30
    robot, config = emulate("tcp")
    assert load_config(config).odometry.tcp == robot.odometry.port
    result, records, _, _ = _run(config, "rotate_left")
    assert result.faults == []
    (loop,) = result.per_loop
    assert 20 < loop.dyaw_deg < 28
    assert math.hypot(loop.dx, loop.dy) < 0.01  # uncorrected: 2 x 0.30 x sin(12 deg) = 0.12 m


def test_the_camera_offset_round_trips_and_yaw_is_unwrapped():
    offset = (-0.30, 0.05, 10.0)
    for chair in [(0.0, 0.0, 0.0), (1.5, -2.0, 135.0), (-3.0, 0.4, -270.0)]:
        assert chair_pose(camera_pose(chair, offset), offset) == pytest.approx(chair)
    odometry = Odometry("/nonexistent", MonotonicClock(), offset=(0.0, 0.0, 0.0))
    yaws = []
    for deg in (170.0, 179.0, -179.0, -170.0, 175.0):  # wrapped, as the T265 gives it
        yaws.append(odometry.decode(POSE, payload(0.0, 0.0, math.radians(deg), 3))[2])
    assert yaws == pytest.approx([170.0, 179.0, 181.0, 190.0, 175.0])


# -- the fault matrix -----------------------------------------------------------------------

FAULTS = {
    # name: (link, config changes, inject on ticks 8, 9, 10, message). As on a board, one
    # bad frame is three errors (its CRC, the gap it leaves, its bytes skipped, counted
    # once): max_errors 3 tolerates the first, the second stops the run
    "odometry stalls": ("pty", {}, lambda o: o.stall(), "stale"),
    "bad CRC beyond max_errors": ("pty", {"max_errors": 3}, lambda o: o.inject("bad_crc"),
                                  "CRC mismatch"),
    "garbage bytes": ("pty", {}, lambda o: o.inject("garbage"), "garbage byte"),
    "truncated frame": ("pty", {}, lambda o: o.inject("truncate"), "CRC mismatch"),
    "sequence gap": ("tcp", {}, lambda o: o.inject("gap"), "sequence gap"),
    "not a pose (NaN)": ("pty", {}, lambda o: o.inject("out_of_range"), "not a pose"),
    "lost tracking": ("tcp", {}, lambda o: o.lose_tracking(), "tracking lost (confidence 0"),
    "the port vanishes": ("pty", {}, lambda o: o.vanish(), "port vanished"),
    "the TCP peer closes": ("tcp", {}, lambda o: o.vanish(), "connection lost"),
}


@pytest.mark.parametrize("name", list(FAULTS))
@pytest.mark.slow
def test_fault_matrix(emulate, name):
    link, changes, inject, message = FAULTS[name]
    robot, config = emulate(link, **changes)
    result, records, injected, found = _run(config, loops=5, inject=lambda: inject(robot.odometry),
                                            at_ticks=(8, 9, 10))
    (fault,) = result.faults
    assert fault.startswith(f"odometry ({'tcp ' if link == 'tcp' else ''}") and message in fault
    assert records[-1]["fault"] == fault  # the tick that found it is logged
    assert result.loops == 0  # stopped in the first loop
    # within a tick of the fault being visible (stale: once stale_after has passed)
    assert found - injected < (STALE if name == "odometry stalls" else 0) + 3 / RATE + 0.2
    if name == "bad CRC beyond max_errors":
        tolerated = records[-2]["health"]
        assert (tolerated["odometry.crc_errors"], tolerated["odometry.gaps"]) == (1, 1)
        assert tolerated["odometry.skipped_bytes"] > 0
        assert found - injected > 0.5 / RATE  # the second, a tick later, stopped it
    robot.odometry.stall(False)
    robot.odometry.lose_tracking(False)


@pytest.mark.parametrize("link", ["pty", "tcp"])
def test_a_link_that_comes_back_is_reconnected_the_fault_stays_latched(emulate, link):
    robot, config = emulate(link)
    backend = make_backend("hardware", ROBOT, MonotonicClock(), config=config)
    try:
        odometry = backend.odometry
        robot.odometry.vanish()
        wait_until(odometry.fault, 5, "the fault of the link gone")
        robot.odometry.come_back()
        wait_until(lambda: odometry.health()["reconnects"] == 1 and odometry.connected, 5,
                   "the driver reconnecting")
        robot.mock.x = 1.0  # the chair moved while the link was away
        wait_until(lambda: backend.pose().x > 0.99, 5, "fresh poses")
        assert backend.snapshot().fault.startswith("odometry (")  # until someone resets it
        odometry.reset()
        assert backend.snapshot().fault is None
    finally:
        backend.close()


@pytest.mark.slow  # waits out the 2 s for a first pose
def test_odometry_missing_at_start_is_a_clear_error_and_nothing_moves(emulate):
    robot, config = emulate("none")
    with socket.socket() as unused:  # a port nothing listens on
        unused.bind(("127.0.0.1", 0))
        port = unused.getsockname()[1]
    data = yaml.safe_load(config.read_text())
    data["odometry"] = {"tcp": f"127.0.0.1:{port}"}
    config.write_text(yaml.safe_dump(data))
    lengths = list(robot.lengths)
    began = time.monotonic()
    with pytest.raises(SessionError) as err:
        with Session(ROBOT, "hardware", realtime=True, config=config):
            pass
    assert time.monotonic() - began < 4.0  # bounded: 2 s for the first pose
    assert str(err.value).startswith(f"odometry (tcp 127.0.0.1:{port}): no pose within 2 s")
    assert robot.lengths == lengths and robot.mock.x == 0.0  # no muscle was commanded


@pytest.mark.slow  # waits out the 2 s for a first pose
def test_a_camera_that_lost_tracking_before_the_start_is_named(emulate):
    robot, config = emulate("pty")
    robot.odometry.lose_tracking()
    with pytest.raises(BackendUnavailable, match=r"^odometry \(.*\): no pose within 2 s "
                                                 r"\(tracking lost \(confidence 0, failed"):
        make_backend("hardware", ROBOT, MonotonicClock(), config=config)


def test_without_odometry_the_pose_is_unknown(emulate):
    _, config = emulate("none")
    backend = make_backend("hardware", ROBOT, MonotonicClock(), config=config)
    try:
        assert backend.pose() is None and backend.snapshot().fault is None
        assert not any(k.startswith("odometry.") for k in backend.snapshot().health)
    finally:
        backend.close()


# -- the config ---------------------------------------------------------------------------

BAD = {
    "both": ({"port": "/dev/ttyUSB0", "tcp": "127.0.0.1:7010"}, "`odometry`", "exactly one of"),
    "neither": ({"offset": [0, 0, 0]}, "`odometry`", "exactly one of"),
    "port out of range": ({"tcp": "localhost:99999"}, "`odometry.tcp`", "1..65535"),
    "no port": ({"tcp": "127.0.0.1"}, "`odometry.tcp`", "not HOST:PORT"),
    "bad host": ({"tcp": "camera pc:7010"}, "`odometry.tcp`", "not a host name"),
    "bad IPv4": ({"tcp": "10.0.0.300:7010"}, "`odometry.tcp`", "not an IPv4 address"),
    "bad IPv6": ({"tcp": "[::g]:7010"}, "`odometry.tcp`", "not an IPv6 address"),
    "baud over tcp": ({"tcp": "127.0.0.1:7010", "baud": 9600}, "`odometry`", "`baud` is for"),
    "short offset": ({"tcp": "127.0.0.1:7010", "offset": [0.1, 0]}, "`odometry.offset`",
                     "at least 3 items"),
    "NaN offset": ({"tcp": "127.0.0.1:7010", "offset": [".nan", 0, 0]}, "`odometry.offset",
                   "finite"),
    "confidence": ({"port": "/dev/ttyUSB0", "min_confidence": 0}, "`odometry.min_confidence`",
                   "greater than or equal to 1"),
    "unknown key": ({"port": "/dev/ttyUSB0", "ofset": [0, 0, 0]}, "`odometry.ofset`",
                    "Extra inputs"),
}


def _config(tmp_path, odometry) -> Path:
    text = ("fsr: {port: /dev/a, left: [0], right: [1]}\n"
            "loadcells: {port: /dev/b, left: [0], right: [1], offsets: [0, 0], gains: [1, 1]}\n"
            "muscles: {port: /dev/c}\n")
    path = tmp_path / "hw.yaml"
    path.write_text(text + yaml.safe_dump({"odometry": odometry}).replace("'.nan'", ".nan"))
    return path


@pytest.mark.parametrize("name", list(BAD))
def test_config_errors_name_the_field(tmp_path, name):
    odometry, field, message = BAD[name]
    path = _config(tmp_path, odometry)
    with pytest.raises(ValueError) as err:
        load_config(path)
    assert str(err.value).startswith(f"{path}: {field}") and message in str(err.value), err.value


@pytest.mark.parametrize("text, address", [
    ("127.0.0.1:7010", ("127.0.0.1", 7010)),
    ("camera-pc.local:7010", ("camera-pc.local", 7010)),  # another computer: allowed
    ("[::1]:7010", ("::1", 7010)),
])
def test_good_addresses(tmp_path, text, address):
    assert parse_address(text) == address
    assert load_config(_config(tmp_path, {"tcp": text})).odometry.tcp == text


def test_a_bad_config_is_a_usage_error_on_the_command_line(tmp_path):
    path = _config(tmp_path, {"tcp": "localhost:99999"})
    status, _, err = sw("run", "motions/move_forward.sw", "--robot", "hardware", "--config",
                        str(path))
    assert status == 2 and "`odometry.tcp`" in err and "Traceback" not in err


# -- the command line -----------------------------------------------------------------------

@pytest.mark.slow
def test_sw_emulate_over_tcp_then_run(tmp_path):
    config = tmp_path / "emulated.yaml"
    emulate = subprocess.Popen([sys.executable, "-m", "seatedwalk_dsl", "emulate", "--config",
                                str(config), "--odometry", "tcp"], cwd=REPO,
                               stdout=subprocess.PIPE, text=True)
    try:
        lines = [emulate.stdout.readline() for _ in range(5)]
        assert re.fullmatch(r"  odometry  tcp 127\.0\.0\.1:\d+ \(loopback\)\n", lines[4]), lines
        wait_until(config.exists, 60, "sw emulate writing its config", proc=emulate)
        assert "tcp: 127.0.0.1:" in config.read_text()
        status, out, err = sw("run", "motions/move_forward.sw", "--robot", "hardware", "--config",
                              str(config), "--rate", "12", "--json")
        assert status == 0, err
        result = json.loads(out)
        assert result["loops"] == 1 and result["faults"] == []
        assert result["per_loop"][0]["dx"] == pytest.approx(0.20, abs=0.04)
        assert result["final_pose"]["x"] == pytest.approx(0.20, abs=0.04)
    finally:
        emulate.terminate()
        emulate.wait(timeout=10)
        emulate.stdout.close()
    assert emulate.returncode == 0


def test_frames_are_the_boards_wire_format():
    data = wire.frame(POSE, 7, payload(1.0, -2.0, math.pi / 2, 3))
    parser = wire.FrameParser()
    ((kind, seq, body),) = parser.feed(data)
    assert (kind, seq, len(body), len(data)) == (POSE, 7, 25, 33)
    odometry = Odometry("/nonexistent", MonotonicClock())
    assert odometry.decode(kind, body) == pytest.approx([1.0, -2.0, 90.0, 3.0])
