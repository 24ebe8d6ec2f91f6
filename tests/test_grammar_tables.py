"""The shipped LALR tables (`grammars/sw_tables.py`) are those of the grammar as it is."""

from __future__ import annotations

import pytest

from seatedwalk_dsl import grammars, lalr, syntax
from seatedwalk_dsl.grammars import __main__ as generator, sw_tables

REMAKE = ("sw.lark changed since grammars/sw_tables.py was made: "
          "run python -m seatedwalk_dsl.grammars")
TEXT = "motion m\n rate 5 Hz # fast\nend\n"


def test_the_shipped_tables_were_made_from_the_shipped_grammar():
    assert grammars.shipped_tables() is not None, REMAKE


def test_the_shipped_tables_are_what_the_generator_makes_of_the_grammar_now():
    """Also after a lark upgrade, and never edited by hand."""
    assert generator.TARGET.read_text(encoding="utf-8") == generator.render(), REMAKE
    assert sw_tables.TABLES == lalr.tables_of(syntax.parser())


def _parse(driver) -> list:
    return driver.parse(TEXT, 0, len(TEXT), "start", [])


def test_a_process_loads_the_tables_and_builds_no_parser(monkeypatch):
    def refuse():
        raise AssertionError("the grammar was built")

    monkeypatch.setattr(syntax, "parser", refuse)
    assert _parse(syntax._driver.__wrapped__()) == _parse(syntax._driver())  # a new driver


def test_a_grammar_edited_since_is_built_from_the_grammar(monkeypatch):
    """A developer who edits sw.lark gets its parser before making the tables anew."""
    built, build = [], syntax.parser.__wrapped__

    def parser():
        built.append(1)
        return build()

    monkeypatch.setattr(sw_tables, "GRAMMAR_SHA256", "stale")
    monkeypatch.setattr(syntax, "parser", parser)
    assert grammars.shipped_tables() is None
    assert _parse(syntax._driver.__wrapped__()) == _parse(syntax._driver())
    assert built == [1]


def test_the_scanner_guard_runs_on_the_shipped_tables():
    tables = dict(sw_tables.TABLES)
    tables["terminals"] = tuple(t for t in tables["terminals"] if t[0] != "REPEAT")
    with pytest.raises(lalr.GrammarMismatch, match=r"scanned but not in the grammar \['REPEAT'\]"):
        lalr.Driver(tables, syntax._Build())
