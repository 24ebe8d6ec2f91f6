"""What the engine runs against: a sensor source, an actuator sink, a backend.

Small typed protocols that the mock robot, the simulator and the hardware drivers
all implement. Values travel as flat lists in a fixed order (the names are
agreed once, when the program is bound to a backend), so a tick never looks a
name up.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, Sequence


@dataclass(slots=True)
class Snapshot:
    """All sensor values read at one instant (docs/language.md, "A tick", point 1).

    `values` follow the source's `names`. `time` is when they were measured, on
    the engine's clock; the engine calls data older than the robot's
    `stale_after` stale. `fault` is a message when the source knows the data
    cannot be trusted (a board that stopped answering, a robot that fell).
    """

    time: float
    values: list[float]
    fault: str | None = None
    health: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Pose:
    """The chair's pose in the world frame: x forward, y left (m), yaw CCW (deg)."""

    x: float
    y: float
    yaw_deg: float


class SensorSource(Protocol):
    names: tuple[str, ...]

    def read(self) -> Snapshot: ...


class ActuatorSink(Protocol):
    joints: tuple[str, ...]

    def write(self, angles: Sequence[float]) -> None:
        """Command every joint (in `joints` order, in the robot's angle unit)."""


class Sensors:
    """A `SensorSource` made of a backend's sensor names and its read function."""

    def __init__(self, names: tuple[str, ...], read):
        self.names = names
        self.read = read


class Actuators:
    """An `ActuatorSink` made of a backend's joint names and its write function."""

    def __init__(self, joints: tuple[str, ...], write):
        self.joints = joints
        self.write = write


class Backend(Protocol):
    """A robot: its sensors, its actuators and, when it knows it, the chair's pose."""

    name: str
    sensors: SensorSource
    actuators: ActuatorSink

    def pose(self) -> Pose | None: ...

    def commanded(self) -> list[float]:
        """The joint angles currently commanded (where a motion starts from)."""

    def close(self) -> None: ...
