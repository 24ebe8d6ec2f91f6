"""The web panel of free teaching (`sw record`): one slider per joint and per group, the
live sensors and chair pose, *mark*, *stop* and *e-stop* (`static/record.html`).

It is served by the teaching panel's server (`web.make_app`: the same token, Host and
Origin checks, Content-Security-Policy and message limits); this module only says what
the page may ask. Every message is validated: a known type, a joint or group the
operator may move, a value that is a finite JSON number within its limits. What is wrong
is answered with an error and never moves a joint.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, StrictFloat, StrictStr, TypeAdapter

from .web import PageOperator, _Msg, parse, plain


class SetJoint(_Msg):
    type: Literal["set"]
    name: StrictStr = Field(max_length=64)
    value: StrictFloat = Field(allow_inf_nan=False)  # a JSON number: not "5", not true


class Button(_Msg):
    type: Literal["mark", "stop", "estop"]


Message = TypeAdapter(Annotated[SetJoint | Button, Field(discriminator="type")])


def description(view, robot, targets) -> dict:
    """What the page is told once (`hello`): the recording, every joint and group with its
    range and members, the sensors' units, which name the balancer holds."""
    angle = robot.angle_unit
    rows = [{"name": name, "kind": "joint", "lower": j.lower, "upper": j.upper, "unit": angle,
             "members": [name]} for name, j in robot.joints.items()]
    rows += [{"name": name, "kind": "group", "lower": targets.ranges[name][0],
              "upper": targets.ranges[name][1], "unit": angle,
              "members": list(members)} for name, members in robot.groups.items()]
    for row in rows:
        row["held"] = targets.problem(row["name"]) is not None
    units = {name: s.unit for name, s in robot.sensors.items()}
    units.update({name: d.unit for name, d in robot.derived.items()})
    return plain({"recording": view.name, "robot": robot.name, "targets": rows,
                  "units": units, "derived": {n: list(d.sum) for n, d in robot.derived.items()}})


class FreeOperator(PageOperator):
    """Commands from the page, queued until the recorder's next tick; the view, for the page."""

    def __init__(self, view, robot, targets):
        super().__init__(view)
        self.targets = targets
        self.description = description(view, robot, targets)

    def accept(self, raw: str) -> str | None:
        """Validate one message from the page; queue it, or say what is wrong with it."""
        message, problem = parse(raw, Message)
        if problem:
            return problem
        phase = self.view()["phase"]
        if phase != "recording" and message.type not in ("stop", "estop"):
            return ("going to the initial posture: wait" if phase == "p_init" else
                    f"the recording is over ({phase})")
        if isinstance(message, SetJoint):
            problem = self.targets.problem(message.name)
            if problem:
                return problem
            lower, upper = self.targets.ranges[message.name]
            if not (math.isfinite(message.value) and lower <= message.value <= upper):
                return f"{message.name} = {message.value:g} is outside [{lower:g}, {upper:g}]"
            self.commands.put(("state", "free", message.name, None, None))  # u: its value
            self.commands.put(("set", message.name, message.value))
        else:
            self.commands.put((message.type,))
        return None
