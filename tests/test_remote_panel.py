"""A remote operator: `sw teach --panel zenoh` (and `sw record --panel zenoh`) on the robot's
side, `sw panel --zenoh` serving the page on the operator's, over loopback Zenoh; the page
driven by a raw websocket client and in Chromium."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys

import pytest
import yaml

from helpers import CHROMIUM, REPO, receive, view_until
from test_zenoh import ENV, free_endpoint, said, start, stop


class Remote:
    """The robot teaching with `--panel zenoh`, and `sw panel` for it; `url` the page's."""

    def __init__(self, tmp_path, command=("teach", "motions/move_forward.sw"), *more):
        self.endpoint = free_endpoint()
        self.out = tmp_path / "taught.thresholds.yaml"
        self.log = tmp_path / "t.jsonl"
        extra = ["--out", str(self.out)] if command[0] == "teach" else []
        self.robot = start(tmp_path, *command, "--panel", "zenoh", "--zenoh-listen",
                           self.endpoint, "--log", str(self.log), *extra, *more, name="robot")
        self.panel = None
        try:
            self.panel = subprocess.Popen(
                [sys.executable, "-m", "seatedwalk_dsl", "panel", "--zenoh", "--zenoh-connect",
                 self.endpoint, "--wait", "60"], cwd=REPO, env=ENV, stdout=subprocess.PIPE,
                stderr=subprocess.PIPE, text=True)
            for line in self.panel.stdout:
                match = re.search(r"http://([^/]+)/\?token=(\S+)", line)
                if match:
                    break
            else:
                raise AssertionError(self.panel.stderr.read() + said(self.robot))
        except BaseException:  # nothing it started outlives a failed start
            stop(self.robot, 1)
            if self.panel is not None:
                self.panel.kill()
                self.panel.communicate(timeout=15)
            raise
        self.url, self.host, self.token = match.group(0), match.group(1), match.group(2)

    def ws(self):
        from websockets.sync.client import connect

        return connect(f"ws://{self.host}/ws?token={self.token}", open_timeout=10)

    def close(self):
        status = stop(self.robot, 30)
        try:
            self.panel.wait(timeout=15)  # it ends with the robot's session
        except subprocess.TimeoutExpired:
            self.panel.terminate()
        self.panel.communicate(timeout=15)
        return status


@pytest.fixture
def remote(tmp_path):
    r = Remote(tmp_path)
    yield r
    stop(r.robot, 1)
    if r.panel.poll() is None:
        r.panel.kill()
    r.panel.communicate(timeout=15)


def test_the_remote_page_teaches_and_the_robot_validates(remote):
    with remote.ws() as ws:
        hello = receive(ws, "hello")
        assert hello["motion"] == "move_forward"
        assert [s["name"] for s in hello["states"]][:2] == ["lean_back", "extend"]
        ws.send(json.dumps({"type": "set_u", "value": 1e9}))  # the robot says what is wrong
        assert "outside [-40, 40] deg" in receive(ws, "error")["message"]
        ws.send(json.dumps({"type": "set_u", "value": -14}))
        view_until(ws, lambda v: v["phase"] == "teaching" and v["s"] is not None and v["s"] <= 0,
                   30, "the foot load falling to 0 N on the robot")
        ws.send(json.dumps({"type": "next"}))
        view_until(ws, lambda v: v["index"] == 1, 30, "`next` moving to the second state")
        ws.send(json.dumps({"type": "stop"}))
    assert remote.close() == 0, said(remote.robot)
    partial = yaml.safe_load(remote.out.with_name(remote.out.name + ".partial").read_text())
    assert list(partial["thresholds"]) == ["lean_back"]
    assert partial["thresholds"]["lean_back"]["value"] <= 0
    err = said(remote.robot)
    assert "remote operator" in err and "connected" in err


def test_the_e_stop_from_the_remote_page(remote):
    with remote.ws() as ws:
        receive(ws, "hello")
        view_until(ws, lambda v: v["phase"] == "teaching", 30, "teaching")
        ws.send(json.dumps({"type": "estop"}))
        view = view_until(ws, lambda v: v["phase"] != "teaching", 20, "the robot stopping")
        assert view["phase"] == "fault"  # the teacher's view of an e-stop
    assert remote.close() == 130
    _, _, summary = _log(remote.log)
    assert summary["teaching"]["status"] == "e-stop"


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium (.ci/run installs it)")
@pytest.mark.slow
def test_the_e_stop_button_in_a_real_browser_on_the_operators_machine(remote):
    from playwright.sync_api import sync_playwright

    from test_panel import _chromium

    with sync_playwright() as p:
        browser = _chromium(p)
        page = browser.new_page()
        page.goto(remote.url)
        page.wait_for_function("() => document.getElementById('phase').textContent"
                               " === 'teaching'", timeout=30000)
        page.click("#estop")
        assert remote.close() == 130
        browser.close()
    assert _log(remote.log)[2]["teaching"]["status"] == "e-stop"


@pytest.mark.slow
def test_losing_the_remote_panel_is_a_safe_stop(remote):
    with remote.ws() as ws:
        receive(ws, "hello")
        view_until(ws, lambda v: v["phase"] == "teaching", 30, "teaching")
    os.kill(remote.panel.pid, signal.SIGKILL)
    assert stop(remote.robot, 30) == 1, said(remote.robot)
    _, ticks, summary = _log(remote.log)
    (fault,) = summary["teaching"]["faults"]
    assert "remote operator" in fault and "lost" in fault
    assert ticks[-1]["fault"] == fault


def test_free_teaching_from_the_remote_page(tmp_path):
    r = Remote(tmp_path, ("record",))
    try:
        with r.ws() as ws:
            hello = receive(ws, "hello")
            assert hello["robot"] == "musashi_olegs" and hello["recording"] == "free"
            view_until(ws, lambda v: v["phase"] == "recording", 30, "recording")
            ws.send(json.dumps({"type": "set", "name": "T-p", "value": 99.0}))
            assert "outside" in receive(ws, "error")["message"]
            ws.send(json.dumps({"type": "set", "name": "T-p", "value": -3.0}))
            view_until(ws, lambda v: abs(v["joints"]["T-p"] + 3.0) < 0.01, 20, "T-p at -3 deg")
            ws.send(json.dumps({"type": "stop"}))
        assert r.close() == 0, said(r.robot)
    finally:
        stop(r.robot, 1)
    _, ticks, summary = _log(r.log)
    assert summary["recording"]["status"] == "done"
    assert min(t["joints"]["T-p"] for t in ticks) == pytest.approx(-3.0)


def test_a_panel_without_the_secret_is_refused(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "SW_ZENOH_SECRET"}
    done = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", "panel", "--zenoh",
                           "--zenoh-connect", free_endpoint(), "--wait", "1"], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert done.stderr.startswith("sw panel: error: ") and "SW_ZENOH_SECRET" in done.stderr


def test_a_panel_with_no_robot_gives_up_when_told(tmp_path):
    done = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", "panel", "--zenoh",
                           "--zenoh-connect", free_endpoint(), "--wait", "1"], cwd=REPO, env=ENV,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "no teaching session of musashi_olegs" in done.stderr


def _log(path):
    from seatedwalk_dsl.runtime.telemetry import read_log

    return read_log(path)


