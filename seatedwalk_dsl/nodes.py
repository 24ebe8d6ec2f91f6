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
    target: Name
    value: Quantity
    span: Span


@dataclass(slots=True)
class InitStmt:
    assignments: list[Assignment]
    span: Span


@dataclass(slots=True)
class Comparison:
    """`SENSOR OP THRESHOLD`: one reading compared."""

    sensor: Name
    op: Name  # `<=` or `>=`
    threshold: Quantity | None  # None: taught (`C`)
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
class StateStmt:
    name: Name
    target: Name
    step: Quantity
    exits: list[Until]  # one or more, in the order written
    within: Within | None
    at_limit: AtLimit | None
    span: Span


@dataclass(slots=True)
class OnStmt:
    """`on COND [for DURATION] -> TARGET`: a motion-level exit."""

    condition: Condition
    dwell: Quantity | None
    goto: Name
    span: Span


MotionStmt = Union[RobotStmt, RateStmt, BalanceStmt, InitStmt, StateStmt, OnStmt]


@dataclass(slots=True)
class Motion:
    name: Name
    body: list[MotionStmt]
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
