"""The grammar of the `.sw` language (`sw.lark`) and its LALR tables (`sw_tables.py`).

lark takes tens of milliseconds to build the tables from the grammar, a good part of a
one-file `sw lint`: they ship, made by `python -m seatedwalk_dsl.grammars` (as plain
literals: never a pickle, which loading would run), with the sha256 of the grammar they
were made from. A grammar edited since is noticed at load: its tables are then built
from it, and a test says to make them anew.
"""

import hashlib
from importlib import resources

GRAMMAR = "sw.lark"


def grammar_sha256() -> str:
    """The sha256 of the grammar's text (UTF-8, lines ending in `\\n`)."""
    text = resources.files(__name__).joinpath(GRAMMAR).read_text(encoding="utf-8")
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def shipped_tables() -> dict | None:
    """The tables of `sw_tables.py` (as `lalr.tables_of` makes them) if they were made from
    the grammar as it is now, else None."""
    from . import sw_tables

    return sw_tables.TABLES if sw_tables.GRAMMAR_SHA256 == grammar_sha256() else None
