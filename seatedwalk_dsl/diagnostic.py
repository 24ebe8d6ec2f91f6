"""Diagnostics: what every check reports, with a stable code.

Checks never raise on a user mistake; they append a `Diagnostic` and carry on, so
one `sw lint` run shows every problem at once. The codes below are part of the
product's contract (tests, editors and CI scripts match on them): add new ones,
never renumber.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable, Literal, NamedTuple

Severity = Literal["error", "warning"]

# code -> (severity, what it is about). The severity is the default; a few
# checks are errors in `sw run` and warnings in `sw lint` (SW701).
CODES: dict[str, tuple[Severity, str]] = {
    # the file itself
    "SW001": ("error", "syntax error"),
    "SW002": ("error", "file is not valid UTF-8"),
    "SW003": ("error", "file is binary"),
    "SW004": ("error", "file is too large"),
    "SW005": ("error", "file defines nothing"),
    "SW006": ("error", "used file cannot be read"),
    # names
    "SW101": ("error", "unknown joint or group"),
    "SW102": ("error", "unknown sensor"),
    "SW103": ("error", "unknown motion or sequence"),
    "SW104": ("error", "unknown or invalid robot description"),
    "SW105": ("error", "unknown unit"),
    "SW106": ("error", "`use` cycle"),
    "SW107": ("error", "duplicate state name"),
    "SW108": ("error", "duplicate motion or sequence name"),
    "SW109": ("error", "invalid group declaration"),
    "SW110": ("error", "motion without states"),
    "SW111": ("error", "statement given twice"),
    "SW112": ("error", "name reads as a repeat count"),
    "SW113": ("error", "invalid parameter declaration"),
    "SW114": ("error", "`sensor` named like a sensor, joint or group"),
    "SW115": ("error", "a joint moved or set twice in one state"),
    "SW121": ("error", "unknown exit target"),
    "SW122": ("error", "state named like an exit target"),
    "SW123": ("error", "unknown parameter"),
    "SW124": ("error", "unknown point"),
    "SW125": ("error", "unknown axis of a point"),
    "SW126": ("error", "target on an axis its point's chain does not control"),
    "SW127": ("error", "a point in `init` or `go`"),
    # units
    "SW201": ("error", "quantity without a unit"),
    "SW202": ("error", "step unit does not match the target"),
    "SW203": ("error", "threshold unit does not match the sensor"),
    "SW204": ("error", "invalid rate"),
    "SW205": ("error", "invalid state time bound"),
    "SW206": ("error", "init unit does not match the joint"),
    "SW207": ("error", "invalid balancer gains"),
    "SW208": ("error", "number too large"),
    "SW209": ("error", "invalid dwell (`for`)"),
    "SW210": ("error", "argument unit does not match the parameter"),
    "SW211": ("error", "a reading mixing units, or scaled by 0"),
    "SW212": ("error", "invalid taught value"),
    # joint limits and speeds
    "SW301": ("error", "initial posture outside joint limits"),
    "SW302": ("error", "threshold outside joint limits"),
    "SW303": ("warning", "step faster than the joint's maximum speed"),
    "SW304": ("error", "a point target that cannot take one step from init"),
    "SW305": ("warning", "threshold beyond what a point reaches from init"),
    # conditions that stepping cannot make true
    "SW401": ("error", "zero step"),
    "SW402": ("error", "step moves the sensor away from the threshold"),
    "SW403": ("error", "condition on a joint the state does not move"),
    # where exits lead
    "SW404": ("warning", "state never entered"),
    "SW405": ("error", "a loop that can never end"),
    "SW406": ("error", "dwell or `in` not shorter than the state's time bound"),
    "SW407": ("error", "one taught value compared with two readings"),
    "SW408": ("error", "taught value in an `on` exit"),
    "SW409": ("error", "parameter outside the limits of what it sets"),
    # sequences
    "SW501": ("error", "sequence cycle"),
    "SW502": ("error", "repeat count out of range"),
    "SW503": ("error", "empty sequence"),
    "SW504": ("error", "sequences nested too deeply"),
    "SW505": ("error", "a motion has errors with the arguments given"),
    # balancer
    "SW601": ("error", "state drives the balancer's joint"),
    "SW602": ("error", "robot has no buttock sensors"),
    "SW603": ("error", "unknown balancer"),
    # thresholds files
    "SW701": ("warning", "taught threshold has no value"),
    "SW702": ("error", "taught threshold has the wrong unit"),
    "SW703": ("warning", "threshold for a state that does not exist"),
    "SW704": ("warning", "thresholds taught from another version of the motion"),
    "SW705": ("error", "invalid thresholds file"),
    "SW706": ("error", "thresholds file is for another motion or robot"),
    "SW707": ("warning", "taught value for a fixed threshold"),
}


class Span(NamedTuple):
    """1-based line and column; the end is exclusive (as lark reports tokens).

    A named tuple: the parser makes one for every token and node, and a tuple is made
    twice as fast as a frozen dataclass.
    """

    line: int
    column: int
    end_line: int
    end_column: int

    @staticmethod
    def point(line: int, column: int) -> "Span":
        return Span(line, column, line, column + 1)

    def to(self, other: "Span") -> "Span":
        return Span(self.line, self.column, other.end_line, other.end_column)



@dataclass(frozen=True, slots=True)
class Diagnostic:
    code: str
    severity: Severity
    message: str
    filename: str
    span: Span
    help: str | None = None

    def sort_key(self) -> tuple:
        # the message too: diagnostics are deduplicated through a set, whose order of two
        # at one place with one code would otherwise change from run to run
        return (self.filename, self.span.line, self.span.column, self.code, self.message)


def make(code: str, message: str, filename: str, span: Span, help: str | None = None,
         severity: Severity | None = None) -> Diagnostic:
    return Diagnostic(code, severity or CODES[code][0], message, filename, span, help)


HIDDEN_HELP = ("diagnostics quote only `.sw` and `.yaml` files (named so after following "
               "symlinks); is this the right file?")


def hide_content(d: Diagnostic) -> Diagnostic:
    """`d` without a word of the file's content: for files that are not ours by name.

    The message becomes what the code is about; the position is kept, shortened to a
    point (the length of a token would tell something too).
    """
    return Diagnostic(d.code, d.severity, f"{CODES[d.code][1]} (the file's content is not shown)",
                      d.filename, Span.point(d.span.line, d.span.column), HIDDEN_HELP)


def has_errors(diagnostics: Iterable[Diagnostic]) -> bool:
    return any(d.severity == "error" for d in diagnostics)


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    """A `help:` text naming the closest candidate, or None."""
    pool = list(candidates)
    # Case slips (`lk-p` for `lK-p`) are the commonest typo with these names.
    folded = [c for c in pool if c.lower() == name.lower()]
    close = folded or difflib.get_close_matches(name, pool, n=1, cutoff=0.6)
    return f"did you mean `{close[0]}`?" if close else None


def number_text(text: str) -> str:
    """A number as written, for a message: shortened if it is absurdly long."""
    return text if len(text) <= 24 else f"{text[:12]}…({len(text):,} characters)"
