"""Reading files as data: motion sources, thresholds files and robot descriptions.

Every other stage works on a `Source` (or on the data `load_yaml` returns), so a
bad file is turned into a diagnostic here, once, before a parser sees it:

- only regular files are read (a named pipe, a device such as `/dev/zero` or
  `/dev/stdin`, or a directory is refused before reading, so nothing hangs), and
  never more than `MAX_BYTES` (the limit applies while reading, not after);
- a file's content appears in diagnostics (excerpts, echoed tokens, YAML error
  contexts) only if the real file, after symlinks, is named like one of ours: a
  `.sw` motion file or a `.yaml` thresholds file or robot description
  (`shows_content`). Anything else (`use "/etc/shadow"`, a thresholds file
  symlinked to a secret) is reported by code and position only;
- YAML is read without aliases (`*name`) and at most `MAX_YAML_DEPTH` deep, so an
  alias bomb or a recursive alias is an error in milliseconds.
"""

from __future__ import annotations

import bisect
import errno
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path

import yaml

# A motion file is a few hundred lines; 8 MiB leaves room for generated files
# (benchmarks) while refusing a stray log or image before it is decoded.
MAX_BYTES = 8 * 1024 * 1024
# Linux's PATH_MAX: no longer path can be opened, and resolving one costs time
# proportional to its length times its number of parts.
MAX_PATH = 4096
# The names of files whose content diagnostics may show (judged after symlinks).
SHOWN_SUFFIXES = (".sw", ".yaml", ".yml")
# Thresholds files nest five levels, robot descriptions four.
MAX_YAML_DEPTH = 32

_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_BaseLoader):
    """Numbers only as decimals: YAML 1.1's `0x33` (51), `0o17`, `010` (8) and `1:00`
    (sexagesimal 60) stay strings, which a number field then refuses."""


_Loader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers
            if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
    for first, resolvers in _BaseLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$"),
                              list("-+0123456789"))
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
               r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
    list("-+0123456789."))
_KINDS = {stat.S_IFDIR: "a directory", stat.S_IFIFO: "a named pipe",
          stat.S_IFCHR: "a character device", stat.S_IFBLK: "a block device",
          stat.S_IFSOCK: "a socket"}


class SourceError(Exception):
    """A file that cannot be taken as motion source text.

    `code` is the diagnostic code (see `diagnostic.CODES`); `line`/`column` say
    where, when a position helps (the first undecodable byte). `shown` is False for
    a file whose content must not appear in diagnostics (`shows_content`).
    """

    def __init__(self, code: str, message: str, line: int = 1, column: int = 1,
                 help: str | None = None):
        super().__init__(message)
        self.code = code
        self.message = message
        self.line = line
        self.column = column
        self.help = help
        self.shown = True


class NotARegularFile(OSError):
    """A path that names a directory, a named pipe, a device or a socket."""

    def __init__(self, path, kind: str):
        code = errno.EISDIR if kind == "a directory" else errno.EINVAL
        super().__init__(code, f"not a regular file ({kind})", str(path))


@dataclass(frozen=True)
class Source:
    """The text of one file, with a line index for spans and excerpts."""

    name: str  # as given by the user (relative paths stay relative in messages)
    text: str
    path: Path | None = None
    shown: bool = True  # may diagnostics show its content (see `shows_content`)
    _starts: list[int] = field(default_factory=list, repr=False, compare=False)

    def __post_init__(self) -> None:
        starts = [0]
        find = self.text.find
        i = find("\n")
        while i >= 0:
            starts.append(i + 1)
            i = find("\n", i + 1)
        object.__setattr__(self, "_starts", starts)

    @property
    def line_count(self) -> int:
        return len(self._starts)

    def line(self, number: int) -> str:
        """The text of 1-based line `number`, without its line break."""
        if not 1 <= number <= len(self._starts):
            return ""
        start = self._starts[number - 1]
        end = self._starts[number] - 1 if number < len(self._starts) else len(self.text)
        return self.text[start:end].rstrip("\r")

    def position(self, offset: int) -> tuple[int, int]:
        """1-based (line, column) of a character offset."""
        offset = max(0, min(offset, len(self.text)))
        index = bisect.bisect_right(self._starts, offset) - 1
        return index + 1, offset - self._starts[index] + 1


def shows_content(path: Path | str) -> bool:
    """Whether diagnostics may quote the file: its real name (after symlinks) is ours."""
    try:
        real = os.path.realpath(path)
    except (OSError, ValueError):
        return False
    return real.endswith(SHOWN_SUFFIXES)


def _too_large(size: int) -> SourceError:
    return SourceError(
        "SW004",
        f"file is too large ({size:,} bytes; the limit is {MAX_BYTES:,})",
        help="motion files, thresholds files and robot descriptions are short texts; "
        "is this the right file?",
    )


def decode(name: str, data: bytes, path: Path | None = None, shown: bool = True) -> Source:
    """Turn raw bytes into a `Source`, or raise `SourceError` saying why not."""
    if len(data) > MAX_BYTES:
        raise _too_large(len(data))
    nul = data.find(b"\0")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        column = nul - (data.rfind(b"\n", 0, nul) + 1) + 1
        raise SourceError("SW003", "file looks binary (it contains a NUL byte)", line, column,
                          help="motion files are UTF-8 text")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise SourceError("SW002", f"file is not valid UTF-8 (byte 0x{data[err.start]:02x})",
                          line, column, help="save the file as UTF-8") from None
    return Source(name, text, path, shown)


def read_bytes(path: Path | str) -> bytes:
    """The bytes of a regular file, at most `MAX_BYTES` of them.

    OSError if it cannot be read, `NotARegularFile` (an OSError) for anything that
    is not a regular file, `SourceError` SW004 if it is larger than the limit.
    """
    if len(os.fsencode(path)) > MAX_PATH:
        raise OSError(errno.ENAMETOOLONG, f"path longer than {MAX_PATH:,} bytes", str(path))
    kind = _KINDS.get(stat.S_IFMT(os.stat(path).st_mode))
    if kind:  # refused before opening: opening a device or a pipe can block or act
        raise NotARegularFile(path, kind)
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    fd = os.open(path, flags)
    with os.fdopen(fd, "rb", buffering=0) as handle:
        info = os.fstat(fd)  # the file opened, which may have been swapped since the stat
        if not stat.S_ISREG(info.st_mode):
            kind = _KINDS.get(stat.S_IFMT(info.st_mode), "an unknown kind of file")
            raise NotARegularFile(path, kind)
        chunks, size = [], 0
        while size <= MAX_BYTES:  # the limit holds while reading: a file may grow
            chunk = handle.read(min(MAX_BYTES + 1 - size, max(info.st_size - size, 0) + 65536))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    if size > MAX_BYTES:
        # Don't read the rest of a huge file just to say it is huge.
        raise _too_large(max(size, info.st_size))
    return b"".join(chunks)


def read(path: Path, name: str | None = None) -> Source:
    """Read a motion file. I/O problems raise `OSError`; bad content `SourceError`."""
    shown = shows_content(path)
    try:
        return decode(name if name is not None else str(path), read_bytes(path), path, shown)
    except SourceError as err:
        err.shown = shown
        raise


# -- YAML ---------------------------------------------------------------------------------

class YAMLProblem(Exception):
    """YAML that is not plain data: `message`, and `line`/`column` (1-based) in the text."""

    def __init__(self, message: str, line: int = 1, column: int = 1):
        super().__init__(message)
        self.message = message
        self.line = line
        self.column = column


def _mark(mark) -> tuple[int, int]:
    return (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)


def load_yaml(text: str):
    """(data, root node) of a YAML document of plain data; `YAMLProblem` if it is not.

    Aliases are refused (thresholds files and robot descriptions need none, and an
    alias is how a few hundred bytes expand to gigabytes, or to a cycle), and so is
    nesting deeper than `MAX_YAML_DEPTH`. Both are found in one pass over the events,
    before any node is built. The root node is None for an empty document.
    """
    depth = 0
    try:
        for event in yaml.parse(text, Loader=_Loader):
            if isinstance(event, yaml.AliasEvent):
                raise YAMLProblem(f"YAML aliases (`*{event.anchor}`) are not allowed here: "
                                  "write the value out", *_mark(event.start_mark))
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_YAML_DEPTH:
                    raise YAMLProblem(f"nested more than {MAX_YAML_DEPTH} levels deep",
                                      *_mark(event.start_mark))
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        loader = _Loader(text)
        try:
            root = loader.get_single_node()
            _refuse_duplicate_keys(root)
            data = loader.construct_document(root) if root is not None else None
        finally:
            loader.dispose()
    except yaml.YAMLError as err:
        problem = getattr(err, "problem", None) or str(err)
        raise YAMLProblem(f"not valid YAML: {problem}",
                          *_mark(getattr(err, "problem_mark", None))) from None
    except (ValueError, OverflowError, RecursionError) as err:
        # an integer of more than 4,300 digits, an impossible date
        why = "a number has too many digits" if "digits" in str(err) else str(err)
        raise YAMLProblem(f"a value cannot be read: {why}") from None
    return data, root


def _refuse_duplicate_keys(root) -> None:
    """`YAMLProblem` at the first key that repeats one before it in its mapping: YAML would
    silently let the last win (`lean_back:` taught twice, `motion:` given twice)."""
    stack = [root] if root is not None else []
    found = None
    while stack:
        node = stack.pop()
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode):
                    ident = (key.tag, key.value)
                    if ident in seen:
                        mark = key.start_mark
                        if found is None or (mark.line, mark.column) < found[0]:
                            found = ((mark.line, mark.column), key.value, seen[ident], mark)
                    else:
                        seen[ident] = key.start_mark.line + 1
                stack.append(value)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)
    if found is not None:
        _, key, first, mark = found
        raise YAMLProblem(f"duplicate key `{key}` (the first is on line {first}): give each "
                          "key once", *_mark(mark))
