"""The foot loadcell board's host driver: 4 cells per foot, calibrated, summed.

Each cell's signed counts become newtons as `(counts - offset) * gain`; `tare()` takes
the current counts of every cell as its offset (with the feet off the floor). F_lfoot
and F_rfoot are the sums of each foot's cells.
"""

from __future__ import annotations

import threading

from . import wire
from .port import BoardError, SerialBoard


class LoadcellBoard(SerialBoard):
    data_types = (wire.SAMPLES32,)

    def __init__(self, port: str, left: list[int], right: list[int], offsets: list[float],
                 gains: list[float], clock, name: str = "loadcell board", max_n: float = 2000.0,
                 **link):
        super().__init__(port, clock, name=name, **link)
        self.left, self.right = list(left), list(right)
        self.offsets, self.gains = list(offsets), list(gains)
        self.max_n = max_n
        self._raw: list[int] | None = None
        self._raw_lock = threading.Lock()

    def decode(self, kind: int, payload: bytes) -> list[float]:
        raw = wire.decode_samples32(payload)
        cells = self.left + self.right
        if max(cells) >= len(raw) or max(cells) >= len(self.gains):
            raise BoardError(f"{len(raw)} channels, the channel map needs {max(cells) + 1}")
        with self._raw_lock:
            self._raw = raw
        newtons = [(raw[i] - self.offsets[i]) * self.gains[i] for i in range(len(self.gains))]
        bad = [(i, f) for i, f in enumerate(newtons) if abs(f) > self.max_n]
        if bad:
            raise BoardError(f"out-of-range load {bad[0][1]:.0f} N on cell {bad[0][0]} "
                             f"(|F| <= {self.max_n:g} N)")
        return [sum(newtons[i] for i in self.left), sum(newtons[i] for i in self.right)]

    def tare(self) -> list[float]:
        """Take the cells' current counts as their zero; the new offsets."""
        with self._raw_lock:
            if self._raw is None:
                raise OSError(f"{self.name} ({self.port}): no data to tare with")
            self.offsets = [float(v) for v in self._raw[:len(self.offsets)]]
        return list(self.offsets)
