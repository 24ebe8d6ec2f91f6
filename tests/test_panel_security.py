"""Who may drive the robot through the web teaching panel, and with what.

Raw clients (sockets and the `websockets` package) send what a browser would never send:
another Host, another Origin, no token, a wrong or non-ASCII one, strings and booleans where
numbers go, binary, invalid UTF-8 and huge frames. Chromium then opens a page served from
another origin that knows the panel's port and even its token, and the operator's page from
the printed address. Each test asserts what happened to the robot (u did not move) and to
the thresholds file (not written), and that the server printed no traceback.
"""

from __future__ import annotations

import json
import math
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import quote

import pytest
from helpers import CHROMIUM, REPO, Panel, latest_view, receive

from seatedwalk_dsl.panel.web import Guard, WebOperator, _split_host, dumps, url

# -- helpers --------------------------------------------------------------------------------


def http(panel, target: bytes, host: bytes | None = None, headers: bytes = b"",
         method: bytes = b"GET", body: bytes = b"") -> tuple[int, bytes]:
    """One raw HTTP/1.1 request to the panel: (status, body)."""
    host = host if host is not None else panel.host.encode()
    request = (method + b" " + target + b" HTTP/1.1\r\nHost: " + host + b"\r\n" + headers
               + b"Content-Length: " + str(len(body)).encode() + b"\r\nConnection: close\r\n\r\n"
               + body)
    with socket.create_connection(("127.0.0.1", panel.port), timeout=10) as s:
        s.sendall(request)
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    head, _, content = data.partition(b"\r\n\r\n")
    return int(head.split(b" ", 2)[1]), content


def connect(panel, query=None, host=None, origin=None):
    """A websocket from a raw client, with any Host and Origin it likes."""
    from websockets.sync.client import connect as ws_connect

    query = f"?token={panel.token}" if query is None else query
    sock = socket.create_connection(("127.0.0.1", panel.port), timeout=10)
    return ws_connect(f"ws://{host or panel.host}/ws{query}", sock=sock, origin=origin,
                      proxy=None, open_timeout=10)


def refused(panel, **kw) -> str:
    """The upgrade is refused with a 403 and a plain sentence; that sentence."""
    from websockets.exceptions import InvalidStatus

    with pytest.raises(InvalidStatus) as err:
        connect(panel, **kw).recv(timeout=5)
    response = err.value.response
    assert response.status_code == 403
    assert response.headers["Content-Type"].startswith("text/plain")
    return response.body.decode()


def still(panel):
    """A legitimate client's view: the robot is where it started, nothing was taught."""
    with connect(panel) as ws:
        receive(ws, "hello")
        view = latest_view(ws)
    assert view["index"] == 0 and view["target_u"] == 0.0 and abs(view["u"]) < 1e-9, view
    assert view["states"][0]["taught"] is None
    assert not panel.out.exists()
    assert not panel.out.with_name(panel.out.name + ".partial").exists()
    return view


def strict_json(text: str):
    """json.loads that refuses NaN and Infinity, as a browser's JSON.parse does."""
    def bad(constant):
        raise AssertionError(f"{constant} in the JSON the panel sent")

    return json.loads(text, parse_constant=bad)


@pytest.fixture(scope="module")
def panel(tmp_path_factory):
    """One panel for the refusals (nothing they do moves the robot); no traceback at the end."""
    p = Panel(tmp_path_factory.mktemp("panel"))
    yield p
    _, _, err = p.close()
    assert "Traceback" not in err and "Exception in ASGI" not in err, err


@pytest.fixture
def own_panel(tmp_path):
    """A panel of its own, for a test that moves the robot."""
    p = Panel(tmp_path)
    yield p
    _, _, err = p.close()
    assert "Traceback" not in err, err


# -- the token ------------------------------------------------------------------------------


@pytest.mark.parametrize("query", [
    "", "?token=", "?token=wrong", "?token=%C3%A9t%C3%A9", "?token=%FF%FE", "?token=%00",
    "?Token={t}", "?token={t}x", "?token={t}&token={t}", "?token={t}&token=wrong",
])
def test_a_websocket_without_the_token_is_refused(panel, query):
    assert "token is needed" in refused(panel, query=query.format(t=panel.token))
    still(panel)


def test_the_page_needs_the_token_too(panel):
    assert http(panel, b"/")[0] == 403
    assert http(panel, b"/?token=nope")[0] == 403
    status, body = http(panel, "/?token=é".encode().replace(b"\xc3\xa9", b"%C3%A9"))
    assert status == 403 and b"token is needed" in body
    assert http(panel, b"/?token=" + panel.token.encode())[0] == 200
    assert http(panel, b"/nothing-here?token=" + panel.token.encode())[0] == 404
    assert http(panel, b"/nothing-here")[0] == 403  # no token: nothing is said about paths


def test_raw_non_ascii_bytes_are_a_client_error_not_a_server_error(panel):
    status, _ = http(panel, b"/?token=\xc3\xa9")
    assert 400 <= status < 500
    status, _ = http(panel, b"/ws?token=\xff", headers=b"Upgrade: websocket\r\n"
                     b"Connection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                     b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n")
    assert 400 <= status < 500
    still(panel)


# -- Host and Origin ------------------------------------------------------------------------


@pytest.mark.parametrize("host", [
    "evil.example:{port}", "evil.example", "127.0.0.1.evil.example:{port}", "127.0.0.1:1",
    "localhost:{other}", "localhost.:{port}", "[::1]:1", "0.0.0.0:{port}", "10.0.0.1:{port}",
])
def test_another_host_is_refused(panel, host):
    """DNS rebinding: a name that an attacker points at 127.0.0.1 reaches the socket, not
    the panel. The token is right; the Host is not."""
    host = host.format(port=panel.port, other=panel.port + 1)
    assert "Host refused" in refused(panel, host=host)
    status, body = http(panel, b"/?token=" + panel.token.encode(), host=host.encode())
    assert status == 403 and b"Host refused" in body
    still(panel)


def test_a_missing_or_doubled_host_is_refused(panel):
    status, _ = http(panel, b"/?token=" + panel.token.encode(),
                     host=panel.host.encode() + b"\r\nHost: evil.example")
    assert status in (400, 403)  # h11 itself may refuse two Host headers
    with socket.create_connection(("127.0.0.1", panel.port), timeout=10) as s:
        s.sendall(b"GET /?token=" + panel.token.encode() + b" HTTP/1.0\r\n\r\n")
        assert s.recv(100).split(b" ")[1] == b"403"


@pytest.mark.parametrize("host", ["127.0.0.1:{port}", "localhost:{port}", "LOCALHOST:{port}",
                                  "[::1]:{port}"])
def test_the_panels_own_names_are_served(panel, host):
    host = host.format(port=panel.port)
    with connect(panel, host=host) as ws:
        assert receive(ws, "hello")["motion"] == "move_forward"
    with connect(panel, host=host, origin=f"http://{host.lower()}") as ws:
        assert receive(ws, "hello")["motion"] == "move_forward"
    assert http(panel, b"/?token=" + panel.token.encode(), host=host.encode())[0] == 200


@pytest.mark.parametrize("origin", [
    "http://evil.example", "http://127.0.0.1:{other}", "http://localhost:{port}",
    "https://127.0.0.1:{port}", "null", "http://127.0.0.1:{port}/x", "ws://127.0.0.1:{port}",
    "file://", "http://127.0.0.1",
])
def test_another_origin_is_refused(panel, origin):
    """A page open in the operator's browser, wherever it comes from, with the right token."""
    origin = origin.format(port=panel.port, other=panel.port + 1)
    assert "another page" in refused(panel, origin=origin)
    status, body = http(panel, b"/?token=" + panel.token.encode(),
                        headers=b"Origin: " + origin.encode() + b"\r\n")
    assert status == 403 and b"another page" in body
    status, _ = http(panel, b"/ws?token=" + panel.token.encode(), method=b"POST",
                     headers=b"Origin: " + origin.encode() + b"\r\n", body=b'{"type": "next"}')
    assert status == 403
    still(panel)


def test_nothing_but_the_page_and_its_websocket_is_served(panel):
    token = b"?token=" + panel.token.encode()
    for method in (b"POST", b"PUT", b"DELETE"):
        status, _ = http(panel, b"/" + token, method=method, body=b'{"type": "next"}')
        assert status == 405
    status, _ = http(panel, b"/ws" + token, method=b"POST", body=b'{"type": "next"}')
    assert status in (404, 405)
    still(panel)


def test_the_page_cannot_be_framed_and_says_so(panel):
    import urllib.request

    with urllib.request.urlopen(panel.url) as response:
        policy = response.headers["Content-Security-Policy"]
        assert "frame-ancestors 'none'" in policy and "connect-src 'self'" in policy
        assert response.headers["X-Frame-Options"] == "DENY"
        assert response.headers["Referrer-Policy"] == "no-referrer"


# -- messages -------------------------------------------------------------------------------


@pytest.mark.parametrize("value", ['"5"', '"1e1"', "true", "false", "null", "[5]", '{"v": 5}',
                                   "1e400", "-1e400", "NaN", "Infinity", "-Infinity", "0x10",
                                   "5,"])
def test_only_json_numbers_move_u(panel, value):
    with connect(panel) as ws:
        receive(ws, "hello")
        ws.send('{"type": "set_u", "value": ' + value + "}")
        assert "invalid message" in receive(ws, "error")["message"]
    still(panel)


@pytest.mark.parametrize("raw", [
    '{"type": "NEXT"}', '{"type": ["next"]}', '{"type": null}', '{"type": "next", "type": 1}',
    '["next"]', '"next"', "next", "", " ", "{}", '{"type": "set_u", "value": 1, "v": 2}',
    '{"type": "set_u", "value": 5}\n{"type": "next"}', "\u00e9", "\x00",
])
def test_malformed_messages_are_answered_and_move_nothing(panel, raw):
    with connect(panel) as ws:
        receive(ws, "hello")
        ws.send(raw)
        assert "invalid message" in receive(ws, "error")["message"]
    still(panel)


def test_binary_and_long_messages_are_answered_and_the_socket_stays_usable(own_panel):
    with connect(own_panel) as ws:
        receive(ws, "hello")
        for binary in (b"", b"\x00\xff", json.dumps({"type": "next"}).encode()):
            ws.send(binary)
            assert "binary messages are not accepted" in receive(ws, "error")["message"]
        ws.send(json.dumps({"type": "next", "pad": "x" * 5000}))
        assert "too long" in receive(ws, "error")["message"]
        view = latest_view(ws)
        assert view["index"] == 0 and view["target_u"] == 0.0
        ws.send(json.dumps({"type": "set_u", "value": 5}))  # a JSON integer is a number
        deadline = time.monotonic() + 10
        while latest_view(ws, settle=0.1)["target_u"] != 5.0:
            assert time.monotonic() < deadline, "set_u after the refusals did not arrive"


def test_huge_and_invalid_utf8_frames_close_the_socket_cleanly(panel):
    from websockets.exceptions import ConnectionClosedError
    from websockets.frames import Frame, Opcode

    with connect(panel) as ws:
        receive(ws, "hello")
        ws.send("x" * (2 * 1024 * 1024))
        with pytest.raises(ConnectionClosedError) as closed:
            while True:
                ws.recv(timeout=10)
        assert closed.value.rcvd.code == 1009  # message too big
    with connect(panel) as ws:
        receive(ws, "hello")
        with ws.protocol_mutex:  # a text frame that is not UTF-8: no API sends one
            ws.protocol.send_frame(Frame(Opcode.TEXT, b"{\"type\": \"next\xff\"}"))
            ws.send_data()
        with pytest.raises(ConnectionClosedError) as closed:
            while True:
                ws.recv(timeout=10)
        assert closed.value.rcvd.code == 1007  # invalid frame payload data
    still(panel)  # the panel serves the next client


# -- what the server sends ------------------------------------------------------------------


def _oddly_named(folder):
    """move_forward as a motion named NaNny whose first state is named Infinity."""
    motion = folder / "nanny.sw"
    motion.write_text((REPO / "motions/move_forward.sw").read_text()
                      .replace("motion move_forward", "motion NaNny")
                      .replace("state lean_back:", "state Infinity:"))
    return motion


@pytest.mark.slow
def test_the_server_sends_strict_json_and_names_verbatim(tmp_path):
    """A motion named NaNny and a state named Infinity arrive as they are; a sensor that has
    no reading yet is null, never NaN."""
    p = Panel(tmp_path, file=_oddly_named(tmp_path))
    try:
        with connect(p) as ws:
            hello = strict_json(ws.recv(timeout=10))
            assert hello["type"] == "hello" and hello["motion"] == "NaNny"
            assert hello["states"][0]["name"] == "Infinity"
            for _ in range(5):
                view = strict_json(ws.recv(timeout=10))
                assert view["states"][0]["name"] == "Infinity"
    finally:
        _, _, err = p.close()
    assert "Traceback" not in err


def test_non_finite_values_are_null_in_process():
    from seatedwalk_dsl.runtime.teaching.view import View

    view = View("NaNny", [{"name": "NaN", "taught": math.nan, "lower": -math.inf, "upper": 40,
                           "values": {"NaN": math.nan, "NaN.C_inf": math.inf}}],
                s=math.nan, sensors={"Infinity": math.inf, "F": 1.5}, pose={"x": math.nan},
                readings={"NaN": math.nan}, drives=[math.inf])
    operator = WebOperator(view)
    text = dumps({"type": "view", **operator.view()})
    data = strict_json(text)
    assert data["motion"] == "NaNny" and data["states"] == [
        {"name": "NaN", "taught": None, "values": {"NaN": None, "NaN.C_inf": None}}]
    assert data["readings"] == {"NaN": None} and data["drives"] == [None]
    assert data["s"] is None and data["sensors"] == {"Infinity": None, "F": 1.5}
    assert data["pose"] == {"x": None}
    assert strict_json(dumps(operator.description))["states"][0]["lower"] is None
    with pytest.raises(ValueError):
        json.dumps(math.nan, allow_nan=False)  # what dumps relies on


@pytest.mark.parametrize("value, parsed", [
    ("127.0.0.1:8000", ("127.0.0.1", 8000)), ("[::1]:80", ("::1", 80)),
    ("LocalHost", ("localhost", 80)), ("[::1", None), ("a:b", None), ("a:1:2", None),
    ("", None), (":5", None), ("a b:1", None), ("é:1", None),
])
def test_host_values_are_parsed_strictly(value, parsed):
    assert _split_host(value) == parsed


def _scope(host: str, port: int = 8000, token: str = "t", origin: str | None = None):
    headers = [(b"host", host.encode())] + ([(b"origin", origin.encode())] if origin else [])
    return {"type": "http", "headers": headers, "server": ("0.0.0.0", port),
            "query_string": f"token={token}".encode()}


def test_a_panel_on_every_interface_takes_address_literals_and_its_own_names():
    """No DNS answer can make a browser send an address literal as Host: those are safe."""
    everywhere, loopback = Guard(None, "t", "0.0.0.0"), Guard(None, "t", "127.0.0.1")
    for host in ("192.0.2.7:8000", "[2001:db8::1]:8000", f"{socket.gethostname()}:8000",
                 "localhost:8000"):
        assert everywhere.problem(_scope(host)) is None, host
    assert everywhere.problem(_scope("evil.example:8000"))[1] == "Host 'evil.example:8000'"
    assert everywhere.problem(_scope("192.0.2.7:8001")) is not None  # another port
    assert loopback.problem(_scope("192.0.2.7:8000")) is not None
    assert Guard(None, "t", "robot.local").problem(_scope("Robot.Local:8000")) is None
    assert everywhere.problem(_scope("192.0.2.7:8000", origin="http://192.0.2.8:8000"))
    assert everywhere.problem(_scope("192.0.2.7:8000", token="T"))[1] == "no valid token"
    with pytest.raises(ValueError):
        Guard(None, "", "127.0.0.1")


def test_the_printed_address():
    assert url("127.0.0.1", 5, "a b/é") == "http://127.0.0.1:5/?token=a%20b%2F%C3%A9"
    assert url("::1", 5, "t") == "http://[::1]:5/?token=t"
    assert url("0.0.0.0", 5, "t") == f"http://{socket.gethostname()}:5/?token=t"


# -- in a real browser ----------------------------------------------------------------------

needs_chromium = pytest.mark.skipif(not CHROMIUM.exists(),
                                    reason="needs Debian's chromium (.ci/run installs it)")

EVIL = """<!doctype html><title>cute cats</title><script>
const results = {};
function attempt(name, url) {
  return new Promise((done) => {
    let ws;
    try { ws = new WebSocket(url); } catch (e) { results[name] = "threw"; return done(); }
    ws.onopen = () => {
      results[name] = "open";
      ws.send(JSON.stringify({type: "set_u", value: -30}));
      for (let i = 0; i < 4; i++) ws.send(JSON.stringify({type: "next"}));
      setTimeout(done, 300);
    };
    ws.onclose = () => { if (!results[name]) results[name] = "refused"; done(); };
  });
}
async function tryFetch(name, url, init) {
  try {
    const r = await fetch(url, init);
    results[name] = r.type === "opaque" ? "opaque" : r.status;
  }
  catch (e) { results[name] = "blocked"; }
}
(async () => {
  const panel = "127.0.0.1:PANEL", token = "TOKEN";
  await attempt("control", "ws://127.0.0.1:CONTROL/");
  await attempt("ws", `ws://${panel}/ws?token=${token}`);
  await attempt("ws_localhost", `ws://localhost:PANEL/ws?token=${token}`);
  await attempt("ws_no_token", `ws://${panel}/ws`);
  await tryFetch("get", `http://${panel}/?token=${token}`, {});
  await tryFetch("post", `http://${panel}/?token=${token}`,
                 {method: "POST", mode: "no-cors", body: '{"type": "next"}'});
  window.results = results;
})();
</script><iframe id="framed" src="http://127.0.0.1:PANEL/?token=TOKEN"></iframe>"""


class _Page(BaseHTTPRequestHandler):
    def do_GET(self):
        body = self.server.page.encode()
        self.send_response(200)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args):
        pass


@pytest.fixture
def evil_server():
    """Another site on another loopback port, and a websocket server that accepts anyone
    (so the browser is shown to connect across origins: the panel is what says no)."""
    from websockets.sync.server import serve

    site = ThreadingHTTPServer(("127.0.0.1", 0), _Page)
    control = serve(lambda ws: [None for _ in ws], "127.0.0.1", 0)
    threads = [threading.Thread(target=s.serve_forever, daemon=True) for s in (site, control)]
    for t in threads:
        t.start()
    yield site, control.socket.getsockname()[1]
    site.shutdown()
    control.shutdown()


def _browser(p):
    return p.chromium.launch(executable_path=str(CHROMIUM), args=[
        "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run",
        "--host-resolver-rules=MAP evil.example 127.0.0.1"])


@needs_chromium
@pytest.mark.parametrize("evil_host", ["127.0.0.1", "evil.example"])
@pytest.mark.slow
def test_a_page_from_another_origin_cannot_drive_the_robot(own_panel, evil_server, evil_host):
    """The page knows the panel's port and even its token; it still moves nothing."""
    from playwright.sync_api import sync_playwright

    site, control = evil_server
    site.page = (EVIL.replace("PANEL", str(own_panel.port)).replace("TOKEN", own_panel.token)
                 .replace("CONTROL", str(control)))
    with sync_playwright() as p:
        browser = _browser(p)
        page = browser.new_page()
        console = []
        page.on("console", lambda m: console.append(m.text))
        page.goto(f"http://{evil_host}:{site.server_address[1]}/")
        page.wait_for_function("() => window.results !== undefined", timeout=20000)
        results = page.evaluate("() => window.results")
        deadline = time.monotonic() + 10
        while not any("frame-ancestors" in line for line in console):
            assert time.monotonic() < deadline, console
            page.wait_for_timeout(50)
        framed = page.frame_locator("#framed").locator("#state-name")
        assert framed.count() == 0  # the panel did not load inside the other page
        browser.close()
    assert results["control"] == "open"  # the browser does connect across origins...
    assert results["ws"] == results["ws_localhost"] == results["ws_no_token"] == "refused"
    assert results["get"] == "blocked" and results["post"] == "opaque"
    still(own_panel)  # ...and the robot did not move: u where it was, nothing written
    _, _, err = own_panel.close()
    assert "refused a websocket (Origin 'http://" + evil_host in err  # the panel said no
    assert "Traceback" not in err


@needs_chromium
@pytest.mark.slow
def test_the_printed_address_works_and_a_rebound_name_does_not(own_panel):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = _browser(p)
        page = browser.new_page()
        console = []
        page.on("console", lambda m: console.append(m.text))
        # the page under a name that resolves to 127.0.0.1 (DNS rebinding), then no token
        response = page.goto(own_panel.url.replace("127.0.0.1", "evil.example"))
        assert response.status == 403 and "Host refused" in page.content()
        response = page.goto(own_panel.url.split("?")[0])
        assert response.status == 403 and "token is needed" in page.content()

        page.goto(own_panel.url)
        page.wait_for_function("() => document.getElementById('phase').textContent === 'teaching'",
                               timeout=20000)
        assert page.locator("#motion").text_content() == "move_forward"
        assert page.locator("#state-name").text_content() == "lean_back"
        page.locator("#slider").fill("-6")
        page.wait_for_function("() => document.getElementById('target-u').textContent === '-6.00'")
        page.keyboard.press("Escape")  # the e-stop key still works
        page.wait_for_function("() => ['stopped', 'fault', 'disconnected']"
                               ".includes(document.getElementById('phase').textContent)",
                               timeout=20000)
        assert not [line for line in console if "Content Security Policy" in line], console
        browser.close()
    status, _, err = own_panel.close(wait=20)
    assert status == 130 and "e-stop" in err and not own_panel.out.exists()


@needs_chromium
@pytest.mark.slow
def test_names_arrive_verbatim_in_the_browser(tmp_path):
    from playwright.sync_api import sync_playwright

    panel = Panel(tmp_path, file=_oddly_named(tmp_path))
    try:
        with sync_playwright() as p:
            browser = _browser(p)
            page = browser.new_page()
            page.goto(panel.url)
            page.wait_for_function(
                "() => document.getElementById('state-name').textContent === 'Infinity'")
            assert page.locator("#motion").text_content() == "NaNny"
            first = page.locator("#states tr").first.locator("td")
            assert first.nth(1).text_content() == "Infinity"
            browser.close()
    finally:
        _, _, err = panel.close()
    assert "Traceback" not in err


def test_the_address_carries_a_fresh_token(tmp_path):
    tokens = set()
    for _ in range(2):
        p = Panel(tmp_path)
        try:
            assert p.url == f"http://127.0.0.1:{p.port}/?token={quote(p.token, safe='')}"
            tokens.add(p.token)
        finally:
            p.close()
    assert len(tokens) == 2


# -- choosing the exit ----------------------------------------------------------------------

def _two_operator(tmp_path, phase="teaching"):
    """A web operator for test_teach_second's motion, in its state `pull` (three exits:
    two with taught values, one fixed)."""
    from helpers import check_files
    from test_teach_second import TWO

    from seatedwalk_dsl.runtime.program import compile_motion
    from seatedwalk_dsl.runtime.teaching.view import view_for

    program, _ = check_files(tmp_path, {"two.sw": TWO}, "two.sw", with_thresholds=False)
    motion = program.motions["two"]
    code = compile_motion(motion, program.robots[motion.robot],
                          ("F_lfoot", "F_rfoot", "F_lhip", "F_rhip"), untaught_ok=True)
    view = view_for(code, motion, {})
    operator = WebOperator(view)
    view.index, view.phase = 1, phase
    operator.publish(view)
    return operator


@pytest.mark.parametrize("raw, problem", [
    ('{"type": "exit", "index": 3}', "`pull` has 3 exits: there is no exit 4"),
    ('{"type": "exit", "index": 99999999999999999999}', "there is no exit 100000000000000000000"),
    ('{"type": "exit", "index": 2}', "exit 3 of `pull` (`until lH-p >= -60 deg -> lift`) has no "
                                     "taught value"),
    ('{"type": "exit", "index": -1}', "invalid message"),
    ('{"type": "exit", "index": 1.0}', "invalid message"),
    ('{"type": "exit", "index": "1"}', "invalid message"),
    ('{"type": "exit", "index": true}', "invalid message"),
    ('{"type": "exit", "index": null}', "invalid message"),
    ('{"type": "exit", "index": 1e400}', "invalid message"),
    ('{"type": "exit"}', "invalid message"),
    ('{"type": "exit", "index": 1, "also": 2}', "invalid message"),
])
def test_an_exit_the_state_cannot_demonstrate_is_refused(tmp_path, raw, problem):
    operator = _two_operator(tmp_path)
    said = operator.accept(raw)
    assert said is not None and problem in said, said
    assert operator.commands.empty()  # nothing reaches the teacher


def test_a_good_exit_is_queued_and_a_state_that_runs_by_itself_takes_only_stop(tmp_path):
    operator = _two_operator(tmp_path)
    assert operator.accept('{"type": "exit", "index": 1}') is None
    assert operator.commands.get_nowait() == ("exit", 1)
    hello = operator.description["states"][1]
    assert [e["text"] for e in hello["exits"]] == [
        "until lK-p <= C_knee", "until F_lfoot >= C_load and lK-p <= C_low -> retract",
        "until lH-p >= -60 deg -> lift"]
    assert [e["keys"] for e in hello["exits"]] == [["pull.C_knee"],
                                                   ["pull.C_load", "pull.C_low"], []]
    assert [t["name"] for t in hello["targets"]] == ["lK-p", "lH-p"] and hello["exit"] == 0
    running = _two_operator(tmp_path, phase="running")
    for raw in ('{"type": "set_u", "value": 80}', '{"type": "next"}', '{"type": "exit", '
                '"index": 0}', '{"type": "back"}'):
        assert "runs by itself: wait" in running.accept(raw)
    assert running.commands.empty()
    assert running.accept('{"type": "stop"}') is None
    assert running.accept('{"type": "estop"}') is None
    replaying = _two_operator(tmp_path, phase="replay")
    assert "replaying `pull` to reach the state to teach" in replaying.accept('{"type": "next"}')
    assert replaying.commands.empty()
