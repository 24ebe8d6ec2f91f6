"""Units of the language: `deg`, `rad`, `N`, `raw`, `m`, `cm`, `mm`, `s`, `Hz`.

A quantity always carries its unit. Units of the same dimension convert (deg and
rad; m, cm and mm); nothing else does.
"""

from __future__ import annotations

import math
import re

# unit -> (dimension, factor to the dimension's base unit)
UNITS: dict[str, tuple[str, float]] = {
    "deg": ("angle", math.pi / 180.0),
    "rad": ("angle", 1.0),
    "N": ("force", 1.0),
    "raw": ("raw", 1.0),  # dimensionless FSR values
    "m": ("length", 1.0),  # task space: a point's coordinates
    "cm": ("length", 0.01),
    "mm": ("length", 0.001),
    "s": ("time", 1.0),
    "Hz": ("frequency", 1.0),
}

_NUMBER = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_QUANTITY = re.compile(rf"\s*({_NUMBER})\s*([A-Za-z]+)\s*")


def dimension(unit: str) -> str:
    return UNITS[unit][0]


def compatible(a: str, b: str) -> bool:
    return a in UNITS and b in UNITS and UNITS[a][0] == UNITS[b][0]


def convert(value: float, unit: str, to: str) -> float:
    """`value` in `unit` expressed in `to`; ValueError if they do not convert."""
    if unit == to:
        return value
    if not compatible(unit, to):
        raise ValueError(f"cannot convert {unit} to {to}")
    return value * UNITS[unit][1] / UNITS[to][1]


def parse_quantity(text: str) -> tuple[float, str]:
    """`"38N"`, `"38 N"` or `"-2.5 deg"` -> (value, unit), as given on a command line."""
    match = _QUANTITY.fullmatch(text)
    if not match:
        raise ValueError(f"not a quantity: {text!r} (write a number and a unit, e.g. 38N)")
    value, unit = float(match.group(1)), match.group(2)
    if unit not in UNITS:
        raise ValueError(f"unknown unit {unit!r} in {text!r} (units: {', '.join(UNITS)})")
    return value, unit


def format_value(value: float) -> str:
    """A float as a short literal: 90.0 -> '90', 51.3 -> '51.3'."""
    return f"{value:.6g}"


# The rates the engine keeps (its lateness is measured up to 1 kHz); below 0.01 Hz a
# tick is more than a minute and a half apart.
MIN_RATE_HZ, MAX_RATE_HZ = 0.01, 1000.0
RATE_HELP = (f"a rate is a positive number of Hz from {format_value(MIN_RATE_HZ)} to "
             f"{format_value(MAX_RATE_HZ)}")


def rate_problem(hz: float) -> str | None:
    """What is wrong with a control rate in Hz (a `rate` line or `--rate`), or None."""
    if not math.isfinite(hz):
        return "is not a finite number"
    if hz <= 0:
        return "is not positive"
    if hz < MIN_RATE_HZ:
        return f"is below the lowest rate, {format_value(MIN_RATE_HZ)} Hz"
    if hz > MAX_RATE_HZ:
        return f"is above the highest rate, {format_value(MAX_RATE_HZ)} Hz"
    return None
