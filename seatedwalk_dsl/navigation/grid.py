"""An occupancy grid in the ROS map_server format, and the chair on it as a disc.

    # motions/maps/lab.yaml
    image: lab.pgm            # relative to this file: PGM (P5 8/16-bit, P2) or PNG
    resolution: 0.05          # m per cell
    origin: [-3.0, -4.0, 0.0] # x, y (m), yaw (rad) of the image's lower-left corner
    occupied_thresh: 0.65
    free_thresh: 0.196
    negate: 0
    mode: trinary             # optional: trinary (the default), scale or raw

A pixel's shade s = value / maxval (0 black .. 1 white; a colour PNG's R, G, B averaged)
becomes, as map_server makes it:

- trinary and scale: p = 1 - s (s if `negate`); occupied if p > occupied_thresh, free if
  p < free_thresh, else unknown. In scale mode a pixel that is not opaque is unknown, and
  map_server gives the cells between the thresholds a probability, 1..99: the chair never
  enters them, so here they are unknown, as in trinary;
- raw: the value is the occupancy in percent (round(s * 255), so the 8-bit sample itself),
  anything above 100 unknown (map_server's -1 stored as 255). There is no map_server
  meaning for the thresholds in raw mode; here a cell is occupied if percent / 100 >
  occupied_thresh and free if percent / 100 < free_thresh, else unknown. `negate` with raw
  is refused: ROS 1 inverts the value first, Nav2 does not.

The image's first row is the top of the map: `Grid` rows count up from the bottom (row 0 at
y = origin y). The origin's yaw must be 0: most of ROS ignores it (Nav2 says so), and a
map turned under the planner would be a surprise. Keys other than the above are refused,
and so is anything map_server would refuse. Every file is read with `source.read_bytes`
(regular files only, at most `source.MAX_BYTES`).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# Larger maps are refused before their cells are made (and before a PNG is decoded).
MAX_CELLS_SIDE = 10_000
MAX_CELLS = 16_000_000  # 200 m x 200 m at 5 cm: a PNG that small on disk cannot fill the memory
# A disc that touches exactly counts as touching, whatever r / resolution rounds to.
TOUCH_TOLERANCE = 1e-9


class MapError(Exception):
    """A map that cannot be used: "FILE:LINE: what" or "FILE: what"."""


@dataclass(frozen=True, eq=False)
class Grid:
    resolution: float  # m per cell
    origin: tuple[float, float, float]  # x, y (m), yaw (rad) of cell (0, 0)'s lower-left corner
    occupied: np.ndarray  # bool [rows, cols], row 0 the bottom row (the image flipped)
    unknown: np.ndarray  # bool, same shape: neither free nor occupied
    name: str = ""  # as shown in messages
    _blocked: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        occupied = np.array(self.occupied, dtype=bool)
        unknown = (np.zeros_like(occupied) if self.unknown is None
                   else np.array(self.unknown, dtype=bool))
        if occupied.ndim != 2 or 0 in occupied.shape:
            raise ValueError(f"a grid is a 2-D array of at least one cell, not {occupied.shape}")
        if unknown.shape != occupied.shape:
            raise ValueError(f"unknown {unknown.shape} and occupied {occupied.shape} differ")
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise ValueError(f"resolution {self.resolution!r} is not a positive number")
        origin = tuple(float(v) for v in self.origin)
        if len(origin) != 3 or not all(math.isfinite(v) for v in origin):
            raise ValueError(f"origin {self.origin!r} is not three finite numbers")
        if origin[2] != 0.0:
            raise ValueError(f"origin yaw {origin[2]!r}: only 0 is supported")
        occupied.setflags(write=False)
        unknown.setflags(write=False)
        object.__setattr__(self, "occupied", occupied)
        object.__setattr__(self, "unknown", unknown)
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "resolution", float(self.resolution))

    @classmethod
    def from_array(cls, occupied, resolution: float, origin=(0.0, 0.0, 0.0), unknown=None,
                   name: str = "") -> Grid:
        """A grid from arrays whose row 0 is the bottom (y = origin y); `ValueError` if bad."""
        return cls(float(resolution), tuple(origin), occupied, unknown, name)

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape

    def bounds(self) -> tuple[float, float, float, float]:
        """xmin, xmax, ymin, ymax of the map, in the world."""
        rows, cols = self.shape
        x, y, _ = self.origin
        return x, x + cols * self.resolution, y, y + rows * self.resolution

    def cell(self, x: float, y: float) -> tuple[int, int] | None:
        """(row, col) of the cell holding (x, y); None off the map."""
        rows, cols = self._cells(np.array([[x, y]], dtype=float))
        if rows[0] < 0:
            return None
        return int(rows[0]), int(cols[0])

    def contains(self, x: float, y: float) -> bool:
        """Whether (x, y) is on the map at all (free or not)."""
        return self.cell(x, y) is not None

    def blocked(self, radius: float) -> np.ndarray:
        """bool [rows, cols], read-only: the chair, a disc of `radius` m centred on the cell's
        centre, touches an occupied or unknown cell or reaches the map's edge.

        Exactly: with R = radius / resolution and, for a cell (i, j) and another (k, m),
        a = max(|i - k| - 1/2, 0), b = max(|j - m| - 1/2, 0) (the distance in cells from (i, j)'s
        centre to the nearest point of (k, m)'s square is hypot(a, b)), cell (i, j) is blocked
        iff a² + b² <= R² (1 + TOUCH_TOLERANCE) for some occupied or unknown (k, m), or for
        some (k, m) off the map (that is, the disc reaches an edge: (i + 1/2)² <= R² (1 +
        TOUCH_TOLERANCE), or the same from another side). A closed disc: touching is
        blocked. Computed once per radius."""
        radius = float(radius)
        if not (math.isfinite(radius) and radius >= 0):
            raise ValueError(f"radius {radius!r} is not a non-negative number")
        found = self._blocked.get(radius)
        if found is None:
            found = _dilate(self.occupied | self.unknown, radius / self.resolution)
            found.setflags(write=False)
            self._blocked[radius] = found
        return found

    def free_path(self, radius: float, points: np.ndarray) -> bool:
        """Whether every point (N, 2: world x, y) is on the map in a cell that is not
        `blocked(radius)`; True for no points."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        if not len(points):
            return True
        rows, cols = self._cells(points)
        if (rows < 0).any():
            return False
        return not self.blocked(radius)[rows, cols].any()

    def _cells(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(rows, cols) of world points, both -1 where a point is off the map (or not finite)."""
        x0, y0, _ = self.origin
        with np.errstate(invalid="ignore", over="ignore"):
            fc = np.floor((points[:, 0] - x0) / self.resolution)
            fr = np.floor((points[:, 1] - y0) / self.resolution)
        nrows, ncols = self.shape
        on = np.isfinite(fc) & np.isfinite(fr) & (fc >= 0) & (fc < ncols) & (fr >= 0) & \
            (fr < nrows)
        rows = np.where(on, fr, -1).astype(np.int64)
        cols = np.where(on, fc, -1).astype(np.int64)
        return rows, cols


def _dilate(obstacle: np.ndarray, reach: float) -> np.ndarray:
    """`obstacle` (off the map included) grown by a disc of `reach` cells, as `Grid.blocked`
    defines it: per row offset, a run of columns summed with a cumulative sum, then the
    row offsets OR-ed: O(reach x cells)."""
    r2 = reach * reach * (1 + TOUCH_TOLERANCE)
    rows, cols = obstacle.shape
    if r2 >= (min(rows, cols) / 2) ** 2:  # no cell is that far from every edge
        return np.ones(obstacle.shape, dtype=bool)
    half = {}  # row offset -> the widest column offset the disc reaches in that row
    for di in range(int(math.floor(math.sqrt(r2) + 0.5)) + 2):
        a = max(di - 0.5, 0.0)
        if a * a > r2:
            break
        w = int(math.floor(0.5 + math.sqrt(r2 - a * a))) + 1
        while w > 0 and a * a + max(w - 0.5, 0.0) ** 2 > r2:
            w -= 1
        half[di] = w
    k = max(max(half.values()), max(half))
    padded = np.pad(obstacle, k, constant_values=True)
    sums = np.zeros((rows + 2 * k, cols + 2 * k + 1), dtype=np.int32)
    np.cumsum(padded, axis=1, out=sums[:, 1:])
    runs = {}  # half width -> any obstacle in columns j - w .. j + w, for the map's columns
    for w in set(half.values()):
        runs[w] = sums[:, k + w + 1:k + w + 1 + cols] > sums[:, k - w:k - w + cols]
    out = np.zeros((rows, cols), dtype=bool)
    for di, w in half.items():
        for row in {k + di, k - di}:
            out |= runs[w][row:row + rows]
    return out


# -- the YAML file -----------------------------------------------------------------------

KEYS = ("image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate", "mode")
REQUIRED = ("image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate")
MODES = ("trinary", "scale", "raw")


def load(path: Path) -> Grid:
    """The map a map_server YAML file describes, its image read and classified; `MapError`
    naming the file (and the line, for the YAML) for anything wrong with either."""
    from ..source import SourceError, YAMLProblem, load_yaml

    path = Path(path)
    name = _shown(path)
    data = _read(path, "map")
    if isinstance(data, str):
        raise MapError(data.removeprefix("map "))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise MapError(f"{name}: not a UTF-8 text file (a map is a YAML file naming its "
                       "image)") from None
    try:
        values, root = load_yaml(text)
    except (YAMLProblem, SourceError) as err:
        raise MapError(f"{name}:{getattr(err, 'line', 1)}: {err.message}") from None
    if not isinstance(values, dict):
        raise MapError(f"{name}:1: a map file is a mapping of keys ({', '.join(KEYS)})")
    lines = {key.value: (key.start_mark.line + 1, value.start_mark.line + 1)
             for key, value in root.value if isinstance(key.value, str)}

    def fail(key: str, why: str, at_value: bool = True):
        line = lines.get(key, (1, 1))[1 if at_value else 0]
        raise MapError(f"{name}:{line}: {why}")

    for key in values:
        if key not in KEYS:
            fail(str(key), f"unknown key `{key}`; a map file has {', '.join(KEYS)}",
                 at_value=False)
    missing = [key for key in REQUIRED if key not in values]
    if missing:
        raise MapError(f"{name}: missing {', '.join(f'`{k}`' for k in missing)} (a map "
                       f"file has {', '.join(KEYS)}; `mode` may be left out)")
    resolution = _number(values["resolution"], "resolution", fail)
    if resolution <= 0:
        fail("resolution", f"resolution {resolution:g} must be above 0 (m per cell)")
    origin = values["origin"]
    if not isinstance(origin, list) or len(origin) != 3:
        fail("origin", "origin must be [x, y, yaw]: the map's lower-left corner (m) and yaw "
             "(rad)")
    origin = [_number(v, "origin", fail) for v in origin]
    if origin[2] != 0:
        fail("origin", f"origin yaw {origin[2]:g}: only 0 is supported (most of ROS ignores "
             "it; rotate the image instead)")
    occupied = _number(values["occupied_thresh"], "occupied_thresh", fail)
    free = _number(values["free_thresh"], "free_thresh", fail)
    for key, value in (("occupied_thresh", occupied), ("free_thresh", free)):
        if not 0 <= value <= 1:
            fail(key, f"{key} {value:g} must be within 0..1")
    if free >= occupied:
        fail("free_thresh", f"free_thresh {free:g} must be below occupied_thresh "
             f"{occupied:g}")
    negate = values["negate"]
    if negate not in (0, 1) or isinstance(negate, float):
        fail("negate", f"negate must be 0 or 1 (or false, true), not {_shown(negate, 40)}")
    mode = values.get("mode", "trinary")
    if mode not in MODES:
        fail("mode", f"mode must be one of {', '.join(MODES)}, not {_shown(mode, 40)}")
    if mode == "raw" and negate:
        fail("negate", "negate with mode raw: ROS 1 inverts raw values and Nav2 does not; "
             "write the image as occupancy percentages and give negate 0")
    image = values["image"]
    if not isinstance(image, str) or not image.strip():
        fail("image", "image must be the image's file name (relative to the map file)")
    image_path = path.parent / image
    data = _read(image_path, "image")
    if isinstance(data, str):
        fail("image", data)
    samples, maxval, alpha = _image(data, _shown(image_path))
    occ, unknown = _classify(samples, maxval, alpha, mode, bool(negate), occupied, free)
    return Grid.from_array(np.flipud(occ), resolution, tuple(origin), np.flipud(unknown),
                           name=str(path))


def _number(value, key: str, fail) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(key, f"{key} must be a number, not {_shown(value, 40)}")
    try:
        value = float(value)
    except OverflowError:  # an integer of hundreds of digits
        value = math.inf
    if not math.isfinite(value):
        fail(key, f"{key} must be a finite number, not {value}")
    return value


def _read(path: Path, what: str) -> bytes | str:
    """A regular file's bytes, or why it cannot be read: "WHAT NAME: why"."""
    from ..source import SourceError, read_bytes

    try:
        return read_bytes(path)
    except FileNotFoundError:
        return f"{what} {_shown(path)}: no such file"
    except OSError as err:
        return f"{what} {_shown(path)}: {err.strerror or err}"
    except ValueError:  # a NUL in the path: no file can have that name
        return f"{what} {_shown(path)}: not a file name (it holds a NUL character)"
    except SourceError as err:
        return f"{what} {_shown(path)}: {err.message}"


def _shown(value, cut: int = 0) -> str:
    """A path or a value as messages print it: on one line, control characters escaped; cut
    short after `cut` characters if given."""
    text = str(value)
    text = text[:cut - 3] + "..." if cut and len(text) > cut else text
    return "".join(c if c.isprintable() else f"\\x{ord(c):02x}" if ord(c) < 0x100
                   else f"\\u{ord(c):04x}" for c in text)


# -- the image ---------------------------------------------------------------------------

def _image(data: bytes, name: str) -> tuple[np.ndarray, int, np.ndarray | None]:
    """(samples [rows, cols] top row first, maxval, opaque or None) of a PGM or PNG."""
    if data[:2] in (b"P5", b"P2"):
        samples, maxval = _pgm(data, name)
        return samples, maxval, None
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return _png(data, name)
    if data[:2] in (b"P1", b"P3", b"P4", b"P6"):
        raise MapError(f"{name}: a PBM or PPM image ({data[:2].decode()}): the image must be "
                       "a greyscale PGM (P5 or P2) or a PNG")
    raise MapError(f"{name}: not a PGM (P5 or P2) or PNG image")


_TOKEN = re.compile(rb"(?:\s|#[^\r\n]*)*([^\s#]*)")


def _pgm(data: bytes, name: str) -> tuple[np.ndarray, int]:
    """A PGM's samples and maxval: P5 (one byte a sample, two big-endian above maxval 255)
    or P2 (decimal text); `#` comments in the header (and in a P2's samples)."""
    pos, header = 2, []
    for what in ("width", "height", "maxval"):
        match = _TOKEN.match(data, pos)
        token = match[1]
        if not token:
            raise MapError(f"{name}: the PGM header ends before its {what} (truncated?)")
        if not token.isdigit() or (pos == 2 and match.start(1) == 2):
            raise MapError(f"{name}: the PGM header's {what} is not a whole number: "
                           f"{_shown(token[:20].decode('latin-1'))}")
        header.append(int(token[:12]) if len(token) <= 12 else 10 ** 12)
        pos = match.end(1)
    width, height, maxval = header
    for what, n in (("width", width), ("height", height)):
        if not 1 <= n <= MAX_CELLS_SIDE:
            raise MapError(f"{name}: {what} {n}: a map is 1 to {MAX_CELLS_SIDE:,} cells on "
                           "a side")
    if not 1 <= maxval <= 65535:
        raise MapError(f"{name}: maxval {maxval} must be within 1..65535")
    _not_too_large(width, height, name)
    count = width * height
    if data[1:2] == b"5":
        if pos >= len(data) or not data[pos:pos + 1].isspace():
            raise MapError(f"{name}: the PGM header ends before its samples (truncated?)")
        body = data[pos + 1:]
        size = 2 if maxval > 255 else 1
        if len(body) < count * size:
            raise MapError(f"{name}: truncated: {width} x {height} samples need "
                           f"{count * size:,} bytes, the file has {len(body):,}")
        if len(body) > count * size:
            raise MapError(f"{name}: {len(body) - count * size:,} bytes after the "
                           f"{width} x {height} samples: is the header's size right?")
        samples = np.frombuffer(body, dtype=">u2" if size == 2 else np.uint8)
    else:
        body = re.sub(rb"#[^\r\n]*", b" ", data[pos:])
        tokens = body.split()
        bad = next((t for t in tokens if not t.isdigit()), None)
        if bad is not None:
            raise MapError(f"{name}: a P2 sample is not a whole number: "
                           f"{_shown(bad[:20].decode('latin-1'))}")
        if len(tokens) != count:
            raise MapError(f"{name}: {width} x {height} samples expected, the file has "
                           f"{len(tokens):,}" + (" (truncated?)" if len(tokens) < count else ""))
        if any(len(t) > 5 for t in tokens):
            raise MapError(f"{name}: a sample is above maxval {maxval}")
        samples = np.array(tokens).astype(np.int64) if tokens else np.zeros(0, np.int64)
    samples = samples.reshape(height, width)
    above = np.argwhere(samples > maxval)
    if len(above):
        row, col = above[0]
        raise MapError(f"{name}: sample {samples[row, col]} at row {row + 1} (from the top), "
                       f"column {col + 1} is above maxval {maxval}")
    return samples.astype(np.int64), maxval


def _not_too_large(width: int, height: int, name: str) -> None:
    if width * height > MAX_CELLS:
        raise MapError(f"{name}: {width} x {height} cells: a map has at most {MAX_CELLS:,} "
                       "(4000 x 4000)")


def _png(data: bytes, name: str) -> tuple[np.ndarray, int, np.ndarray | None]:
    """A PNG's samples (R, G, B averaged), maxval and opacity, decoded by matplotlib (which
    uses Pillow), after its header's size is checked."""
    if len(data) < 33 or data[12:16] != b"IHDR":
        raise MapError(f"{name}: truncated PNG (no IHDR header)")
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    depth = data[24]
    if not (1 <= width <= MAX_CELLS_SIDE and 1 <= height <= MAX_CELLS_SIDE):
        raise MapError(f"{name}: {width} x {height}: a map is 1 to {MAX_CELLS_SIDE:,} cells "
                       "on a side")
    _not_too_large(width, height, name)
    import io

    from matplotlib import image

    try:
        pixels = np.asarray(image.imread(io.BytesIO(data), format="png"), dtype=np.float64)
    except Exception as err:  # Pillow's errors have no common base
        raise MapError(f"{name}: not a readable PNG ({_shown(err)})") from None
    maxval = 65535 if depth == 16 else 255
    alpha = None
    if pixels.ndim == 3:
        if pixels.shape[2] in (2, 4):
            alpha = pixels[:, :, -1] >= 1.0
            pixels = pixels[:, :, :-1]
        pixels = pixels.mean(axis=2)
    if pixels.shape != (height, width):
        raise MapError(f"{name}: decoded as {pixels.shape}, not {height} x {width}")
    return np.rint(pixels * maxval).astype(np.int64), maxval, alpha


def _classify(samples: np.ndarray, maxval: int, opaque: np.ndarray | None, mode: str,
              negate: bool, occupied_thresh: float, free_thresh: float):
    """(occupied, unknown) of an image's samples, as the module's docstring says."""
    if mode == "raw":
        percent = np.rint(samples * (255.0 / maxval))
        p = percent / 100.0
        valid = percent <= 100
    else:
        p = (samples if negate else maxval - samples) / float(maxval)
        valid = np.ones(samples.shape, dtype=bool)
        if mode == "scale" and opaque is not None:
            valid &= opaque
    occupied = valid & (p > occupied_thresh)
    free = valid & (p < free_thresh)
    return occupied, ~(occupied | free)
