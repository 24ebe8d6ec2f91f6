"""Lowering a state's exits and a motion's `on` exits: conditions, readings, dwell, where
they lead.

A condition is comparisons joined by `and` and `or`; each comparison resolves its reading (a
sensor, a joint, a point's coordinate, or an expression of them: `sensor NAME = EXPR`,
`abs()`, `k *`, `+`, `-`, all of one unit) and its threshold (a quantity or a parameter in
the reading's unit, or a taught value `C`, `C_name`, `k * C`, `C + P`, `C - P`). `for
DURATION` becomes a number of ticks at the motion's rate (at least one reading). An exit
leads to a state of the motion or to `next`, `loop`, `stop`, `fail` (`ir.GOTO_WORDS`); an
unknown one is SW121.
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
# A reading, its `sensor`s expanded, reads at most this many sensors, this deeply nested:
# it is compiled into one expression the tick evaluates.
MAX_READING_PARTS, MAX_READING_DEPTH = 256, 32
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
    sensor = reading(low, cmp.sensor, robot, groups)
    threshold = None
    if sensor is not None:
        if type(cmp.threshold) is nodes.Taught:
            threshold = taught(low, cmp.threshold, sensor)
        else:
            value = low.quantity(cmp.threshold, sensor.unit, "SW203",
                                 f"threshold for `{sensor.name}`")
            if value is not None:
                threshold = trusted(ir.FixedThreshold, value=low.q(value, sensor.unit))
                if sensor.kind in ("joint", "group"):
                    low.within_limits(cmp.threshold, value, *robot.u_range(
                        (m.joint, m.sign) for m in sensor.members), f"`{sensor.name}`",
                        cmp.span)
    if sensor is None or threshold is None:
        return None
    return trusted(ir.Comparison, sensor=sensor, op=cmp.op.text, threshold=threshold,
                   span=ir.loc(cmp.span))


def taught(low: Lowering, node: nodes.Taught, sensor: ir.SensorRef
           ) -> ir.TaughtThreshold | None:
    """`C`, `C_name`, `k * C`, `C + P`, `C - P`, or None after SW212 (or a unit error)."""
    name = node.name.text
    if not ir.is_taught_name(name):
        low.error("SW212", f"`{name}` is no taught value's name", node.name.span,
                  "a taught value is `C`, or `C_` and a name: `C_load`")
        return None
    if name == "C" and node.scale is None and node.offset is None:
        return _UNTAUGHT
    scale, offset = 1.0, 0.0
    if node.scale is not None:
        scale = node.scale.value
        if not math.isfinite(scale):
            low.error("SW208", f"`{number_text(node.scale.text)} * {name}`: the factor is too "
                      "large to be a number", node.scale.span)
            return None
        if scale <= 0:
            low.error("SW212", f"`{number_text(node.scale.text)} * {name}`: the factor must be "
                      "a positive number", node.scale.span,
                      "a factor of 0 or less would turn the taught value into another condition")
            return None
    if node.offset is not None:
        value = low.quantity(node.offset, sensor.unit, "SW203", f"`{name} {node.sign} ...` "
                             f"for `{sensor.name}`")
        if value is None:
            return None
        offset = value if node.sign == "+" else -value
    return trusted(ir.TaughtThreshold, name=name, scale=float(scale), offset=float(offset))


def reading(low: Lowering, node: nodes.Expr, robot: RobotDescription, groups
            ) -> ir.SensorRef | None:
    """What a comparison reads: a sensor, a joint, a point's coordinate, a motion's
    `sensor`, or an expression."""
    if type(node) is nodes.Point:
        return low.sensor(node, robot, groups)
    if type(node) is nodes.Name:
        if node.text in low.computed:  # None: its `sensor` line had an error, reported
            return low.computed[node.text]
        return low.sensor(node, robot, groups)
    expr, unit = _expr(low, node, robot, groups)
    if expr is None:
        return None
    size, depth = _extent(expr, {})
    if size > MAX_READING_PARTS or depth > MAX_READING_DEPTH:
        low.error("SW211", f"`{nodes.reading_text(node)}` reads {size:,} "
                  f"sensor{'s' if size > 1 else ''} nested "
                  f"{depth} deep once its `sensor`s are expanded: at most "
                  f"{MAX_READING_PARTS} and {MAX_READING_DEPTH}", node.span,
                  "a reading is computed every tick: keep it small")
        return None
    return trusted(ir.SensorRef, name=nodes.reading_text(node), kind="computed", unit=unit,
                   expr=expr)


def _extent(expr, memo: dict) -> tuple[int, int]:
    """(the sensors it reads, counted with repeats; how deeply it nests) of an expression,
    each shared part measured once (`sensor b = a + a` shares `a`)."""
    if not isinstance(expr, ir.Expr):
        return 1, 0
    found = memo.get(id(expr))
    if found is None:
        parts = [_extent(arg, memo) for arg in expr.args]
        found = memo[id(expr)] = (sum(n for n, _ in parts), 1 + max(d for _, d in parts))
    return found


def _expr(low: Lowering, node: nodes.Expr, robot: RobotDescription, groups
          ) -> tuple[ir.Expr | ir.SensorRef | None, str | None]:
    """An expression's IR (a leaf: its SensorRef; a motion's `sensor`: its expression) and
    its unit, or (None, None) after a diagnostic; every part is lowered, so that each
    mistake is reported."""
    if type(node) is nodes.Name or type(node) is nodes.Point:
        ref = reading(low, node, robot, groups)
        if ref is None:
            return None, None
        return (ref.expr if ref.kind == "computed" else ref), ref.unit
    if type(node) is nodes.Abs:
        arg, unit = _expr(low, node.arg, robot, groups)
        return (None, None) if arg is None else \
            (trusted(ir.Expr, op="abs", coeffs=(1.0,), args=(arg,)), unit)
    if type(node) is nodes.Scaled:
        arg, unit = _expr(low, node.arg, robot, groups)
        k = node.factor.value
        if not math.isfinite(k) or k == 0:
            low.error("SW211", f"`{number_text(node.factor.text)} * ...`: the factor must be a "
                      "finite number other than 0", node.factor.span)
            return None, None
        return (None, None) if arg is None else \
            (trusted(ir.Expr, op="sum", coeffs=(float(k),), args=(arg,)), unit)
    parts = [(sign, *_expr(low, term, robot, groups), term) for sign, term in node.terms]
    if any(arg is None for _, arg, _, _ in parts):
        return None, None
    first_unit = parts[0][2]
    for sign, _, unit, term in parts[1:]:
        if unit != first_unit:
            low.error("SW211", f"`{nodes.reading_text(node)}` adds `{first_unit}` and "
                      f"`{unit}`: a reading is in one unit", term.span,
                      "add or subtract readings of one unit only (forces with forces, "
                      "buttock sensors with buttock sensors)")
            return None, None
    coeffs = tuple(1.0 if sign == "+" else -1.0 for sign, _, _, _ in parts)
    return trusted(ir.Expr, op="sum", coeffs=coeffs, args=tuple(a for _, a, _, _ in parts)), \
        first_unit


def duration(low: Lowering, q: nodes.Quantity, keyword: str, code: str, help: str
             ) -> float | None:
    """`keyword DURATION`: a positive duration in seconds of at most a day, or None after a
    diagnostic."""
    value = low.quantity(q, "s", code, f"`{keyword}`", code)
    if value is not None and value <= 0:
        low.error(code, f"`{keyword}` must be a positive duration", q.span)
        return None
    if value is not None and value > MAX_DURATION_S:
        low.error(code, f"`{keyword} {nodes.value_text(q)}` is longer than a day "
                  f"({format_value(MAX_DURATION_S)} s)", q.span, help)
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
