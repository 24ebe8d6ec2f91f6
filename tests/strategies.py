"""Hypothesis strategies: valid `.sw` programs written in many ways, and mutations.

A generated program is valid by construction: names, units and limits fit the built-in
robot; every comparison on a joint lies ahead of its state's step; a state compares with
the taught `C` once at most, and an `on` exit never; a `for` is shorter than its state's
time bound (`within`, else the robot's); `->` leads to a state of the motion or to
`next`, `loop`, `stop`, `fail`, and each state's first exit leads forward (to `next`, a
later state, `loop` or `stop`), so that every motion can end. Spacing, line breaks,
comments, parentheses and unit spellings vary, so that the parser, the checker and `fmt`
see the forms users write; so do the exits (several `until`, `for`, `->`, `within ->`,
`at limit`, conditions with `and`, `or` and parentheses, `on` statements) and the rest of
the second edition: parameters (declared with defaults, standing for a threshold, a step
or a dwell, passed by sequences), `sensor NAME = EXPR` readings with `abs()`, `k *`, `+`,
`-`, taught values `C_name`, `k * C`, `C + P`, a second target in a state, and `go`
posture states (slow enough from anywhere within the joint limits). Task space too: a
motion may move named points (`lfoot.x := u step +1 cm`, in m, cm or mm, slow enough and
with room for a step from its init, which then sets only the points' chains, to their
seated angles), read them (its own target ahead of its step, within its reach; `com.x`,
which every joint moves, either way), and any motion may read them through a `sensor`.
"""

from __future__ import annotations

import re
import string

from hypothesis import strategies as st

from seatedwalk_dsl import kinematics
from seatedwalk_dsl.robot import builtin

ROBOT = builtin("musashi_olegs")
KEYWORDS = {"motion", "end", "robot", "rate", "balance", "init", "state", "step", "until",
            "within", "group", "use", "sequence", "u", "C", "for", "and", "or", "on", "at",
            "limit", "go", "in", "sensor", "abs"}
GOTO_WORDS = ["next", "loop", "stop", "fail"]  # a state may not take one (SW122)
FORCES = {"F_foot": "N", "F_lfoot": "N", "F_rfoot": "N", "F_lhip": "raw", "F_rhip": "raw"}
TARGETS = ["T-p", "T-y", "K-p", "lK-p", "rK-p", "H-p", "lH-p", "rH-p", "H-r", "lH-y", "rK-y"]

# Task space: each point target's largest step (m) a tick, slow enough for its chain at the
# highest generated rate (6 Hz), and the reach (m) from the seated posture, a centimetre in.
POINT_STEPS = {"lfoot.x": 0.02, "lfoot.z": 0.02, "rfoot.x": 0.02, "rfoot.z": 0.02,
               "torso.x": 0.02, "com.x": 0.01}
POINT_JOINTS = sorted({j for p in ROBOT.body.points.values() for j in p.chain})
_MODEL = kinematics.model(ROBOT)
_SEATED = [ROBOT.joints[j].default for j in _MODEL.joints]
REACH = {t: tuple(v + d for v, d in zip(_MODEL.reach(*t.split("."), _SEATED), (0.01, -0.01)))
         for t in POINT_STEPS}
LENGTHS = {"m": 1.0, "cm": 100.0, "mm": 1000.0}  # a length in metres, in each unit

# not keywords, and not `x2`-like: those read as repeat counts in a sequence (SW112)
names = st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True).filter(
    lambda n: n not in KEYWORDS and n not in GOTO_WORDS and not re.fullmatch(r"x[0-9]+", n))
# the new keywords name states too: they are keywords only where the grammar takes them
state_names = st.one_of(names, names, names,
                        st.sampled_from(["on", "for", "and", "or", "at", "limit", "go", "in",
                                         "sensor", "abs"]))
# A motion's parameters, when it has them: a force threshold, a step size, a dwell.
PARAMS = {"load": ("N", 0.0, 100.0), "stride": ("deg", 0.5, 5.0), "hold": ("s", 0.1, 0.5)}
# `sensor` readings a motion may define, in raw units (buttock) or newtons (feet)
READINGS = {"imbalance": ("F_lhip - F_rhip", "raw"), "spread": ("abs(F_lhip - F_rhip)", "raw"),
            "feet": ("F_lfoot + F_rfoot", "N"), "half": ("0.5 * F_foot", "N"),
            "stance": ("lfoot.x - rfoot.x", "m")}
RANGES = {"raw": (0.0, 4.0), "N": (0.0, 100.0), "m": (-0.3, 0.3)}  # a threshold, by unit
comment_text = st.text(alphabet=string.ascii_letters + string.digits + " _-.,:=<>()'\"#é—",
                       max_size=30)


@st.composite
def gap(draw, newline_ok: bool = False) -> str:
    """Whitespace between two tokens."""
    choices = [" ", "  ", "\t", " \t "]
    if newline_ok:
        choices += ["\n    ", "\n\n  "]
    return draw(st.sampled_from(choices))


@st.composite
def number(draw, lower: float, upper: float, signed: bool = False) -> tuple[str, float]:
    value = draw(st.floats(lower, upper, allow_nan=False).map(lambda v: round(v, 2)))
    text = f"{value:g}" if draw(st.booleans()) else repr(value)
    if signed and value > 0 and draw(st.booleans()):
        text = "+" + text
    return text, float(text)


def members(name: str, groups: dict) -> tuple[tuple[str, int], ...]:
    if name in POINT_STEPS:  # a point target moves its chain
        return tuple((j, 1) for j in ROBOT.body.points[name.split(".")[0]].chain)
    if name in ROBOT.joints:
        return ((name, 1),)
    if name in groups:
        return groups[name]
    return ROBOT.members(name)


@st.composite
def quantity(draw, value_text: str, unit: str) -> str:
    """A quantity with its unit, sometimes written without the space (`38N`)."""
    sep = "" if draw(st.booleans()) and not value_text.endswith(".") else draw(gap())
    return value_text + sep + unit


@st.composite
def comparison(draw, target: str, mem, step: float, taught: list, extra: dict | None = None
               ) -> str:
    """`SENSOR OP THRESHOLD` that can come true while the state steps: a force (or a
    reading of the motion's), either way, or the target's own (first) joint, ahead of the
    step. A taught value while `taught[0]` (used up); `taught[1]`: the names taken, each
    by one sensor. `extra`: the motion's parameters and readings."""
    extra = extra or {"params": {}, "readings": {}}
    if extra.get("forces_only") or draw(st.booleans()):  # a force sensor: any direction
        forces = {**FORCES, **{n: u for n, (_, u) in extra["readings"].items()}}
        sensor = draw(st.sampled_from(sorted(forces)))
        if draw(st.integers(0, 5)) == 0:
            sensor = f"abs({sensor})"
        op = draw(st.sampled_from(["<=", ">="]))
        unit = forces[sensor.removeprefix("abs(").removesuffix(")")]
        lo, hi = RANGES[unit]
        g = lambda: draw(gap())  # noqa: E731
        if taught[0] and draw(st.booleans()):  # a taught value, maybe named, scaled, shifted
            taught[0] -= 1
            # one name per sensor: the one this sensor has, else one no sensor has
            mine = [n for n, other in taught[1].items() if other == sensor]
            free = [n for n in ("C", "C_load", "C_reach") if n not in taught[1]]
            name = mine[0] if mine else draw(st.sampled_from(free))
            taught[1][name] = sensor
            form = draw(st.integers(0, 3))
            if form == 1:
                name = f"{draw(number(0.5, 2))[0]}{g()}*{g()}{name}"
            elif form == 2:
                params = [p for p, (u, _, _) in extra["params"].items() if u == unit]
                offset = draw(st.sampled_from(params)) if params and draw(st.booleans()) \
                    else draw(quantity(draw(number(0, 5))[0], unit))
                name = f"{name}{g()}{draw(st.sampled_from(['+', '-']))}{g()}{offset}"
            return f"{sensor}{g()}{op}{g()}{name}"
        params = [p for p, (u, _, _) in extra["params"].items() if u == unit]
        if params and draw(st.booleans()):
            return f"{sensor}{g()}{op}{g()}{draw(st.sampled_from(params))}"
        return f"{sensor}{g()}{op}{g()}{draw(quantity(draw(number(lo, hi))[0], unit))}"
    else:  # the target's own (first) joint: the condition must lie ahead of the step
        joint, sign = mem[0]
        sensor = target if draw(st.booleans()) or target not in ROBOT.joints else joint
        op = ">=" if step > 0 else "<="
        unit, (lo, hi) = "deg", ROBOT.u_range(((joint, sign),) if sensor == joint else mem)
        if sensor == joint and sign < 0:
            op = "<=" if op == ">=" else ">="
    threshold = None
    if taught[0] and draw(st.booleans()) and taught[1].get("C", sensor) == sensor:
        threshold, taught[0], taught[1]["C"] = "C", taught[0] - 1, sensor
    threshold = threshold or draw(quantity(draw(number(lo, hi))[0], unit))
    g = lambda: draw(gap())  # noqa: E731
    return f"{sensor}{g()}{op}{g()}{threshold}"


@st.composite
def length(draw, metres: float) -> str:
    """A length given in metres, written in m, cm or mm."""
    unit = draw(st.sampled_from(sorted(LENGTHS)))
    value = round(metres * LENGTHS[unit], 4 if unit == "m" else 2)
    return draw(quantity(f"{value:g}", unit))


@st.composite
def point_comparison(draw, target: str, step: float, taught: list, extra: dict) -> str:
    """A comparison in a state of a point target: the target's own coordinate ahead of its
    step and within its reach (or a taught `C`), `com.x` (every joint moves it) either
    way, or a force."""
    g = lambda: draw(gap())  # noqa: E731
    kind = draw(st.integers(0, 3))
    if kind == 0:
        return draw(comparison("", (), 0, taught, {**extra, "forces_only": True}))
    if kind == 1 and target != "com.x":
        lo, hi = REACH["com.x"]
        return f"com.x{g()}{draw(st.sampled_from(['<=', '>=']))}{g()}" \
            f"{draw(length(draw(st.floats(lo, hi))))}"
    op = ">=" if step > 0 else "<="
    if taught[0] and draw(st.booleans()) and taught[1].get("C", target) == target:
        taught[0], taught[1]["C"] = taught[0] - 1, target
        return f"{target}{g()}{op}{g()}C"
    return f"{target}{g()}{op}{g()}{draw(length(draw(st.floats(*REACH[target]))))}"


@st.composite
def point_head(draw, groups: dict, balance: bool) -> tuple[str, str, float]:
    """`POINT.AXIS := u step Q` and maybe a second target (a point or a joint, its own
    joints): (the text, the first target, its step in m)."""
    g = lambda: draw(gap())  # noqa: E731
    target = draw(st.sampled_from(sorted(POINT_STEPS)))
    step = draw(st.floats(0.001, POINT_STEPS[target])) * draw(st.sampled_from([1, -1]))
    step_text = draw(length(step))
    if not step_text.startswith("-") and draw(st.booleans()):
        step_text = "+" + step_text
    head = f"{target}{g()}:={g()}u{g()}step{g()}{step_text}"
    if draw(st.booleans()):  # not `com.x`: a comparison on it would read that target
        others = [t for t in (*POINT_STEPS, *TARGETS, *groups, *([] if balance else ["T-r"]))
                  if t != "com.x" and _disjoint(members(t, groups), members(target, groups))]
        other = draw(st.sampled_from(others))
        if other in POINT_STEPS:
            other_step = draw(length(draw(st.floats(0.001, POINT_STEPS[other]))))
        else:
            other_step = draw(quantity(draw(number(0.5, 5.0, signed=True))[0], "deg"))
        head += f",{draw(gap(newline_ok=True))}{other}{g()}:={g()}u{g()}step{g()}{other_step}"
    return head, target, step


@st.composite
def on_comparison(draw) -> str:
    """A comparison of an `on` exit: a force, a joint or a point against a fixed quantity
    (no state teaches an `on` exit's `C`)."""
    if draw(st.integers(0, 4)) == 0:
        point = draw(st.sampled_from(sorted(REACH)))
        return f"{point} {draw(st.sampled_from(['<=', '>=']))} " \
            f"{draw(length(draw(st.floats(*REACH[point]))))}"
    if draw(st.booleans()):
        sensor = draw(st.sampled_from(sorted(FORCES)))
        unit, lo, hi = FORCES[sensor], 0, 4.0 if FORCES[sensor] == "raw" else 100.0
    else:
        sensor = draw(st.sampled_from(sorted(ROBOT.joints)))
        unit, lo, hi = "deg", ROBOT.joints[sensor].lower, ROBOT.joints[sensor].upper
    op = draw(st.sampled_from(["<=", ">="]))
    return f"{sensor} {op} {draw(quantity(draw(number(lo, hi))[0], unit))}"


@st.composite
def condition(draw, leaf: st.SearchStrategy[str], depth: int = 0) -> tuple[str, str]:
    """Comparisons of `leaf` joined by `and` and `or`, and the operator that joins it at the
    top ("" if none does): an `or` inside an `and` is parenthesised, any part sometimes."""
    if depth >= 2 or draw(st.integers(0, 2)) > 0:
        text, top = draw(leaf), ""
    else:
        top = draw(st.sampled_from(["and", "or"]))
        parts = []
        for _ in range(draw(st.integers(2, 3))):
            part, inner = draw(condition(leaf, depth + 1))
            if (inner == "or" and top == "and") or draw(st.integers(0, 4)) == 0:
                part = draw(parenthesised(part))
            parts.append(part)
        text = parts[0]
        for part in parts[1:]:
            text += f"{draw(gap(newline_ok=True))}{top}{draw(gap(newline_ok=True))}{part}"
    if draw(st.integers(0, 6)) == 0:
        text, top = draw(parenthesised(text)), ""
    return text, top


@st.composite
def parenthesised(draw, text: str) -> str:
    inside = draw(st.sampled_from(["", " "]))
    return f"({inside}{text}{inside})"


@st.composite
def goto(draw, targets: list[str | None]) -> str:
    """` -> TARGET` (spaced or not), or nothing for None."""
    target = draw(st.sampled_from(targets))
    if target is None:
        return ""
    return f"{draw(st.sampled_from(['', ' ', '  ']))}->{draw(st.sampled_from(['', ' ']))}{target}"


@st.composite
def clause_gap(draw) -> str:
    """Between a state's clauses: a space, line breaks, comments."""
    return draw(st.sampled_from([" ", "\n        ", "\n    ", "\n\n        ",
                                 f"  # {draw(comment_text)}\n        ",
                                 f"\n        # {draw(comment_text)}\n        "]))


def _disjoint(a, b) -> bool:
    return not {j for j, _ in a} & {j for j, _ in b}


@st.composite
def state_line(draw, index: int, states: list[str], groups: dict, balance: bool,
               extra: dict | None = None) -> str:
    """A state: part one's form (one `until`, maybe `within`) or, half the time, the second
    edition's: exits, a second target, a parameter as the step, or a `go` posture."""
    extra = extra or {"params": {}, "readings": {}}
    targets = TARGETS + list(groups) + ([] if balance else ["T-r"])
    target = draw(st.sampled_from(targets))
    mem = members(target, groups)
    step_text, step = draw(number(0.5, 5.0, signed=True).filter(lambda t: t[1] != 0))
    if draw(st.booleans()):
        step_text, step = "-" + step_text.lstrip("+"), -step
    g = lambda: draw(gap())  # noqa: E731
    second = draw(st.booleans())
    step_written = draw(quantity(step_text, 'deg'))
    if second and "stride" in extra["params"] and draw(st.booleans()):
        step_written, step = "stride", extra["params"]["stride"][1]
    head = f"{target}{g()}:={g()}u{g()}step{g()}{step_written}"
    task = extra.get("points") and draw(st.booleans())  # a point target instead
    if task:
        head, target, step = draw(point_head(groups, balance))
        mem = members(target, groups)
    posture = second and not task and draw(st.integers(0, 4)) == 0
    go_in = None
    if second and not posture and not task and draw(st.booleans()):  # a second target
        other = draw(st.sampled_from(targets))
        if _disjoint(members(other, groups), mem):
            other_step = draw(number(0.5, 5.0, signed=True).filter(lambda t: t[1] != 0))[0]
            head += f",{draw(gap(newline_ok=True))}{other}{g()}:={g()}u{g()}step{g()}" \
                f"{draw(quantity(other_step, 'deg'))}"
    if posture:  # `go`: slow enough from anywhere within the limits (SW303)
        chosen = draw(st.lists(st.sampled_from(sorted(ROBOT.joints)), min_size=1, max_size=3,
                               unique=True))
        if balance:
            chosen = [j for j in chosen if j != "T-r"] or ["T-p"]
        settings = ", ".join(f"{j} = {draw(quantity(draw(number(ROBOT.joints[j].lower, ROBOT.joints[j].upper))[0], 'deg'))}"  # noqa: E501
                             for j in chosen)
        head = f"go{g()}{settings}"
        if draw(st.booleans()):
            go_in = draw(number(6, 20))
            head += f"{g()}in{g()}{draw(quantity(go_in[0], 's'))}"
        head += draw(goto([None, "next", "loop", "stop", *states[index + 1:]]))
    text = f"state{g()}{states[index]}:{g()}{head}"
    within = draw(number(1, 120)) if draw(st.booleans()) else None
    if within and posture and go_in and within[1] <= go_in[1]:
        within = None  # `in` must be shorter than the time bound (SW406)
    bound = within[1] if within else ROBOT.safety.state_timeout_s
    leaf = point_comparison(target, step, [2, {}], extra) if task else \
        comparison(target, mem, step, [2, {}], extra)
    if posture:  # a posture state's exits read forces only: its joints move every way
        leaf = comparison("", (), 0, [0, {}], {**extra, "forces_only": True})
    anywhere = [None, *states, *GOTO_WORDS]
    count = draw(st.integers(0 if posture else 1, 3)) if second else 1
    for i in range(count):
        clause = f"until{g()}{draw(condition(leaf))[0] if second else draw(leaf)}"
        if second and draw(st.booleans()):
            if "hold" in extra["params"] and bound > 1 and draw(st.booleans()):
                clause += f"{g()}for{g()}hold"
            else:
                dwell = draw(number(0.1, min(bound, 30) * 0.9))[0]
                clause += f"{g()}for{g()}{draw(quantity(dwell, 's'))}"
        if second:  # the first exit leads forward: the motion can end
            forward = [None, "next", "loop", "stop", *states[index + 1:]]
            clause += draw(goto(anywhere if i or posture else forward))
        text += draw(clause_gap()) + clause
    if within:
        text += f"{draw(clause_gap())}within{g()}{draw(quantity(within[0], 's'))}"
        text += draw(goto(anywhere)) if second else ""
    if second and not posture and draw(st.booleans()):
        text += f"{draw(clause_gap())}at{g()}limit{draw(goto(anywhere))}"
    return text


@st.composite
def on_line(draw, states: list[str]) -> str:
    """`on COND [for D] -> TARGET`, the target any."""
    text = f"on {draw(condition(on_comparison()))[0]}"
    if draw(st.booleans()):
        text += f" for {draw(quantity(draw(number(0.1, 30))[0], 's'))}"
    return text + draw(goto([*states, *GOTO_WORDS]))


@st.composite
def motion(draw, name: str, groups: dict) -> str:
    extra = {"params": {}, "readings": {}, "points": draw(st.integers(0, 2)) == 0}
    header = f"motion {name}"
    if draw(st.booleans()):  # parameters, with their defaults
        chosen = draw(st.lists(st.sampled_from(sorted(PARAMS)), min_size=1, unique=True))
        written = []
        for param in chosen:
            unit, lo, hi = PARAMS[param]
            text, value = draw(number(lo, hi))
            extra["params"][param] = (unit, value, text)
            written.append(f"{param}{draw(gap())}={draw(gap())}{draw(quantity(text, unit))}")
        header += "(" + ("," + draw(gap(newline_ok=True))).join(written) + ")"
    lines = [header]
    if draw(st.booleans()):
        lines.append("robot musashi_olegs")
    if draw(st.booleans()):
        lines.append(f"rate {draw(quantity(draw(number(1, 6))[0], 'Hz'))}")
    balance = draw(st.booleans())
    if balance:
        lines.append(f"balance buttock p {draw(number(0, 10))[0]} i {draw(number(0, 1))[0]}")
    if draw(st.booleans()):  # points move from the seated posture: room for every step
        pool = POINT_JOINTS if extra["points"] else sorted(ROBOT.joints)
        chosen = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=4, unique=True))
        parts = []
        for joint in chosen:
            j = ROBOT.joints[joint]
            value = f"{j.default:g}" if extra["points"] else draw(number(j.lower, j.upper))[0]
            parts.append(f"{joint} = {draw(quantity(value, 'deg'))}")
        lines.append("init " + ("," + draw(gap(newline_ok=True))).join(parts))
    for reading in draw(st.lists(st.sampled_from(sorted(READINGS)), max_size=2, unique=True)):
        expr, unit = READINGS[reading]
        extra["readings"][reading] = (expr, unit)
        lines.append(f"sensor {reading} = {expr}")
    states = draw(st.lists(state_names, min_size=1, max_size=6, unique=True))
    body = [draw(state_line(i, states, groups, balance, extra)) for i in range(len(states))]
    for _ in range(draw(st.integers(0, 2))):
        body.insert(draw(st.integers(0, len(body))), draw(on_line(states)))
    lines += body
    lines.append("end")
    return "\n".join(draw(decorate(line)) for line in lines)


@st.composite
def decorate(draw, line: str) -> str:
    """Indentation, a trailing comment, a comment or blank line before."""
    before = draw(st.sampled_from(["", "", "\n", f"# {draw(comment_text)}\n"]))
    after = f"  # {draw(comment_text)}" if draw(st.integers(0, 3)) == 0 else ""
    return before + draw(st.sampled_from(["", "    ", "\t"])) + line + after


@st.composite
def program(draw) -> str:
    """A whole valid file: groups, motions and sequences over them."""
    groups = {}
    parts = []
    if draw(st.booleans()):
        groups["HR"] = (("lH-r", 1), ("rH-r", -1))
        parts.append("group HR = lH-r, -rH-r")
    motion_names = draw(st.lists(names, min_size=1, max_size=3, unique=True))
    parts += [draw(motion(name, groups)) for name in motion_names]
    params = {name: dict(re.findall(r"(load|stride|hold)[ \t]*=[ \t]*[0-9.+-]+[ \t]*"
                                    r"(N|deg|s)", text.split("\n")[0]))
              for name, text in zip(motion_names, parts[-len(motion_names):])}
    if draw(st.booleans()):
        items = draw(st.lists(st.sampled_from(motion_names), min_size=1, max_size=4))
        seq_name = draw(names.filter(lambda n: n not in motion_names))
        body = "\n".join(f"    {i}{draw(arguments(params[i]))}"
                         + draw(st.sampled_from(["", " x1", " x3"])) for i in items)
        parts.append(f"sequence {seq_name}\n{body}\nend")
    return "\n\n".join(parts) + "\n"


@st.composite
def arguments(draw, params: dict[str, str]) -> str:
    """`(P = Q, ...)` for some of a motion's parameters (name -> unit), or nothing."""
    chosen = [p for p in sorted(params) if draw(st.booleans())]
    if not chosen:
        return ""
    return "(" + ", ".join(
        f"{p} = {draw(quantity(draw(number(*PARAMS[p][1:]))[0], params[p]))}"
        for p in chosen) + ")"


@st.composite
def mutated(draw) -> str:
    """A valid program with a few random edits: what a typo or a bad merge makes."""
    text = draw(program())
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 12)))
        edit = draw(st.sampled_from(["delete", "insert", "duplicate", "replace"]))
        junk = draw(st.text(alphabet=":=-+<>,.#\"xC0123 \n\tmotionendstate()afr\u00e9\x00",
                            max_size=6))
        if edit == "delete":
            text = text[:i] + text[j:]
        elif edit == "insert":
            text = text[:i] + junk + text[i:]
        elif edit == "duplicate":
            text = text[:i] + text[i:j] + text[i:]
        else:
            text = text[:i] + junk + text[j:]
    return text


@st.composite
def unitless(draw) -> str:
    """A valid program with some quantities' units left out (SW201), so that a number is
    followed by a word that may be a unit or a keyword (`5 for`, `5 and`, `5 at limit`)."""
    text = draw(program())
    units = list(re.finditer(r"(?<=[0-9.])[ \t]*(deg|Hz|raw|N|s|m|cm|mm)(?![A-Za-z0-9_-])",
                             text))
    if not units:
        return text
    chosen = draw(st.lists(st.sampled_from(range(len(units))), min_size=1, unique=True))
    for m in sorted((units[i] for i in chosen), key=lambda m: m.start(), reverse=True):
        text = text[:m.start()] + text[m.end():]
    return text
