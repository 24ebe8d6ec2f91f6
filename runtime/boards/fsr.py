"""The buttock-contact FSR board's host driver.

Each 10-bit value A is corrected to exp(A/100) and normalised by exp(1023/100) (the robot
description's `fsr`), and each buttock's channels are summed into F_lhip and F_rhip. The
serial link, faults, staleness and reconnection are `board.SerialBoard`'s.
"""

from __future__ import annotations

import struct

from . import wire
from .port import BoardError, SerialBoard


class FsrBoard(SerialBoard):
    def __init__(self, port: str, left: list[int], right: list[int], fsr, clock,
                 name: str = "FSR board", **link):
        super().__init__(port, clock, name=name, **link)
        self.left, self.right, self.fsr = list(left), list(right), fsr

    def decode(self, kind: int, payload: bytes) -> list[float]:
        values = wire.decode_samples(payload)
        bad = [(i, v) for i, v in enumerate(values) if v > self.fsr.adc_max]
        if bad:
            raise BoardError(f"out-of-range value {bad[0][1]} on channel {bad[0][0]} "
                             f"(0..{self.fsr.adc_max})")
        if max(self.left + self.right) >= len(values):
            raise BoardError(f"{len(values)} channels, the channel map needs "
                             f"{max(self.left + self.right) + 1}")
        return [sum(self.fsr.normalise(values[i]) for i in self.left),
                sum(self.fsr.normalise(values[i]) for i in self.right)]

    def set_rate(self, hz: int) -> int:
        return struct.unpack("<H", self.request(wire.SET_RATE, struct.pack("<H", hz),
                                                answer=wire.RATE_OK))[0]
