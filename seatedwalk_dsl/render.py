"""Diagnostics as text for people (`full`, `concise`) and as JSON for tools.

The formats are modelled on ruff's: `full` shows the
code, the message, ` --> file:line:col`, the source line with a caret underline
and `help:`; `concise` is one `file:line:col: CODE message` line; `json` is an
array of objects with `code`, `severity`, `message`, `filename`, `location`,
`end_location` (1-based rows and columns, end exclusive) and `help`.
"""

from __future__ import annotations

import json
import re
from typing import Iterable, Mapping

from .diagnostic import Diagnostic
from .source import Source

FORMATS = ("full", "concise", "json")

# What must never reach a terminal raw from a file, a file name or a message: control
# characters (escape sequences retitle, recolour or clear the terminal), DEL, the C1
# controls, line and paragraph separators, and the bidirectional overrides that make text
# read otherwise than it is; and lone surrogates (from a `\ud800` escape in a JSON log), which no
# terminal encoding can print.
_UNSAFE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069"
                     "\ud800-\udfff]")


def printable(text: str) -> str:
    """`text` with every unsafe character shown as an escape (`\\x1b`, `\\u202e`); tabs
    and line ends are kept."""
    return _UNSAFE.sub(lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 0x100
                       else f"\\u{ord(m[0]):04x}", text)


def concise(d: Diagnostic) -> str:
    return printable(f"{d.filename}:{d.span.line}:{d.span.column}: {d.code} {d.message}")


def full(d: Diagnostic, source: Source | None) -> str:
    lines = [printable(f"{d.severity}[{d.code}]: {d.message}"),
             printable(f" --> {d.filename}:{d.span.line}:{d.span.column}")]
    text = source.line(d.span.line) if source is not None else ""
    if source is not None and text.strip():
        number = str(d.span.line)
        pad = " " * len(number)
        shown = printable(text.expandtabs(4))
        # the caret under what the columns point at, in the line as shown (escapes widen it)
        start = len(printable(text[:d.span.column - 1].expandtabs(4)))
        if d.span.end_line == d.span.line:
            end = len(printable(text[:d.span.end_column - 1].expandtabs(4)))
        else:
            end = len(shown)
        width = max(1, end - start)
        lines += [f"{pad} |", f"{number} | {shown}", f"{pad} | {' ' * start}{'^' * width}",
                  f"{pad} |"]
    if d.help:
        lines.append(printable(f"help: {d.help}"))
    return "\n".join(lines)


def as_json(diagnostics: Iterable[Diagnostic]) -> str:
    return json.dumps([{
        "code": d.code,
        "severity": d.severity,
        "message": d.message,
        "filename": d.filename,
        "location": {"row": d.span.line, "column": d.span.column},
        "end_location": {"row": d.span.end_line, "column": d.span.end_column},
        "help": d.help,
    } for d in diagnostics], indent=2)


def summary(diagnostics: list[Diagnostic], files: int) -> str:
    errors = sum(d.severity == "error" for d in diagnostics)
    warnings = len(diagnostics) - errors
    checked = f"{files} file{'s' if files != 1 else ''} checked"
    if not diagnostics:
        return f"All checks passed ({checked})."
    parts = []
    if errors:
        parts.append(f"{errors} error{'s' if errors != 1 else ''}")
    if warnings:
        parts.append(f"{warnings} warning{'s' if warnings != 1 else ''}")
    return f"Found {' and '.join(parts)} ({checked})."


def render(diagnostics: list[Diagnostic], fmt: str, sources: Mapping[str, Source],
           files: int) -> str:
    if fmt == "json":
        return as_json(diagnostics)
    if fmt == "concise":
        body = [concise(d) for d in diagnostics]
    else:
        body = [full(d, sources.get(d.filename)) + "\n" for d in diagnostics]
    return "\n".join(body + [summary(diagnostics, files)])
