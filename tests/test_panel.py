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

import pytest
import yaml

from helpers import CHROMIUM, REPO, Panel, latest_view, receive, sw, view_until


def _chromium(playwright):
    """Debian's chromium, headless, quiet (no network of its own, no sandbox as root)."""
    return playwright.chromium.launch(executable_path=str(CHROMIUM), args=[
        "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"])


@pytest.fixture
def panel(tmp_path):
    p = Panel(tmp_path)
    yield p
    p.close()


def test_hello_and_live_view(panel):
    with panel.ws() as ws:
        hello = receive(ws, "hello")
        assert hello["motion"] == "move_forward"
        assert [s["name"] for s in hello["states"]] == ["lean_back", "extend", "lean_fwd",
                                                        "bend_knees"]
        first = hello["states"][0]
        assert (first["target"], first["lower"], first["upper"], first["target_unit"]) == (
            "T-p", -40, 40, "deg")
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


@pytest.mark.slow
def test_stop_from_the_page_keeps_the_partial_file(panel):
    with panel.ws() as ws:
        receive(ws, "hello")
        ws.send(json.dumps({"type": "set_u", "value": -14}))
        view_until(ws, lambda v: v["phase"] == "teaching" and v["s"] is not None and v["s"] <= 0,
                   30, "the foot load never fell to 0 N")
        ws.send(json.dumps({"type": "next"}))
        view_until(ws, lambda v: v["index"] == 1, 30, "`next` never moved to the second state")
        ws.send(json.dumps({"type": "stop"}))
    status, _, err = panel.close(wait=20)
    assert status == 0 and "unchanged" in err and not panel.out.exists()
    partial = yaml.safe_load(panel.out.with_name(panel.out.name + ".partial").read_text())
    assert list(partial["thresholds"]) == ["lean_back"]


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)")
@pytest.mark.slow
def test_teach_in_a_real_browser(panel, tmp_path):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = _chromium(p)
        page = browser.new_page(viewport={"width": 1280, "height": 760})
        page.goto(panel.url)
        page.wait_for_function("() => document.getElementById('state-name').textContent"
                               " === 'lean_back'")
        s = lambda: float(page.locator("#s").text_content())  # noqa: E731
        start = s()

        # drag the slider with the mouse: lean back to about -14 deg
        box = page.locator("#slider").bounding_box()
        y = box["y"] + box["height"] / 2
        page.mouse.move(box["x"] + box["width"] / 2, y)
        page.mouse.down()
        page.mouse.move(box["x"] + box["width"] * (26 / 80), y, steps=12)
        page.mouse.up()
        page.wait_for_function("() => Number(document.getElementById('s').textContent) <= 0",
                               timeout=15000)
        assert s() < start  # the foot load fell as the torso leaned back
        page.screenshot(path=str(tmp_path / "panel.png"))
        page.click("#next")

        for name, value, done in [("extend", 51, "() => Number(document.getElementById('s')"
                                                 ".textContent) <= 51.5"),
                                  ("lean_fwd", 16, "() => Number(document.getElementById('s')"
                                                   ".textContent) >= 75.8"),
                                  ("bend_knees", 90, "() => Number(document.getElementById('s')"
                                                     ".textContent) >= 90")]:
            page.wait_for_function("() => document.getElementById('state-name').textContent"
                                   f" === '{name}'")
            page.locator("#slider").fill(str(value))
            page.wait_for_function(done, timeout=20000)
            page.keyboard.press("Enter") if name == "bend_knees" else page.click("#next")
        page.wait_for_function("() => document.getElementById('phase').textContent === 'done'",
                               timeout=10000)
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
        self.eof = False

    def read(self, seconds):
        """Read what the panel wrote for `seconds`; its current line."""
        return self.read_until(lambda line: False, seconds, None)

    def read_until(self, predicate, timeout, what):
        """Read until the current line satisfies `predicate` (the line is returned); fail
        after `timeout` s saying `what` never showed (`what` None: return the line then)."""
        import os
        import select

        deadline = time.monotonic() + timeout
        while True:
            line = self.screen.decode("utf-8", "replace").rsplit("\r", 1)[-1]
            if predicate(line):
                return line
            left = deadline - time.monotonic()
            if left <= 0:
                if what is None:
                    return line
                raise AssertionError(f"{what} not within {timeout} s; the line: {line!r}")
            if self.eof:  # the panel closed the terminal: nothing more to read
                if what is None:
                    return line
                time.sleep(min(0.02, left))
                continue
            ready, _, _ = select.select([self.leader], [], [], min(0.05, left))
            if ready:
                try:
                    self.screen += os.read(self.leader, 65536)
                except OSError:
                    self.eof = True

    def keys(self, data: bytes, times: int = 1):
        import os

        for _ in range(times):
            os.write(self.leader, data)
            time.sleep(0.02)

    def exit_status(self, timeout=60):
        """Wait for the panel to end, reading the terminal meanwhile (it must not block)."""
        self.read_until(lambda line: self.proc.poll() is not None, timeout, "the panel's exit")
        self.proc.wait(timeout=10)
        self.read(0.2)  # the last of the screen
        return self.proc.returncode


LEFT, RIGHT, ENTER, ESC = b"\x1b[D", b"\x1b[C", b"\r", b"\x1b"
SLOW = 60  # s: a deadline for what takes a second or two, also on a loaded machine


@pytest.mark.slow
def test_keyboard_panel_teaches_a_motion(tmp_path):
    term = Terminal(tmp_path)
    term.read_until(lambda line: "lean_back" in line and "T-p u=0.00" in line, SLOW,
                    "lean_back at u=0")
    term.keys(LEFT, 7)  # 7 steps of 2 deg: T-p to -14
    term.read_until(lambda line: "T-p u=-14.00 " in line and "F_foot=0.000 N" in line, SLOW,
                    "T-p at -14 deg with the feet off")
    term.keys(ENTER)
    term.read_until(lambda line: "] extend:" in line, SLOW, "the extend state")
    term.keys(LEFT, 13)  # K-p: 90 - 13 x 3 = 51
    term.read_until(lambda line: "extend" in line and "u=51.00 " in line, SLOW, "K-p at 51 deg")
    term.keys(ENTER)
    term.read_until(lambda line: "] lean_fwd:" in line, SLOW, "the lean_fwd state")
    term.keys(RIGHT, 15)  # T-p: -14 + 15 x 2 = 16
    term.read_until(lambda line: "lean_fwd" in line and "u=16.00 " in line, SLOW, "T-p at 16 deg")
    term.keys(ENTER)
    term.read_until(lambda line: "] bend_knees:" in line, SLOW, "the bend_knees state")
    term.keys(RIGHT, 39)  # K-p: 51 + 39 = 90
    term.read_until(lambda line: "bend_knees" in line and "u=90.00 " in line, SLOW, "K-p at 90 deg")
    term.keys(ENTER)
    assert term.exit_status() == 0, term.screen.decode(errors="replace")[-500:]
    taught = yaml.safe_load(term.out.read_text())["thresholds"]
    assert [round(v["u"]) for v in taught.values()] == [-14, 51, 16, 90]


@pytest.mark.slow
def test_keyboard_escape_is_an_estop(tmp_path):
    term = Terminal(tmp_path)
    term.read_until(lambda line: "lean_back" in line, SLOW, "the lean_back state")
    term.keys(LEFT, 3)
    term.read_until(lambda line: "(-> -6.00)" in line, SLOW, "the target at -6 deg")
    term.keys(ESC)
    assert term.exit_status() == 130
    assert "e-stop: operator" in term.screen.decode(errors="replace")
    assert not term.out.exists()


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)")
@pytest.mark.slow
def test_choose_an_exit_and_teach_a_two_exit_state_in_a_real_browser(tmp_path):
    """test_teach_second's motion: lift; pull (two targets, three exits) taught by its second
    exit, chosen on the page; retract and settle run by themselves; lean."""
    from playwright.sync_api import sync_playwright

    from test_teach_second import TWO

    (tmp_path / "two.sw").write_text(TWO)
    panel = Panel(tmp_path, file=tmp_path / "two.sw")
    text = "document.getElementById('{}').textContent"
    try:
        with sync_playwright() as p:
            browser = _chromium(p)
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            console = []
            page.on("console", lambda m: console.append(m.text))
            page.goto(panel.url)
            page.wait_for_function(f"() => {text.format('state-name')} === 'lift' && "
                                   f"{text.format('phase')} === 'teaching'", timeout=20000)
            page.locator("#slider").fill("-100")
            page.wait_for_function(f"() => {text.format('u')} === '-100.00' && "
                                   f"Number({text.format('s')}) <= 0", timeout=20000)
            page.click("#next")

            page.wait_for_function(f"() => {text.format('state-name')} === 'pull'", timeout=20000)
            exits = page.locator("#exits button")
            assert exits.count() == 3
            assert "chosen" in exits.nth(0).get_attribute("class")  # the first taught value's
            assert exits.nth(2).is_disabled()  # a fixed exit records nothing
            assert page.locator("#target").text_content() == "lK-p, lH-p"
            page.keyboard.press("3")  # the number keys choose too: this one cannot be
            page.wait_for_function(
                f"() => {text.format('message')}.includes('has no taught value')")
            exits.nth(1).click()
            page.wait_for_function("() => document.querySelectorAll('#exits button')[1]"
                                   ".classList.contains('chosen')")
            assert page.locator("#sensor").text_content() == "F_lfoot"
            page.locator("#slider").fill("70")
            page.wait_for_function(f"() => {text.format('u')} === '70.00'", timeout=20000)
            shown = page.locator("#targets").text_content()
            assert "lK-p 70.00 deg" in shown and "lH-p -90.00 deg" in shown  # -100 + 20 / 2
            page.screenshot(path=str(tmp_path / "two.png"))
            page.click("#next")

            page.wait_for_function(f"() => {text.format('state-name')} === 'lean' && "
                                   f"{text.format('phase')} === 'teaching'", timeout=30000)
            page.locator("#slider").fill("-15")
            page.wait_for_function(f"() => Number({text.format('s')}) <= 0", timeout=20000)
            page.keyboard.press("Enter")
            page.wait_for_function(f"() => {text.format('phase')} === 'done'", timeout=10000)
            assert not [line for line in console if "Content Security Policy" in line], console
            browser.close()
    finally:
        status, out, err = panel.close(wait=20)
    assert status == 0, err
    taught = yaml.safe_load(panel.out.read_text())["thresholds"]
    assert list(taught) == ["lift", "pull.C_load", "pull.C_low", "lean"]
    load, low = taught["pull.C_load"], taught["pull.C_low"]
    assert load["tick"] == low["tick"] and load["sensors"] == low["sensors"]
    assert low["value"] == 70.0 and load["value"] == load["sensors"]["F_lfoot"] > 0


def test_number_keys_choose_the_exit_and_the_line_shows_it(tmp_path):
    """The keyboard panel on a pseudo-terminal, in process: 2 chooses the second exit; the
    line names the exit demonstrated, its reading, and every target."""
    import os
    import pty

    from helpers import check_files
    from test_teach_second import TWO

    from seatedwalk_dsl.panel.keys import KeysOperator
    from seatedwalk_dsl.runtime.program import compile_motion
    from seatedwalk_dsl.runtime.teaching.view import view_for

    program, _ = check_files(tmp_path, {"two.sw": TWO}, "two.sw", with_thresholds=False)
    motion = program.motions["two"]
    code = compile_motion(motion, program.robots[motion.robot],
                          ("F_lfoot", "F_rfoot", "F_lhip", "F_rhip"), untaught_ok=True)
    view = view_for(code, motion, {})
    view.index, view.phase, view.exit, view.u, view.target_u = 1, "teaching", 1, 80.0, 80.0
    view.s, view.drives = 3.5, [80.0, -95.0]
    leader, follower = pty.openpty()
    out = tmp_path / "screen.txt"
    with open(follower, "rb", buffering=0, closefd=False) as stdin, open(out, "w") as screen:
        keys = KeysOperator(view, stdin=stdin, stdout=screen)
        try:
            os.write(leader, b"2\x1b[D9")
            deadline = time.monotonic() + 10
            heard = []
            while len(heard) < 3 and time.monotonic() < deadline:
                heard += keys.poll(view)
                time.sleep(0.02)
        finally:
            keys.close()
            os.close(leader)
            os.close(follower)
    assert heard == [("exit", 1), ("u", 78.0), ("exit", 8)]  # the teacher refuses exit 9
    line = out.read_text()  # cut to 80 columns: the screen is not a terminal
    assert "[2/5] pull: lK-p u=80.00 (-> 80.00) deg lH-p=-95.00  exit 2/3  F_lfoot=3.500 N" \
        in line


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)")
@pytest.mark.slow
def test_teach_a_point_in_metres_in_a_real_browser(tmp_path):
    """A point state's slider runs in metres, at millimetre steps, over what IK reaches
    from init; the taught value is the sole's x."""
    from playwright.sync_api import sync_playwright

    (tmp_path / "reach.sw").write_text("""\
motion reach
    rate 5 Hz
    init T-p = 0 deg, K-p = 90 deg, H-p = -90 deg, H-r = 0 deg
    state reach: lfoot.x := u step +2 cm until lfoot.x >= C
end
""")
    panel = Panel(tmp_path, file=tmp_path / "reach.sw")
    text = "document.getElementById('{}').textContent"
    try:
        with sync_playwright() as p:
            browser = _chromium(p)
            page = browser.new_page()
            page.goto(panel.url)
            page.wait_for_function(f"() => {text.format('state-name')} === 'reach' && "
                                   f"{text.format('phase')} === 'teaching'", timeout=20000)
            slider = page.locator("#slider")
            assert slider.get_attribute("step") == "0.001"
            assert float(slider.get_attribute("max")) == pytest.approx(0.75, abs=0.006)
            assert page.locator("#unit").text_content() == "m"
            assert page.locator("#upper").text_content().endswith(" m")
            slider.fill("0.55")
            page.wait_for_function(f"() => {text.format('u')} === '0.550'", timeout=20000)
            page.click("#next")
            page.wait_for_function(f"() => {text.format('phase')} === 'done'", timeout=10000)
            browser.close()
    finally:
        status, out, err = panel.close(wait=20)
    assert status == 0, err
    taught = yaml.safe_load(panel.out.read_text())["thresholds"]["reach"]
    assert taught["unit"] == "m" and taught["value"] == pytest.approx(0.55, abs=1e-4)
