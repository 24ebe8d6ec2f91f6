"""Reading motion files as text: size, binary and encoding checks, and positions.

Every other stage works on a `Source`, so a bad file is turned into a diagnostic
here, once, before the parser sees it.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from pathlib import Path

# A motion file is a few hundred lines; 8 MiB leaves room for generated files
# (benchmarks) while refusing a stray log or image before it is decoded.
MAX_BYTES = 8 * 1024 * 1024


class SourceError(Exception):
    """A file that cannot be taken as motion source text.

    `code` is the diagnostic code (see `diagnostic.CODES`); `line`/`column` say
    where, when a position helps (the first undecodable byte).
    """

    def __init__(self, code: str, message: str, line: int = 1, column: int = 1,
                 help: str | None = None):
        super().__init__(message)
        self.code = code
        self.message = message
        self.line = line
        self.column = column
        self.help = help


@dataclass(frozen=True)
class Source:
    """The text of one file, with a line index for spans and excerpts."""

    name: str  # as given by the user (relative paths stay relative in messages)
    text: str
    path: Path | None = None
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


def _too_large(size: int) -> SourceError:
    return SourceError(
        "SW004",
        f"file is too large for a motion file ({size:,} bytes; the limit is {MAX_BYTES:,})",
        help="motion files are short texts; is this the right file?",
    )


def decode(name: str, data: bytes, path: Path | None = None) -> Source:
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
    return Source(name, text, path)


def read(path: Path, name: str | None = None) -> Source:
    """Read a motion file. I/O problems raise `OSError`; bad content `SourceError`."""
    with open(path, "rb") as handle:
        data = handle.read(MAX_BYTES + 1)
        if len(data) > MAX_BYTES:
            # Don't read the rest of a huge file just to say it is huge.
            raise _too_large(path.stat().st_size)
    return decode(name if name is not None else str(path), data, path)
