"""`pip install .` (not editable) into a fresh venv gives a working `sw`.

Also: the lint path imports neither the runtime nor numpy (nor plotting, the panel, logs or
serial ports), and the IR it builds without validation is the IR validation would build.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from helpers import REPO


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    root = tmp_path_factory.mktemp("install")
    src = root / "src"
    # a copy, so the build never writes into the working tree
    shutil.copytree(REPO, src, ignore=shutil.ignore_patterns(
        ".venv", ".git", "*.egg-info", "build", "__pycache__", ".pytest_cache", ".hypothesis"))
    env_dir = root / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    subprocess.run([py, "-m", "pip", "install", "-q", str(src)], check=True, timeout=600,
                   capture_output=True)
    shutil.rmtree(src)  # the installed package must not need the source tree
    return env_dir


def run(env_dir: Path, *args: str, cwd: Path):
    return subprocess.run(list(args), cwd=cwd, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PATH": f"{env_dir / 'bin'}:{os.environ['PATH']}"})


@pytest.mark.slow
def test_console_script_and_module(installed, tmp_path):
    shutil.copytree(REPO / "motions", tmp_path / "motions")
    sw = run(installed, str(installed / "bin" / "sw"), "lint", "motions", cwd=tmp_path)
    count = len(list((REPO / "motions").rglob("*.sw")))
    assert sw.returncode == 0 and f"All checks passed ({count} files checked)." in sw.stdout, \
        sw.stderr
    mod = run(installed, str(installed / "bin" / "python"), "-m", "seatedwalk_dsl", "compile",
              "motions/carry_bag.sw", cwd=tmp_path)
    assert mod.returncode == 0 and '"carry_bag"' in mod.stdout, mod.stderr
    fmt = run(installed, str(installed / "bin" / "sw"), "fmt", "--check", "motions", cwd=tmp_path)
    assert fmt.returncode == 0


# the folders installed as the package: (source folder, package path)
SHIPPED = [("seatedwalk_dsl", "seatedwalk_dsl"), ("runtime", "seatedwalk_dsl/runtime"),
           ("grammars", "seatedwalk_dsl/grammars")]
DATA = ("*.py", "*.yaml", "*.lark", "*.html")


@pytest.mark.slow
def test_every_module_and_data_file_is_installed(installed):
    """Each subpackage is listed in pyproject.toml by hand: a new one left out (or a data
    file not declared) would be missing from a wheel while every editable test passes."""
    site = next((installed / "lib").glob("python*/site-packages"))
    expected = {f"{package}/{path.relative_to(REPO / folder)}" for folder, package in SHIPPED
                for pattern in DATA for path in (REPO / folder).rglob(pattern)
                if "__pycache__" not in path.parts}
    assert len(expected) > 60
    missing = sorted(name for name in expected if not (site / name).is_file())
    assert missing == []


@pytest.mark.slow
def test_package_data_and_subpackages(installed, tmp_path):
    code = ("import importlib.resources as r, seatedwalk_dsl.runtime, seatedwalk_dsl.grammars;"
            "print(r.files('seatedwalk_dsl.grammars').joinpath('sw.lark').is_file(),"
            " r.files('seatedwalk_dsl.robots').joinpath('musashi_olegs.yaml').is_file(),"
            " r.files('seatedwalk_dsl.runtime.backends').joinpath('mock.yaml').is_file(),"
            " r.files('seatedwalk_dsl.panel').joinpath('static/index.html').is_file(),"
            " seatedwalk_dsl.runtime.__file__.startswith(sys.prefix))")
    out = run(installed, str(installed / "bin" / "python"), "-c", "import sys; " + code,
              cwd=tmp_path)
    assert out.stdout.split() == ["True"] * 5, out.stderr


def test_lint_path_imports_no_runtime_or_numpy():
    code = ("import sys, io, contextlib\nfrom seatedwalk_dsl.commands import main\n"
            "with contextlib.redirect_stdout(io.StringIO()): main(['lint', 'motions/'])\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in"
            " ('numpy', 'matplotlib', 'starlette', 'uvicorn', 'mcap', 'serial')"
            " or m.startswith('seatedwalk_dsl.runtime')))")
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True)
    assert out.stdout.strip() == "[]", out.stderr


def test_lowered_ir_is_what_validation_builds():
    """The lowering builds the IR unvalidated (`ir.trusted`): validating its dump must give
    the same objects and the same JSON (a float left an int would show as `5`, not `5.0`)."""
    from seatedwalk_dsl import ir
    from seatedwalk_dsl.loader import Loader

    motions = sorted((REPO / "motions").rglob("*.sw"))  # the examples too
    assert motions
    for path in motions:
        for loader in (Loader(), Loader(rate_hz=10)):
            program, diagnostics = loader.program(path)
            assert program is not None, diagnostics
            validated = ir.Program.model_validate(program.model_dump())
            assert validated == program
            assert validated.model_dump_json() == program.model_dump_json()
            assert [m.model_fields_set for m in validated.motions.values()] == \
                [m.model_fields_set for m in program.motions.values()]


def test_trusted_refuses_unknown_fields():
    from seatedwalk_dsl import ir

    assert ir.trusted(ir.TaughtThreshold) == ir.TaughtThreshold()
    with pytest.raises(TypeError):
        ir.trusted(ir.Quantity, value=1.0, unit="deg", comment="x")
