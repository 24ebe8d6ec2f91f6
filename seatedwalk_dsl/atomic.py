"""Writing files so that a crash leaves the old file or the new one, never half of either.

`write_atomic(path, text)`:

- the text goes to one temporary file beside the target, `.NAME.tmp`, is fsynced and
  renamed over `NAME`, and the folder is fsynced. The temporary name is the same
  every time, so a writer killed mid-write (kill -9, a power cut) leaves at most that
  one file, and the next write of `NAME` removes it, along with any other stale
  `.NAME.*.tmp` (the names earlier versions used, a `.partial` file's);
- writers in one folder take turns (an advisory lock on the folder), so two never share
  a temporary file;
- a new file gets the mode the user's umask gives (0666 masked, as editors do); a
  replaced file keeps its mode. A symlink stays a symlink: the file it points to is
  replaced;
- with `backup=True` the file as it was is kept first as `NAME.~N~`, N one more than
  the highest there (GNU `cp --backup=numbered`): a hard link to it, so the backup is
  the old file itself, made before the rename (a copy where hard links are not
  supported).
"""

from __future__ import annotations

import errno
import os
import re
from pathlib import Path

try:
    import fcntl
except ImportError:  # not on POSIX: no lock, the rest holds
    fcntl = None

_CLOEXEC = getattr(os, "O_CLOEXEC", 0)


def temp_path(path: Path) -> Path:
    """The temporary file a write of `path` goes through."""
    return path.with_name(f".{path.name}.tmp")


def write_atomic(path: Path, text: str, backup: bool = False) -> Path | None:
    """Replace `path` with `text` (UTF-8) atomically; the backup made, if any."""
    path = Path(path)
    if path.is_symlink():
        path = Path(os.path.realpath(path))
    folder = path.parent
    folder.mkdir(parents=True, exist_ok=True)
    data = text.encode("utf-8")
    folder_fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | _CLOEXEC)
    try:
        _lock(folder_fd)
        _remove_stale(folder, path.name)
        tmp = temp_path(path)
        kept = None
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _CLOEXEC, 0o666)
        try:
            with os.fdopen(fd, "wb") as handle:
                try:
                    os.fchmod(handle.fileno(), os.stat(path).st_mode & 0o7777)
                except FileNotFoundError:
                    pass
                handle.write(data)
                handle.flush()
                os.fsync(handle.fileno())
            if backup and path.exists():
                kept = _backup(path)
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise
        os.fsync(folder_fd)
    finally:
        os.close(folder_fd)  # and the lock with it
    return kept


def _lock(folder_fd: int) -> None:
    if fcntl is None:
        return
    try:
        fcntl.flock(folder_fd, fcntl.LOCK_EX)
    except OSError:
        pass  # a file system without locks (some network ones): write unlocked


def _remove_stale(folder: Path, name: str) -> None:
    """Temporary files of earlier writes of `name` that did not finish (the lock is held:
    no writer of ours is using them)."""
    prefix = f".{name}."
    with os.scandir(folder) as entries:
        stale = [e.name for e in entries if e.name.startswith(prefix) and e.name.endswith(".tmp")]
    for stale_name in stale:
        try:
            os.unlink(folder / stale_name)
        except FileNotFoundError:
            pass


def _backup(path: Path) -> Path:
    """Keep `path` as `NAME.~N~`, N one more than the highest backup there."""
    pattern = re.compile(re.escape(path.name) + r"\.~([0-9]{1,9})~")
    with os.scandir(path.parent) as entries:
        numbers = [int(m.group(1)) for e in entries if (m := pattern.fullmatch(e.name))]
    number = max(numbers, default=0) + 1
    while True:
        kept = path.with_name(f"{path.name}.~{number}~")
        try:
            os.link(path, kept, follow_symlinks=False)
            return kept
        except FileExistsError:
            number += 1
        except OSError as err:
            if err.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV,
                                 errno.EMLINK, errno.ENOSYS):
                raise
            return _copy(path, kept)


def _copy(path: Path, kept: Path) -> Path:
    data = path.read_bytes()
    fd = os.open(kept, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _CLOEXEC,
                 os.stat(path).st_mode & 0o777)
    with os.fdopen(fd, "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())
    return kept
