"""Joint angles -> muscle lengths, and the muscle-module board's host driver.

The default model is the robot description's linear moment-arm matrix:
`l_i = rest_i - sum_j arm_ij * (theta_j - default_j)` (angles in radians). Anything with
`names` and `lengths(angles)` can take its place (a learned model, say).

The board takes length targets (TARGETS frames) and reports each muscle's temperature
`c`, tension `f` and length `l` (MUSCLES frames); a temperature or tension past the
robot description's limits is a fault, and the backend then sends RELAX.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from . import wire
from .port import BoardError, SerialBoard


class MomentArmModel:
    """The linear model of the robot description's `muscles` (angles in its angle unit)."""

    def __init__(self, robot):
        self.names = tuple(m.name for m in robot.muscles)
        joints = list(robot.joints)
        self.scale = math.pi / 180 if robot.angle_unit == "deg" else 1.0
        self.arms = np.array([[m.arms.get(j, 0.0) for j in joints] for m in robot.muscles])
        self.rest = np.array([m.rest_length_m for m in robot.muscles])
        self.default = np.array([j.default for j in robot.joints.values()])

    def lengths(self, angles: Sequence[float]) -> list[float]:
        delta = (np.asarray(angles, dtype=float) - self.default) * self.scale
        return (self.rest - self.arms @ delta).tolist()

    def angles(self, lengths: Sequence[float]) -> list[float]:
        """The joint angles that best explain `lengths` (least squares; for emulators)."""
        delta, *_ = np.linalg.lstsq(self.arms, self.rest - np.asarray(lengths), rcond=None)
        return (self.default + delta / self.scale).tolist()


class MuscleBoard(SerialBoard):
    data_types = (wire.MUSCLES,)

    def __init__(self, port: str, robot, clock, name: str = "muscle board", **link):
        super().__init__(port, clock, name=name, **link)
        self.muscles = list(robot.muscles)

    def decode(self, kind: int, payload: bytes) -> list[float]:
        status = wire.decode_floats(payload, 3)
        if len(status) != len(self.muscles):
            raise BoardError(f"{len(status)} muscles reported, the robot has {len(self.muscles)}")
        for muscle, (c, f, _) in zip(self.muscles, status):
            if c > muscle.max_temperature_c:
                raise BoardError(f"{muscle.name} over temperature: {c:.1f} C "
                                 f"(limit {muscle.max_temperature_c:g} C)")
            if f > muscle.max_tension_n:
                raise BoardError(f"{muscle.name} over tension: {f:.0f} N "
                                 f"(limit {muscle.max_tension_n:g} N)")
        return [x for item in status for x in item]

    def targets(self, lengths: Sequence[float]) -> None:
        self.send(wire.TARGETS, wire.floats(lengths))

    def relax(self) -> None:
        self.send(wire.RELAX)
