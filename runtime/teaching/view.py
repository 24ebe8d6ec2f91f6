"""What a teaching panel shows: a motion's states as the operator sees them (`view_for`),
the view updated every tick (`View`), and which exits may be demonstrated."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from seatedwalk_dsl import ir

from ..program import MotionCode, StateCode


@dataclass
class View:
    """What a panel shows; updated every tick."""

    motion: str
    # per state (`view_for`): name, target, sensor, op, unit, target_unit, lower, upper,
    # step, taught (the primary value), values (every key's), targets, exits, exit, alone
    states: list[dict]
    index: int = 0
    exit: int | None = None  # the exit being demonstrated; None: the state runs by itself
    u: float = 0.0
    target_u: float = 0.0
    # the slider's range in the state being taught: its first target's limits, a point's
    # reach from where the state began (its `states` entry has the reach from init)
    lower: float = math.nan
    upper: float = math.nan
    s: float = math.nan  # the reading of the demonstrated exit's first taught comparison
    readings: dict[str, float] = field(default_factory=dict)  # every taught key's, this tick
    drives: list[float] = field(default_factory=list)  # every target's value
    sensors: dict[str, float] = field(default_factory=dict)
    joints: dict[str, float] = field(default_factory=dict)  # the commanded angles
    pose: dict | None = None
    time: float = 0.0
    tick: int = 0
    phase: str = "p_init"  # p_init, replay, teaching, running, done, stopped, fault
    message: str = ""


def alone(state: StateCode) -> bool:
    """Whether a state runs by itself while teaching: a posture state, or one with
    nothing to teach (every threshold fixed)."""
    return state.go is not None or not any(e.taught for e in state.exits)


def exit_problem(info: dict, k: int) -> str | None:
    """Why exit `k` of a state (`view_for`'s entry) cannot be demonstrated, or None."""
    name, found = info["name"], info["exits"]
    if info["alone"]:
        return f"`{name}` runs by itself: there is no exit to choose"
    if not 0 <= k < len(found):
        return (f"`{name}` has {len(found)} exit{'s' if len(found) != 1 else ''}: there is no "
                f"exit {k + 1}")
    if not found[k]["keys"]:
        return (f"exit {k + 1} of `{name}` (`{found[k]['text']}`) has no taught value: "
                f"*next* would record nothing; choose an exit with `C`")
    return None


def view_for(motion: MotionCode, ir_motion, taught: dict[str, float]) -> View:
    """The panel's description of a motion's states (from the IR: names, units, limits,
    exits); `taught` the values already known, by key."""
    states = []
    for code, state in zip(motion.states, ir_motion.states):
        primary = state.primary
        keys = state.taught()
        key = primary.threshold.key(state.name) if primary is not None and \
            primary.threshold.kind == "taught" else None
        found = []
        for e, exit_code in zip(state.exits, code.exits):
            seen = [c for c in ir.comparisons(e.condition) if c.threshold.kind == "taught"]
            ekeys = list(dict.fromkeys(c.threshold.key(state.name) for c in seen))
            found.append({
                "text": exit_code.text + ("" if e.goto == "next" else f" -> {e.goto}"),
                "to": e.goto, "keys": ekeys,
                "taught": [{"key": k, "sensor": keys[k].sensor.name, "op": keys[k].op,
                            "unit": keys[k].sensor.unit} for k in ekeys]})
        is_alone = alone(code)
        default = None if is_alone else code.primary_exit if code.primary_exit is not None \
            and found[code.primary_exit]["keys"] else next(
                k for k, e in enumerate(found) if e["keys"])
        values = {k: taught.get(k) for k in keys}
        states.append({
            "name": state.name, "target": state.target.name,
            "sensor": primary.sensor.name if primary is not None else "",
            "op": primary.op if primary is not None else "",
            "unit": primary.sensor.unit if primary is not None else "",
            "target_unit": state.target.unit, "lower": state.target.lower,
            "upper": state.target.upper, "step": state.step.value,
            "key": key, "taught": values.get(key) if key else None,
            "scale": primary.threshold.scale if key else 1.0,
            "offset": primary.threshold.offset if key else 0.0,
            "values": values,
            "targets": [{"name": t.name, "unit": t.unit, "lower": t.lower, "upper": t.upper,
                         "step": q.value} for t, q in state.drives],
            "exits": found, "exit": default, "alone": is_alone,
            "go": state.go is not None})
    return View(motion.name, states)
