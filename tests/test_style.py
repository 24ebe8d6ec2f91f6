"""The house rules a tool checks: ruff, configured in pyproject.toml (line length 100;
pyflakes and pycodestyle), clean over the whole repository."""

from __future__ import annotations

import subprocess
import sys

from helpers import REPO


def test_ruff_is_clean():
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(REPO)],
                          capture_output=True, text=True, timeout=120, cwd=REPO)
    assert done.returncode == 0, done.stdout + done.stderr
