"""Thresholds files: taught `C` values, kept apart from the motion.

`<stem>.thresholds.yaml` next to the `.sw` file that defines a motion, or any
file given with `--thresholds`. Reading is strict (pydantic, `extra="forbid"`,
finite numbers only, YAML without aliases) and every problem is a diagnostic
located in the YAML file.

Writing (`write`, for `sw teach`) replaces the file atomically and keeps every
other motion's entry. Nothing taught is lost: when a write would change or remove
a taught value that the file holds (a state's entry under `thresholds:`, of any
motion), the file as it was is kept first as a numbered backup beside it,
`NAME.~1~`, `NAME.~2~`, ... (the highest number is the latest, as with
`cp --backup=numbered`); a write that only adds states makes none.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import yaml
import re
from typing import Annotated

from pydantic import (AfterValidator, BaseModel, ConfigDict, StrictFloat, StrictInt,
                      ValidationError, model_validator)

from . import check, ir, units
from .diagnostic import Diagnostic, Span, hide_content, make
from .robot import RobotDescription
from .source import Source, SourceError, YAMLProblem, decode, load_yaml, read_bytes, shows_content
from .units import format_value

SUFFIX = ".thresholds.yaml"
_FORMAT_HELP = ("a thresholds file holds `motion: NAME` and `thresholds: {STATE: {value: ..., "
                "unit: ...}}`, or `motions: {NAME: {thresholds: ...}}` for several motions")


# A number as YAML writes one (an int or a float): never `true` (1), never the string "51.3".
Number = StrictFloat


def _sha256(text: str) -> str:
    if not re.fullmatch(r"[0-9a-fA-F]{64}", text):
        raise ValueError("a sha256 is 64 hexadecimal digits")
    return text


Sha256 = Annotated[str, AfterValidator(_sha256)]


class _Model(BaseModel):
    # defer_build: validators are built when a file is first validated, not at import
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False, defer_build=True)


class Taught(_Model):
    """Who taught a file, on what, when."""

    by: str
    backend: str | None = None
    at: str | None = None


class Extracted(_Model):
    """Where `sw extract` found a threshold: the stops it is the mean of."""

    ticks: dict[str, list[StrictInt]]  # log -> the tick of each repetition's stop reading
    mean: Number  # of the stop values (the value may keep a sensor's 0 within its noise)
    spread: Number  # the largest stop value less the smallest
    repetitions: StrictInt


class Value(_Model):
    """One state's threshold; teaching adds where it came from, extraction its stops."""

    value: Number | None
    unit: str
    u: Number | None = None
    tick: StrictInt | None = None
    time_s: Number | None = None
    sensors: dict[str, Number] | None = None
    extracted: Extracted | None = None


class MotionThresholds(_Model):
    robot: str | None = None
    source_sha256: Sha256 | None = None
    taught: Taught | None = None
    thresholds: dict[str, Value]


class ThresholdsFile(_Model):
    """Either one motion (`motion:` and `thresholds:`) or several (`motions:`)."""

    motion: str | None = None
    robot: str | None = None
    source_sha256: Sha256 | None = None
    taught: Taught | None = None
    thresholds: dict[str, Value] | None = None
    motions: dict[str, MotionThresholds] | None = None

    @model_validator(mode="after")
    def _one_form(self) -> "ThresholdsFile":
        if (self.thresholds is None) == (self.motions is None):
            raise ValueError("give either `motion:` with `thresholds:`, or `motions:`")
        if self.thresholds is not None and self.motion is None:
            raise ValueError("`thresholds:` needs `motion:` naming the motion")
        return self

    def for_motion(self, name: str) -> tuple[MotionThresholds | None, tuple]:
        """The entry for motion `name` and its path in the YAML document."""
        if self.motions is not None:
            entry = self.motions.get(name)
            return entry, ("motions", name)
        if self.motion != name:
            return None, ()
        return MotionThresholds(robot=self.robot, source_sha256=self.source_sha256,
                                taught=self.taught, thresholds=self.thresholds or {}), ()


def default_path(motion_file: str) -> Path:
    path = Path(motion_file)
    return path.with_name(path.name.removesuffix(".sw") + SUFFIX)


def sha256(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _marks(node, path=(), out=None) -> dict[tuple, Span]:
    """YAML path -> span of the key (mappings) or item (sequences)."""
    out = {} if out is None else out
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            sub = path + (key.value,)
            out[sub] = Span(key.start_mark.line + 1, key.start_mark.column + 1,
                            key.end_mark.line + 1, key.end_mark.column + 1)
            out[sub + ("=",)] = Span(value.start_mark.line + 1, value.start_mark.column + 1,
                                     value.end_mark.line + 1, value.end_mark.column + 1)
            _marks(value, sub, out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out[path + (i,)] = Span(item.start_mark.line + 1, item.start_mark.column + 1,
                                    item.end_mark.line + 1, item.end_mark.column + 1)
            _marks(item, path + (i,), out)
    return out


class Loaded:
    """A parsed thresholds file with the positions of its keys."""

    def __init__(self, source: Source, doc: ThresholdsFile | None, marks: dict[tuple, Span]):
        self.source = source
        self.doc = doc
        self.marks = marks

    def span(self, *path, value: bool = False) -> Span:
        """The span of `path` (its value with value=True), or of the closest parent."""
        key = tuple(path) + (("=",) if value else ())
        while key and key not in self.marks:
            key = key[:-1]
        return self.marks.get(key, Span(1, 1, 1, 1))


def load(path: Path, name: str, out: list[Diagnostic]) -> Loaded | None:
    """Read and validate a thresholds file; None (after diagnostics) if unusable."""
    source = read_source(path, name, out)
    return parse(source, out) if source is not None else None


def read_source(path: Path, name: str, out: list[Diagnostic]) -> Source | None:
    """The text of a thresholds file (a regular file, at most `source.MAX_BYTES`), or None
    after a diagnostic. The source's `shown` says whether later diagnostics may quote it."""
    shown = shows_content(path)
    try:
        return decode(name, read_bytes(path), path, shown)
    except SourceError as err:
        found = make("SW705", err.message, name, Span.point(err.line, err.column), err.help)
        out.append(found if shown else hide_content(found))
    except OSError as err:
        out.append(make("SW705", f"cannot read the thresholds file: {err.strerror or err}", name,
                        Span(1, 1, 1, 1)))
    return None


def parse(source: Source, out: list[Diagnostic]) -> Loaded | None:
    """Validate the text of a thresholds file; None (after diagnostics) if unusable."""
    name = source.name
    try:
        data, root = load_yaml(source.text)
    except YAMLProblem as err:
        out.append(make("SW705", err.message, name,
                        _clip(Span.point(err.line, err.column), source)))
        return None
    marks = _marks(root) if root is not None else {}
    loaded = Loaded(source, None, marks)
    if not isinstance(data, dict):
        kind = "empty" if data is None else f"a {type(data).__name__}"
        out.append(make("SW705", f"a thresholds file is a YAML mapping, this one is {kind}",
                        name, Span(1, 1, 1, 1), _FORMAT_HELP))
        return None
    try:
        loaded.doc = ThresholdsFile.model_validate(data)
    except ValidationError as err:
        for problem in err.errors()[:10]:
            loc = tuple(problem["loc"])
            where = ".".join(str(p) for p in loc) or "file"
            out.append(make("SW705", f"`{where}`: {problem['msg']}", name,
                            loaded.span(*loc), _FORMAT_HELP))
        return None
    return loaded


def _clip(span: Span, source: Source) -> Span:
    """Keep a span inside the file (YAML marks can point one past the end)."""
    line = min(span.line, source.line_count)
    column = min(span.column, len(source.line(line)) + 1)
    return Span(line, column, line, min(column + 1, len(source.line(line)) + 1))


def apply(motion: ir.Motion, robot: RobotDescription, loaded: Loaded | None, filename: str,
          missing_is_error: bool, out: list[Diagnostic],
          declared: set[str] | None = None) -> ir.Motion:
    """The motion with its taught thresholds filled in from `loaded`: every taught value of
    every state, by its key (`STATE` for `C`, `STATE.C_name` for a named one).

    Reports taught values without one (SW701: a warning for lint, an error for run),
    wrong units (SW702), keys no state has (SW703), a stale hash (SW704), a file for
    another motion or robot (SW706), values for fixed thresholds (SW707), keys that are
    not keys (SW705) and taught joint angles outside the limits (SW302). `declared`
    names every state of the source, for a motion whose IR lacks the states that had
    errors.
    """
    keys = [key for s in motion.states for key in s.taught()]
    severity = "error" if missing_is_error else "warning"
    entry, base = _entry(motion, loaded, filename, keys, severity, out)
    if entry is None:
        return motion
    check.check_thresholds_entry(motion, entry, loaded, base, filename, declared, out)
    return _fill(motion, robot, entry, loaded, base, filename, severity, out)


def _entry(motion: ir.Motion, loaded: Loaded | None, filename: str, keys: list[str],
           severity: str, out: list[Diagnostic]) -> tuple[MotionThresholds | None, tuple]:
    """The motion's entry in `loaded` and its YAML path; without one, the motion's taught
    values are reported: the file is another motion's (SW706), or missing or unusable (SW701).
    """
    if loaded is not None and loaded.doc is not None:
        entry, base = loaded.doc.for_motion(motion.name)
        if entry is None and keys:
            other = loaded.doc.motion or ", ".join(loaded.doc.motions or {})
            out.append(make("SW706", f"`{filename}` holds thresholds for `{other}`, not for "
                            f"motion `{motion.name}`", filename, loaded.span("motion"),
                            help="teach this motion, or pass its own file with --thresholds"))
        return entry, base
    if keys:
        names = ", ".join(f"`{k}`" for k in keys)
        why = (f"but `{filename}` cannot be used (see its error)"
               if loaded is not None or Path(filename).is_symlink() or Path(filename).exists()
               else f"but no thresholds file `{filename}`")
        out.append(make("SW701", f"motion `{motion.name}` has taught thresholds ({names}) "
                        f"{why}", motion.file,
                        ir.span_of(motion.span), f"teach the motion (`sw teach "
                        f"{motion.file}`), or write `{filename}`",
                        severity=severity))
    return None, ()


def _fill(motion: ir.Motion, robot: RobotDescription, entry: MotionThresholds, loaded: Loaded,
          base: tuple, filename: str, severity: str, out: list[Diagnostic]) -> ir.Motion:
    """The motion with each taught value from the entry; a taught value without one is
    reported (SW701) and keeps no value."""
    states = list(motion.states)
    for i, state in enumerate(states):
        found: dict[str, ir.Quantity] = {}
        for key, comparison in state.taught().items():
            value = entry.thresholds.get(key)
            path = (*base, "thresholds", key)
            if value is None or value.value is None:
                out.append(_untaught(state, key, comparison, value, loaded, path, filename,
                                     motion.file, severity))
                continue
            quantity = _quantity(key, comparison, value, loaded, path, filename, robot, out,
                                 state)
            if quantity is not None:
                found[key] = quantity
        if found:
            states[i] = state.with_taught(found, filename)
    return motion.model_copy(update={"states": tuple(states)})


def _untaught(state: ir.State, key: str, comparison: ir.Comparison, value: Value | None,
              loaded: Loaded, path: tuple, filename: str, motion_file: str,
              severity: str) -> Diagnostic:
    """SW701: a taught value the file has no number for: at its `null`, or where the
    state (for `C`) or the comparison (for `C_name`) is written."""
    if value is not None:
        where = (filename, loaded.span(*path))
    else:
        where = (motion_file, ir.span_of(state.span if key == state.name else comparison.span))
    what = f"state `{state.name}`" if key == state.name else f"`{key}`"
    return make("SW701", f"{what} has not been taught (no value in `{filename}`)", *where,
                f"teach it, or add `{key}: {{value: ..., unit: {comparison.sensor.unit}}}` "
                "under `thresholds:`", severity=severity)


def _quantity(key: str, comparison: ir.Comparison, value: Value, loaded: Loaded, path: tuple,
              filename: str, robot: RobotDescription, out: list[Diagnostic],
              taught_in: ir.State) -> ir.Quantity | None:
    """A taught value in the unit of the sensor its comparison reads, or None after a
    diagnostic (SW702 a unit, SW302 a joint angle outside the limits, or the state's own
    point target's coordinate outside what IK reaches from init)."""
    sensor = comparison.sensor
    span = loaded.span(*path, "unit", value=True)
    state, dot, name = key.partition(".")
    what = f"state `{state}`" if not dot else f"`{key}`"
    if value.unit not in units.UNITS:
        out.append(make("SW702", f"unknown unit `{value.unit}` for {what}",
                        filename, span, f"`{sensor.name}` is in {sensor.unit}"))
        return None
    if not units.compatible(value.unit, sensor.unit):
        owner = f"threshold of state `{state}`" if not dot else f"threshold `{key}`"
        out.append(make("SW702", f"{owner} is in `{value.unit}`, but `{sensor.name}` is in "
                        f"`{sensor.unit}`", filename, span,
                        f"write `unit: {sensor.unit}` if the number is right"))
        return None
    converted = units.convert(value.value, value.unit, sensor.unit)
    limits = None
    if sensor.kind in ("joint", "group"):
        limits = robot.u_range((m.joint, m.sign) for m in sensor.members), "its joint limits"
    elif sensor.kind == "point":  # the state's own target: its range is IK's reach
        own = taught_in.own_point(sensor)
        if own is not None:
            limits = (own[0].lower, own[0].upper), "what IK reaches from init"
    if limits is not None:
        (lower, upper), range_name = limits
        # a point's reach from init binds the first state alone (check/taskspace.py)
        soft = sensor.kind == "point" and taught_in.index > 0
        # the value as compared too (`C - 200 deg`), as `sw run --set` checks it
        compared = comparison.threshold.effective(converted)
        for shown, what in ((converted, "taught threshold"), (compared, "threshold")):
            if not lower <= shown <= upper:
                as_compared = "" if shown == converted else \
                    f" (the taught {format_value(converted)} {sensor.unit} as compared)"
                out.append(make("SW302", f"{what} {format_value(shown)} {sensor.unit}"
                                f"{as_compared} for `{sensor.name}` is outside {range_name} "
                                f"[{format_value(lower)}, {format_value(upper)}] {sensor.unit}",
                                filename, loaded.span(*path, "value", value=True),
                                severity="warning" if soft else None))
                if not soft:
                    return None
                break
    return ir.Quantity(value=converted, unit=sensor.unit)


# -- writing (sw teach) ---------------------------------------------------------------------

def read_file(path: Path) -> ThresholdsFile | None:
    """An existing file, validated; None if there is none. ValueError if it is unusable."""
    if not path.exists():
        return None
    found: list[Diagnostic] = []
    loaded = load(path, str(path), found)
    if loaded is None or loaded.doc is None:
        if not shows_content(path):
            found = [hide_content(d) for d in found]
        raise ValueError("; ".join(f"{d.filename}:{d.span.line}: {d.message}" for d in found))
    return loaded.doc


def entries(doc: ThresholdsFile | None) -> dict[str, MotionThresholds]:
    """Every motion's entry of a file, whichever form it has."""
    if doc is None:
        return {}
    if doc.motions is not None:
        return dict(doc.motions)
    entry, _ = doc.for_motion(doc.motion)
    return {doc.motion: entry}


class _Dumper(yaml.SafeDumper):
    """Never `&anchor` / `*alias`: the reader refuses them."""

    def ignore_aliases(self, data) -> bool:
        return True


def dump(motions: dict[str, MotionThresholds]) -> str:
    """A thresholds file: the single-motion form for one motion, `motions:` for several."""
    def entry(m: MotionThresholds) -> dict:
        data = m.model_dump(exclude_none=True)
        data["thresholds"] = {name: {k: v for k, v in value.items() if v is not None}
                              for name, value in data["thresholds"].items()}
        return data

    if len(motions) == 1:
        (name, only), = motions.items()
        data = {"motion": name, **entry(only)}
    else:
        robots = {m.robot for m in motions.values()}
        data = {"robot": robots.pop()} if len(robots) == 1 else {}
        data["motions"] = {name: {k: v for k, v in entry(m).items()
                                  if not (k == "robot" and "robot" in data)}
                           for name, m in motions.items()}
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=100)


def loses_values(before: dict[str, MotionThresholds], after: dict[str, MotionThresholds]) -> bool:
    """Whether `after` changes or drops a state's taught entry that `before` holds."""
    for name, old in before.items():
        new = after.get(name)
        for state, value in old.thresholds.items():
            if new is None or new.thresholds.get(state) != value:
                return True
    return False


def write(path: Path, motion: str, taught: MotionThresholds) -> Path | None:
    """Replace `motion`'s entry in the file at `path` (others are kept), atomically.

    Returns the numbered backup the file was kept as (`NAME.~N~`) when the write changes
    or removes a taught value, else None. ValueError if the file there is unusable.
    """
    from .atomic import write_atomic

    before = entries(read_file(path))
    motions = dict(before)
    motions[motion] = taught
    return write_atomic(path, dump(motions), backup=loses_values(before, motions))
