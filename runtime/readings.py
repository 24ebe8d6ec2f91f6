"""Readings and conditions as tables, and the functions the tick calls, compiled from them.

A reading is a pair `(kind, sources)`: SENSOR `((i, 1),)` (an index into the backend's
sensors), SUM (a derived sensor's parts), JOINT `((joint, sign),)` (a joint's command
times its sign), or COMPUTED with an expression `("sum", ((coeff, reading), ...))` or
`("abs", reading)` for sources, or POINT `(value,)` (a named point's coordinate in the
commanded posture, `value(cmd)`: forward kinematics); NOTHING reads NaN (a state that
compares nothing). A condition is `(kind, sources, le, threshold)` for a comparison and
`(AND or OR, parts)` for a junction. `test` compiles a condition into `test(values, cmd) ->
bool` and `read` a reading into `read(values, cmd) -> float`: one call a tick whatever their
size.
"""

from __future__ import annotations

import math
from typing import Callable

SENSOR, SUM, JOINT = 0, 1, 2  # how a comparison reads its value
AND, OR = 3, 4  # a junction of conditions
COMPUTED = 5  # a reading computed from others (`sensor NAME = EXPR`, `abs(...)`)
NOTHING = 6  # a state with no comparison (a posture state without `until`): s is NaN
POINT = 7  # a named point's coordinate, from the commanded posture (`lfoot.x`)

# What a compiled function may call: `abs` for `abs(...)`, nothing else.
_GLOBALS = {"__builtins__": {}, "abs": abs}


def test(node: tuple) -> Callable[[list[float], list[float]], bool]:
    """A condition's table compiled into one function, `test(values, cmd)`: the tick calls
    it for every exit, so a compound condition is one call too, not one a part. Its source
    is made of the table's indices and operators alone (never a file's text), with the
    thresholds, coefficients and point readings bound by name (a NaN has no literal)."""
    bound: dict[str, float] = {}
    source = _source(node, bound)
    return eval(f"lambda v, c: {source}", {**_GLOBALS, **bound})


def read(reading: tuple) -> Callable[[list[float], list[float]], float]:
    """A reading's table compiled into `read(values, cmd) -> float`, as `test` compiles
    a condition; NOTHING reads NaN."""
    if reading[0] == NOTHING:
        return lambda v, c, nan=math.nan: nan
    bound: dict[str, float] = {}
    source = _value(reading, bound)
    return eval(f"lambda v, c: {source}", {**_GLOBALS, **bound})


def _source(node: tuple, bound: dict[str, float]) -> str:
    if node[0] in (AND, OR):
        word = " and " if node[0] == AND else " or "
        return f"({word.join(_source(part, bound) for part in node[1])})"
    kind, sources, le, threshold = node
    name = f"t{len(bound)}"
    bound[name] = threshold
    return f"({_value((kind, sources), bound)} {'<=' if le else '>='} {name})"


def _value(reading: tuple, bound: dict[str, float], nested: bool = False) -> str:
    """A reading's source: a joint's command times its sign (as `Engine.sensor_value`
    reads it), a sensor, a derived sensor's parts added in order, a point's coordinate, or
    an expression."""
    kind, sources = reading
    if kind == POINT:  # bound by name, as a threshold is
        name = f"p{len(bound)}"
        bound[name] = sources[0]
        return f"{name}(c)"
    if kind == JOINT:
        ((j, sign),) = sources
        return f"{'-' if sign < 0 else ''}c[{int(j)}]"
    if kind in (SENSOR, SUM):
        text = " + ".join(f"v[{int(i)}]" for i, _ in sources)
        return f"({text})" if nested and len(sources) > 1 else text
    if sources[0] == "abs":
        return f"abs({_value(sources[1], bound)})"
    terms = []
    for coeff, arg in sources[1]:
        value = _value(arg, bound, nested=True)
        if coeff == 1.0:
            terms.append(f"+ {value}")
        elif coeff == -1.0:
            terms.append(f"- {value}")
        else:
            name = f"k{len(bound)}"
            bound[name] = coeff
            terms.append(f"+ {name} * {value}")
    text = " ".join(terms)
    return f"({text[2:] if text.startswith('+ ') else text})"
