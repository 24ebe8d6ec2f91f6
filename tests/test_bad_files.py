"""Files are read as data, within limits, and never disclosed.

Whatever a path names (a secret, a named pipe, a device, an alias bomb, a number of
thousands of digits), `sw` answers with a coded diagnostic in bounded time and quotes
nothing from a file that is not ours by name (`.sw`, `.yaml`, after symlinks). Times
are bounded by the subprocess timeout, not by timed assertions.
"""

from __future__ import annotations

from importlib import resources

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import MOTION

REPO_ROBOT = (Path(__file__).resolve().parents[1] / "seatedwalk_dsl" / "robots"
              / "musashi_olegs.yaml")

SECRET_WORDS = ("hunter2", "s3cr3t_key", "api_token")
# a secret that reads as a YAML mapping of ten keys: ten validation errors, each of
# which used to quote its line
SECRET = "".join(f"api_token_{i}: hunter2-s3cr3t_key-{i}\n" for i in range(10))
TAUGHT = MOTION.replace("until F_foot >= 75.8 N", "until F_foot >= C")
BILLION_LAUGHS = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(8))
RECURSIVE = "motion: &m [*m]\n"


def sw(*args: str, cwd: Path, stdin=None, timeout: float = 60):
    """`sw` in a subprocess, killed after `timeout` s: (status, stdout, stderr)."""
    proc = subprocess.run([sys.executable, "-m", "seatedwalk_dsl", *args], cwd=cwd,
                          capture_output=stdin is None, stdin=stdin, timeout=timeout,
                          **({} if stdin is None else {"stdout": subprocess.PIPE,
                                                       "stderr": subprocess.PIPE}))
    out, err = proc.stdout.decode("utf-8"), proc.stderr.decode("utf-8")
    assert "Traceback" not in err, err
    return proc.returncode, out, err


def lint_json(folder: Path, *args: str, **kw) -> tuple[int, list[dict], str]:
    status, out, err = sw("lint", "--format", "json", *args, cwd=folder, **kw)
    return status, json.loads(out), out + err


def undisclosed(text: str) -> None:
    for word in SECRET_WORDS:
        assert word not in text, text


@pytest.fixture
def secret(tmp_path) -> Path:
    path = tmp_path / "shadow"
    path.write_text(SECRET)
    return path


# -- never disclosed ------------------------------------------------------------------------

SECRET_MOTION = ("motion hunter2_m\n"
                 "    state api_token: T-p := u step -2 deg until F_foot <= 0 N\nend\n")


@pytest.mark.parametrize("fmt", ["full", "concise", "json"])
def test_a_used_secret_is_not_read(tmp_path, secret, fmt):
    (tmp_path / "m.sw").write_text(f'use "{secret}"\n' + MOTION)
    status, out, err = sw("lint", "--format", fmt, "m.sw", cwd=tmp_path)
    assert status == 1 and "SW006" in out and "SW001" not in out
    assert "a used file must be a `.sw` motion file" in out
    undisclosed(out + err)


def test_a_used_symlink_to_a_secret_is_judged_by_its_target(tmp_path, secret):
    (tmp_path / "common.sw").symlink_to(secret)
    (tmp_path / "m.sw").write_text('use "common.sw"\n' + MOTION)
    status, found, text = lint_json(tmp_path, "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW006"]
    undisclosed(text)


@pytest.mark.parametrize("link", [False, True])
def test_names_in_a_used_file_not_ours_never_come_back(tmp_path, link):
    """Not in a "did you mean", nor in `sw compile`'s IR: the file is not read at all."""
    (tmp_path / "sec.txt").write_text(SECRET_MOTION)
    used = "sec.txt"
    if link:
        (tmp_path / "sec.sw").symlink_to("sec.txt")
        used = "sec.sw"
    (tmp_path / "m.sw").write_text(f'use "{used}"\nsequence q\n    huntr2_m\nend\n')
    status, found, text = lint_json(tmp_path, "m.sw")
    assert status == 1 and sorted(d["code"] for d in found) == ["SW006", "SW103"]
    undisclosed(text)
    status, out, err = sw("compile", "m.sw", cwd=tmp_path)
    assert status == 1
    undisclosed(out + err)


def test_a_robot_symlinked_to_a_text_file_is_not_read(tmp_path):
    """Its joint names would otherwise be offered as "did you mean" hints."""
    robot = (REPO_ROBOT.read_text().replace("T-p:", "api_token_joint:"))
    (tmp_path / "rob.txt").write_text(robot)
    (tmp_path / "link.yaml").symlink_to("rob.txt")
    (tmp_path / "m.sw").write_text(MOTION.replace("robot musashi_olegs", 'robot "link.yaml"')
                                   .replace("T-p := u", "api_token_joint_ := u"))
    status, found, text = lint_json(tmp_path, "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW104"]
    assert "must be a `.yaml` or `.yml` file" in found[0]["message"]
    assert "api_token_joint`" not in text


@pytest.mark.parametrize("fmt", ["full", "json"])
def test_a_thresholds_file_symlinked_to_a_secret_is_not_quoted(tmp_path, secret, fmt):
    (tmp_path / "m.sw").write_text(TAUGHT)
    (tmp_path / "m.thresholds.yaml").symlink_to(secret)
    status, out, err = sw("lint", "--format", fmt, "m.sw", cwd=tmp_path)
    assert status == 1 and "SW705" in out
    undisclosed(out + err)


def test_thresholds_option_naming_a_secret(tmp_path, secret):
    (tmp_path / "m.sw").write_text(TAUGHT)
    status, found, text = lint_json(tmp_path, "m.sw", "--thresholds", str(secret))
    assert status == 1 and "SW705" in [d["code"] for d in found]
    undisclosed(text)


def test_a_robot_symlinked_to_a_secret_is_not_quoted(tmp_path):
    """Validation messages name the keys they are about."""
    secret = tmp_path / "vault"
    secret.write_text("name: vault\njoints: {api_token: hunter2}\n")
    (tmp_path / "r.yaml").symlink_to(secret)
    (tmp_path / "m.sw").write_text(MOTION.replace("robot musashi_olegs", 'robot "r.yaml"'))
    status, found, text = lint_json(tmp_path, "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW104"]
    undisclosed(text)


def test_fmt_does_not_quote_a_secret(tmp_path, secret):
    link = tmp_path / "x.sw"
    link.symlink_to(secret)
    status, out, err = sw("fmt", "x.sw", cwd=tmp_path)
    assert status == 1 and "SW001" in err
    undisclosed(out + err)


def test_a_bad_byte_of_a_secret_is_not_quoted(tmp_path):
    (tmp_path / "blob").write_bytes(b"motion m\n\xfe")
    (tmp_path / "blob.sw").symlink_to("blob")
    status, found, text = lint_json(tmp_path, "blob.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW002"]
    assert "0xfe" not in text


def test_our_own_files_are_still_quoted(tmp_path):
    """The other side: `.sw` and `.yaml` files keep their excerpts and messages."""
    (tmp_path / "m.sw").write_text(TAUGHT)
    (tmp_path / "m.thresholds.yaml").write_text("motion: m\nthresholds: {}\nhunter2: 1\n")
    status, out, _ = sw("lint", "m.sw", cwd=tmp_path)
    assert status == 1 and "hunter2" in out and "3 | hunter2: 1" in out


# -- only regular files, never more than the limit ---------------------------------------------

SPECIAL = ["fifo", "/dev/zero", "/dev/urandom", "/dev/stdin", "dir"]


def special(tmp_path: Path, kind: str) -> str:
    if kind == "fifo":
        os.mkfifo(tmp_path / "p.sw")
        return "p.sw"
    if kind == "dir":
        (tmp_path / "d.sw").mkdir()
        return "d.sw"
    if not os.path.exists(kind):
        pytest.skip(f"no {kind}")
    return kind


def run_with_open_stdin(tmp_path: Path, *args: str):
    """With stdin a pipe that never ends: reading /dev/stdin would wait forever."""
    read_end, write_end = os.pipe()
    try:
        with os.fdopen(read_end, "rb") as stdin:
            return lint_json(tmp_path, *args, stdin=stdin, timeout=60)
    finally:
        os.close(write_end)


@pytest.mark.parametrize("kind", SPECIAL)
def test_special_file_as_use(tmp_path, kind):
    path = special(tmp_path, kind)
    (tmp_path / "m.sw").write_text(f'use "{path}"\n' + MOTION)
    status, found, _ = run_with_open_stdin(tmp_path, "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW006"]
    assert "not a regular file" in found[0]["message"]


@pytest.mark.parametrize("kind", SPECIAL)
def test_special_file_as_robot(tmp_path, kind):
    path = special(tmp_path, kind)
    (tmp_path / "m.sw").write_text(MOTION.replace("robot musashi_olegs", f'robot "{path}"'))
    status, found, _ = run_with_open_stdin(tmp_path, "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW104"]
    assert "not a regular file" in found[0]["message"]


@pytest.mark.parametrize("kind", [k for k in SPECIAL if k != "dir"])
def test_special_file_as_thresholds(tmp_path, kind):
    """The thresholds file beside the motion is a pipe, or a symlink to a device."""
    path = special(tmp_path, kind)
    beside = tmp_path / "m.thresholds.yaml"
    if kind == "fifo":
        os.rename(tmp_path / path, beside)
    else:
        beside.symlink_to(path)
    (tmp_path / "m.sw").write_text(TAUGHT)
    status, found, _ = run_with_open_stdin(tmp_path, "m.sw")
    assert status == 1 and "SW705" in [d["code"] for d in found]
    assert any("not a regular file" in d["message"] for d in found)


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "/dev/stdin"])
def test_special_file_given_with_thresholds_option(tmp_path, kind):
    path = special(tmp_path, kind)
    (tmp_path / "m.sw").write_text(TAUGHT)
    read_end, write_end = os.pipe()
    try:
        with os.fdopen(read_end, "rb") as stdin:
            status, out, err = sw("lint", "m.sw", "--thresholds", path, cwd=tmp_path, stdin=stdin)
    finally:
        os.close(write_end)
    assert status in (1, 2) and "not a regular file" in out + err


def test_thresholds_file_that_is_a_folder(tmp_path):
    (tmp_path / "m.sw").write_text(TAUGHT)
    (tmp_path / "m.thresholds.yaml").mkdir()
    status, found, _ = lint_json(tmp_path, "m.sw")
    assert status == 1 and "SW705" in [d["code"] for d in found]


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "/dev/stdin"])
def test_special_file_as_the_file_to_check_is_an_io_error(tmp_path, kind):
    path = special(tmp_path, kind)
    read_end, write_end = os.pipe()
    try:
        with os.fdopen(read_end, "rb") as stdin:
            status, out, err = sw("lint", path, cwd=tmp_path, stdin=stdin)
    finally:
        os.close(write_end)
    assert status == 2 and "not a regular file" in err


def test_huge_thresholds_file_is_refused(tmp_path):
    (tmp_path / "m.sw").write_text(TAUGHT)
    with open(tmp_path / "m.thresholds.yaml", "w") as handle:
        handle.write("# " + "x" * 1_000_000 + "\n")
        handle.truncate(1 << 40)  # a terabyte, sparse: reading it all would never end
    status, found, _ = lint_json(tmp_path, "m.sw")
    assert status == 1 and "SW705" in [d["code"] for d in found]
    assert any("too large" in d["message"] for d in found)


# -- YAML is data ---------------------------------------------------------------------------

@pytest.mark.parametrize("text", [BILLION_LAUGHS, RECURSIVE, "motion: m\nthresholds: *x\n"])
def test_yaml_aliases_in_a_thresholds_file(tmp_path, text):
    (tmp_path / "m.sw").write_text(TAUGHT)
    (tmp_path / "m.thresholds.yaml").write_text(text)
    status, found, _ = lint_json(tmp_path, "m.sw", timeout=30)
    (d,) = [d for d in found if d["code"] == "SW705"]
    assert status == 1 and "YAML aliases (`*" in d["message"]


@pytest.mark.parametrize("text", [BILLION_LAUGHS, RECURSIVE])
def test_yaml_aliases_in_a_robot_description(tmp_path, text):
    (tmp_path / "r.yaml").write_text(text)
    (tmp_path / "m.sw").write_text(MOTION.replace("robot musashi_olegs", 'robot "r.yaml"'))
    status, found, _ = lint_json(tmp_path, "m.sw", timeout=30)
    assert status == 1 and [d["code"] for d in found] == ["SW104"]
    assert "YAML aliases (`*" in found[0]["message"]


SOLE = "lfoot: {link: l_foot, at: [0.04, 0, -0.055], chain: [lH-p, lK-p], axes: [x, z]}"


@pytest.mark.parametrize("point,said", [
    ("lfoot: {link: l_foot, at: [0.04, .nan, -0.055], chain: [lH-p, lK-p], axes: [x, z]}",
     "body.points.lfoot.at.1"),
    ("lfoot: {link: l_foot, at: [0, 0, 0], chain: [rK-p], axes: [x]}",
     "joint `rK-p` of its chain does not move link `l_foot`"),
    ("lfoot: {link: l_toe, chain: [lK-p], axes: [x]}", "no link `l_toe`"),
    ("lfoot: {link: l_foot, chain: [lK-p], axes: [w]}", "body.points.lfoot.axes.0"),
    ("lfoot: {link: l_foot, chain: [], axes: [x]}", "body.points.lfoot.chain"),
    ("lfoot: {link: l_foot, chain: [lK-p, lK-p], axes: [x]}", "names a joint or an axis twice"),
    ('"l.foot": {link: l_foot, chain: [lK-p], axes: [x]}', "a point's name is a letter"),
    ("F_lfoot: {link: l_foot, chain: [lK-p], axes: [x]}", "has the name of a joint, group"),
    ("lfoot: {link: com, at: [0, 0, 0.1], chain: [T-p], axes: [x]}", "takes no `at`"),
])
def test_a_robot_description_with_a_bad_point(tmp_path, point, said):
    """Task space's points are read as data like the rest: a bad one is SW104 at the
    `robot` line, saying what is wrong, before any kinematics runs."""
    text = resources.files("seatedwalk_dsl.robots").joinpath("musashi_olegs.yaml").read_text()
    assert SOLE in text
    (tmp_path / "r.yaml").write_text(text.replace(SOLE, point))
    (tmp_path / "m.sw").write_text(MOTION.replace("robot musashi_olegs", 'robot "r.yaml"'))
    status, found, _ = lint_json(tmp_path, "m.sw", timeout=30)
    assert status == 1 and [d["code"] for d in found] == ["SW104"], found
    assert said in found[0]["message"] and "Traceback" not in found[0]["message"]


@pytest.mark.parametrize("text", [
    "motion: m\nthresholds:\n  lean_fwd: {value: 1, unit: N, tick: " + "7" * 5000 + "}\n",
    "motion: m\nthresholds: " + "[" * 5000 + "]" * 5000 + "\n",
    "motion: m\nthresholds:\n" + "".join("  " * i + f"k{i}:\n" for i in range(1, 60)),
])
def test_yaml_numbers_and_nesting_beyond_reason(tmp_path, text):
    (tmp_path / "m.sw").write_text(TAUGHT)
    (tmp_path / "m.thresholds.yaml").write_text(text)
    status, found, _ = lint_json(tmp_path, "m.sw", timeout=30)
    assert status == 1 and "SW705" in [d["code"] for d in found]


# -- .sw numbers and paths --------------------------------------------------------------------

def test_a_4301_digit_repeat_count(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION + "sequence s\n    m x" + "9" * 4301 + "\nend\n")
    status, found, text = lint_json(tmp_path, "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW502"]
    assert "4,301 digits" in found[0]["message"] and "9" * 50 not in text


def test_a_repeat_count_above_the_limit(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION + "sequence s\n    m x10001\nend\n")
    status, found, _ = lint_json(tmp_path, "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW502"]
    assert "x10001" in found[0]["message"]


@pytest.mark.parametrize("path", ["a/" * 2_000_000 + "x.sw", "a" * 4_000_000 + ".sw"])
def test_a_long_use_path(tmp_path, path):
    """4 MB of path: refused at once (resolving it cost its length times its parts)."""
    (tmp_path / "m.sw").write_text(f'use "{path}"\n' + MOTION)
    status, found, text = lint_json(tmp_path, "m.sw", timeout=30)
    assert status == 1 and [d["code"] for d in found] == ["SW006"]
    assert len(text) < 10_000


def test_a_long_robot_path(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION.replace("robot musashi_olegs",
                                                  'robot "' + "a/" * 2_000_000 + 'r.yaml"'))
    status, found, text = lint_json(tmp_path, "m.sw", timeout=30)
    assert status == 1 and [d["code"] for d in found] == ["SW104"]


@pytest.mark.slow
def test_fmt_never_writes_a_file_lint_refuses(tmp_path):
    """A file just under the limit that the canonical form's spaces push over it."""
    from seatedwalk_dsl.source import MAX_BYTES

    line = "state s{:06d}:T-p:=u step -1deg until F_foot<=0N\n"
    count = (MAX_BYTES - 20) // len(line.format(0))
    text = "motion m\n" + "".join(line.format(i) for i in range(count)) + "end\n"
    assert len(text) <= MAX_BYTES
    path = tmp_path / "big.sw"
    path.write_text(text)
    status, out, err = sw("fmt", "-w", "big.sw", cwd=tmp_path, timeout=120)
    assert status == 1 and "SW004" in err and "too large" in err
    assert path.read_text() == text
    status, _, err = sw("fmt", "--check", "big.sw", cwd=tmp_path, timeout=120)
    assert status == 1 and "SW004" in err


def test_a_thresholds_file_that_cannot_be_used_is_not_called_missing(tmp_path):
    (tmp_path / "m.sw").write_text(TAUGHT)
    (tmp_path / "m.thresholds.yaml").write_text("a: &a [1]\nb: *a\n")
    status, found, _ = lint_json(tmp_path, "m.sw")
    assert status == 1 and sorted(d["code"] for d in found) == ["SW701", "SW705"]
    (warning,) = [d for d in found if d["code"] == "SW701"]
    assert "cannot be used" in warning["message"] and "no thresholds file" not in warning["message"]


# -- demonstration scripts (`sw record --panel script`) ---------------------------------------

MOVE = "  - {move: T-p, rate: -2 deg/s, for: 1 s}\n"


@pytest.mark.parametrize("text,said", [
    ("moves:\n  - {move: T-q, rate: -2 deg/s, for: 1 s}\n",
     ":2: move: unknown joint or group `T-q`"),
    ("moves:\n  - {move: T-p, rate: -2 deg/s, until: F_feet <= 0 N}\n",
     ":2: unknown sensor, joint or group `F_feet`"),
    ("moves:\n  - {move: T-p, rate: -2 deg/s, until: F_foot <= 0 deg}\n",
     ":2: `F_foot <= 0 deg`: `F_foot` reads in N, not deg"),
    ("moves:\n  - {move: T-p, rate: -2 degs/s, for: 1 s}\n", ":2: unknown unit 'degs'"),
    ("moves:\n  - {move: T-p, rate: -2 N/s, for: 1 s}\n",
     ":2: rate `-2 N/s`: `T-p` moves by an angle"),
    ("init:\n  T-p: 50 deg\n" + "moves:\n" + MOVE, ":2: `T-p: 50 deg` is outside its limits"),
    ("moves:\n" + MOVE + "  - {go: {lK-p: 150 deg}, in: 2 s}\n",
     ":3: `lK-p: 150 deg` is outside its limits [0, 140] deg"),
    ("moves:\n  - {move: T-p, rate: -2 deg/s}\n", ":2: give `until: SENSOR OP QUANTITY` or `for"),
    ("moves:\n  - {move: T-p, rate: 0 deg/s, for: 1 s}\n", ":2: rate `0 deg/s` must not be zero"),
    ("moves:\n  - {move: T-p, rate: -2 deg/s, for: 1e309 s}\n", ":2: `1e309 s` is not a finite"),
    ("moves:\n  - {move: T-p, rate: -2 deg/s, for: 1 s, speed: 3}\n",
     ":2: `moves.0.speed`: Extra inputs are not permitted"),
    ("moves:\n" + MOVE + "repeat: '3'\n", ":3: `repeat`: Input should be a valid integer"),
    ("robot: other_robot\nmoves:\n" + MOVE, ":1: the script is for `other_robot`"),
    ("x: &a {move: T-p, rate: -2 deg/s, for: 1 s}\nmoves:\n  - *a\n", ":3:5: YAML aliases"),
    ("moves:\n  - {move: T-p, move: K-p, rate: -2 deg/s, for: 1 s}\n", ":2:17: duplicate key"),
    ("- move\n", ":1: a demonstration script is a mapping"),
    # a group and one of its members: two targets for one joint, a `go` that never arrives
    ("moves:\n  - {go: {K-p: 10 deg, lK-p: 80 deg}, in: 1 s}\n",
     ":2: `go` moves lK-p twice (by K-p and by lK-p)"),
])
def test_a_bad_demonstration_script_is_refused_by_line_before_anything_moves(tmp_path, text,
                                                                              said):
    (tmp_path / "demo.yaml").write_text(text)
    status, out, err = sw("record", "--panel", "script", "--script", "demo.yaml", cwd=tmp_path)
    assert status == 2 and not out, out + err
    assert err.startswith("sw record: error: demonstration script demo.yaml") and said in err, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "runs").exists()  # nothing moved: no log


def test_a_secret_given_as_a_demonstration_script_is_not_shown(tmp_path, secret):
    status, out, err = sw("record", "--panel", "script", "--script", str(secret), cwd=tmp_path)
    assert status == 2 and "demonstration script" in err
    undisclosed(out + err)


def test_a_script_not_named_yaml_is_judged_by_line_but_never_quoted(tmp_path):
    (tmp_path / "notes.txt").write_text("moves:\n  - {move: hunter2, rate: -2 deg/s, for: 1 s}\n")
    status, out, err = sw("record", "--panel", "script", "--script", "notes.txt", cwd=tmp_path)
    assert status == 2 and "demonstration script notes.txt:2: not a valid" in err, err
    undisclosed(out + err)
