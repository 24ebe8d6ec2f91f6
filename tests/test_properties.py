"""Property tests for the parser, the checker and the formatter."""

from __future__ import annotations

import os
import tempfile
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from lark.exceptions import UnexpectedInput, UnexpectedToken

from seatedwalk_dsl import ir, syntax
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.fmt import format_module
from seatedwalk_dsl.render import render
from seatedwalk_dsl.source import Source
from strategies import mutated, program, unitless

# In CI (CI=true) the examples are the same every run, so a submission's result does not
# depend on luck; locally they are new each run, and SW_EXAMPLES=2000 explores further.
SETTINGS = settings(max_examples=int(os.environ.get("SW_EXAMPLES", "150")), deadline=None,
                    derandomize=bool(os.environ.get("CI")),
                    suppress_health_check=[HealthCheck.too_slow])
_reference = syntax.reference_parser()


def compile_text(text: str | bytes, name: str = "p.sw"):
    """Write to a fresh folder and compile; (program, diagnostics, sources)."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
        loader = Loader()
        program_, diagnostics = loader.program(path)
        return program_, diagnostics, loader.sources


def fmt(text: str) -> str:
    module, errors = syntax.parse(Source("p.sw", text))
    assert errors == []
    return format_module(module, Source("p.sw", text))


def shape(text: str):
    """The nodes of `text` as plain data without their spans: what `fmt` must keep."""
    def plain(node):
        if isinstance(node, (list, tuple)) and not hasattr(node, "_fields"):
            return [plain(n) for n in node]
        if hasattr(node, "__dataclass_fields__"):
            return (type(node).__name__, *(plain(getattr(node, f)) for f in
                                           node.__dataclass_fields__ if not f.endswith("span")))
        return node

    return plain(syntax.parse(Source("p.sw", text))[0].items)


def comments(text: str) -> Counter:
    module, _ = syntax.parse(Source("p.sw", text))
    return Counter(c.text.rstrip() for c in module.comments)


@SETTINGS
@given(program())
@pytest.mark.slow
def test_valid_programs_check_clean(text):
    compiled, diagnostics, _ = compile_text(text)
    errors = [f"{d.code} {d.message}" for d in diagnostics if d.severity == "error"]
    assert errors == [] and compiled is not None, text


@SETTINGS
@given(program())
@pytest.mark.slow
def test_fmt_round_trip(text):
    once = fmt(text)
    assert fmt(once) == once  # idempotent
    assert comments(once) == comments(text)  # every comment kept
    assert shape(once) == shape(text)  # the same nodes, spans aside
    before, _, _ = compile_text(text)
    after, _, _ = compile_text(once)
    assert ir.comparable(before) == ir.comparable(after)


@SETTINGS
@given(st.one_of(program(), mutated(), unitless()))
@pytest.mark.slow
def test_parser_agrees_with_larks(text):
    """Our driver and lexer give the nodes (positions included) that `_Build` makes of
    lark's own parse tree with its contextual lexer, and fail where it fails.

    One difference is by design: a keyword is a whole word for us, while lark's lexer,
    where only the keyword can come next, also takes it from the front of a longer word
    (`untilK-p` as `until K-p`). So we may reject what lark accepts, never the reverse.
    """
    try:
        expected = syntax.reference_nodes(text, _reference)
    except UnexpectedInput:
        expected = None
    module, errors = syntax.parse(Source("p.sw", text))
    if errors:
        assert expected is None or _glued_keyword(text), text
    else:
        assert expected is not None, text
        assert module.items == expected, text


@SETTINGS
@given(mutated())
@pytest.mark.slow
def test_what_a_syntax_error_expects_is_what_larks_parser_accepts(text):
    """The terminals an error lists are those that can come next (lark's `accepts()`), not
    every terminal of the LALR row (which also reduces on some that cannot)."""
    try:
        syntax._driver().parse(text, 0, len(text), "start", [])
        return
    except UnexpectedToken as err:
        ours = err
    except UnexpectedInput:
        return
    try:
        _reference.parse(text, start="start")
    except UnexpectedToken as err:
        if err.token.start_pos == ours.token.start_pos:  # else a glued keyword (below)
            assert set(ours.expected) == err.interactive_parser.accepts(), text
    except UnexpectedInput:  # lark's contextual lexer split a glued keyword (`within0`)
        assert _glued_keyword(text), text  # and stopped at a character further on


def _glued_keyword(text: str) -> bool:
    import re

    keywords = ("motion|end|robot|rate|balance|init|state|step|until|within|group|use|sequence"
                "|for|and|or|on|at|limit")
    return re.search(rf"(?<![A-Za-z0-9_-])({keywords}|u|C)[A-Za-z0-9_]", text) is not None


def assert_spans_inside(diagnostics, sources):
    for d in diagnostics:
        source = sources.get(d.filename)
        if source is None:  # not decodable: the position of the first bad byte
            assert d.code in ("SW002", "SW003") and d.span.line >= 1, d
            continue
        s = d.span
        assert 1 <= s.line <= s.end_line <= source.line_count, d
        assert 1 <= s.column <= len(source.line(s.line)) + 1, d
        assert 1 <= s.end_column <= len(source.line(s.end_line)) + 1, d
        assert (s.end_line, s.end_column) >= (s.line, s.column), d


@SETTINGS
@given(mutated())
@pytest.mark.slow
def test_mutated_programs_never_crash(text):
    _, diagnostics, sources = compile_text(text)
    assert_spans_inside(diagnostics, sources)
    for fmt_name in ("full", "concise", "json"):
        render(diagnostics, fmt_name, sources, 1)


@SETTINGS
@given(st.binary(max_size=400))
def test_random_bytes_never_crash(data):
    _, diagnostics, sources = compile_text(data)
    assert diagnostics  # random bytes are never a motion
    assert_spans_inside(diagnostics, sources)
