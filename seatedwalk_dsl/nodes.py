"""The syntax tree of a `.sw` file: what the user wrote, with where they wrote it.

`syntax` builds these from the lark tree; `lower` resolves them into the IR and
`fmt` prints them back. Nothing here knows about robots or units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from .diagnostic import Span


@dataclass(slots=True)
class Name:
    text: str
    span: Span


@dataclass(slots=True)
class Point:
    """A coordinate of a robot's named point, `POINT.AXIS` (`lfoot.x`): a target moved by
    IK, or a reading (forward kinematics of the commanded posture)."""

    point: Name
    axis: Name
    span: Span

    @property
    def text(self) -> str:
        return f"{self.point.text}.{self.axis.text}"


# What `:=`, `init` and `go` set: a joint or a group by its name, or a point's coordinate.
Target = Union[Name, Point]


@dataclass(slots=True)
class Number:
    text: str  # kept verbatim so that `fmt` never rewrites a value
    value: float
    span: Span


@dataclass(slots=True)
class Quantity:
    number: Number
    unit: Name | None  # None: the user forgot it (SW201)
    span: Span


@dataclass(slots=True)
class Ref:
    """A motion parameter's name where a quantity stands (`step knee`)."""

    name: Name
    span: Span


Value = Union[Quantity, Ref]


@dataclass(slots=True)
class Use:
    path: str
    path_span: Span
    span: Span


@dataclass(slots=True)
class Member:
    name: Name
    mirrored: bool  # written `-rH-r`: the joint takes -u
    span: Span


@dataclass(slots=True)
class GroupDecl:
    name: Name
    members: list[Member]
    span: Span


@dataclass(slots=True)
class RobotStmt:
    name: Name  # the built-in name, or the path without its quotes
    is_path: bool
    span: Span


@dataclass(slots=True)
class RateStmt:
    rate: Quantity
    span: Span


@dataclass(slots=True)
class Gain:
    name: Name
    value: Number
    span: Span


@dataclass(slots=True)
class BalanceStmt:
    kind: Name
    gains: list[Gain]
    span: Span


@dataclass(slots=True)
class Assignment:
    target: Target  # a point is an error here, reported when lowered
    value: Value
    span: Span


@dataclass(slots=True)
class Param:
    """`P = Q` in `motion NAME(P = Q, ...)`: a parameter and its default."""

    name: Name
    default: Quantity
    span: Span


@dataclass(slots=True)
class Sum:
    """`a + b - c`: readings added and subtracted, in the order written."""

    terms: list[tuple[str, "Expr"]]  # (sign "+" or "-", term); the first's sign is "+"
    span: Span
    depth: int = 1  # how deeply its readings nest (a name: 0), bounded by the parser


@dataclass(slots=True)
class Scaled:
    """`k * reading`."""

    factor: Number
    arg: "Expr"
    span: Span
    depth: int = 1


@dataclass(slots=True)
class Abs:
    """`abs(EXPR)`."""

    arg: "Expr"
    span: Span
    depth: int = 1


# A reading: a sensor's (or joint's, or a derived sensor's) name, a point's coordinate, or
# an expression of them.
Expr = Union[Name, Point, Sum, Scaled, Abs]


@dataclass(slots=True)
class SensorStmt:
    """`sensor NAME = EXPR`: a reading computed from others on the same snapshot."""

    name: Name
    expr: Expr
    span: Span


@dataclass(slots=True)
class Taught:
    """A taught threshold: `C`, `C_name`, `k * C`, `C + P`, `C - P`."""

    name: Name  # `C` or `C_name`
    scale: Number | None  # `k *`
    sign: str | None  # "+" or "-" before `offset`
    offset: Value | None
    span: Span


@dataclass(slots=True)
class InitStmt:
    assignments: list[Assignment]
    span: Span


@dataclass(slots=True)
class Comparison:
    """`READING OP THRESHOLD`: one reading compared."""

    sensor: Expr
    op: Name  # `<=` or `>=`
    threshold: Value | Taught
    threshold_span: Span
    span: Span


@dataclass(slots=True)
class Junction:
    """`a and b ...` or `a or b ...`: two parts or more, none a junction of the same `op`
    (the parser flattens `(a and b) and c` into `a and b and c`)."""

    op: str  # "and" or "or"
    parts: list["Condition"]
    span: Span


Condition = Union[Comparison, Junction]


@dataclass(slots=True)
class Until:
    """`until COND [for DURATION] [-> TARGET]`."""

    condition: Condition
    dwell: Quantity | None  # `for`
    goto: Name | None  # None: `next`
    span: Span


@dataclass(slots=True)
class Within:
    """`within DURATION [-> TARGET]`."""

    duration: Quantity
    goto: Name | None  # None: a fault when the time is out
    span: Span


@dataclass(slots=True)
class AtLimit:
    """`at limit [-> TARGET]`."""

    goto: Name | None  # None: a fault at once
    span: Span


@dataclass(slots=True)
class Drive:
    """`TARGET := u step Q`: one target of a state."""

    target: Target
    step: Value
    span: Span


@dataclass(slots=True)
class Go:
    """`go J = Q, ... [in D] [-> TARGET]`: a posture state's move."""

    assignments: list[Assignment]
    duration: Value | None  # `in`; None: at the robot's safe speed
    goto: Name | None  # None: `next`
    span: Span


@dataclass(slots=True)
class StateStmt:
    name: Name
    drives: list[Drive]  # one or more; none for a posture state
    go: Go | None
    exits: list[Until]  # one or more, in the order written; a posture state may have none
    within: Within | None
    at_limit: AtLimit | None
    span: Span

    @property
    def target(self) -> Target:
        """The first target (a posture state's first posture target)."""
        return self.drives[0].target if self.drives else self.go.assignments[0].target

    @property
    def head_end(self) -> Span:
        """The span of what the state's first line ends with (its drives, or its `go`)."""
        return self.drives[-1].span if self.drives else self.go.span


@dataclass(slots=True)
class OnStmt:
    """`on COND [for DURATION] -> TARGET`: a motion-level exit."""

    condition: Condition
    dwell: Quantity | None
    goto: Name
    span: Span


MotionStmt = Union[RobotStmt, RateStmt, BalanceStmt, InitStmt, StateStmt, OnStmt, SensorStmt]


@dataclass(slots=True)
class Motion:
    name: Name
    body: list[MotionStmt]
    span: Span
    params: list[Param] = field(default_factory=list)


@dataclass(slots=True)
class Arg:
    """`P = Q` passed to a motion in a sequence."""

    name: Name
    value: Value
    span: Span


@dataclass(slots=True)
class SeqItem:
    name: Name
    repeat: int | None  # None: written without `xN`, runs once
    repeat_span: Span | None
    span: Span
    # as written (`x2`, `x02`); `repeat` is capped at `syntax.HUGE_REPEAT` for counts of
    # more digits than that: they are out of range whatever they are
    repeat_text: str | None = None
    args: list[Arg] = field(default_factory=list)  # `NAME(P = Q, ...)`


@dataclass(slots=True)
class Sequence:
    name: Name
    items: list[SeqItem]
    span: Span


Item = Union[Use, GroupDecl, Motion, Sequence]


@dataclass(slots=True)
class Comment:
    text: str  # with its leading `#`
    line: int
    column: int


@dataclass(slots=True)
class Module:
    items: list[Item] = field(default_factory=list)
    comments: list[Comment] = field(default_factory=list)
    # Blocks that did not parse: their names are known (so a sequence naming
    # them is not also told "unknown motion") but they have no content.
    broken: dict[str, Span] = field(default_factory=dict)


def looks_taught(name: str) -> bool:
    """`C` and `C_...` are taught values wherever a threshold stands (and nothing else may
    take such a name); one that is not a valid name (`C_`) is an error when lowered."""
    return name == "C" or name.startswith("C_")


def value_text(value: Value) -> str:
    """A quantity or a parameter as written (`-2 deg`, `knee`)."""
    if type(value) is Ref:
        return value.name.text
    return value.number.text + ("" if value.unit is None else f" {value.unit.text}")


def reading_text(expr: Expr) -> str:
    """A reading as written, in canonical spacing: `abs(F_lhip - F_rhip)`, `2 * F_foot`."""
    if type(expr) is Name or type(expr) is Point:
        return expr.text
    if type(expr) is Abs:
        return f"abs({reading_text(expr.arg)})"
    if type(expr) is Scaled:
        return f"{expr.factor.text} * {reading_text(expr.arg)}"
    (_, first), *rest = expr.terms
    return " ".join([reading_text(first), *(f"{sign} {reading_text(t)}" for sign, t in rest)])


def threshold_text(threshold: "Value | Taught") -> str:
    """A threshold as written: `30 N`, `knee`, `C`, `0.8 * C`, `C_load + 2 N`."""
    if type(threshold) is not Taught:
        return value_text(threshold)
    text = threshold.name.text
    if threshold.scale is not None:
        text = f"{threshold.scale.text} * {text}"
    if threshold.offset is not None:
        text = f"{text} {threshold.sign} {value_text(threshold.offset)}"
    return text
