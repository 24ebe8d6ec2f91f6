"""The checked intermediate representation: what the runtime executes.

Frozen pydantic models with `extra="forbid"`. Names are resolved (a state's
target knows its member joints and their mirror signs), quantities are in the
unit of what they act on (joint angles in the robot's angle unit, thresholds in
the sensor's unit), and every construct keeps the source span it came from.
`sw compile FILE --emit ir` prints a `Program`; `--emit schema` its JSON Schema.
"""

import re
from typing import Annotated, Literal, TypeVar, Union

from pydantic import BaseModel, ConfigDict, Field

from .diagnostic import Span
from .robot import RobotDescription

Unit = Literal["deg", "rad", "N", "raw", "m", "cm", "mm", "s", "Hz"]
Axis = Literal["x", "y", "z"]
Op = Literal["<=", ">="]


class _IR(BaseModel):
    # defer_build: a model's validator and schema are built when it is first validated
    # (or its schema asked for), not at import: the lowering constructs the IR from
    # values it has already checked (`model_construct`), so `sw lint` may never need them.
    model_config = ConfigDict(frozen=True, extra="forbid", defer_build=True)


M = TypeVar("M", bound=_IR)
_LAYOUTS: dict[type, tuple[tuple[str, ...], frozenset, dict]] = {}
_set = object.__setattr__


def trusted(cls: type[M], **values) -> M:
    """`cls(**values)` without validation, for values the lowering has already checked.

    What `cls.model_construct(**values)` makes (fields in their declared order, defaults
    filled in, `model_fields_set` the names given), in a third of the time of a validated
    construction: a long file lowers tens of thousands of IR objects. Only for values of
    the right types (floats as floats, tuples as tuples); the IR read back from JSON
    (`Program.model_validate_json`) and every file a user writes are validated as ever.
    """
    layout = _LAYOUTS.get(cls)
    if layout is None:
        layout = _LAYOUTS[cls] = _layout(cls)
    names, known, defaults = layout
    if len(values) == len(names):
        fields = {name: values[name] for name in names}
    else:
        if not known.issuperset(values):
            raise TypeError(f"{cls.__name__} has no field {', '.join(sorted(set(values) - known))}")
        fields = {name: values[name] if name in values else defaults[name] for name in names}
    obj = cls.__new__(cls)
    _set(obj, "__dict__", fields)
    _set(obj, "__pydantic_fields_set__", set(values))
    _set(obj, "__pydantic_extra__", None)
    _set(obj, "__pydantic_private__", None)
    return obj


def _layout(cls: type[_IR]) -> tuple[tuple[str, ...], frozenset, dict]:
    # what model_construct would do differently: private attributes, post-init hooks
    assert not cls.__private_attributes__ and cls.__pydantic_post_init__ is None, cls
    fields = cls.model_fields
    defaults = {}
    for name, info in fields.items():
        if not info.is_required():
            assert info.default_factory is None, name
            assert isinstance(info.default, (str, float, tuple, type(None))), name
            defaults[name] = info.default  # immutable: shared, as model_construct's copy would be
    return tuple(fields), frozenset(fields), defaults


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
    """What a state's `u` drives (`f_i`): a joint, a group of joints, or a coordinate of a
    named point (`lfoot.x`, task space: IK moves the point's chain, its members)."""

    name: str
    kind: Literal["joint", "group", "point"]
    members: tuple[Member, ...] = Field(min_length=1)
    unit: Unit
    lower: float = Field(description="lowest u that keeps every member within its limits; "
                         "a point's: how far IK reaches from the motion's init")
    upper: float
    point: str | None = Field(None, description="a point target's point (`lfoot`)")
    axis: Axis | None = Field(None, description="a point target's coordinate, in metres")


class SensorRef(_IR):
    """What a condition reads (`s_i`). Joints and groups read the commanded angle, points
    their position in the commanded posture; a `computed` reading is an expression of
    others (`sensor NAME = EXPR`, `abs(...)`)."""

    name: str = Field(description="as written: a name, or an expression's text")
    kind: Literal["sensor", "derived", "joint", "group", "point", "computed"]
    unit: Unit
    parts: tuple[str, ...] = Field((), description="summed sensors of a derived sensor")
    members: tuple[Member, ...] = Field((), description="joints of a joint or group sensor")
    expr: "Expr | None" = Field(None, description="a computed reading's expression")
    point: str | None = Field(None, description="a point's coordinate (`lfoot.x`), read "
                              "from the commanded posture by forward kinematics, in m")
    axis: Axis | None = None


class Expr(_IR):
    """A computed reading: `sum` adds `coeffs[i] x args[i]`; `abs` is |args[0]|. A leaf is
    a sensor, a derived sensor, a joint or a group (never a computed one: those are
    expanded)."""

    op: Literal["sum", "abs"]
    coeffs: tuple[float, ...]
    args: tuple[Union[SensorRef, "Expr"], ...] = Field(min_length=1)


class FixedThreshold(_IR):
    kind: Literal["fixed"] = "fixed"
    value: Quantity


# A named taught value: `C_` and a name (`C_load`); the state's own is `C`.
TAUGHT_NAME = re.compile(r"C_[A-Za-z0-9_]+")


def is_taught_name(name: str) -> bool:
    return name == "C" or TAUGHT_NAME.fullmatch(name) is not None


class TaughtThreshold(_IR):
    """`C` or `C_name`, taught by the operator, in an expression `scale x C + offset`;
    `value` (the reading taught) is None until it has been."""

    kind: Literal["taught"] = "taught"
    name: str = Field("C", description="`C`, keyed by the state's name, or `C_name`, keyed "
                      "`STATE.C_name`")
    scale: float = Field(1.0, description="`k * C`")
    offset: float = Field(0.0, description="`C + P`, `C - P`, in the sensor's unit")
    value: Quantity | None = None
    source: str | None = Field(None, description="thresholds file the value came from")

    def key(self, state: str) -> str:
        """Its key in a thresholds file: `STATE` for `C`, `STATE.C_name` for the others."""
        return state if self.name == "C" else f"{state}.{self.name}"

    def effective(self, taught: float) -> float:
        """The threshold a reading is compared with, for a taught reading `taught`."""
        return self.scale * taught + self.offset


Threshold = Annotated[Union[FixedThreshold, TaughtThreshold], Field(discriminator="kind")]


class Comparison(_IR):
    """`g_i(s_i, C_i)`: `sensor op threshold`, one reading compared."""

    kind: Literal["compare"] = "compare"
    sensor: SensorRef
    op: Op
    threshold: Threshold
    span: Loc


class Junction(_IR):
    """`a and b ...` (every part holds) or `a or b ...` (one part holds); two parts or more,
    none of them a junction of the same kind (`(a and b) and c` is `a and b and c`)."""

    kind: Literal["and", "or"]
    parts: tuple["Cond", ...] = Field(min_length=2)
    span: Loc


Cond = Annotated[Union[Comparison, Junction], Field(discriminator="kind")]

# Where an exit leads: a state of the motion, or one of these.
GOTO_WORDS = ("next", "loop", "stop", "fail")


class Exit(_IR):
    """`until COND [for D] [-> TARGET]` of a state, or `on COND [for D] -> TARGET` of a motion:
    taken on the tick the condition has held for `dwell_ticks` ticks in a row (at least 1)."""

    condition: Cond
    dwell_s: float = Field(ge=0, description="`for`: how long the condition must hold")
    dwell_ticks: int = Field(ge=1, description="ceil(dwell_s x rate), at least one reading")
    goto: str = Field(description="a state of the motion, or next, loop, stop, fail")
    span: Loc


def comparisons(cond) -> list[Comparison]:
    """The comparisons of a condition, in the order written."""
    if cond.kind == "compare":
        return [cond]
    return [c for part in cond.parts for c in comparisons(part)]


class Drive(_IR):
    """One more target of a state (`T1 := u step Q1, T2 := u step Q2`): stepped by its own
    Δu on the same tick as the first."""

    target: Target
    step: Quantity
    target_span: Loc
    step_span: Loc


class InitSetting(_IR):
    """One `TARGET = QUANTITY` of `init` or `go`, as written (value in the target's unit)."""

    target: Target
    value: float
    span: Loc


class Go(_IR):
    """`go J = Q, ... [in D] [-> T]`: a posture state; it moves every target linearly from
    where it is to `posture` and exits to `goto` when it arrives."""

    posture: tuple[InitSetting, ...] = Field(min_length=1)
    duration_s: float | None = Field(description="`in`; None: at the robot's safe speed")
    goto: str
    span: Loc


class Param(_IR):
    """A motion parameter `P = Q`: the value this motion is lowered with, and its default."""

    name: str
    value: Quantity
    default: Quantity
    span: Loc


class State(_IR):
    name: str
    index: int = Field(ge=0)
    target: Target = Field(description="the first target: the one `u` and teaching follow; "
                           "a posture state's first")
    step: Quantity = Field(description="Δu per tick, in the target's unit (0 for `go`)")
    also: tuple[Drive, ...] = Field((), description="further targets, stepped with the first")
    go: Go | None = Field(None, description="a posture state")
    exits: tuple[Exit, ...] = Field(description="`until` exits, the first that holds wins "
                                    "(at least one, but a posture state may have none)")
    timeout_s: float = Field(gt=0)
    timeout_from: Literal["within", "robot"]
    timeout_goto: str | None = Field(description="`within ... -> TARGET`; None: a fault")
    at_limit_goto: str | None = Field(description="`at limit -> TARGET`, `fail` for a bare "
                                      "`at limit`; None: none written")
    span: Loc
    target_span: Loc
    step_span: Loc

    @property
    def primary(self) -> Comparison | None:
        """The comparison the state is taught and reported by (its `s` and `C`): the first
        with a taught `C`, else the first exit's first; None for a posture state without
        exits."""
        found = [c for e in self.exits for c in comparisons(e.condition)]
        return next((c for c in found if c.threshold.kind == "taught"), found[0] if found
                    else None)

    @property
    def drives(self) -> tuple[tuple[Target, Quantity], ...]:
        """Every target with its step, the first first."""
        return ((self.target, self.step), *((d.target, d.step) for d in self.also))

    def own_point(self, sensor: "SensorRef") -> "tuple[Target, Quantity] | None":
        """The state's point target whose coordinate `sensor` reads (its `u`), with its
        step; None when it reads no target of the state."""
        return next(((t, q) for t, q in self.drives if t.kind == "point" and
                     (t.point, t.axis) == (sensor.point, sensor.axis)), None)

    def taught(self) -> dict[str, Comparison]:
        """The taught values of the state by key (`STATE`, `STATE.C_name`): the first
        comparison that names each."""
        found: dict[str, Comparison] = {}
        for e in self.exits:
            for c in comparisons(e.condition):
                if c.threshold.kind == "taught":
                    found.setdefault(c.threshold.key(self.name), c)
        return found

    def with_taught(self, values: "dict[str, Quantity]", source: str | None = None
                    ) -> "State":
        """The state with the taught values of `values` (by key) and the file they came
        from filled in; each comparison keeps its own scale and offset (`0.8 * C`)."""
        def swap(cond):
            if cond.kind == "compare":
                t = cond.threshold
                value = values.get(t.key(self.name)) if t.kind == "taught" else None
                if value is None:
                    return cond
                return cond.model_copy(update={"threshold": t.model_copy(
                    update={"value": value, "source": source})})
            return cond.model_copy(update={"parts": tuple(swap(p) for p in cond.parts)})

        return self.model_copy(update={"exits": tuple(
            e.model_copy(update={"condition": swap(e.condition)}) for e in self.exits)})


class Balancer(_IR):
    """The buttock-contact PI on `joint`: d = left - right, D += d, θ = p·d + i·D."""

    kind: Literal["buttock"] = "buttock"
    joint: str
    left: str
    right: str
    p_gain: float
    i_gain: float
    span: Loc


class Motion(_IR):
    name: str
    params: tuple[Param, ...] = Field((), description="`motion NAME(P = Q, ...)`, with the "
                                      "values this motion was lowered with")
    robot: str = Field(description="key into Program.robots")
    rate_hz: float = Field(gt=0)
    balancer: Balancer | None
    init: tuple[InitSetting, ...]
    p_init: dict[str, Quantity] = Field(
        description="the initial posture: every joint, `init` over the robot's default")
    states: tuple[State, ...]
    on_exits: tuple[Exit, ...] = Field(description="`on COND -> TARGET`: checked every tick "
                                       "in every state, before the state's own exits")
    file: str
    source_sha256: str
    span: Loc


class Argument(_IR):
    """`P = Q` passed to a motion in a sequence."""

    name: str
    value: Quantity
    span: Loc


class SequenceItem(_IR):
    name: str = Field(description="the key into Program.motions or .sequences: a motion "
                      "given arguments is its own motion, `NAME(P = Q, ...)`")
    kind: Literal["motion", "sequence"]
    args: tuple[Argument, ...] = ()
    repeat: int = Field(ge=1, description="loops of a motion, runs of a sequence")
    span: Loc


class Sequence(_IR):
    name: str
    items: tuple[SequenceItem, ...] = Field(min_length=1)
    file: str
    span: Loc


class Program(_IR):
    """Everything one file brings into scope: its own motions and sequences and those it uses.
    A motion run with arguments (by a sequence, or `--param`) is lowered with them: it is
    in `motions` under `NAME(P = Q, ...)`."""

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


SensorRef.model_rebuild()
