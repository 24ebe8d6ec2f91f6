"""`--robot hardware --config FILE`: the real robot, composed from its boards.

The configuration names each board's port, baud rate and channel map, and the odometry:

    fsr:       {port: /dev/ttyACM0, baud: 1000000, left: [0, 1, 2, 3], right: [4, 5, 6, 7]}
    loadcells: {port: /dev/ttyACM1, baud: 1000000, left: [0, 1, 2, 3], right: [4, 5, 6, 7],
                offsets: [0, 0, 0, 0, 0, 0, 0, 0], gains: [0.01, ...]}   # N per count
    muscles:   {port: /dev/ttyACM2, baud: 1000000}   # muscles in the robot description's order
    odometry:  {tcp: "192.168.1.20:7010", offset: [-0.30, 0.0, 0.0]}   # optional
    max_errors: 0          # integrity errors tolerated per board before a safe stop

Sensors: F_lfoot, F_rfoot from the loadcells; F_lhip, F_rhip from the FSRs. Joint
commands go to the muscle modules as lengths (runtime/boards/muscles.py); while the muscle
board is in fault every write is a RELAX.

A port may be `zenoh:KEY` instead of a device: the board hangs off another machine, where
`sw bridge --config FILE` serves it over Zenoh (runtime/boards/bridge.py); the command
then needs a Zenoh session (`--zenoh-connect`, `--zenoh-listen`). The driver is the same.

The chair's pose comes from `odometry` (runtime/boards/odometry.py: the tracking camera's
POSE frames), on a serial port (`port`, `baud`, default 115200) or over TCP (`tcp:
HOST:PORT`, the host connecting to the camera's forwarder), exactly one of them;
`offset: [dx, dy, dyaw_deg]` is where the camera sits in the chair's frame (default
none); `min_confidence` (1..3, default 1) the lowest tracker confidence a run goes on
with. `start()` waits up to 2 s for the first pose; a configured odometry that goes
stale, drops or loses tracking is a fault like a board's. Without `odometry` the chair
pose is unknown (None).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Sequence

from pydantic import (AfterValidator, BaseModel, ConfigDict, Field, FiniteFloat, ValidationError,
                      field_validator, model_validator)

from ..boards.odometry import Odometry, parse_address
from ..boards.port import SerialBoard
from ..protocols import Actuators, Pose, Sensors, Snapshot
from ..boards.fsr import FsrBoard
from ..boards.loadcell import LoadcellBoard
from ..boards.muscles import MomentArmModel, MuscleBoard
from ..params import read_yaml, validation_message


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


def _port(port: str | None) -> str | None:
    """A serial device, or `zenoh:KEY`: a board that `sw bridge` serves over the network."""
    if port is not None and port.startswith("zenoh:"):
        from ..network import NetworkError, board_key

        try:
            board_key(port.removeprefix("zenoh:"))
        except NetworkError as err:
            raise ValueError(str(err)) from None
    return port


Port = Annotated[str, AfterValidator(_port)]


class Link(_Model):
    port: Port
    baud: int = Field(1_000_000, gt=0)


class FsrConfig(Link):
    left: list[int] = Field(min_length=1)
    right: list[int] = Field(min_length=1)


class LoadcellConfig(Link):
    left: list[int] = Field(min_length=1)
    right: list[int] = Field(min_length=1)
    offsets: list[float]
    gains: list[float]

    @model_validator(mode="after")
    def _sizes(self) -> "LoadcellConfig":
        cells = max(self.left + self.right) + 1
        if len(self.offsets) < cells or len(self.gains) < cells:
            raise ValueError(f"offsets and gains need {cells} entries, one per cell")
        return self


class OdometryConfig(_Model):
    port: Port | None = None
    baud: int = Field(115_200, gt=0)
    tcp: str | None = None
    offset: list[FiniteFloat] = Field([0.0, 0.0, 0.0], min_length=3, max_length=3)
    min_confidence: int = Field(1, ge=1, le=3)

    @field_validator("tcp")
    @classmethod
    def _address(cls, tcp: str | None) -> str | None:
        if tcp is not None:
            parse_address(tcp)
        return tcp

    @model_validator(mode="after")
    def _one_link(self) -> "OdometryConfig":
        if (self.port is None) == (self.tcp is None):
            raise ValueError("give exactly one of `port` (a serial port) and `tcp` (HOST:PORT)")
        if self.tcp is not None and "baud" in self.model_fields_set:
            raise ValueError("`baud` is for a serial port, not `tcp`")
        return self


class HardwareConfig(_Model):
    fsr: FsrConfig
    loadcells: LoadcellConfig
    muscles: Link
    odometry: OdometryConfig | None = None
    max_errors: int = Field(0, ge=0)

    def bridged(self) -> list[str]:
        """The ports that are `zenoh:KEY` (boards `sw bridge` serves)."""
        links = [self.fsr, self.loadcells, self.muscles, self.odometry]
        return [link.port for link in links if link is not None and link.port is not None
                and link.port.startswith("zenoh:")]


def load_config(path: Path) -> HardwareConfig:
    """The config file, checked; `ValueError` naming the file and the field, never its
    content."""
    data = read_yaml(path, "hardware config")
    try:
        return HardwareConfig.model_validate(data)
    except ValidationError as err:
        raise ValueError(f"{path}: {validation_message(err)}") from None


def _odometry(config: OdometryConfig | None, clock, link: dict) -> Odometry | None:
    if config is None:
        return None
    address = None if config.tcp is None else parse_address(config.tcp)
    return Odometry(config.port, clock, address, offset=config.offset,
                    min_confidence=config.min_confidence, baud=config.baud, **link)


class HardwareBackend:
    name = "hardware"

    def __init__(self, robot, config: HardwareConfig, clock, model=None, network=None):
        self.robot, self.clock = robot, clock
        self.joint_names = tuple(robot.joints)
        self.sensor_names = tuple(robot.sensors)
        if config.bridged() and network is None:
            raise ValueError(f"{', '.join(config.bridged())}: a bridged board is reached over "
                             "Zenoh: give --zenoh-connect ENDPOINT (where `sw bridge` listens) "
                             "or --zenoh-listen ENDPOINT")
        stale = robot.safety.stale_after_s
        link = {"stale_after": stale, "max_errors": config.max_errors, "network": network}
        self.model = model or MomentArmModel(robot)
        self.fsr = FsrBoard(config.fsr.port, config.fsr.left, config.fsr.right, robot.fsr, clock,
                            baud=config.fsr.baud, **link)
        c = config.loadcells
        self.loadcells = LoadcellBoard(c.port, c.left, c.right, c.offsets, c.gains, clock,
                                       baud=c.baud, **link)
        self.muscles = MuscleBoard(config.muscles.port, robot, clock, baud=config.muscles.baud,
                                   **link)
        self.boards: list[SerialBoard] = [self.loadcells, self.fsr, self.muscles]
        self.odometry = _odometry(config.odometry, clock, link)
        if self.odometry is not None:
            self.boards.append(self.odometry)
        self.cmd = [j.default for j in robot.joints.values()]  # assumed: seated, at rest
        self.relaxed = False
        self.sensors = Sensors(self.sensor_names, self.snapshot)
        self.actuators = Actuators(self.joint_names, self.command)

    def start(self) -> "HardwareBackend":
        started = []
        try:
            for board in self.boards:
                started.append(board)  # the one that fails has its reader running too
                board.start()
        except OSError:
            for board in started:
                board.close()
            raise
        return self

    def snapshot(self) -> Snapshot:
        foot_t, feet = self.loadcells.latest()
        hip_t, hips = self.fsr.latest()
        by_name = {"F_lfoot": feet[0], "F_rfoot": feet[1], "F_lhip": hips[0], "F_rhip": hips[1]}
        fault = next((f for f in (b.fault() for b in self.boards) if f), None)
        health = {f"{b.name}.{k}": v for b in self.boards for k, v in b.health().items()}
        latest = self.muscles.latest()
        if latest is not None:  # every muscle's temperature, tension and length, logged
            for muscle, i in zip(self.robot.muscles, range(0, len(latest[1]), 3)):
                c, f, length = latest[1][i:i + 3]
                health[f"{muscle.name}.c"] = round(c, 2)
                health[f"{muscle.name}.f"] = round(f, 2)
                health[f"{muscle.name}.l"] = round(length, 5)
        return Snapshot(min(foot_t, hip_t), [by_name[n] for n in self.sensor_names], fault, health)

    def command(self, angles: Sequence[float]) -> None:
        self.cmd = list(angles)
        if self.muscles.fault() is not None:
            if not self.relaxed:
                self.muscles.relax()  # over-temperature or over-tension: let go
                self.relaxed = True
            return
        self.muscles.targets(self.model.lengths(angles))

    def pose(self) -> Pose | None:
        """The chair's latest pose from the odometry (yaw in deg); None without one."""
        latest = self.odometry.latest() if self.odometry is not None else None
        return None if latest is None else Pose(*latest[1][:3])

    def commanded(self) -> list[float]:
        return list(self.cmd)

    def close(self) -> None:
        for board in self.boards:
            board.stop()  # every reader asked at once, then each waited for
        for board in self.boards:
            board.close()
