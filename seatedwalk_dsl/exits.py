"""Lowering a state's exits and a motion's `on` exits: conditions, dwell, where they lead.

A condition is comparisons joined by `and` and `or`; each comparison resolves its sensor and
its threshold (a quantity in the sensor's unit, or the taught `C`). `for DURATION` becomes a
number of ticks at the motion's rate (at least one reading). An exit leads to a state of the
motion or to `next`, `loop`, `stop`, `fail` (`ir.GOTO_WORDS`); an unknown one is SW121.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from . import ir, nodes
from .diagnostic import did_you_mean, number_text
from .ir import trusted
from .units import format_value

if TYPE_CHECKING:
    from .lower import Lowering
    from .robot import RobotDescription

_UNTAUGHT = trusted(ir.TaughtThreshold)
# A dwell or a time bound longer than a day is a mistake (a state is seconds long).
MAX_DURATION_S = 86400.0


def condition(low: Lowering, cond: nodes.Condition, robot: RobotDescription, groups
              ) -> ir.Comparison | ir.Junction | None:
    """The condition's IR, or None after a diagnostic (every part is still lowered, so that
    each mistake is reported)."""
    if isinstance(cond, nodes.Comparison):
        return comparison(low, cond, robot, groups)
    parts = [condition(low, part, robot, groups) for part in cond.parts]
    if None in parts:
        return None
    return trusted(ir.Junction, kind=cond.op, parts=tuple(parts), span=ir.loc(cond.span))


def comparison(low: Lowering, cmp: nodes.Comparison, robot: RobotDescription, groups
               ) -> ir.Comparison | None:
    sensor = low.sensor(cmp.sensor, robot, groups)
    threshold = _UNTAUGHT
    if cmp.threshold is not None:
        threshold = None
        if sensor is not None:
            value = low.quantity(cmp.threshold, sensor.unit, "SW203",
                                 f"threshold for `{sensor.name}`")
            if value is not None:
                threshold = trusted(ir.FixedThreshold, value=low.q(value, sensor.unit))
    if sensor is None or threshold is None:
        return None
    return trusted(ir.Comparison, sensor=sensor, op=cmp.op.text, threshold=threshold,
                   span=ir.loc(cmp.span))


def duration(low: Lowering, q: nodes.Quantity, keyword: str, code: str, help: str
             ) -> float | None:
    """`keyword DURATION`: a positive duration in seconds of at most a day, or None after a
    diagnostic."""
    value = low.quantity(q, "s", code, f"`{keyword}`", code)
    if value is not None and value <= 0:
        low.error(code, f"`{keyword}` must be a positive duration", q.span)
        return None
    if value is not None and value > MAX_DURATION_S:
        low.error(code, f"`{keyword} {number_text(q.number.text)} {q.unit.text}` is longer "
                  f"than a day ({format_value(MAX_DURATION_S)} s)", q.span, help)
        return None
    return value


def exit_of(low: Lowering, node: nodes.Until | nodes.OnStmt, robot: RobotDescription, groups,
            rate_hz: float, states: set[str]) -> ir.Exit | None:
    """An `until` exit of a state or an `on` exit of the motion."""
    cond = condition(low, node.condition, robot, groups)
    dwell = 0.0
    if node.dwell is not None:
        dwell = duration(low, node.dwell, "for", "SW209", "a condition held for that long "
                         "is better a state of its own")
        if dwell is None:
            return None
    goto = target(low, node.goto, states, "next")
    if cond is None or goto is None:
        return None
    ticks = max(1, math.ceil(dwell * rate_hz - 1e-9))
    return trusted(ir.Exit, condition=cond, dwell_s=float(dwell), dwell_ticks=ticks, goto=goto,
                   span=ir.loc(node.span))


def target(low: Lowering, name: nodes.Name | None, states: set[str], default: str | None
           ) -> str | None:
    """Where `-> NAME` leads (`default` without one), or None after SW121."""
    if name is None:
        return default
    if name.text in ir.GOTO_WORDS or name.text in states:
        return name.text
    low.error("SW121", f"unknown exit target `{name.text}`", name.span,
              did_you_mean(name.text, [*states, *ir.GOTO_WORDS])
              or f"an exit leads to a state of the motion or to {', '.join(ir.GOTO_WORDS)}")
    return None
