"""The FSR board's firmware, built for an ATmega328P and run in simavr, read by the driver.

The sketch is compiled with Debian's avr-gcc and Arduino core (firmware/fsr_board/
Makefile), and runs in simavr with its UART on a pseudo-terminal
(firmware/fsr_board/simavr_host.c): the host driver talks to the real firmware over a
real pty. .ci/run installs the Debian packages this needs.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import time
from pathlib import Path

import pytest

from helpers import REPO, wait_until
from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.clock import MonotonicClock
from seatedwalk_dsl.runtime.boards.fsr import FsrBoard

FIRMWARE = REPO / "firmware" / "fsr_board"
NEEDED = [Path("/usr/share/arduino/Arduino.mk"), Path("/usr/include/simavr/parts/uart_pty.h")]
pytestmark = pytest.mark.skipif(
    not all(p.exists() for p in NEEDED) or not shutil.which("avr-gcc"),
    reason="needs gcc-avr, arduino-mk, arduino-core-avr and libsimavr-dev (.ci/run installs them)")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fsr_board")
    for name in ("fsr_board.ino", "Makefile"):
        shutil.copy(FIRMWARE / name, folder / name)
    subprocess.run(["make", "-s"], cwd=folder, check=True, capture_output=True, timeout=600)
    (elf,) = folder.glob("build-*/*.elf")
    host = folder / "simavr_host"
    subprocess.run(["gcc", "-O2", "-o", str(host), str(FIRMWARE / "simavr_host.c"),
                    "-I/usr/include/simavr", "-lsimavrparts", "-lsimavr", "-lelf", "-lpthread",
                    "-lutil"], check=True, capture_output=True, timeout=120)
    return elf, host


@pytest.fixture
def board(built):
    elf, host = built
    volts = ["5000"] * 4 + ["2500"] * 4  # left buttock at full scale, right at half
    proc = subprocess.Popen([str(host), str(elf), *volts], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    port = None
    deadline = time.monotonic() + 10
    while port is None and time.monotonic() < deadline:
        line = proc.stdout.readline()
        if line.startswith("PTY "):
            port = line.split()[1]
    assert port, "simavr did not report its pty"
    robot = builtin("musashi_olegs")
    driver = FsrBoard(port, [0, 1, 2, 3], [4, 5, 6, 7], robot.fsr, MonotonicClock(),
                      stale_after=1.0)
    driver.start(timeout=10)
    yield driver, robot
    driver.close()
    proc.kill()
    proc.wait()


@pytest.mark.slow
def test_firmware_frames_read_by_the_driver(board):
    driver, robot = board
    wait_until(lambda: driver.health()["frames"] > 5, 30, "more than 5 frames from the firmware")
    _, (left, right) = driver.latest()
    assert left == pytest.approx(4.0)  # 5 V: 1023 counts on each left FSR
    assert right == pytest.approx(4 * math.exp((511 - 1023) / 100), rel=0.02)  # 2.5 V: ~511
    health = driver.health()
    assert health["frames"] > 5 and health["crc_errors"] == 0 and health["gaps"] == 0
    assert driver.fault() is None


def test_firmware_answers_commands(board):
    driver, _ = board
    driver.ping()
    assert driver.version() == "fsr_board 1.0"
    assert driver.set_rate(200) == 200
    assert driver.set_rate(5000) == 200  # out of 1..1000: refused, the old rate kept
