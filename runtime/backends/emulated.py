"""Emulated hardware (`sw emulate`): the three boards on pseudo-terminals and the odometry,
driven by the mock.

The muscle board turns the length targets it receives back into joint angles (least
squares on the moment-arm matrix) and commands the mock robot with them; the FSR and
loadcell boards report the mock's buttock pressures and foot loads as the counts real
boards would send. So `sw run --robot hardware` against these ports performs the motion
end to end, through the real drivers and the real wire format. Faults can be injected
(`fsr`, `loadcells`, `muscles` are `BoardEmulator`s; `overheat` and `overload` are the
muscles').

The odometry (`odometry`, unless asked for none) is a tracking camera's forwarder sending
the mock chair's pose as POSE frames (runtime/boards/odometry.py), as a camera mounted at
`CAMERA_OFFSET` sees it, with its yaw wrapped as a T265's: on a pseudo-terminal ("pty"),
or listening on a loopback TCP port ("tcp"). Its faults are the boards' (garbage,
bad_crc, truncate, gap, out_of_range: a NaN position; `stall`), `lose_tracking` (confidence
0) and `vanish` (the port disappears; over TCP the forwarder closes the connection and
stops listening until `come_back`).
"""

from __future__ import annotations

import math
import socket
import threading
from pathlib import Path

import yaml

from ..boards import wire
from ..boards.odometry import POSE, camera_pose, payload, wrap
from ..boards.emulators import BoardEmulator, damaged
from .mock import MockRobot
from ..boards.muscles import MomentArmModel

CELL_GAIN = 0.01  # N per count, the emulated loadcells' calibration
CELL_OFFSET = 8000
CAMERA_OFFSET = (-0.30, 0.0, 0.0)  # the emulated T265: 30 cm behind the chair's centre
ODOMETRY = ("pty", "tcp", "none")


class PoseEmulator(BoardEmulator):
    """A tracking camera's forwarder on a pseudo-terminal: POSE frames of `pose()`, the
    camera's (x m, y m, yaw deg)."""

    def __init__(self, link: Path, pose, rate_hz: float):
        super().__init__(link, pose, rate_hz, "odometry 1.0 (emulated)", kind=POSE)
        self.lost = False

    def lose_tracking(self, lost: bool = True) -> None:
        self.lost = lost

    def _samples(self) -> bytes:
        x, y, yaw = self.values()
        with self._lock:
            faults, self._inject = self._inject, []
        if "out_of_range" in faults:
            x = math.nan
        if "gap" in faults:
            self.seq = (self.seq + 3) & 0xFF
        yaw = math.radians(wrap(yaw))
        data = self._frame(self.kind, payload(x, y, yaw, 0 if self.lost else 3))
        return damaged(data, faults)


class TcpPoseEmulator(PoseEmulator):
    """The same forwarder listening on a loopback TCP port: one host at a time."""

    def __init__(self, pose, rate_hz: float, host: str = "127.0.0.1"):
        self.host, self.tcp_port = host, 0  # 0: any free port, kept when it comes back
        self._listener: socket.socket | None = None
        self._connection: socket.socket | None = None
        super().__init__(Path("tcp"), pose, rate_hz)

    @property
    def port(self) -> str:
        return f"{self.host}:{self.tcp_port}"

    def _open(self) -> None:
        listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        listener.bind((self.host, self.tcp_port))
        listener.listen(1)
        listener.settimeout(0.05)
        self.tcp_port = listener.getsockname()[1]
        self._listener, self.leader = listener, -1
        threading.Thread(target=self._accept, args=(listener,), daemon=True,
                         name="odometry emulator accept").start()

    def _accept(self, listener: socket.socket) -> None:
        while not self._stop.is_set() and self._listener is listener:
            try:
                connection, _ = listener.accept()
            except socket.timeout:
                continue
            except OSError:
                return  # closed
            connection.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            with self._lock:
                self._hang_up()
                self._connection, self.leader = connection, connection.fileno()

    def _hang_up(self) -> None:
        """Close the connection (the lock held)."""
        if self._connection is not None:
            _shut(self._connection)
        self._connection, self.leader = None, -1

    def _close(self) -> None:
        listener, self._listener = self._listener, None
        if listener is not None:
            _shut(listener)
        self._hang_up()

    def _answer(self, buffer: bytearray, parser) -> None:
        if buffer:
            super()._answer(buffer, parser)
            return
        with self._lock:  # end of stream: the host hung up; wait for the next one
            self._hang_up()


def _shut(sock: socket.socket) -> None:
    """Shut down, then close: a thread still waiting on it (accept, select) wakes, and a
    listener stops accepting at once."""
    try:
        sock.shutdown(socket.SHUT_RDWR)
    except OSError:
        pass  # not connected
    sock.close()


class EmulatedRobot:
    def __init__(self, robot, folder: Path, clock, rate_hz: float = 100.0, seed: int | None = None,
                 odometry: str = "pty"):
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
        if odometry not in ODOMETRY:
            raise ValueError(f"odometry `{odometry}`: one of {', '.join(ODOMETRY)}")
        self.odometry = (PoseEmulator(self.folder / "odometry", self._camera, rate_hz)
                         if odometry == "pty" else
                         TcpPoseEmulator(self._camera, rate_hz) if odometry == "tcp" else None)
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

    def _camera(self) -> tuple[float, float, float]:
        with self._lock:
            pose = self.mock.pose()
        return camera_pose((pose.x, pose.y, pose.yaw_deg), CAMERA_OFFSET)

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

    @property
    def devices(self) -> list[BoardEmulator]:
        return [self.fsr, self.loadcells, self.muscles] + ([self.odometry] if self.odometry
                                                          else [])

    def start(self) -> "EmulatedRobot":
        for device in self.devices:
            device.start()
        return self

    def stop(self) -> None:
        for device in self.devices:
            device.stop()

    def config(self) -> dict:
        cells = list(range(8))
        return {
            "fsr": {"port": self.fsr.port, "baud": 1_000_000, "left": [0, 1, 2, 3],
                    "right": [4, 5, 6, 7]},
            "loadcells": {"port": self.loadcells.port, "baud": 1_000_000, "left": cells[:4],
                          "right": cells[4:], "offsets": [float(CELL_OFFSET)] * 8,
                          "gains": [CELL_GAIN] * 8},
            "muscles": {"port": self.muscles.port, "baud": 1_000_000},
            **({"odometry": self._odometry_config()} if self.odometry else {}),
            "max_errors": 0,
        }

    def _odometry_config(self) -> dict:
        link = ({"tcp": self.odometry.port} if isinstance(self.odometry, TcpPoseEmulator)
                else {"port": self.odometry.port, "baud": 115_200})
        return {**link, "offset": list(CAMERA_OFFSET)}

    def write_config(self, path: Path) -> Path:
        path = Path(path)
        what = {PoseEmulator: ", odometry too", TcpPoseEmulator: ", odometry over loopback TCP",
                type(None): ", no odometry"}[type(self.odometry)]
        path.write_text(f"# written by sw emulate: emulated boards on pseudo-terminals{what}\n"
                        + yaml.safe_dump(self.config(), sort_keys=False, default_flow_style=None),
                        encoding="utf-8")
        return path
