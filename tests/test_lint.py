"""`sw lint`: golden diagnostics in all three formats, exit status, directories."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from helpers import MOTION, REPO, sw

GOLDEN = Path(__file__).parent / "golden"
EXPECTED = {"full": "errors.full.txt", "concise": "errors.concise.txt", "json": "errors.json"}


@pytest.mark.parametrize("fmt", sorted(EXPECTED))
def test_golden_diagnostics(fmt):
    status, out, err = sw("lint", "--format", fmt, "errors.sw", cwd=GOLDEN)
    assert status == 1 and err == ""
    path = GOLDEN / EXPECTED[fmt]
    if os.environ.get("SW_UPDATE_GOLDEN"):
        path.write_text(out, encoding="utf-8")
    assert out == path.read_text(encoding="utf-8")


def test_golden_diagnostics_of_the_second_edition():
    """Parameters, readings, taught names, several targets, postures, arguments: each
    mistake reported once, where it was made, with a "did you mean" where one fits."""
    status, out, err = sw("lint", "second.sw", cwd=GOLDEN)
    assert status == 1 and err == ""
    path = GOLDEN / "second.full.txt"
    if os.environ.get("SW_UPDATE_GOLDEN"):
        path.write_text(out, encoding="utf-8")
    assert out == path.read_text(encoding="utf-8")


def test_json_shape_is_the_specs():
    _, out, _ = sw("lint", "--format", "json", "errors.sw", cwd=GOLDEN)
    found = json.loads(out)
    assert found and all(set(d) == {"code", "severity", "message", "filename", "location",
                                    "end_location", "help"} for d in found)
    assert all(set(d["location"]) == {"row", "column"} for d in found)
    # the thresholds file's problems are reported in the thresholds file
    assert {"errors.sw", "errors.thresholds.yaml"} == {d["filename"] for d in found}


def test_full_format_parts():
    _, out, _ = sw("lint", "errors.sw", cwd=GOLDEN)
    block = next(b for b in out.split("\n\n") if "SW101" in b)
    assert block.splitlines() == [
        "error[SW101]: unknown joint or group `lK-q`",
        " --> errors.sw:9:23",
        "  |",
        "9 |     state extend:     lK-q := u step -3 deg until lK-p <= C",
        "  |                       ^^^^",
        "  |",
        "help: did you mean `lK-y`?",
    ]


def test_exit_status_warnings_only(tmp_path):
    (tmp_path / "m.sw").write_text(MOTION.replace("step -3 deg", "step -20 deg"))
    status, out, _ = sw("lint", "--format", "concise", "m.sw", cwd=tmp_path)
    assert status == 0 and "SW303" in out


def test_clean_exit_and_summary():
    status, out, _ = sw("lint", "motions")  # the paper's motions and the examples
    count = len(list((REPO / "motions").rglob("*.sw")))
    assert count >= 5
    assert status == 0 and out.strip() == f"All checks passed ({count} files checked)."


def test_directories_and_files_together(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "one.sw").write_text(MOTION)
    (tmp_path / "a" / "notes.txt").write_text("not a motion")
    (tmp_path / "two.sw").write_text(MOTION.replace("motion m", "motion n")
                                     .replace("5 Hz", "5 Hzz"))
    status, out, _ = sw("lint", "--format", "concise", "a", "two.sw", cwd=tmp_path)
    assert status == 1
    assert out.splitlines() == ["two.sw:3:12: SW105 unknown unit `Hzz`",
                                "Found 1 error (2 files checked)."]


def test_used_file_diagnostics_reported_once(tmp_path):
    (tmp_path / "lib.sw").write_text(MOTION.replace("5 Hz", "5 Hzz"))
    (tmp_path / "main.sw").write_text('use "lib.sw"\nsequence s\n    m x2\nend\n')
    status, out, _ = sw("lint", "--format", "concise", ".", cwd=tmp_path)
    assert status == 1 and out.count("SW105") == 1


def test_thresholds_option_needs_one_file():
    status, _, err = sw("lint", "--thresholds", "x.yaml", "motions")
    assert status == 2 and "one motion file" in err


def test_help_lists_the_commands():
    status, out, _ = sw("--help")
    assert status == 0
    for command in ("lint", "fmt", "compile"):
        assert command in out
    assert (REPO / "README.md").read_text().count("sw lint") >= 1
