"""The teaching panels: the web panel's protocol, and the panel in a real browser.

The browser is Debian's chromium (`/usr/bin/chromium`, installed by .ci/run), driven by
Playwright; `playwright install` cannot fetch browsers here.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from conftest import REPO, sw

CHROMIUM = Path("/usr/bin/chromium")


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


@pytest.fixture
def panel(tmp_path):
    p = Panel(tmp_path)
    yield p
    p.close()


def test_hello_and_live_view(panel):
    with panel.ws() as ws:
        hello = receive(ws, "hello")
        assert hello["motion"] == "move_forward"
        assert [s["name"] for s in hello["states"]] == ["lean_back", "extend", "lean_fwd", "bend_knees"]
        first = hello["states"][0]
        assert (first["target"], first["lower"], first["upper"], first["target_unit"]) == ("T-p", -40, 40, "deg")
        view = receive(ws, "view")
        assert set(view) >= {"index", "u", "target_u", "s", "sensors", "pose", "phase", "states"}


@pytest.mark.parametrize("raw, problem", [
    ("not json", "invalid message"),
    (json.dumps({"type": "set_u"}), "invalid message"),
    (json.dumps({"type": "set_u", "value": "fast"}), "invalid message"),
    (json.dumps({"type": "set_u", "value": 1e9}), "outside [-40, 40] deg"),
    ('{"type": "set_u", "value": NaN}', "invalid message"),
    (json.dumps({"type": "jump"}), "invalid message"),
    (json.dumps({"type": "next", "extra": 1}), "invalid message"),
    (json.dumps({"type": "set_u", "value": 1, "pad": "x" * 2000}), "too long"),
])
def test_bad_messages_are_rejected_and_move_nothing(panel, raw, problem):
    with panel.ws() as ws:
        receive(ws, "hello")
        before = latest_view(ws)
        ws.send(raw)
        error = receive(ws, "error")
        assert problem in error["message"]
        after = latest_view(ws, settle=0.8)
        assert after["index"] == before["index"] == 0
        assert after["target_u"] == before["target_u"] and after["u"] == before["u"]


def test_slider_commands_are_rate_limited(panel):
    with panel.ws() as ws:
        receive(ws, "hello")
        while latest_view(ws)["phase"] != "teaching":
            pass
        ws.send(json.dumps({"type": "set_u", "value": -30}))
        start = time.monotonic()
        view = latest_view(ws, settle=0.6)
        elapsed = time.monotonic() - start
        assert view["target_u"] == -30
        assert -(10 * elapsed + 2.5) <= view["u"] < 0  # 10 deg/s at most, never a jump to -30


def test_token(tmp_path):
    from websockets.exceptions import InvalidStatus, ConnectionClosed

    p = Panel(tmp_path, "--token", "s3cret")
    try:
        assert p.url.endswith("?token=s3cret")
        import urllib.request
        import urllib.error

        with pytest.raises(urllib.error.HTTPError):
            urllib.request.urlopen(f"http://{p.host}/")
        assert urllib.request.urlopen(p.url).status == 200
        with pytest.raises((InvalidStatus, ConnectionClosed)):
            with p.ws("?token=wrong") as ws:
                ws.recv(timeout=5)
        with p.ws("?token=s3cret") as ws:
            assert receive(ws, "hello")["motion"] == "move_forward"
    finally:
        p.close()


def test_a_random_token_unless_one_is_given(panel):
    from websockets.exceptions import InvalidStatus

    assert len(panel.token) >= 40 and re.fullmatch(r"[A-Za-z0-9_-]+", panel.token)
    with pytest.raises(InvalidStatus) as refused:
        panel.ws("").recv(timeout=5)
    assert refused.value.response.status_code == 403


@pytest.mark.parametrize("token", ["", "two words", "\xff", "x" * 257])
def test_a_token_that_is_not_printable_ascii_is_refused(tmp_path, token):
    status, _, err = sw("teach", "motions/move_forward.sw", "--panel", "web", "--token", token,
                        "--out", str(tmp_path / "x.yaml"))
    assert status == 2 and "printable ASCII" in err and "Traceback" not in err


def test_stop_from_the_page_keeps_the_partial_file(panel):
    with panel.ws() as ws:
        receive(ws, "hello")
        ws.send(json.dumps({"type": "set_u", "value": -14}))
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            view = latest_view(ws, settle=0.1)
            if view["phase"] == "teaching" and view["s"] is not None and view["s"] <= 0:
                break
        ws.send(json.dumps({"type": "next"}))
        time.sleep(0.5)
        ws.send(json.dumps({"type": "stop"}))
    status, _, err = panel.close(wait=20)
    assert status == 0 and "unchanged" in err and not panel.out.exists()
    partial = yaml.safe_load(panel.out.with_name(panel.out.name + ".partial").read_text())
    assert list(partial["thresholds"]) == ["lean_back"]


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)")
def test_teach_in_a_real_browser(panel, tmp_path):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run"])
        page = browser.new_page(viewport={"width": 1280, "height": 760})
        page.goto(panel.url)
        page.wait_for_function("() => document.getElementById('state-name').textContent === 'lean_back'")
        s = lambda: float(page.locator("#s").text_content())  # noqa: E731
        start = s()

        # drag the slider with the mouse: lean back to about -14 deg
        box = page.locator("#slider").bounding_box()
        y = box["y"] + box["height"] / 2
        page.mouse.move(box["x"] + box["width"] / 2, y)
        page.mouse.down()
        page.mouse.move(box["x"] + box["width"] * (26 / 80), y, steps=12)
        page.mouse.up()
        page.wait_for_function("() => Number(document.getElementById('s').textContent) <= 0", timeout=15000)
        assert s() < start  # the foot load fell as the torso leaned back
        page.screenshot(path=str(tmp_path / "panel.png"))
        page.click("#next")

        for name, value, done in [("extend", 51, "() => Number(document.getElementById('s').textContent) <= 51.5"),
                                  ("lean_fwd", 16, "() => Number(document.getElementById('s').textContent) >= 75.8"),
                                  ("bend_knees", 90, "() => Number(document.getElementById('s').textContent) >= 90")]:
            page.wait_for_function(f"() => document.getElementById('state-name').textContent === '{name}'")
            page.locator("#slider").fill(str(value))
            page.wait_for_function(done, timeout=20000)
            page.keyboard.press("Enter") if name == "bend_knees" else page.click("#next")
        page.wait_for_function("() => document.getElementById('phase').textContent === 'done'", timeout=10000)
        browser.close()
    status, out, err = panel.close(wait=20)
    assert status == 0, err
    taught = yaml.safe_load(panel.out.read_text())["thresholds"]
    assert list(taught) == ["lean_back", "extend", "lean_fwd", "bend_knees"]
    assert taught["lean_back"]["value"] == 0.0 and taught["lean_fwd"]["value"] >= 75.8
    assert taught["extend"]["value"] == pytest.approx(51, abs=0.6)


class Terminal:
    """`sw teach --panel keys` on a real pseudo-terminal."""

    def __init__(self, tmp_path):
        import os
        import pty

        self.out = tmp_path / "keys.thresholds.yaml"
        self.leader, follower = pty.openpty()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "seatedwalk_dsl", "teach", "motions/move_forward.sw",
             "--panel", "keys", "--out", str(self.out), "--log", str(tmp_path / "k.jsonl")],
            cwd=REPO, stdin=follower, stdout=subprocess.PIPE, stderr=follower)
        os.close(follower)
        self.screen = b""

    def read(self, seconds):
        import os
        import select

        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            ready, _, _ = select.select([self.leader], [], [], 0.05)
            if ready:
                try:
                    self.screen += os.read(self.leader, 65536)
                except OSError:
                    return
        return self.screen.decode("utf-8", "replace").rsplit("\r", 1)[-1]

    def keys(self, data: bytes, times: int = 1, settle: float = 0.0):
        import os

        for _ in range(times):
            os.write(self.leader, data)
            time.sleep(0.02)
        return self.read(settle)


LEFT, RIGHT, ENTER, ESC = b"\x1b[D", b"\x1b[C", b"\r", b"\x1b"


def test_keyboard_panel_teaches_a_motion(tmp_path):
    term = Terminal(tmp_path)
    line = term.read(2.0)
    assert "lean_back" in line and "T-p u=0.00" in line
    line = term.keys(LEFT, 7, settle=2.5)  # 7 steps of 2 deg: T-p to -14
    assert "T-p u=-14.00" in line and "F_foot=0.000 N" in line
    term.keys(ENTER, settle=0.5)
    line = term.keys(LEFT, 13, settle=5.0)  # K-p: 90 - 13 x 3 = 51
    assert "extend" in line and "u=51.00" in line
    term.keys(ENTER, settle=0.5)
    term.keys(RIGHT, 15, settle=4.0)  # T-p: -14 + 15 x 2 = 16
    term.keys(ENTER, settle=0.5)
    term.keys(RIGHT, 39, settle=5.0)  # K-p: 51 + 39 = 90
    term.keys(ENTER, settle=0.5)
    term.proc.wait(timeout=20)
    assert term.proc.returncode == 0, term.screen.decode(errors="replace")[-500:]
    taught = yaml.safe_load(term.out.read_text())["thresholds"]
    assert [round(v["u"]) for v in taught.values()] == [-14, 51, 16, 90]


def test_keyboard_escape_is_an_estop(tmp_path):
    term = Terminal(tmp_path)
    term.read(1.5)
    term.keys(LEFT, 3, settle=0.5)
    term.keys(ESC, settle=1.0)
    term.proc.wait(timeout=20)
    assert term.proc.returncode == 130 and "e-stop: operator" in term.screen.decode(errors="replace")
    assert not term.out.exists()
