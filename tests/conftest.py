"""Fixtures, and the markers that follow from what a test does (see pytest_collection_modifyitems).

The helpers live in tests/helpers.py: `from helpers import sw, check_files, ...`.
"""

from __future__ import annotations

import inspect
import subprocess
import types
from pathlib import Path

import pytest

import helpers
from helpers import MOTION, MOTIONS, REPO, check_files, codes, sw  # noqa: F401  (older imports)

TESTS = Path(__file__).resolve().parent


@pytest.fixture
def check(tmp_path):
    """check(text, **files) -> (program, diagnostics) of `m.sw` holding `text`."""

    def run(text: str, extra: dict[str, str] | None = None, **kw):
        return check_files(tmp_path, {"m.sw": text, **(extra or {})}, "m.sw", **kw)

    return run


# -- markers by rule --------------------------------------------------------------------------
# sim, firmware: every test of test_sim.py / test_firmware.py (others mark themselves).
# subprocess: the test, a fixture it uses, or a function or class of tests/ that it calls
#   (followed through their code) reaches helpers.sw or the subprocess module.
# browser: the same walk reaches playwright.
# slow: marked by hand where measured (`--durations=0`), over about 2 s.

BY_MODULE = {"test_sim.py": "sim", "test_firmware.py": "firmware"}
CHILD = (helpers.sw, subprocess, subprocess.Popen, subprocess.run)


def _codes(code: types.CodeType):
    yield code
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _codes(const)


def _ours(obj) -> bool:
    try:
        return Path(inspect.getfile(obj)).resolve().parent == TESTS
    except (TypeError, OSError):
        return False


def _reaches(obj, seen: set[int]) -> set[str]:
    """The rule-made markers that calling `obj` (a function or class of tests/) implies."""
    if id(obj) in seen:
        return set()
    seen.add(id(obj))
    found: set[str] = set()
    if isinstance(obj, type):
        for member in vars(obj).values():
            if inspect.isfunction(member):
                found |= _reaches(member, seen)
        return found
    obj = inspect.unwrap(obj)
    if not inspect.isfunction(obj):
        return found
    for code in _codes(obj.__code__):
        for name in code.co_names:
            if name.startswith("playwright") or name == "sync_playwright":
                found.add("browser")
            value = obj.__globals__.get(name)
            if value is None:
                continue
            if any(value is child for child in CHILD):
                found.add("subprocess")
            elif (inspect.isfunction(value) or isinstance(value, type)) and _ours(value):
                found |= _reaches(value, seen)
    return found


def pytest_collection_modifyitems(config, items):
    for item in items:
        names = set()
        module = BY_MODULE.get(item.path.name)
        if module:
            names.add(module)
        seen: set[int] = set()
        function = getattr(item, "function", None)
        if function is not None:
            names |= _reaches(function, seen)
        info = getattr(item, "_fixtureinfo", None)
        for name in getattr(info, "names_closure", ()):
            for fixturedef in info.name2fixturedefs.get(name, ()):
                if _ours(fixturedef.func):
                    names |= _reaches(fixturedef.func, seen)
        for name in sorted(names - {m.name for m in item.iter_markers()}):
            item.add_marker(getattr(pytest.mark, name))
