"""Bad input (issue: "Bad input"): each gives a diagnostic and the right exit status."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import MOTION, sw
from seatedwalk_dsl.source import MAX_BYTES


def lint_json(path):
    status, out, err = sw("lint", "--format", "json", str(path))
    assert "Traceback" not in err
    return status, json.loads(out)


@pytest.mark.parametrize("name, data, code", [
    ("empty.sw", b"", "SW005"),
    ("blank.sw", b"\n  \n\t\n", "SW005"),
    ("comments.sw", b"# nothing here yet\n", "SW005"),
    ("binary.sw", b"motion m\n\x00\x01\x02\xff", "SW003"),
    ("latin1.sw", "motion m # caf\xe9\nend\n".encode("latin-1"), "SW002"),
    ("gibberish.sw", b"\x89PNG\r\n\x1a\n", "SW002"),
])
def test_bad_files_give_one_diagnostic(tmp_path, name, data, code):
    path = tmp_path / name
    path.write_bytes(data)
    status, found = lint_json(path)
    assert status == 1
    assert [d["code"] for d in found] == [code]


def test_position_of_the_first_bad_byte(tmp_path):
    path = tmp_path / "latin1.sw"
    path.write_bytes("motion m\n    # caf\xe9\nend\n".encode("latin-1"))
    _, (d,) = lint_json(path)
    assert d["location"] == {"row": 2, "column": 10}


def test_huge_file_is_refused_without_reading_it_all(tmp_path):
    path = tmp_path / "huge.sw"
    with open(path, "wb") as handle:  # 50 MB of plausible text
        line = b"# " + b"x" * 98 + b"\n"
        handle.write(line * (50 * 1024 * 1024 // len(line)))
    assert path.stat().st_size > MAX_BYTES
    status, (d,) = lint_json(path)
    assert status == 1 and d["code"] == "SW004"


def test_utf8_bom_is_accepted(tmp_path):
    path = tmp_path / "bom.sw"
    path.write_bytes(b"\xef\xbb\xbf" + MOTION.encode())
    status, found = lint_json(path)
    assert status == 0 and found == []


def test_missing_path_is_a_usage_error(tmp_path):
    status, out, err = sw("lint", str(tmp_path / "nope.sw"))
    assert status == 2 and "no such file or directory" in err and "Traceback" not in err


def test_read_error_is_an_io_error():
    """/proc/self/mem exists but reading it from the start fails (EIO)."""
    if not Path("/proc/self/mem").exists():
        pytest.skip("needs Linux /proc")
    status, _, err = sw("lint", "/proc/self/mem")
    assert status == 2 and "cannot read /proc/self/mem" in err and "Traceback" not in err


def test_used_path_that_cannot_be_read(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "m.sw").write_text('use "sub"\n' + MOTION)
    status, found = lint_json(tmp_path / "m.sw")
    assert status == 1 and [d["code"] for d in found] == ["SW006"]
    assert found[0]["location"] == {"row": 1, "column": 5}


def test_bad_usage_exits_2():
    status, _, err = sw("lint", "--format", "xml", "motions")
    assert status == 2 and "invalid choice" in err


def test_motion_files_are_data(tmp_path):
    """Nothing in a motion file is evaluated: Python in it is just a syntax error."""
    marker = tmp_path / "pwned"
    path = tmp_path / "evil.sw"
    path.write_text(f'motion m\n    __import__("os").system("touch {marker}")\nend\n')
    status, found = lint_json(path)
    assert status == 1 and {d["code"] for d in found} == {"SW001"}
    assert not marker.exists()


def test_deep_nesting_is_a_diagnostic_not_a_crash(tmp_path):
    depth = 5000
    items = [MOTION] + [f"sequence s{i}\n    {'s' + str(i + 1) if i + 1 < depth else 'm'}\nend\n"
                        for i in range(depth)]
    path = tmp_path / "deep.sw"
    path.write_text("\n".join(items))
    status, found = lint_json(path)
    assert status == 1 and {d["code"] for d in found} == {"SW504"}


def test_long_use_chain_is_a_diagnostic(tmp_path):
    for i in range(40):
        body = f'use "f{i + 1}.sw"\n' if i < 39 else ""
        (tmp_path / f"f{i}.sw").write_text(body + MOTION.replace("motion m", f"motion m{i}"))
    status, found = lint_json(tmp_path / "f0.sw")
    assert status == 1 and "SW106" in {d["code"] for d in found}
