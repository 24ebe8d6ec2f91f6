"""Atomic writes: the old file or the new one, the user's umask, nothing left behind."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from seatedwalk_dsl.atomic import temp_path, write_atomic

# A writer that stops for good just before its temporary file is complete and renamed:
# where a kill -9 or a power cut hurts most.
STUCK_WRITER = """
import os, sys, time
from pathlib import Path
from seatedwalk_dsl import atomic

def stuck(fd):
    print("writing", flush=True)
    time.sleep(600)

atomic.os.fsync = stuck
atomic.write_atomic(Path(sys.argv[1]), "half of the new text" * 1000)
"""


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def in_subprocess(code: str, *args: str, umask: int | None = None, **kw):
    def preexec():
        if umask is not None:
            os.umask(umask)
    return subprocess.run([sys.executable, "-c", code, *args], preexec_fn=preexec,
                          capture_output=True, timeout=60, **kw)


@pytest.mark.parametrize("umask, expected", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_new_files_get_the_users_umask(tmp_path, umask, expected):
    path = tmp_path / "new.thresholds.yaml"
    proc = in_subprocess("import sys; from pathlib import Path; "
                         "from seatedwalk_dsl.atomic import write_atomic; "
                         "write_atomic(Path(sys.argv[1]), 'x: 1\\n')", str(path), umask=umask)
    assert proc.returncode == 0, proc.stderr
    assert mode(path) == expected


def test_a_replaced_file_keeps_its_mode(tmp_path):
    path = tmp_path / "m.sw"
    path.write_text("old\n")
    path.chmod(0o640)
    write_atomic(path, "new\n")
    assert path.read_text() == "new\n" and mode(path) == 0o640


def test_a_symlink_stays_a_symlink(tmp_path):
    (tmp_path / "profiles").mkdir()
    target = tmp_path / "profiles" / "real.thresholds.yaml"
    target.write_text("old\n")
    link = tmp_path / "m.thresholds.yaml"
    link.symlink_to(target)
    write_atomic(link, "new\n")
    assert link.is_symlink() and target.read_text() == "new\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.thresholds.yaml", "profiles"]


def test_kill_9_mid_write_keeps_the_old_file_and_the_next_write_cleans_up(tmp_path):
    path = tmp_path / "m.thresholds.yaml"
    path.write_text("the old text\n")
    writer = subprocess.Popen([sys.executable, "-c", STUCK_WRITER, str(path)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        assert writer.stdout.readline() == b"writing\n", writer.stderr.read()
        os.kill(writer.pid, signal.SIGKILL)
        writer.wait(timeout=30)
    finally:
        if writer.poll() is None:
            writer.kill()
    assert path.read_text() == "the old text\n"  # never half of the new one
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == \
        [temp_path(path).name]  # one file with a known name, not a new one per crash
    write_atomic(path, "the new text\n")  # the lock died with the writer
    assert path.read_text() == "the new text\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.thresholds.yaml"]


def test_stale_temporary_files_of_earlier_versions_are_removed(tmp_path):
    """mkstemp's random names (earlier versions), a teaching session's `.partial`'s."""
    path = tmp_path / "m.thresholds.yaml"
    for stale in (".m.thresholds.yaml.k2j4h3a1.tmp", ".m.thresholds.yaml.partial.tmp",
                  ".m.thresholds.yaml.partial.x8d7f6g5.tmp"):
        (tmp_path / stale).write_text("half")
    (tmp_path / ".other.tmp").write_text("not ours")
    write_atomic(path, "x\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.tmp", "m.thresholds.yaml"]


def test_concurrent_writers_never_mix(tmp_path):
    """Two processes replacing one file 100 times each: every read is one whole text."""
    path = tmp_path / "m.thresholds.yaml"
    code = ("import sys; from pathlib import Path; from seatedwalk_dsl.atomic import "
            "write_atomic\nfor i in range(100):\n    write_atomic(Path(sys.argv[1]), "
            "sys.argv[2] * 20000)\n")
    writers = [subprocess.Popen([sys.executable, "-c", code, str(path), letter])
               for letter in "ab"]
    while any(w.poll() is None for w in writers):
        if path.exists():
            text = path.read_text()
            assert text in ("a" * 20000, "b" * 20000)
    assert all(w.wait(timeout=60) == 0 for w in writers)
    assert [p.name for p in tmp_path.iterdir()] == ["m.thresholds.yaml"]


def test_backup_is_the_old_file(tmp_path):
    path = tmp_path / "m.thresholds.yaml"
    path.write_text("old\n")
    path.chmod(0o600)
    kept = write_atomic(path, "new\n", backup=True)
    assert kept == tmp_path / "m.thresholds.yaml.~1~"
    assert kept.read_text() == "old\n" and mode(kept) == 0o600
    assert write_atomic(tmp_path / "fresh.yaml", "x\n", backup=True) is None
