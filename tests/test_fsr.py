"""The FSR board driver against an emulated board on a real pseudo-terminal."""

from __future__ import annotations

import math
import time

import pytest

from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.boards import wire
from seatedwalk_dsl.runtime.clock import MonotonicClock
from seatedwalk_dsl.runtime.boards.emulators import BoardEmulator
from seatedwalk_dsl.runtime.boards.fsr import FsrBoard

ROBOT = builtin("musashi_olegs")
LEFT, RIGHT = [0, 1, 2, 3], [4, 5, 6, 7]


@pytest.fixture
def board(tmp_path):
    values = {"adc": [1023] * 4 + [500] * 4}
    emulator = BoardEmulator(tmp_path / "ttyFSR0", lambda: values["adc"], rate_hz=100).start()
    driver = FsrBoard(emulator.port, LEFT, RIGHT, ROBOT.fsr, MonotonicClock(), stale_after=0.3)
    driver.start()
    yield emulator, driver, values
    driver.close()
    emulator.stop()


def wait_for(check, timeout=3.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if check():
            return True
        time.sleep(0.02)
    return False


def test_frames_are_read_corrected_and_summed(board):
    emulator, driver, values = board
    _, (left, right) = driver.latest()
    assert left == pytest.approx(4.0)  # exp(A/100) / exp(1023/100) = 1 per FSR at full scale
    assert right == pytest.approx(4 * math.exp((500 - 1023) / 100))
    values["adc"] = [0] * 8
    assert wait_for(lambda: driver.latest()[1][0] < 0.01)
    assert driver.fault() is None and wait_for(lambda: driver.health()["frames"] > 3)


def test_commands_ping_version_rate(board):
    emulator, driver, _ = board
    driver.ping()
    assert driver.version() == "fsr_board 1.0 (emulated)"
    assert driver.set_rate(200) == 200 and emulator.rate_hz == 200


@pytest.mark.parametrize("fault, message", [
    ("garbage", "garbage byte"),
    ("bad_crc", "CRC mismatch"),
    ("truncate", "CRC mismatch"),
    ("gap", "sequence gap: 3 frames lost"),
    ("out_of_range", "out-of-range value 4095 on channel 0"),
])
def test_faults_are_named_with_the_board(board, fault, message):
    emulator, driver, _ = board
    emulator.inject(fault)
    assert wait_for(lambda: driver.fault() is not None), fault
    text = driver.fault()
    assert text.startswith(f"FSR board ({emulator.port}): ") and message in text
    frames = driver.health()["frames"]
    assert wait_for(lambda: driver.health()["frames"] > frames + 3)  # it resynchronised


def test_a_stalled_board_goes_stale(board):
    emulator, driver, _ = board
    emulator.stall()
    assert wait_for(lambda: driver.fault() is not None, timeout=2)
    assert "no frame for" in driver.fault() and "stale" in driver.fault()


def test_port_vanishes_then_comes_back(board):
    emulator, driver, values = board
    emulator.vanish()
    assert wait_for(lambda: driver.fault() is not None and "port vanished" in driver.fault())
    assert driver.health()["connected"] == 0
    emulator.come_back()
    assert wait_for(lambda: driver.health()["reconnects"] == 1
                    and driver.health()["connected"] == 1)
    driver.reset()
    values["adc"] = [700] * 8
    assert wait_for(lambda: driver.latest()[1][0] == pytest.approx(4 * math.exp(-3.23)))
    assert driver.fault() is None


def test_parser_resyncs_and_counts():
    parser = wire.FrameParser()
    good = [wire.samples(i, [i, 2 * i]) for i in range(4)]
    stream = b"junk" + good[0] + good[1][:-1] + b"\x00" + good[2] + b"\xa5" + good[3]
    frames = []
    for k in range(0, len(stream), 3):  # in small pieces, as a serial port delivers them
        frames += parser.feed(stream[k:k + 3])
    assert [wire.decode_samples(p) for _, _, p in frames] == [[0, 0], [2, 4], [3, 6]]
    c = parser.counters
    assert c.crc_errors == 1 and c.frames == 3
    assert c.skipped_bytes > 0  # the bytes after the bad frame; not the junk before the first
