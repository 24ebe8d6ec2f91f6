"""The bad-input matrix: every subcommand given bad paths, devices, FIFOs, non-finite and
out-of-range values. Each must exit 1 (the input is wrong) or 2 (usage or I/O), say so
clearly, never with a traceback, within a time bound (a FIFO or /dev/zero must not hang
it); nothing moves (no run or teaching log is written) and nothing is lost (the motions
and thresholds files are unchanged)."""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import REPO, sw

SECRET = "TOP-SECRET-LINE-7f3a"
CLEAR = re.compile(r"^(sw( \w+)?: error: |error\[SW\d{3}\]: |[^:\s]+:\d+:\d+: SW\d{3} )", re.M)

# names a bad path can take; each is made in the test's folder by `_make`
BAD_PATHS = ["missing", "folder", "fifo", "/dev/zero", "/dev/urandom", "/dev/null", "empty",
             "binary", "secret-link"]
BAD_NUMBERS = ["nan", "inf", "-inf", "1e309", "-5", "0", "9" * 4301]
ESC_NAME = "k\x1b]0;PWNED\x07"  # a terminal escape where a name goes
ENDPOINTS = ["bogus", "tcp/999.0.0.1:1", "tcp/127.0.0.1:99999", "udp/[::1", "tcp/",
             "tcp/127.0.0.1:7447" + "x" * 5000]


HARDWARE = """\
fsr:       {port: PORT, left: [0, 1, 2, 3], right: [4, 5, 6, 7]}
loadcells: {port: /dev/null, left: [0, 1, 2, 3], right: [4, 5, 6, 7],
            offsets: [0, 0, 0, 0, 0, 0, 0, 0], gains: [1, 1, 1, 1, 1, 1, 1, 1]}
muscles:   {port: /dev/null}
"""


def _make(folder: Path, kind: str) -> str:
    if kind.startswith("/dev/"):
        return kind
    if kind.startswith("zenoh-"):  # a hardware config naming a bridged board
        port = {"zenoh-port": "zenoh:fsr", "zenoh-wildcard": "zenoh:fsr/**"}[kind]
        path = folder / f"{kind}.yaml"
        path.write_text(HARDWARE.replace("PORT", f'"{port}"'))
        return str(path)
    path = folder / f"bad-{kind}"
    if kind == "folder":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "binary":
        path.write_bytes(bytes(range(256)) * 64)
    elif kind == "secret-link":
        (folder / "secret.txt").write_text(f"{SECRET}\n" * 10)
        path.symlink_to(folder / "secret.txt")
    return str(path)


def _cases():
    """(command, argv with {} where the bad value goes, the kinds of value)."""
    paths, numbers = BAD_PATHS, BAD_NUMBERS
    return [
        ("lint", ["lint", "{}"], [k for k in paths if k != "folder"]),  # a folder is linted
        # (a folder is a profile folder: without the motion's file in it, C has no value)
        ("lint --thresholds", ["lint", "motions/move_forward.sw", "--thresholds", "{}"],
         [k for k in paths if k != "folder"]),
        # (an empty file formats to an empty file)
        ("fmt", ["fmt", "{}"], [k for k in paths if k not in ("folder", "empty")]),
        ("fmt --check", ["fmt", "--check", "{}"],
         [k for k in paths if k not in ("folder", "empty")]),
        ("compile", ["compile", "{}"], paths),
        ("compile --thresholds", ["compile", "motions/move_forward.sw", "--thresholds", "{}"],
         [k for k in paths if k != "folder"]),
        ("run", ["run", "{}"], paths),
        ("run --thresholds", ["run", "motions/move_forward.sw", "--thresholds", "{}"], paths),
        ("run --mock-params", ["run", "motions/move_forward.sw", "--mock-params", "{}"], paths),
        ("run --log", ["run", "motions/move_forward.sw", "--log", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("run --config", ["run", "motions/move_forward.sw", "--robot", "hardware",
                          "--config", "{}"],
         paths),
        ("run --rate", ["run", "motions/move_forward.sw", "--rate", "{}"], numbers),
        ("run --seed", ["run", "motions/move_forward.sw", "--seed", "{}"], numbers[:4] + ["-5"]),
        ("run --loops", ["run", "motions/move_forward.sw", "--loops", "{}"], numbers),
        ("run --set", ["run", "motions/move_forward.sw", "--set", "lean_fwd={} N"], numbers[:4]),
        # the second edition's flags: a parameter's value and name, a named taught value
        ("run --param", ["run", "motions/examples/paddle_left.sw", "--motion", "paddle_left",
                         "--param", "knee={} deg"], numbers[:4]),
        ("run --param NAME", ["run", "motions/examples/paddle_left.sw", "--param", "{}=5deg"],
         ["", "kne", "C", ESC_NAME]),
        ("run --param unit", ["run", "motions/examples/paddle_left.sw", "--motion",
                              "paddle_left", "--param", "knee={}"], ["5N", "5", "5 degs", "-"]),
        ("run --set C_name", ["run", "motions/examples/paddle_left.sw", "--motion",
                              "paddle_left", "--set", "plant.{}=5N"],
         ["C_", "C_nope", ESC_NAME, "C_load.x"]),
        # task space: a point state's taught value, in a length unit
        ("run --set point", ["run", "motions/examples/forward_taskspace.sw", "--set",
                             "reach={}"], ["nan m", "70deg", "1e309 cm", "-inf mm", "70"]),
        ("teach --param", ["teach", "motions/examples/paddle_left.sw", "--panel", "script",
                           "--script", "motions/teach/examples/paddle_left.yaml",
                           "--param", "knee={} deg"], numbers[:4]),
        ("teach", ["teach", "{}", "--panel", "script", "--script",
                   "motions/teach/move_forward.yaml"],
         paths),
        ("teach --script", ["teach", "motions/move_forward.sw", "--panel", "script",
                            "--script", "{}"],
         paths),
        ("teach --out", ["teach", "motions/move_forward.sw", "--panel", "script", "--script",
                         "motions/teach/move_forward.yaml", "--out", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("teach --port", ["teach", "motions/move_forward.sw", "--port", "{}"],
         ["nan", "-5", "70000", "1e309"]),
        # free teaching: the script, the log, the robot, the flags, before anything moves
        ("record --script", ["record", "--panel", "script", "--script", "{}"], paths),
        ("record --log", ["record", "--panel", "script", "--script", "demo.yaml", "--log",
                          "{}"], ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("record --robot-description", ["record", "--panel", "script", "--script",
                                        "demo.yaml", "--robot-description", "{}"],
         [k for k in paths if k != "missing"] + ["missing.yaml", "nope"]),
        ("record --config", ["record", "--robot", "hardware", "--panel", "script", "--script",
                             "demo.yaml", "--config", "{}"], paths),
        ("record --rate", ["record", "--panel", "script", "--script", "demo.yaml", "--rate",
                           "{}"], numbers),
        ("record --seed", ["record", "--panel", "script", "--script", "demo.yaml", "--seed",
                           "{}"], numbers[:4] + ["-5"]),
        ("record --balance", ["record", "--panel", "script", "--script", "demo.yaml",
                              "--balance", "{}"], ["nan,0.3", "5,inf", "-1,0.3", "5", "x,y"]),
        ("record --port", ["record", "--port", "{}"], ["nan", "-5", "70000", "1e309"]),
        ("report", ["report", "{}"], paths),
        ("report --plots", ["report", "runs-ok.jsonl", "--plots", "{}"], ["fifo", "/dev/null"]),
        ("extract", ["extract", "{}", "--out", "out/x.sw"], paths),
        ("extract --out", ["extract", "runs-ok.jsonl", "--out", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("extract --plots", ["extract", "runs-ok.jsonl", "--out", "out/x.sw", "--plots", "{}"],
         ["fifo", "/dev/null"]),
        ("emulate --config", ["emulate", "--config", "{}"], ["folder", "fifo", "/dev/zero"]),
        ("emulate --rate", ["emulate", "--config", "e.yaml", "--rate", "{}"], numbers),
        ("sensors --config", ["sensors", "--once", "--config", "{}"], paths),
        ("experiments --motions", ["experiments", "--motions", "{}"], paths),
        # the robustness study's flags: refused before a scene is drawn
        ("experiments --randomize", ["experiments", "--robot", "sim", "--randomize", "{}"],
         numbers),
        ("experiments --seed", ["experiments", "--robot", "sim", "--randomize", "1",
                                "--seed", "{}"], ["nan", "-5", "1e309", "9" * 4301]),
        ("experiments --jobs", ["experiments", "--robot", "sim", "--randomize", "1",
                                "--jobs", "{}"], ["0", "-5", "nan", "inf"]),
        ("experiments --ray", ["experiments", "--robot", "sim", "--randomize", "1",
                               "--ray", "{}"], ["", ESC_NAME]),
        # navigation: the sweep's file and range, models, maps, poses, tolerances, outputs
        ("sweep", ["sweep", "{}", "--param", "shorten=0..6:3deg"], paths),
        ("sweep --param", ["sweep", "motions/move_forward.sw", "--param", "shorten={}"],
         ["0..nan:3deg", "inf..6:3deg", "0..6:0deg", "6..0:3deg", "0..6:3", ESC_NAME,
          "0..1e309:1deg"]),
        ("sweep --out", ["sweep", "motions/move_forward.sw", "--param", "shorten=0..6:3deg",
                         "--out", "{}"], ["fifo", "/dev/null", "empty"]),
        ("sweep --model", ["sweep", "motions/move_forward.sw", "--param", "shorten=0..6:3deg",
                           "--out", "out", "--model", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("model", ["model", "{}"], paths),
        ("model --out", ["model", "runs-ok.jsonl", "--out", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("plan --to", ["plan", "--to", "{}", "0", "0"], numbers[:4] + ["x"]),
        ("plan --from", ["plan", "--to", "1", "0", "0", "--from", "0", "{}", "0"],
         numbers[:4]),
        ("plan --map", ["plan", "--to", "1", "0", "0", "--map", "{}"], paths),
        ("plan --model", ["plan", "--to", "1", "0", "0", "--model", "{}"], paths),
        ("plan --tol", ["plan", "--to", "1", "0", "0", "--tol", "{}"],
         ["nan", "5cm", "0cm,5deg", "5cm,0deg", "5cm,500deg", "-5cm,5deg", "5furlong,5deg"]),
        ("plan --radius", ["plan", "--to", "1", "0", "0", "--radius", "{}"], numbers),
        ("plan --margin", ["plan", "--to", "1", "0", "0", "--margin", "{}"],
         ["nan", "inf", "-5", "1e309", "2"]),
        ("plan --out", ["plan", "--to", "1", "0", "0", "--out", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("plan --picture", ["plan", "--to", "1", "0", "0", "--picture", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("plan --name", ["plan", "--to", "1", "0", "0", "--name", "{}"], ["", "1x", ESC_NAME]),
        ("go --to", ["go", "--to", "{}", "0", "0"], numbers[:4]),
        ("go --map", ["go", "--to", "1", "0", "0", "--map", "{}"], paths),
        ("go --model", ["go", "--to", "1", "0", "0", "--model", "{}"], paths),
        ("go --log", ["go", "--to", "1", "0", "0", "--log", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("go --picture", ["go", "--to", "1", "0", "0", "--picture", "{}"],
         ["folder", "fifo", "/dev/zero", "/dev/null"]),
        ("go --config", ["go", "--to", "1", "0", "0", "--robot", "hardware", "--config", "{}"],
         paths),
        ("go --max-loops", ["go", "--to", "1", "0", "0", "--max-loops", "{}"], numbers),
        # across machines: endpoints, Zenoh configurations, the bridge's config, Foxglove
        ("run --zenoh-listen", ["run", "motions/move_forward.sw", "--zenoh-listen", "{}"],
         ENDPOINTS),
        ("run --zenoh-config", ["run", "motions/move_forward.sw", "--zenoh-config", "{}"],
         paths),
        ("teach --zenoh-config", ["teach", "motions/move_forward.sw", "--panel", "zenoh",
                                  "--zenoh-config", "{}"], paths),
        ("run --zenoh-mode client", ["run", "motions/move_forward.sw", "--zenoh-mode", "client",
                                     "--zenoh-listen", "{}"], ["tcp/127.0.0.1:7447"]),
        ("teach --panel zenoh", ["teach", "motions/move_forward.sw", "--panel", "zenoh",
                                 "--zenoh-mode", "{}"], ["peer", "server"]),
        ("bridge --config", ["bridge", "--zenoh", "--config", "{}", "--zenoh-listen",
                             "tcp/127.0.0.1:1"], paths),
        ("bridge --zenoh-listen", ["bridge", "--config", "hw.yaml", "--zenoh-listen", "{}"],
         ENDPOINTS),
        ("panel --zenoh-connect", ["panel", "--zenoh", "--zenoh-connect", "{}", "--wait", "1"],
         ENDPOINTS),
        ("panel --wait", ["panel", "--zenoh-connect", "tcp/127.0.0.1:1", "--wait", "{}"],
         numbers),
        ("run --foxglove", ["run", "motions/move_forward.sw", "--foxglove", "{}"],
         ["nan", "-5", "99999", "host:", ":80", "1e3"]),
        ("run --config zenoh:", ["run", "motions/move_forward.sw", "--robot", "hardware",
                                 "--config", "{}"], ["zenoh-port", "zenoh-wildcard"]),
    ]


CASES = [(name, argv, kind) for name, argv, kinds in _cases() for kind in kinds]


@pytest.fixture(scope="module")
def good_log(tmp_path_factory):
    log = tmp_path_factory.mktemp("bad-input") / "runs-ok.jsonl"
    done = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", "run", "motions/move_forward.sw",
                           "--no-mcap", "--log", str(log)], cwd=REPO, capture_output=True)
    assert done.returncode == 0, done.stderr
    return log


@pytest.fixture
def workdir(tmp_path, good_log):
    """A copy of motions/ and a good run log, so that nothing of the repository is at risk."""
    folder = tmp_path / "work"
    shutil.copytree(REPO / "motions", folder / "motions")
    shutil.copy(good_log, folder / good_log.name)
    (folder / "demo.yaml").write_text("moves:\n  - {move: T-p, rate: -2 deg/s, for: 1 s}\n")
    (folder / "hw.yaml").write_text(HARDWARE.replace("PORT", "/dev/null"))
    return folder


def _digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("name,argv,kind", CASES, ids=[f"{n}:{k[:12]}" for n, _, k in CASES])
def test_bad_input(workdir, tmp_path, name, argv, kind):
    value = _make(tmp_path, kind) if kind in BAD_PATHS or kind.startswith("zenoh-") else kind
    args = [a.replace("{}", value) for a in argv]
    before = _digest(workdir / "motions")
    try:
        done = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", *args], cwd=workdir,
                              capture_output=True, timeout=60, stdin=subprocess.DEVNULL,
                              env={**os.environ, "SW_ZENOH_SECRET": "bad-input-0123456789"})
    except subprocess.TimeoutExpired:
        pytest.fail(f"sw {' '.join(args)} hung")
    out, err = done.stdout.decode(errors="replace"), done.stderr.decode(errors="replace")
    said = err + out
    assert done.returncode in (1, 2), f"exit {done.returncode}: {said}"
    assert "Traceback" not in said, said
    assert CLEAR.search(said), f"no clear error line: {said!r}"
    if done.returncode == 2:  # a usage or I/O error is one line
        assert len(err.strip().splitlines()) == 1 and not out.strip(), said
    assert SECRET not in said  # never disclosed
    assert len(said) < 20_000  # no content dumped
    assert _digest(workdir / "motions") == before  # nothing lost
    assert not list(workdir.glob("runs/*"))  # nothing moved: no run or teaching log


ESC = "\x1b]0;PWNED\x07\x1b[31m"


@pytest.mark.parametrize("argv", [
    ["lint", f"{ESC}missing.sw"],
    ["run", f"{ESC}missing.sw"],
    ["lint", "escape.sw"],
    ["fmt", "--check", f"{ESC}x.sw"],
    ["run", "motions/move_forward.sw", "--log", f"{ESC}.yaml"],
])
def test_no_escape_sequence_reaches_the_terminal(workdir, argv):
    """A file name or a line of a file with terminal escape sequences in it is printed with
    them escaped (`\\x1b`), never raw."""
    (workdir / "escape.sw").write_text(f"# {ESC}\nmotion m\n    state s: T-p := u step 0 deg "
                                       f"until F_foot <= 0 N  # {ESC}\nend\n")
    (workdir / f"{ESC}x.sw").write_text("motion m\n  state s: T-p := u step -2 deg until "
                                         "F_foot <= 0 N\nend\n")  # not canonical
    done = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", *argv], cwd=workdir,
                          capture_output=True, timeout=60)
    said = done.stdout + done.stderr
    assert done.returncode in (1, 2) and b"\x1b" not in said and b"\x07" not in said, said
    assert b"\\x1b" in said or b"SW401" in said


@pytest.mark.parametrize("argv", [
    ["run", "motions/move_forward.sw"],
    ["teach", "motions/move_forward.sw", "--panel", "script", "--script",
     "motions/teach/move_forward.yaml"],
    ["record", "--panel", "script", "--script", "demo.yaml"],
], ids=["run", "teach", "record"])
def test_the_hardware_never_runs_on_a_simulated_clock(workdir, argv):
    """--fast ticks as fast as the machine allows: a step sized for a control period would
    reach real joints at once. Refused before the config is read, nothing moved."""
    (workdir / "hw.yaml").write_text("not read\n")
    before = _digest(workdir)
    status, out, err = sw(*argv, "--robot", "hardware", "--config", "hw.yaml", "--fast",
                          cwd=workdir)
    assert status == 2 and "Traceback" not in err, err
    assert "--robot hardware always runs on the wall clock" in err
    assert _digest(workdir) == before
