"""The layers are a contract: every import in the package (at any depth of a module, lazy
ones in functions included) is read and held against it.

- the compiler's stages never import the runtime, the panels, the reports or the commands;
- the runtime consumes the IR: it never imports the parser, the checker, the loader or a
  command; the drivers (protocols, clock, data files, backends, boards, the network) not
  even the IR, nor the engine; the boards never a backend;
- the reports read logs: never the runtime;
- the commands sit on top: nothing below imports them.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from helpers import REPO

# the package's modules, by layer (names as imported: `seatedwalk_dsl.X`)
FOUNDATION = {"usage", "atomic", "paths", "source", "diagnostic", "units", "kinematics"}
COMPILER = {"syntax", "lalr", "nodes", "lower", "exits", "ir", "check", "robot", "thresholds",
            "loader", "fmt", "render", "grammars"}
PARSER_AND_CHECKER = {"syntax", "lalr", "grammars", "nodes", "lower", "exits", "check", "loader",
                      "fmt", "render"}
# on top: the commands, the teaching panels (operators), the log reports, extraction from logs,
# navigation (models from logs, maps, plans)
TOP = {"commands", "panel", "logs", "report", "plots", "transitions", "extraction", "navigation",
       "__main__"}
# what drives or is a robot: protocols, clock, data files, backends, boards, and the network
# that bridged boards are reached over (its signed sessions)
DRIVERS = {"runtime.protocols", "runtime.clock", "runtime.params", "runtime.backends",
           "runtime.boards", "runtime.network", "runtime.signed"}


def _module(path: Path) -> str:
    """`seatedwalk_dsl.X...` for a file of the package (`runtime/` is `seatedwalk_dsl.runtime`)."""
    rel = path.relative_to(REPO).with_suffix("")
    parts = list(rel.parts)
    if parts[0] in ("runtime", "grammars"):
        parts.insert(0, "seatedwalk_dsl")
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _package(path: Path) -> str:
    module = _module(path)
    return module if path.name == "__init__.py" else module.rsplit(".", 1)[0]


def _imports(path: Path) -> set[str]:
    """Every module `path` imports, absolute, with relative imports resolved."""
    package = _package(path)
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


def _runtime(layer: str) -> bool:
    return layer == "runtime" or layer.startswith("runtime.")


def test_the_compiler_never_imports_the_runtime_or_what_sits_on_top():
    files = [p for p in _files("seatedwalk_dsl") + _files("grammars")
             if _module(p).split(".")[1:2] and _module(p).split(".")[1] in FOUNDATION | COMPILER]
    assert len(files) > 12
    assert _broken(files, lambda layer: _runtime(layer) or layer in TOP) == []


def test_the_runtime_never_imports_the_parser_the_checker_or_what_sits_on_top():
    files = _files("runtime")
    assert len(files) > 15
    assert _broken(files, lambda layer: layer in PARSER_AND_CHECKER | TOP) == []


def test_drivers_and_backends_import_no_compiler_stage_and_no_engine():
    files = [p for p in _files("runtime") if _layer(_module(p)) in DRIVERS]
    assert len(files) > 12
    assert _broken(files, lambda layer: layer in COMPILER | TOP or (
        _runtime(layer) and layer not in DRIVERS)) == []


def test_boards_never_import_a_backend():
    files = _files("runtime/boards")
    assert _broken(files, lambda layer: layer == "runtime.backends") == []


def test_reports_read_logs_alone():
    files = [REPO / "seatedwalk_dsl" / f"{name}.py"
             for name in ("logs", "report", "plots", "transitions")]
    # the loader only for the units of a log too old to carry them; render for `printable`;
    # the IR for the conditions a transition is judged by
    allowed = {"loader", "render", "ir", "logs", "report", "plots", "transitions"}
    assert _broken(files, lambda layer: _runtime(layer)
                   or layer in (COMPILER | TOP) - allowed) == []


def test_extraction_reads_logs_and_writes_motions_without_the_runtime():
    """`sw extract` needs no robot: logs in, a motion's text and thresholds out."""
    files = _files("seatedwalk_dsl/extraction")
    assert len(files) > 5
    assert _broken(files, lambda layer: _runtime(layer) or layer in {"commands", "panel"}) == []


def test_navigation_plans_without_the_runtime():
    """`sw model` and `sw plan` need no robot: logs and a map in, a model and a plan out;
    only `sw go` (a command) runs the loops."""
    files = _files("seatedwalk_dsl/navigation")
    assert len(files) > 6
    assert _broken(files, lambda layer: _runtime(layer)
                   or layer in {"commands", "panel", "extraction"}) == []


def test_nothing_below_the_commands_imports_one():
    files = [p for p in _files("seatedwalk_dsl") + _files("runtime") + _files("grammars")
             if _layer(_module(p)) not in {"commands", "__main__", ""}]
    assert _broken(files, lambda layer: layer == "commands") == []


@pytest.mark.parametrize("layer", sorted(FOUNDATION | COMPILER - {"grammars"}))
def test_every_module_named_in_the_contract_exists(layer):
    path = REPO / "seatedwalk_dsl" / layer
    assert path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


@pytest.mark.parametrize("layer", sorted(DRIVERS))
def test_every_runtime_part_named_in_the_contract_exists(layer):
    name = layer.split(".")[1]
    assert (REPO / "runtime" / f"{name}.py").is_file() or (REPO / "runtime" / name).is_dir()
