"""Shared helpers for the tests: write motion files and check them, run `sw`, wait on a
condition, drive the web panel. Imported as `from helpers import ...` (tests/ is on the
path); the fixtures stay in conftest.py."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from seatedwalk_dsl.loader import Loader

REPO = Path(__file__).resolve().parent.parent
MOTIONS = REPO / "motions"
CHROMIUM = Path("/usr/bin/chromium")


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
        return Loader().program(Path(main), **kw)
    finally:
        os.chdir(cwd)


def reads(robot, name: str) -> str:
    """A reading as compared: a group and its first member read the same angle."""
    for group in robot.groups:
        first, sign = robot.members(group)[0]
        if name == group and sign > 0:
            return first
    return name


def codes(diagnostics) -> list[str]:
    return [d.code for d in diagnostics]


def sw(*args: str, cwd: Path | None = None, input: bytes | None = None):
    """Run the real command line in a subprocess: (exit status, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", *args], cwd=cwd or REPO,
                          capture_output=True, input=input, timeout=120)
    return proc.returncode, proc.stdout.decode("utf-8"), proc.stderr.decode("utf-8")


def wait_until(predicate, timeout: float, what: str, interval: float = 0.02, proc=None):
    """Poll `predicate()` until it is true (its value is returned) or fail after `timeout`
    seconds saying `what` never happened. With `proc`, fail at once if it has exited."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the process exited ({proc.returncode}) before {what}")
        if time.monotonic() >= deadline:
            raise AssertionError(f"{what}: not within {timeout} s")
        time.sleep(interval)


def lines_in(path: Path) -> int:
    """How many complete lines `path` holds so far (0 while it does not exist)."""
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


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


# -- the web teaching panel -------------------------------------------------------------------

class Panel:
    """`sw teach --panel web` in a subprocess, and the address it printed."""

    def __init__(self, tmp_path, *args, file="motions/move_forward.sw"):
        self.out = tmp_path / "taught.thresholds.yaml"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "seatedwalk_dsl", "teach", str(file),
             "--panel", "web", "--out", str(self.out), "--log", str(tmp_path / "t.jsonl"), *args],
            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        match = re.search(r"http://([^/]+)/(\S*)", line)
        assert match, line + self.proc.stderr.read()
        self.url = match.group(0)
        self.host = match.group(1)
        self.port = int(self.host.rsplit(":", 1)[1])
        self.token = re.search(r"\?token=(\S+)$", self.url).group(1)

    def ws(self, query=None, **kw):
        """A raw websocket client; by default with the printed token and no Origin."""
        from websockets.sync.client import connect

        query = f"?token={self.token}" if query is None else query
        return connect(f"ws://{self.host}/ws{query}", open_timeout=10, **kw)

    def close(self, wait: float = 0.0):
        if self.proc.returncode is not None and self.proc.stdout.closed:
            return self.closed  # closed before: the same answer
        try:
            self.proc.wait(timeout=wait) if wait else None
        except subprocess.TimeoutExpired:
            pass
        if self.proc.poll() is None:
            self.proc.terminate()
        out, err = self.proc.communicate(timeout=20)
        self.closed = self.proc.returncode, out, err
        return self.closed


def latest_view(ws, settle=0.35):
    """The newest view: views queue up ten a second, a test wants the current one."""
    view = receive(ws, "view")
    deadline = time.monotonic() + settle
    while time.monotonic() < deadline:
        try:
            message = json.loads(ws.recv(timeout=max(0.01, deadline - time.monotonic())))
        except TimeoutError:
            break
        if message["type"] == "view":
            view = message
    return view


def receive(ws, kind, timeout=10):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        message = json.loads(ws.recv(timeout=timeout))
        if message["type"] == kind:
            return message
    raise AssertionError(f"no {kind} message")


def view_until(ws, predicate, timeout: float, what: str):
    """Read views until one satisfies `predicate` (it is returned); fail after `timeout` s."""
    deadline, view = time.monotonic() + timeout, None
    while time.monotonic() < deadline:
        view = latest_view(ws, settle=0.1)
        if predicate(view):
            return view
    raise AssertionError(f"{what}: not within {timeout} s (last view: {view})")
