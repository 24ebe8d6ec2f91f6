"""The robot description: joints, limits, groups, sensors, muscles — read from YAML.

One source of truth. The built-in `musashi_olegs` ships as package data
(`seatedwalk_dsl/robots/musashi_olegs.yaml`); `robot "path.yaml"` in a motion
points at a user's own file with the same schema (`RobotDescription`). It is read
as data (a regular file, at most `source.MAX_BYTES`, YAML without aliases, finite
numbers); if its real name is not `.yaml`, errors never quote it.
"""

import errno
import math
import os
import re
import stat
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from . import kinematics
from .source import SourceError, YAMLProblem, decode, load_yaml, read_bytes, shows_content

BUILTIN = ("musashi_olegs",)
POINT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


class _Model(BaseModel):
    # defer_build: validators are built when a file is first validated, not at import
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False, defer_build=True)


class Joint(_Model):
    lower: float
    upper: float
    max_speed: float = Field(gt=0, description="angle_unit per second")
    default: float = Field(description="seated posture")

    @model_validator(mode="after")
    def _ordered(self) -> "Joint":
        if not self.lower < self.upper:
            raise ValueError(f"lower ({self.lower}) must be below upper ({self.upper})")
        if not self.lower <= self.default <= self.upper:
            raise ValueError(f"default {self.default} is outside [{self.lower}, {self.upper}]")
        return self


class Sensor(_Model):
    unit: Literal["N", "raw", "deg", "rad"]
    source: Literal["loadcell", "fsr"]
    side: Literal["left", "right"] | None = None
    channels: int = Field(4, ge=1)
    range: tuple[float, float]


class Derived(_Model):
    unit: Literal["N", "raw", "deg", "rad"]
    sum: tuple[str, ...] = Field(min_length=1)


class FSR(_Model):
    adc_max: int = Field(1023, gt=0)
    divisor: float = Field(100.0, gt=0)

    def normalise(self, adc: float) -> float:
        """One FSR: 10-bit value A -> exp(A/divisor) / exp(adc_max/divisor), in (0, 1]."""
        return math.exp((adc - self.adc_max) / self.divisor)


class Buttock(_Model):
    joint: str
    left: str
    right: str


class Safety(_Model):
    state_timeout_s: float = Field(gt=0)
    stale_after_s: float = Field(gt=0)
    safe_joint_speed: float = Field(gt=0, description="angle_unit per second")


class Chair(_Model):
    """The caster chair the robot sits on, as navigation sees it: a disc about the pose."""
    radius_m: float = Field(0.35, gt=0, le=5, description="footprint: the base and the feet")


class Muscle(_Model):
    name: str
    arms: dict[str, float] = Field(description="metres per radian, by joint")
    rest_length_m: float = Field(gt=0)
    max_tension_n: float = Field(gt=0)
    max_temperature_c: float


class BodyPoint(_Model):
    """A named point for task space (`lfoot.x`): a spot on a link, or the centre of mass."""

    link: str = Field(description="a link of the kinematic model, or `com`")
    at: tuple[float, float, float] = Field((0.0, 0.0, 0.0), description="metres, link frame")
    chain: tuple[str, ...] = Field(min_length=1, description="the joints IK moves")
    axes: tuple[Literal["x", "y", "z"], ...] = Field(
        min_length=1, description="the coordinates the chain controls")


class Body(_Model):
    """The links' masses and lengths: the kinematic model (`kinematics`) and the physics
    simulator's scene (runtime/backends/scene.py) are built from them; named points."""

    masses: dict[Literal["pelvis", "torso", "thigh", "shank", "foot"], float]
    lengths: dict[Literal["thigh", "shank", "torso_com", "hip_spacing"], float]
    zero: dict[str, float] = Field({}, description="angle at which a joint's link is straight")
    points: dict[str, BodyPoint] = {}


class RobotDescription(_Model):
    name: str
    description: str = ""
    angle_unit: Literal["deg", "rad"] = "deg"
    joints: dict[str, Joint] = Field(min_length=1)
    groups: dict[str, tuple[str, ...]] = {}
    sensors: dict[str, Sensor] = {}
    derived: dict[str, Derived] = {}
    fsr: FSR = FSR.model_construct()  # the defaults, as FSR() (which would build its validator now)
    buttock: Buttock | None = None
    safety: Safety
    muscles: tuple[Muscle, ...] = ()
    body: Body | None = None
    chair: Chair = Chair.model_construct(radius_m=0.35)  # the default, unvalidated as FSR

    @model_validator(mode="after")
    def _consistent(self) -> "RobotDescription":
        seen: dict[str, str] = {}
        for kind, names in (("joint", self.joints), ("group", self.groups),
                            ("sensor", self.sensors), ("derived sensor", self.derived)):
            for name in names:
                if name in seen:
                    raise ValueError(f"`{name}` is both a {seen[name]} and a {kind}")
                seen[name] = kind
        for group, members in self.groups.items():
            if not members:
                raise ValueError(f"group `{group}` has no members")
            for member in members:
                if member.removeprefix("-") not in self.joints:
                    raise ValueError(f"group `{group}`: unknown joint `{member}`")
        for name, derived in self.derived.items():
            for part in derived.sum:
                if part not in self.sensors:
                    raise ValueError(f"derived sensor `{name}`: unknown sensor `{part}`")
                if self.sensors[part].unit != derived.unit:
                    raise ValueError(f"derived sensor `{name}`: `{part}` is in "
                                     f"{self.sensors[part].unit}")
        if self.buttock:
            if self.buttock.joint not in self.joints:
                raise ValueError(f"buttock: unknown joint `{self.buttock.joint}`")
            for side in (self.buttock.left, self.buttock.right):
                if side not in self.sensors:
                    raise ValueError(f"buttock: unknown sensor `{side}`")
        for joint in (self.body.zero if self.body else {}):
            if joint not in self.joints:
                raise ValueError(f"body.zero: unknown joint `{joint}`")
        for muscle in self.muscles:
            for joint in muscle.arms:
                if joint not in self.joints:
                    raise ValueError(f"muscle `{muscle.name}`: unknown joint `{joint}`")
        if self.body is not None and self.body.points:
            self._points()
        return self

    def _points(self) -> None:
        for name, point in self.body.points.items():
            if not POINT_NAME.fullmatch(name):
                raise ValueError(f"point `{name}`: a point's name is a letter or `_`, then "
                                 "letters, digits or `_`")
            if name in self.joints or name in self.groups or name in self.sensors \
                    or name in self.derived:
                raise ValueError(f"point `{name}` has the name of a joint, group or sensor")
            for joint in point.chain:
                if joint not in self.joints:
                    raise ValueError(f"point `{name}`: unknown joint `{joint}` in its chain")
            if point.link == "com" and any(point.at):
                raise ValueError(f"point `{name}`: the centre of mass (`link: com`) takes no "
                                 "`at`")
            if len(set(point.chain)) != len(point.chain) or \
                    len(set(point.axes)) != len(point.axes):
                raise ValueError(f"point `{name}` names a joint or an axis twice")
        try:
            kinematics.Model(self)
        except kinematics.KinematicsError as err:
            raise ValueError(str(err)) from None

    def members(self, group: str) -> tuple[tuple[str, int], ...]:
        """A group's (joint, sign) pairs."""
        return tuple((m[1:], -1) if m.startswith("-") else (m, 1) for m in self.groups[group])

    def u_range(self, members) -> tuple[float, float]:
        """The values of `u` that keep every (joint, sign) member within its limits."""
        lower, upper = float("-inf"), float("inf")
        for joint, sign in members:
            j = self.joints[joint]
            lo, hi = (j.lower, j.upper) if sign > 0 else (-j.upper, -j.lower)
            lower, upper = max(lower, lo), min(upper, hi)
        return lower, upper



class RobotError(Exception):
    """A robot description that cannot be used; `line`/`column` are in the YAML file."""

    def __init__(self, message: str, filename: str, line: int = 1, column: int = 1):
        super().__init__(message)
        self.message = message
        self.filename = filename
        self.line = line
        self.column = column


def parse_robot(text: str, filename: str) -> RobotDescription:
    try:
        data, _ = load_yaml(text)
    except YAMLProblem as err:
        raise RobotError(err.message, filename, err.line, err.column) from None
    if not isinstance(data, dict):
        raise RobotError("a robot description is a YAML mapping", filename)
    try:
        return RobotDescription.model_validate(data)
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        more = f" (and {err.error_count() - 1} more)" if err.error_count() > 1 else ""
        message = first["msg"].removeprefix("Value error, ")
        raise RobotError(f"invalid robot description{f' at `{where}`' if where else ''}: "
                         f"{message}{more}", filename) from None


@lru_cache(maxsize=None)
def builtin(name: str) -> RobotDescription:
    text = resources.files("seatedwalk_dsl.robots").joinpath(f"{name}.yaml").read_text("utf-8")
    return parse_robot(text, f"<builtin {name}>")


@lru_cache(maxsize=32)
def _load_file(path: str, mtime_ns: int, size: int) -> RobotDescription:
    try:
        return parse_robot(decode(path, read_bytes(path)).text, path)
    except SourceError as err:
        raise RobotError(err.message, path, err.line, err.column) from None


class NotARobotFile(OSError):
    """A regular file whose real name is not a robot description's: refused unread."""

    def __init__(self, path):
        super().__init__(errno.EINVAL, "a robot description must be a `.yaml` or `.yml` file "
                         "(judged after following symlinks)", str(path))


# The names a robot description may have, judged after symlinks (`source.shows_content`).
SUFFIXES = (".yaml", ".yml")


def load(path: Path) -> RobotDescription:
    """A user's robot description file. Raises RobotError or OSError (also for a path
    that is not a regular file). A file whose real name (after symlinks) is not `.yaml` or
    `.yml` is refused unread: nothing of it (not a joint's name) can reach a diagnostic."""
    info = path.stat()
    if stat.S_ISREG(info.st_mode) and not os.path.realpath(path).endswith(SUFFIXES):
        raise NotARobotFile(path)
    try:
        return _load_file(str(path), info.st_mtime_ns, info.st_size)
    except RobotError as err:
        if shows_content(path):
            raise
        raise RobotError("invalid robot description (the file's content is not shown: "
                         "its name is not `.yaml`)", err.filename, err.line, err.column) from None
