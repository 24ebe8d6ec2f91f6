"""Shared helpers: write motion files into a temporary folder, check them, run `sw`."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from seatedwalk_dsl.compiler import Compiler

REPO = Path(__file__).resolve().parent.parent
MOTIONS = REPO / "motions"


def check_files(folder: Path, files: dict[str, str], main: str | None = None, **kw):
    """Write `files` (name -> text) into `folder`, compile `main`; (program, diagnostics)."""
    for name, text in files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    main = main or next(iter(files))
    cwd = os.getcwd()
    os.chdir(folder)  # diagnostics name files relative to the working directory
    try:
        return Compiler().program(Path(main), **kw)
    finally:
        os.chdir(cwd)


def codes(diagnostics) -> list[str]:
    return [d.code for d in diagnostics]


@pytest.fixture
def check(tmp_path):
    """check(text, **files) -> (program, diagnostics) of `m.sw` holding `text`."""

    def run(text: str, extra: dict[str, str] | None = None, **kw):
        return check_files(tmp_path, {"m.sw": text, **(extra or {})}, "m.sw", **kw)

    return run


def sw(*args: str, cwd: Path | None = None, input: bytes | None = None):
    """Run the real command line in a subprocess: (exit status, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", *args], cwd=cwd or REPO,
                          capture_output=True, input=input, timeout=120)
    return proc.returncode, proc.stdout.decode("utf-8"), proc.stderr.decode("utf-8")


MOTION = """\
motion m
    robot musashi_olegs
    rate 5 Hz
    balance buttock p 5.0 i 0.3
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    state lean_back:  T-p := u step -2 deg until F_foot <= 0 N
    state extend:     K-p := u step -3 deg until lK-p <= 51.3 deg
    state lean_fwd:   T-p := u step +2 deg until F_foot >= 75.8 N
    state bend_knees: K-p := u step +1 deg until lK-p >= 90 deg within 60 s
end
"""
