"""Hypothesis strategies: valid `.sw` programs written in many ways, and mutations.

A generated program is valid by construction (names, units, limits and step
directions fit the built-in robot), but spacing, line breaks, comments and
unit spellings vary, so that the parser, the checker and `fmt` see the forms
users write.
"""

from __future__ import annotations

import re
import string

from hypothesis import strategies as st

from seatedwalk_dsl.robot import builtin

ROBOT = builtin("musashi_olegs")
KEYWORDS = {"motion", "end", "robot", "rate", "balance", "init", "state", "step", "until",
            "within", "group", "use", "sequence", "u", "C"}
FORCES = {"F_foot": "N", "F_lfoot": "N", "F_rfoot": "N", "F_lhip": "raw", "F_rhip": "raw"}
TARGETS = ["T-p", "T-y", "K-p", "lK-p", "rK-p", "H-p", "lH-p", "rH-p", "H-r", "lH-y", "rK-y"]

# not keywords, and not `x2`-like: those read as repeat counts in a sequence (SW112)
names = st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True).filter(
    lambda n: n not in KEYWORDS and not re.fullmatch(r"x[0-9]+", n))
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
def state_line(draw, name: str, groups: dict, balance: bool) -> str:
    targets = TARGETS + list(groups) + ([] if balance else ["T-r"])
    target = draw(st.sampled_from(targets))
    mem = members(target, groups)
    lower, upper = ROBOT.u_range(mem)
    step_text, step = draw(number(0.5, 5.0, signed=True).filter(lambda t: t[1] != 0))
    if draw(st.booleans()):
        step_text, step = "-" + step_text.lstrip("+"), -step
    q = draw(quantity(step_text, "deg"))
    if draw(st.booleans()):  # a force sensor: any direction
        sensor = draw(st.sampled_from(sorted(FORCES)))
        op = draw(st.sampled_from(["<=", ">="]))
        top = 4.0 if FORCES[sensor] == "raw" else 100.0
        threshold = ("C" if draw(st.booleans())
                     else draw(quantity(draw(number(0, top))[0], FORCES[sensor])))
    else:  # the target's own (first) joint: the condition must lie ahead of the step
        joint, sign = mem[0]
        sensor = target if draw(st.booleans()) or target not in ROBOT.joints else joint
        op = ">=" if step > 0 else "<="
        lo, hi = ROBOT.u_range(((joint, sign),)) if sensor == joint else (lower, upper)
        if sensor == joint and sign < 0:
            op = "<=" if op == ">=" else ">="
        threshold = "C" if draw(st.booleans()) else draw(quantity(draw(number(lo, hi))[0], "deg"))
    within = ""
    if draw(st.booleans()):
        within = f" within {draw(quantity(draw(number(1, 120))[0], 's'))}"
    g = lambda: draw(gap())  # noqa: E731
    return (f"state{g()}{name}:{g()}{target}{g()}:={g()}u{g()}step{g()}{q}{g()}until{g()}"
            f"{sensor}{g()}{op}{g()}{threshold}{within}")


@st.composite
def motion(draw, name: str, groups: dict) -> str:
    lines = [f"motion {name}"]
    if draw(st.booleans()):
        lines.append("robot musashi_olegs")
    if draw(st.booleans()):
        lines.append(f"rate {draw(quantity(draw(number(1, 6))[0], 'Hz'))}")
    balance = draw(st.booleans())
    if balance:
        lines.append(f"balance buttock p {draw(number(0, 10))[0]} i {draw(number(0, 1))[0]}")
    if draw(st.booleans()):
        chosen = draw(st.lists(st.sampled_from(sorted(ROBOT.joints)), min_size=1, max_size=4,
                               unique=True))
        parts = []
        for joint in chosen:
            j = ROBOT.joints[joint]
            parts.append(f"{joint} = {draw(quantity(draw(number(j.lower, j.upper))[0], 'deg'))}")
        lines.append("init " + ("," + draw(gap(newline_ok=True))).join(parts))
    states = draw(st.lists(names, min_size=1, max_size=6, unique=True))
    lines += [draw(state_line(s, groups, balance)) for s in states]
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
    if draw(st.booleans()):
        items = draw(st.lists(st.sampled_from(motion_names), min_size=1, max_size=4))
        seq_name = draw(names.filter(lambda n: n not in motion_names))
        body = "\n".join(f"    {i}" + draw(st.sampled_from(["", " x1", " x3"])) for i in items)
        parts.append(f"sequence {seq_name}\n{body}\nend")
    return "\n\n".join(parts) + "\n"


@st.composite
def mutated(draw) -> str:
    """A valid program with a few random edits: what a typo or a bad merge makes."""
    text = draw(program())
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        j = draw(st.integers(i, min(len(text), i + 12)))
        edit = draw(st.sampled_from(["delete", "insert", "duplicate", "replace"]))
        junk = draw(st.text(alphabet=":=-+<>,.#\"xC0123 \n\tmotionendstate\u00e9\x00", max_size=6))
        if edit == "delete":
            text = text[:i] + text[j:]
        elif edit == "insert":
            text = text[:i] + junk + text[i:]
        elif edit == "duplicate":
            text = text[:i] + text[i:j] + text[i:]
        else:
            text = text[:i] + junk + text[j:]
    return text
