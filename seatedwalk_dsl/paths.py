"""The paths a command reads and writes, checked before anything moves, so that a bad
path is a usage error, never a fault halfway through a run.

An input a flag names must exist and be a regular file (or a folder, where one is
meant). An output is a regular file, or a new one, in a folder that can be written: a
folder, a FIFO or a device where a file should be is refused, and writability is proved
by making (and removing) a file there, so that a read-only disk is found even by root.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from .usage import UsageError


def input_path(flag: str, text: str | None, folder_ok: bool = False) -> Path | None:
    """A path a flag names that must exist (a regular file, or a folder if allowed)."""
    if text is None:
        return None
    path = Path(text)
    if path.is_dir():
        if folder_ok:
            return path
        raise UsageError(f"{flag} {text}: is a folder, not a file")
    if not path.exists():
        raise UsageError(f"{flag} {text}: no such file" + (" or folder" if folder_ok else ""))
    if not path.is_file():
        raise UsageError(f"{flag} {text}: not a regular file")
    return path


class OutputError(OSError):
    """An output path that cannot be written; the message names it and says why."""


def _refuse(path: Path, why: str) -> OutputError:
    return OutputError(f"{path}: {why}")


def check_output(path: str | Path, what: str = "file") -> Path:
    """Raise `OutputError` unless `path` can be written as a regular file (a new one
    included, in folders still to be made). Nothing is written."""
    text = str(path)
    path = Path(path)
    if text.endswith(("/", os.sep)) or path.is_dir():
        raise _refuse(path, f"is a folder; give the {what} a file name")
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as err:
        raise _refuse(path, err.strerror or str(err)) from None
    if mode is not None and not stat.S_ISREG(mode):
        raise _refuse(path, f"is not a regular file (a device, FIFO or socket); give the "
                      f"{what} a file name")
    check_folder(path.parent, what)
    return path


def check_folder(folder: Path, what: str = "file") -> Path:
    """Prove that a file can be made in `folder`, or, if it does not exist yet, in the
    nearest folder above it that does (where it would be made). Makes nothing."""
    folder = Path(folder)
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise _refuse(folder, f"cannot write the {what} there: {existing} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".sw-write-check.")
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise _refuse(folder, f"cannot write the {what} there: {err.strerror or err}") from None
    return folder


def open_output(path: Path, what: str = "file") -> tuple[int, bool]:
    """`check_output`, then open `path` for writing, without truncating it: (descriptor,
    whether the file was made here, with the user's umask). The caller truncates when it
    starts writing, so that a usage error found before then leaves a user's file as it was."""
    path = check_output(path, what)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise _refuse(path.parent, err.strerror or str(err)) from None
    flags = os.O_WRONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)
    try:
        try:
            fd, created = os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o666), True
        except FileExistsError:
            fd, created = os.open(path, flags), False
    except OSError as err:
        raise _refuse(path, err.strerror or str(err)) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):  # swapped for something else since the check
        os.close(fd)
        raise _refuse(path, "is not a regular file")
    return fd, created


def display_name(path: Path) -> str:
    """A path as users read it: relative to the working directory when inside it."""
    try:
        relative = os.path.relpath(path)
    except ValueError:
        return str(path)
    return relative if not relative.startswith("..") else str(Path(path).absolute())


def write_regular(path: Path, data: bytes) -> None:
    """`data` into `path`, a regular file (made if need be): a FIFO or a device put there
    since it was checked is refused (OSError), never opened for writing."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | \
        getattr(os, "O_CLOEXEC", 0)
    fd = os.open(path, flags, 0o666)
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise OSError(0, "not a regular file")
        os.ftruncate(fd, 0)
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
    finally:
        os.close(fd)
