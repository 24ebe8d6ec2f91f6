"""The checked intermediate representation: what the runtime executes.

Frozen pydantic models with `extra="forbid"`. Names are resolved (a state's
target knows its member joints and their mirror signs), quantities are in the
unit of what they act on (joint angles in the robot's angle unit, thresholds in
the sensor's unit), and every construct keeps the source span it came from.
`sw compile FILE --emit ir` prints a `Program`; `--emit schema` its JSON Schema.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field

from .diagnostic import Span
from .robot import RobotDescription

Unit = Literal["deg", "rad", "N", "raw", "s", "Hz"]
Op = Literal["<=", ">="]


class _IR(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


# Where a construct was written: (line, column, end_line, end_column), 1-based,
# end exclusive, in the file of the motion or sequence that holds it (`file`).
# Plain tuples: a long file has tens of thousands and they need no validation.
Loc = tuple[int, int, int, int]


def loc(span: Span) -> Loc:
    return (span.line, span.column, span.end_line, span.end_column)


def span_of(location: Loc) -> Span:
    return Span(*location)


class Quantity(_IR):
    value: float
    unit: Unit


class Member(_IR):
    joint: str
    sign: Literal[1, -1] = Field(description="-1: the joint takes -u (mirrored)")


class Target(_IR):
    """What a state's `u` drives (`f_i`): a joint, or a group of joints."""

    name: str
    kind: Literal["joint", "group"]
    members: tuple[Member, ...] = Field(min_length=1)
    unit: Unit
    lower: float = Field(description="lowest u that keeps every member within its limits")
    upper: float


class SensorRef(_IR):
    """What a condition reads (`s_i`). Joints and groups read the commanded angle."""

    name: str
    kind: Literal["sensor", "derived", "joint", "group"]
    unit: Unit
    parts: tuple[str, ...] = Field((), description="summed sensors of a derived sensor")
    members: tuple[Member, ...] = Field((), description="joints of a joint or group sensor")


class FixedThreshold(_IR):
    kind: Literal["fixed"] = "fixed"
    value: Quantity


class TaughtThreshold(_IR):
    """`C`: taught by the operator; `value` is None until it has been."""

    kind: Literal["taught"] = "taught"
    value: Quantity | None = None
    source: str | None = Field(None, description="thresholds file the value came from")


Threshold = Annotated[Union[FixedThreshold, TaughtThreshold], Field(discriminator="kind")]


class Condition(_IR):
    """`g_i(s_i, C_i)`: `sensor op threshold`."""

    sensor: SensorRef
    op: Op
    threshold: Threshold
    span: Loc


class State(_IR):
    name: str
    index: int = Field(ge=0)
    target: Target
    step: Quantity = Field(description="Δu per tick, in the target's unit")
    condition: Condition
    timeout_s: float = Field(gt=0)
    timeout_from: Literal["within", "robot"]
    span: Loc
    target_span: Loc
    step_span: Loc


class Balancer(_IR):
    """The buttock-contact PI on `joint`: d = left - right, D += d, θ = p·d + i·D."""

    kind: Literal["buttock"] = "buttock"
    joint: str
    left: str
    right: str
    p_gain: float
    i_gain: float
    span: Loc


class InitSetting(_IR):
    """One `TARGET = QUANTITY` of `init`, as written (value in the target's unit)."""

    target: Target
    value: float
    span: Loc


class Motion(_IR):
    name: str
    robot: str = Field(description="key into Program.robots")
    rate_hz: float = Field(gt=0)
    balancer: Balancer | None
    init: tuple[InitSetting, ...]
    p_init: dict[str, Quantity] = Field(
        description="the initial posture: every joint, `init` over the robot's default")
    states: tuple[State, ...]
    file: str
    source_sha256: str
    span: Loc


class SequenceItem(_IR):
    name: str
    kind: Literal["motion", "sequence"]
    repeat: int = Field(ge=1, description="loops of a motion, runs of a sequence")
    span: Loc


class Sequence(_IR):
    name: str
    items: tuple[SequenceItem, ...] = Field(min_length=1)
    file: str
    span: Loc


class Program(_IR):
    """Everything one file brings into scope: its own motions and sequences and those it uses."""

    file: str
    motions: dict[str, Motion]
    sequences: dict[str, Sequence]
    robots: dict[str, RobotDescription]


def comparable(program: Program) -> dict:
    """The program without spans, file names and hashes: what formatting must not change."""

    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items()
                    if not k.endswith("span") and k not in ("file", "source_sha256", "source")}
        if isinstance(value, (list, tuple)):
            return [strip(v) for v in value]
        return value

    return strip(program.model_dump())
