"""Teaching scripts (`sw teach --panel script --script FILE`): an operator written down.

Per state, drive `u` at a rate until a sensor condition holds (or for a time), wait a
moment as a person would, then press *next*. A reading that falls back during the wait (a
transient: a foot landing overshoots its load) sends the operator on driving `u`, as a
person watching it would:

    motion: move_forward
    states:
      lean_back:  {rate: -3 deg/s, until: F_foot <= 0 N, pause: 2 s}
      extend:     {rate: -5 deg/s, until: lK-p <= 51.3 deg}
      bend_knees: {rate: +2 deg/s, for: 10 s}
      plant:      {rate: +2 deg/s, until: F_lfoot >= 5 N, exit: 2}

`until` names a sensor a comparison of the state reads, any measured or derived sensor of
the robot, a joint, a group or a point's coordinate (`lfoot.x >= 50 cm`). A rate is in
deg/s (or rad/s) for a joint or a group, in m/s, cm/s or mm/s for a point. `exit`
(optional) is the exit demonstrated, numbered from 1 among the state's `until` exits as
the panels number them; without it, the one holding
the state's first taught value. A state that runs by itself while teaching (a posture
state, or one with nothing taught) needs no entry.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, StrictInt, ValidationError

from .. import kinematics
from ..runtime.params import DataFileError, read_yaml, validation_message

_QUANTITY = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_RATE = re.compile(rf"\s*({_QUANTITY})\s*([a-z]+)\s*/\s*s\s*")
_SECONDS = re.compile(rf"\s*({_QUANTITY})\s*s\s*")
_CONDITION = re.compile(rf"\s*([A-Za-z_][A-Za-z0-9_-]*(?:\.[xyz])?)\s*(<=|>=)\s*({_QUANTITY})"
                        rf"\s*([A-Za-z]+)\s*")
CONDITION = _CONDITION  # `SENSOR OP QUANTITY UNIT`: also a demonstration script's (`demo`)
# a rate's unit: an angle's for a joint or a group, a length's for a point (task space)
_RATE_UNITS = {"deg": ("deg", 1.0), "rad": ("deg", 180 / math.pi),
               "m": ("m", 1.0), "cm": ("m", 0.01), "mm": ("m", 0.001)}
_LENGTHS = {"m": 1.0, "cm": 0.01, "mm": 0.001}


class ScriptError(Exception):
    pass


class _Step(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)

    rate: str
    until: str | None = None
    for_: str | None = Field(None, alias="for")
    pause: str = "0 s"
    exit: StrictInt | None = None


class _Script(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    motion: str | None = None
    states: dict[str, _Step]


# A script's durations (`for`, `pause`) are a person's: an hour is already absurd.
MAX_SECONDS = 3600.0
# A state whose condition is not met this long after `u` could have swept the target's
# whole range is a mistake in the script (a sign, a threshold out of reach): a fault.
SLACK_S = 10.0


def _seconds(text: str, where: str) -> float:
    match = _SECONDS.fullmatch(text)
    if not match or not 0 <= float(match.group(1)) <= MAX_SECONDS:
        raise ScriptError(f"{where}: `{text}` is not a duration like `2 s` (at most "
                          f"{MAX_SECONDS:g} s)")
    return float(match.group(1))


class ScriptOperator:
    """Plays a teaching script against the view the teacher shows."""

    def __init__(self, path: Path, view, robot, units_of: dict[str, str]):
        try:
            script = _Script.model_validate(read_yaml(path, "teaching script"))
        except DataFileError as err:
            raise ScriptError(str(err)) from None
        except ValidationError as err:
            raise ScriptError(f"teaching script {path}: {validation_message(err)}") from None
        names = [s["name"] for s in view.states]
        if script.motion not in (None, view.motion):
            raise ScriptError(f"{path}: the script is for `{script.motion}`, not `{view.motion}`")
        unknown = [n for n in script.states if n not in names]
        if unknown:
            raise ScriptError(f"{path}: no state {', '.join(unknown)} in `{view.motion}`")
        self.derived = {name: d.sum for name, d in robot.derived.items()}
        self.joints = set(robot.joints)
        self.groups = {name: robot.members(name) for name in robot.groups}
        self.robot = robot
        self.points = robot.body.points if robot.body is not None else {}
        self.steps = {}
        # per state, what its comparisons read: sensor name -> a key whose reading it is
        self.read = {s["name"]: {t["sensor"]: t["key"] for e in s["exits"] for t in e["taught"]}
                     for s in view.states}
        self.untils = {name: " ".join((step.until or "").split())
                       for name, step in script.states.items()}
        for name, step in script.states.items():
            where = f"{path}: state `{name}`"
            state = view.states[names.index(name)]
            value = self._rate(step.rate, state, where)
            exit_ = self._exit(step.exit, state, where)
            if (step.until is None) == (step.for_ is None):
                raise ScriptError(f"{where}: give `until: SENSOR OP QUANTITY` or `for: DURATION`")
            condition = None
            if step.until is not None:
                match = _CONDITION.fullmatch(step.until)
                if not match:
                    raise ScriptError(f"{where}: `{step.until}` is not like `F_foot <= 0 N`")
                sensor, op, number, unit = match.groups()
                point = sensor.partition(".")[0] if "." in sensor else None
                known = sensor in self.read[name] or sensor in units_of or sensor in \
                    self.derived or sensor in self.joints or sensor in self.groups or \
                    point in self.points
                if not known:
                    raise ScriptError(f"{where}: unknown sensor `{sensor}`")
                if not math.isfinite(float(number)):
                    raise ScriptError(f"{where}: `{step.until}`: the quantity is not finite")
                number = float(number)
                if point is not None:  # a point's coordinate, in metres
                    if unit not in _LENGTHS:
                        raise ScriptError(f"{where}: `{step.until}`: `{sensor}` is a point's "
                                          "coordinate, in m, cm or mm")
                    number *= _LENGTHS[unit]
                condition = (sensor, op == "<=", number)
            duration = _seconds(step.for_, where) if step.for_ is not None else None
            self.steps[name] = (value, condition, duration, _seconds(step.pause, where), exit_)
        self.index = None
        self.started = self.met_at = None

    @staticmethod
    def _rate(text: str, state, where: str) -> float:
        """A rate in the state's target unit a second: deg/s or rad/s for a joint or a
        group, m/s, cm/s or mm/s for a point."""
        rate = _RATE.fullmatch(text)
        if not rate or rate.group(2) not in _RATE_UNITS:
            raise ScriptError(f"{where}: rate `{text}` is not like `-3 deg/s` (or `+2 cm/s` "
                              "for a point)")
        unit, factor = _RATE_UNITS[rate.group(2)]
        wants = "m" if state["target_unit"] == "m" else "deg"
        if unit != wants:
            what = "a point's coordinate" if wants == "m" else "an angle"
            raise ScriptError(f"{where}: rate `{text}`: `{state['target']}` is {what}: give "
                              f"it in {'m/s, cm/s or mm/s' if wants == 'm' else 'deg/s'}")
        value = float(rate.group(1)) * factor
        if not math.isfinite(value) or value == 0:
            raise ScriptError(f"{where}: rate `{text}` must be a finite speed, not zero")
        return value

    @staticmethod
    def _exit(number, state, where) -> int | None:
        """`exit: N` of a state's entry, checked against its exits: the exit's place (from
        0), or None for the state's default."""
        if number is None:
            return None
        exits = state["exits"]
        if state["alone"]:
            raise ScriptError(f"{where}: `exit: {number}`: the state runs by itself while "
                              f"teaching, there is no exit to choose")
        if not 1 <= number <= len(exits):
            raise ScriptError(f"{where}: `exit: {number}` names no exit: the state has "
                              f"{len(exits)} (`exit: 1`" + (f" to `exit: {len(exits)}`)"
                                                           if len(exits) > 1 else ")"))
        if not exits[number - 1]["keys"]:
            raise ScriptError(f"{where}: `exit: {number}` (`{exits[number - 1]['text']}`) has no "
                              f"taught value: *next* would record nothing")
        return number - 1

    def _value(self, sensor, view) -> float:
        """What `sensor` reads this tick: a comparison's reading, a measured or derived
        sensor, a joint's command or a group's (its first member's, times its sign)."""
        key = self.read[view.states[view.index]["name"]].get(sensor)
        if key is not None:
            return view.readings[key]
        if sensor in self.derived:
            return sum(view.sensors[p] for p in self.derived[sensor])
        if sensor in self.groups:
            joint, sign = self.groups[sensor][0]
            return sign * view.joints[joint]
        if sensor in self.joints:
            return view.joints[sensor]
        if "." in sensor:  # a point's coordinate in the commanded posture
            point, _, axis = sensor.partition(".")
            model = kinematics.model(self.robot)
            return float(model.position(point, model.vector(view.joints))["xyz".index(axis)])
        return view.sensors[sensor]

    def poll(self, view) -> list[tuple]:
        if view.phase != "teaching":  # a state running by itself: nothing to do
            return []
        state = view.states[view.index]
        out: list[tuple] = []
        if view.index != self.index:  # a new state: start driving it
            self.index, self.started, self.met_at = view.index, view.time, None
            self.last = view.time
        if state["name"] not in self.steps:
            raise ScriptError(f"the script has no entry for state `{state['name']}`")
        rate, condition, duration, pause, exit_ = self.steps[state["name"]]
        if exit_ is not None and view.exit != exit_:
            out.append(("exit", exit_))
        dt, self.last = view.time - self.last, view.time
        if condition is not None:
            sensor, le, threshold = condition
            value = self._value(sensor, view)
            met = value <= threshold if le else value >= threshold
        else:
            met = self.met_at is not None or view.time - self.started >= duration
        if not met:
            self.met_at = None
            span = view.upper - view.lower  # the slider's range from where the state began
            if not math.isfinite(span):
                span = state["upper"] - state["lower"]
            sweep = span / abs(rate) + pause + SLACK_S
            if condition is not None and view.time - self.started > sweep:
                raise ScriptError(f"script: state `{state['name']}`: "
                                  f"`{self.untils[state['name']]}` not met after "
                                  f"{view.time - self.started:.0f} s, time enough for `u` to "
                                  f"cross the target's whole range at {rate:g} "
                                  f"{state['target_unit']}/s")
            return out + [("u", view.u + rate * dt)]
        if self.met_at is None:
            self.met_at = view.time
        if view.time - self.met_at >= pause:
            return out + [("next",)]
        return out
