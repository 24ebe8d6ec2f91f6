"""Emulated hardware (`sw emulate`): the three boards on pseudo-terminals, driven by the mock.

The muscle board turns the length targets it receives back into joint angles (least
squares on the moment-arm matrix) and commands the mock robot with them; the FSR and
loadcell boards report the mock's buttock pressures and foot loads as the counts real
boards would send. So `sw run --robot hardware` against these ports performs the motion
end to end, through the real drivers and the real wire format. Faults can be injected
(`fsr`, `loadcells`, `muscles` are `BoardEmulator`s; `overheat` and `overload` are the
muscles').
"""

from __future__ import annotations

import math
import threading
from pathlib import Path

import yaml

from ..boards import wire
from ..boards.emulators import BoardEmulator
from .mock import MockRobot
from ..boards.muscles import MomentArmModel

CELL_GAIN = 0.01  # N per count, the emulated loadcells' calibration
CELL_OFFSET = 8000


class EmulatedRobot:
    def __init__(self, robot, folder: Path, clock, rate_hz: float = 100.0, seed: int | None = None):
        self.robot = robot
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.mock = MockRobot(robot, clock, seed=seed)
        self.model = MomentArmModel(robot)
        self.lengths = self.model.lengths(self.mock.cmd)
        self.relaxed = False
        self.heat: dict[int, float] = {}
        self.extra_tension: dict[int, float] = {}
        self._lock = threading.Lock()
        fsr = robot.fsr
        self.fsr = BoardEmulator(self.folder / "fsr", self._fsr_counts, rate_hz,
                                 "fsr_board 1.0 (emulated)")
        self.loadcells = BoardEmulator(self.folder / "loadcells", self._cell_counts, rate_hz,
                                       "loadcell_board 1.0 (emulated)", kind=wire.SAMPLES32)
        self.muscles = BoardEmulator(self.folder / "muscles", self._muscle_status, rate_hz,
                                     "muscle_board 1.0 (emulated)", kind=wire.MUSCLES,
                                     on_command=self._command)
        self._fsr_floor = fsr.normalise(0)
        self._adc_max, self._divisor = fsr.adc_max, fsr.divisor

    # -- what the boards send ------------------------------------------------------------

    def _side(self, total: float) -> list[int]:
        """Four equal FSRs whose normalised sum is `total`, as 10-bit counts."""
        each = max(self._fsr_floor, min(1.0, total / 4))
        count = round(self._adc_max + self._divisor * math.log(each))
        return [max(0, min(self._adc_max, count))] * 4

    def _fsr_counts(self) -> list[int]:
        with self._lock:
            values = dict(zip(self.mock.sensor_names, self.mock.values()))
        return self._side(values["F_lhip"]) + self._side(values["F_rhip"])

    def _cell_counts(self) -> list[int]:
        with self._lock:
            values = dict(zip(self.mock.sensor_names, self.mock.values()))
        cells = []
        for foot in ("F_lfoot", "F_rfoot"):
            cells += [CELL_OFFSET + round(values[foot] / 4 / CELL_GAIN)] * 4
        return cells

    def _muscle_status(self) -> list[tuple[float, float, float]]:
        with self._lock:
            out = []
            for i, (m, length) in enumerate(zip(self.robot.muscles, self.lengths)):
                tension = 5.0 if self.relaxed else 40.0 + self.extra_tension.get(i, 0.0)
                out.append((36.0 + self.heat.get(i, 0.0), tension, length))
            return out

    def _command(self, kind: int, payload: bytes) -> None:
        if kind == wire.RELAX:
            with self._lock:
                self.relaxed = True
        elif kind == wire.TARGETS:
            lengths = [x for (x,) in wire.decode_floats(payload)]
            with self._lock:
                if self.relaxed or len(lengths) != len(self.lengths):
                    return
                self.lengths = lengths
                self.mock.command(self.model.angles(lengths))

    # -- faults ---------------------------------------------------------------------------

    def overheat(self, muscle: int, degrees: float = 40.0) -> None:
        with self._lock:
            self.heat[muscle] = degrees

    def overload(self, muscle: int, newtons: float = 5000.0) -> None:
        with self._lock:
            self.extra_tension[muscle] = newtons

    # -- running ------------------------------------------------------------------------

    def start(self) -> "EmulatedRobot":
        for board in (self.fsr, self.loadcells, self.muscles):
            board.start()
        return self

    def stop(self) -> None:
        for board in (self.fsr, self.loadcells, self.muscles):
            board.stop()

    def config(self) -> dict:
        cells = list(range(8))
        return {
            "fsr": {"port": self.fsr.port, "baud": 1_000_000, "left": [0, 1, 2, 3],
                    "right": [4, 5, 6, 7]},
            "loadcells": {"port": self.loadcells.port, "baud": 1_000_000, "left": cells[:4],
                          "right": cells[4:], "offsets": [float(CELL_OFFSET)] * 8,
                          "gains": [CELL_GAIN] * 8},
            "muscles": {"port": self.muscles.port, "baud": 1_000_000},
            "max_errors": 0,
        }

    def write_config(self, path: Path) -> Path:
        path = Path(path)
        path.write_text("# written by sw emulate: emulated boards on pseudo-terminals\n"
                        + yaml.safe_dump(self.config(), sort_keys=False, default_flow_style=None),
                        encoding="utf-8")
        return path
