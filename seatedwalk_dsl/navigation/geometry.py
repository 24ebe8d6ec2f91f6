"""Poses in the plane: x forward, y left (m), yaw counter-clockwise (deg), as the runtime's
`Pose`; a loop's displacement is (dx, dy, dyaw) in the chair's frame at the loop's start."""

from __future__ import annotations

import math
from typing import NamedTuple


class Pose2(NamedTuple):
    x: float
    y: float
    yaw_deg: float


def wrap(angle_deg: float) -> float:
    """An angle in (-180, 180]."""
    a = math.fmod(angle_deg, 360.0)
    if a <= -180.0:
        a += 360.0
    elif a > 180.0:
        a -= 360.0
    return a


def compose(pose: Pose2, dx: float, dy: float, dyaw_deg: float) -> Pose2:
    """Where a loop that moves (dx, dy, dyaw) in the chair's frame ends, from `pose`."""
    c, s = math.cos(math.radians(pose.yaw_deg)), math.sin(math.radians(pose.yaw_deg))
    return Pose2(pose.x + c * dx - s * dy, pose.y + s * dx + c * dy, pose.yaw_deg + dyaw_deg)


def relative(start: Pose2, end: Pose2) -> tuple[float, float, float]:
    """(dx, dy, dyaw) from `start` to `end`, in the chair's frame at `start` (the inverse of
    `compose`); dyaw is the yaw turned, not wrapped (a loop may turn past 180 deg)."""
    c, s = math.cos(math.radians(start.yaw_deg)), math.sin(math.radians(start.yaw_deg))
    ex, ey = end.x - start.x, end.y - start.y
    return c * ex + s * ey, -s * ex + c * ey, end.yaw_deg - start.yaw_deg


def error(pose: Pose2, goal: Pose2) -> tuple[float, float]:
    """(distance in m, |yaw difference| in deg, wrapped) from `pose` to `goal`."""
    return math.hypot(goal.x - pose.x, goal.y - pose.y), abs(wrap(goal.yaw_deg - pose.yaw_deg))
