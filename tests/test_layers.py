"""The layers are a contract: every import in the package (at any depth of a module, lazy
ones in functions included) is read and held against it.

- the compiler's stages never import the runtime, the panels or the commands;
- the runtime consumes the IR: it never imports the parser, the checker, the loader or a
  command; the drivers and backends not even the IR;
- the commands sit on top: nothing below imports them.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from helpers import REPO

# the package's modules, by layer (names as imported: `seatedwalk_dsl.X`)
FOUNDATION = {"usage", "atomic", "paths", "source", "diagnostic", "units"}
COMPILER = {"syntax", "nodes", "lower", "ir", "check", "robot", "thresholds", "compiler", "fmt",
            "render", "grammars"}
COMMANDS = {"cli", "run", "teach", "report", "plots", "experiments", "hardware_cli", "panel",
            "__main__"}
PARSER_AND_CHECKER = {"syntax", "nodes", "lower", "check", "compiler", "fmt", "render"}
DRIVERS = {"drivers", "wire", "board", "fsr", "loadcell", "muscles", "hardware", "emulator",
           "emulated", "mock", "sim", "scene", "clock", "params"}


def _module(path: Path) -> str:
    """`seatedwalk_dsl.X` or `seatedwalk_dsl.runtime.X` for a file of the package."""
    if path.parts[-2] == "runtime" and path.parent.parent == REPO:
        return f"seatedwalk_dsl.runtime.{path.stem}"
    rel = path.relative_to(REPO).with_suffix("")
    return ".".join(rel.parts)


def _imports(path: Path) -> set[str]:
    """Every module `path` imports, absolute, with relative imports resolved."""
    package = _module(path).rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[:len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            found.add(name)
            found.update(f"{name}.{alias.name}" for alias in node.names)
    return {name for name in found if name.startswith("seatedwalk_dsl")}


def _files(folder: str) -> list[Path]:
    return sorted((REPO / folder).rglob("*.py"))


def _layer(name: str) -> str:
    """The first part below `seatedwalk_dsl` (`runtime.X` for the runtime)."""
    parts = name.split(".")[1:]
    if not parts:
        return ""
    return f"runtime.{parts[1]}" if parts[0] == "runtime" and len(parts) > 1 else parts[0]


def _broken(files, forbidden) -> list[str]:
    return [f"{path.relative_to(REPO)} imports {name}" for path in files
            for name in sorted(_imports(path)) if forbidden(_layer(name))]


def test_the_compiler_never_imports_the_runtime_the_panels_or_a_command():
    files = [p for p in _files("seatedwalk_dsl") + _files("grammars")
             if _module(p).split(".")[1] in FOUNDATION | COMPILER]
    assert len(files) > 12
    assert _broken(files, lambda layer: layer == "runtime" or layer.startswith("runtime.")
                   or layer in COMMANDS) == []


def test_the_runtime_never_imports_the_parser_the_checker_or_a_command():
    files = _files("runtime")
    assert len(files) > 15
    assert _broken(files, lambda layer: layer in PARSER_AND_CHECKER | COMMANDS) == []


def test_drivers_and_backends_import_no_compiler_stage_at_all():
    files = [p for p in _files("runtime") if p.stem in DRIVERS]
    assert _broken(files, lambda layer: layer in COMPILER | COMMANDS) == []


@pytest.mark.parametrize("layer", sorted(FOUNDATION | COMPILER - {"grammars"}))
def test_every_module_named_in_the_contract_exists(layer):
    assert (REPO / "seatedwalk_dsl" / f"{layer}.py").is_file()
