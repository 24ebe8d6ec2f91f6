"""The FSR driver's speed : parsing and latency.

Prints one JSON object:
- `parse_frames_per_s`: SAMPLES frames of the 8-channel FSR board parsed, checked and
  turned into F_lhip/F_rhip per second, from bytes in memory (the driver's own code:
  `wire.FrameParser` and `FsrBoard.decode`), beside `link_frames_per_s`, what a 1 Mbaud
  link can carry (10 bits a byte on the wire);
- `latency_ms`: from the emulator writing a frame on its pseudo-terminal to the driver's
  newest values showing it (p50, p99), i.e. what the engine's next snapshot sees.

Usage: python bench/drivers.py [--frames N] [--seconds S]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import tempfile
import time
from pathlib import Path

from seatedwalk_dsl.robot import builtin
from seatedwalk_dsl.runtime.boards import wire
from seatedwalk_dsl.runtime.clock import MonotonicClock
from seatedwalk_dsl.runtime.boards.emulators import BoardEmulator
from seatedwalk_dsl.runtime.boards.fsr import FsrBoard

ROBOT = builtin("musashi_olegs")


def parse_rate(frames: int) -> tuple[float, int]:
    stream = b"".join(wire.samples(i, [(i * 7 + c) % 1024 for c in range(8)])
                      for i in range(frames))
    board = FsrBoard("/dev/null", [0, 1, 2, 3], [4, 5, 6, 7], ROBOT.fsr, MonotonicClock())
    best = math.inf
    for _ in range(3):
        parser = wire.FrameParser()
        start = time.perf_counter()
        for k in range(0, len(stream), 4096):  # as a serial read delivers them
            for kind, _, payload in parser.feed(stream[k:k + 4096]):
                board.decode(kind, payload)
        best = min(best, time.perf_counter() - start)
        assert parser.counters.frames == frames and parser.counters.crc_errors == 0
    return frames / best, len(stream) // frames


def latency(seconds: float) -> dict:
    sent: dict[int, float] = {}
    counter = {"k": 0}

    def values():
        counter["k"] = (counter["k"] + 1) % 1000
        sent[counter["k"]] = time.monotonic()
        return [counter["k"]] + [0] * 7

    with tempfile.TemporaryDirectory() as folder:
        emulator = BoardEmulator(Path(folder) / "fsr", values, rate_hz=200).start()
        driver = FsrBoard(emulator.port, [0], [1], ROBOT.fsr, MonotonicClock(), stale_after=1.0)
        driver.start()
        delays, seen, end = [], None, time.monotonic() + seconds
        while time.monotonic() < end:
            _, (left, _) = driver.latest()
            k = round(ROBOT.fsr.adc_max + ROBOT.fsr.divisor * math.log(left))
            if k != seen and k in sent:
                delays.append(time.monotonic() - sent[k])
                seen = k
            time.sleep(0.0002)
        driver.close()
        emulator.stop()
    delays.sort()
    return {"samples": len(delays), "p50_ms": round(statistics.median(delays) * 1000, 3),
            "p99_ms": round(delays[int(0.99 * (len(delays) - 1))] * 1000, 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    rate, size = parse_rate(args.frames)
    link = 1_000_000 / 10 / size
    print(json.dumps({
        "bench": "drivers",
        "frame_bytes": size,
        "parse_frames_per_s": round(rate),
        "link_frames_per_s": round(link),
        "parse_vs_link": round(rate / link, 1),
        "latency_ms": latency(args.seconds),
    }, indent=2))


if __name__ == "__main__":
    main()
