"""The occupancy grid: ROS map_server files read as map_server reads them, the chair a disc on
the map, and every bad map file refused with a message naming the file (and the line)."""

from __future__ import annotations

import importlib.util
import math
import os
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import MOTIONS
from seatedwalk_dsl.navigation.grid import TOUCH_TOLERANCE, Grid, MapError, load

MAPS = MOTIONS / "maps"
SETTINGS = settings(max_examples=int(os.environ.get("SW_EXAMPLES", "150")), deadline=None,
                    derandomize=bool(os.environ.get("CI")),
                    suppress_health_check=[HealthCheck.too_slow])

YAML = """\
image: m.pgm
resolution: 0.1
origin: [0.0, 0.0, 0.0]
occupied_thresh: 0.65
free_thresh: 0.196
negate: 0
"""


def pgm(rows, maxval: int = 255, plain: bool = False, comment: str = "") -> bytes:
    """A PGM of `rows` (the first the top), P5 (16-bit above maxval 255) or P2."""
    rows = np.asarray(rows)
    height, width = rows.shape
    head = f"P{2 if plain else 5}\n{comment}{width} {height}\n{maxval}\n".encode()
    if plain:
        return head + "\n".join(" ".join(str(v) for v in row) for row in rows).encode()
    return head + rows.astype(">u2" if maxval > 255 else np.uint8).tobytes()


def write_map(folder: Path, image: bytes | None, yaml: str = YAML, name: str = "m.pgm") -> Path:
    if image is not None:
        (folder / name).write_bytes(image)
    path = folder / "m.yaml"
    path.write_text(yaml)
    return path


def with_keys(**changes) -> str:
    """YAML with keys replaced (None: removed) or added."""
    lines = dict(line.split(": ", 1) for line in YAML.splitlines())
    for key, value in changes.items():
        if value is None:
            lines.pop(key)
        else:
            lines[key] = value
    return "".join(f"{k}: {v}\n" for k, v in lines.items())


# -- the shipped map ------------------------------------------------------------------------

def test_the_lab_map_is_an_8_m_room_with_the_start_free_near_the_middle():
    grid = load(MAPS / "lab.yaml")
    assert grid.shape == (160, 160) and grid.resolution == 0.05
    assert grid.bounds() == (-3.0, 5.0, -4.0, 4.0)
    blocked = grid.blocked(0.45)
    assert not blocked[grid.cell(0.0, 0.0)]
    assert not blocked[grid.cell(1.14, -0.18)]  # where the paper's carry_bag run ends
    for x, y in [(1.1, 0.9), (-1.3, -0.3), (0.0, -1.2), (-2.98, 0.0), (4.98, 3.0)]:
        assert grid.occupied[grid.cell(x, y)], (x, y)  # table, cabinet, pillar, walls
    assert grid.unknown[grid.cell(4.3, 3.3)] and not grid.occupied[grid.cell(4.3, 3.3)]
    assert grid.occupied.sum() == 1892 and grid.unknown.sum() == 484


def _component(free: np.ndarray, seed: tuple[int, int]) -> np.ndarray:
    """The cells of `free` 4-connected to `seed`."""
    reached = np.zeros_like(free)
    reached[seed] = True
    while True:
        grown = reached.copy()
        grown[1:] |= reached[:-1]
        grown[:-1] |= reached[1:]
        grown[:, 1:] |= reached[:, :-1]
        grown[:, :-1] |= reached[:, 1:]
        grown &= free
        if (grown == reached).all():
            return reached
        reached = grown


def test_the_lab_map_free_space_near_the_start_is_one_piece_and_some_goals_need_a_detour():
    grid = load(MAPS / "lab.yaml")
    free = ~grid.blocked(0.45)
    reached = _component(free, grid.cell(0.0, 0.0))
    rows, cols = np.indices(grid.shape)
    x = grid.origin[0] + (cols + 0.5) * grid.resolution
    y = grid.origin[1] + (rows + 0.5) * grid.resolution
    near = np.hypot(x, y) <= 2.2
    assert (reached[near & free]).all()
    for goal in [(1.0, 1.7), (-1.9, -0.3), (0.0, -1.9)]:  # behind the table, cabinet, pillar
        assert math.hypot(*goal) < 2.0 and grid.free_path(0.45, np.array([goal]))
        line = np.linspace((0.0, 0.0), goal, 200)
        assert not grid.free_path(0.45, line), goal


def test_the_lab_map_is_what_its_generator_makes():
    spec = importlib.util.spec_from_file_location("make_maps", MAPS / "make_maps.py")
    make_maps = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_maps)
    assert (MAPS / "lab.pgm").read_bytes() == make_maps.lab_pgm()
    assert (MAPS / "lab.yaml").read_text() == make_maps.LAB_YAML


# -- map_server's semantics ------------------------------------------------------------------

LEVELS = [0, 89, 90, 204, 205, 206, 254, 255]  # p = (255 - v) / 255: 1, .651, .647, .2, .196...


def classes(grid: Grid) -> list[str]:
    """Row 0 of the grid as o (occupied), ? (unknown), . (free)."""
    return ["o" if o else "?" if u else "." for o, u in zip(grid.occupied[0], grid.unknown[0])]


@pytest.mark.parametrize("mode", ["", "mode: trinary\n", "mode: scale\n"])
def test_trinary_and_scale_thresholds_as_map_server(tmp_path, mode):
    grid = load(write_map(tmp_path, pgm([LEVELS]), YAML + mode))
    assert classes(grid) == list("oo???...")


def test_the_thresholds_are_strict(tmp_path):
    # 51 is p = 204/255 = 0.8 exactly: not above 0.8, so not occupied; 204 is p = 0.2: not free
    grid = load(write_map(tmp_path, pgm([[50, 51, 204, 205]]),
                          with_keys(occupied_thresh="0.8", free_thresh="0.2")))
    assert classes(grid) == list("o??.")


def test_negate_makes_white_occupied(tmp_path):
    grid = load(write_map(tmp_path, pgm([LEVELS]), with_keys(negate="1")))
    assert classes(grid) == list(".??ooooo")  # p = v / 255
    assert classes(load(write_map(tmp_path, pgm([LEVELS]), with_keys(negate="true")))) == \
        classes(grid)


def test_raw_values_are_occupancy_percent(tmp_path):
    grid = load(write_map(tmp_path, pgm([[0, 19, 20, 65, 66, 100, 101, 255]]),
                          YAML + "mode: raw\n"))
    assert classes(grid) == list("..??oo??")  # percent / 100 against the thresholds


def test_sixteen_bit_and_other_maxvals_are_scaled(tmp_path):
    grid = load(write_map(tmp_path, pgm([[0, 65535, 32768, 60000]], maxval=65535)))
    assert classes(grid) == list("o.?.")  # p = (65535 - v) / 65535
    grid = load(write_map(tmp_path, pgm([[0, 100, 50, 90]], maxval=100)))
    assert classes(grid) == list("o.?.")


def test_plain_pgm_with_comments(tmp_path):
    image = b"P2\n# made by hand\n4 # width\n2\n# maxval next\n255\n0 254 # a comment\n205 254\n" \
            b"254 254 254 0\n"
    grid = load(write_map(tmp_path, image))
    assert grid.shape == (2, 4)
    assert grid.occupied[1].tolist() == [True, False, False, False]  # the top row
    assert grid.unknown[1].tolist() == [False, False, True, False]
    assert grid.occupied[0].tolist() == [False, False, False, True]


def test_png_images_are_read_too(tmp_path):
    from matplotlib import image

    rgba = np.zeros((2, 3, 4), dtype=np.uint8)
    rgba[..., :3] = np.array([[0, 254, 205], [254, 254, 254]])[..., None]
    rgba[..., 3] = 255
    rgba[1, 2, 3] = 128  # a translucent pixel: unknown in scale mode only
    image.imsave(tmp_path / "m.png", rgba)
    trinary = load(write_map(tmp_path, None, with_keys(image="m.png")))
    assert trinary.occupied[1].tolist() == [True, False, False]
    assert trinary.unknown[1].tolist() == [False, False, True]
    assert not trinary.unknown[0].any()
    scale = load(write_map(tmp_path, None, with_keys(image="m.png") + "mode: scale\n"))
    assert scale.unknown[0].tolist() == [False, False, True]


def test_the_first_image_row_is_the_top_of_the_map_and_the_origin_is_its_lower_left(tmp_path):
    image = pgm([[0, 254, 254], [254, 254, 254]])  # black: top left
    grid = load(write_map(tmp_path, image, with_keys(origin="[2.0, -1.0, 0.0]",
                                                      resolution="0.5")))
    assert grid.bounds() == (2.0, 3.5, -1.0, 0.0)
    assert grid.cell(2.1, -0.1) == (1, 0) and grid.occupied[1, 0]
    assert not grid.occupied[0, 0]
    assert grid.cell(2.0, -1.0) == (0, 0)
    assert grid.cell(3.49, -0.01) == (1, 2)
    for x, y in [(1.99, -0.5), (3.5, -0.5), (2.5, 0.0), (2.5, -1.01), (math.nan, -0.5)]:
        assert grid.cell(x, y) is None and not grid.contains(x, y)


def test_the_yaml_image_path_is_relative_to_the_yaml(tmp_path, monkeypatch):
    (tmp_path / "maps").mkdir()
    write_map(tmp_path / "maps", pgm([[254]]))
    monkeypatch.chdir(tmp_path)
    assert load(Path("maps/m.yaml")).shape == (1, 1)


# -- the chair as a disc -------------------------------------------------------------------------

def one_obstacle(size: int = 21, resolution: float = 0.1) -> Grid:
    occupied = np.zeros((size, size), dtype=bool)
    occupied[size // 2, size // 2] = True
    return Grid.from_array(occupied, resolution)


def test_a_disc_just_touching_an_obstacle_is_blocked():
    grid = one_obstacle()
    # 3 cells to the right: 2.5 cells = 0.25 m from its centre to the obstacle's square
    assert grid.blocked(0.25)[10, 13] and grid.blocked(0.25)[13, 10]
    assert not grid.blocked(0.2499)[10, 13]
    # diagonally: (1.5, 1.5) cells away, 0.2121 m
    assert grid.blocked(0.2122)[12, 12] and not grid.blocked(0.2120)[12, 12]
    assert grid.blocked(0.0).sum() == 1


def test_a_disc_that_reaches_the_edge_is_blocked():
    grid = Grid.from_array(np.zeros((9, 40), dtype=bool), 0.1)
    assert grid.blocked(0.05)[4, 0] and not grid.blocked(0.0499)[4, 0]
    assert grid.blocked(0.25)[4, 37] and not grid.blocked(0.25)[4, 36]
    assert not grid.blocked(0.449)[4, 20] and grid.blocked(0.449)[3, 20]
    assert grid.blocked(0.45)[4, 20]  # 4.5 cells from the top and the bottom
    corridor = Grid.from_array(np.zeros((5, 40), dtype=bool), 0.1)
    assert corridor.blocked(0.25).all()  # no room for a 0.5 m disc in a 0.5 m corridor


def test_unknown_cells_block_as_occupied_ones():
    unknown = np.zeros((9, 9), dtype=bool)
    unknown[4, 4] = True
    grid = Grid.from_array(np.zeros((9, 9), dtype=bool), 0.1, unknown=unknown)
    assert (grid.blocked(0.1) == one_obstacle(9).blocked(0.1)).all()


def test_blocked_is_cached_per_radius_and_read_only():
    grid = one_obstacle()
    assert grid.blocked(0.3) is grid.blocked(0.3)
    with pytest.raises(ValueError):
        grid.blocked(0.3)[0, 0] = False
    with pytest.raises(ValueError):
        grid.blocked(-0.1)
    with pytest.raises(ValueError):
        grid.blocked(math.nan)
    assert grid.blocked(1e9).all()  # at once: no disc that size fits


def test_blocked_is_fast_on_a_10_m_map():
    rng = np.random.default_rng(7)
    best = math.inf
    for _ in range(3):
        grid = Grid.from_array(rng.random((200, 200)) < 0.02, 0.05)
        t = time.perf_counter()
        grid.blocked(0.45)
        best = min(best, time.perf_counter() - t)
    assert best < 0.1


def test_free_path():
    grid = one_obstacle()  # the obstacle's square: x, y 1.0..1.1
    through = np.linspace((0.3, 1.05), (1.8, 1.05), 50)
    assert not grid.free_path(0.2, through)
    around = np.linspace((0.5, 0.5), (1.7, 0.5), 50)
    assert grid.free_path(0.2, around)
    assert not grid.free_path(0.5, around)
    assert not grid.free_path(0.2, np.array([[0.5, 0.5], [2.5, 0.5]]))  # off the map
    assert not grid.free_path(0.0, np.array([[math.nan, 0.5]]))
    assert grid.free_path(0.2, np.zeros((0, 2)))


def reference_blocked(obstacle: np.ndarray, reach: float) -> np.ndarray:
    """`Grid.blocked` as its docstring defines it, cell by cell."""
    rows, cols = obstacle.shape
    r2 = reach * reach * (1 + TOUCH_TOLERANCE)
    near = [(k, m) for k in range(rows) for m in range(cols) if obstacle[k, m]]
    out = np.zeros_like(obstacle)
    for i in range(rows):
        for j in range(cols):
            edge = min(i + 0.5, rows - i - 0.5, j + 0.5, cols - j - 0.5)
            hit = edge * edge <= r2
            for k, m in near:
                a, b = max(abs(i - k) - 0.5, 0.0), max(abs(j - m) - 0.5, 0.0)
                hit = hit or a * a + b * b <= r2
            out[i, j] = hit
    return out


@SETTINGS
@given(st.integers(1, 9), st.integers(1, 9), st.data(),
       st.sampled_from([0.05, 0.1, 0.25, 1.0]), st.floats(0.0, 1.5))
def test_blocked_is_the_disc_touching_an_obstacle_or_the_edge(rows, cols, data, resolution,
                                                               radius):
    cells = st.lists(st.booleans(), min_size=rows * cols, max_size=rows * cols)
    occupied = np.array(data.draw(cells)).reshape(rows, cols)
    unknown = np.array(data.draw(cells)).reshape(rows, cols) & ~occupied
    grid = Grid.from_array(occupied, resolution, unknown=unknown)
    expected = reference_blocked(occupied | unknown, radius / resolution)
    assert (grid.blocked(radius) == expected).all()
    assert (grid.blocked(radius) <= grid.blocked(radius * 1.5 + 0.01)).all()  # monotone


def test_from_array_refuses_what_is_not_a_grid():
    for bad in [dict(occupied=np.zeros(3), resolution=0.1),
                dict(occupied=np.zeros((2, 2)), resolution=0.0),
                dict(occupied=np.zeros((2, 2)), resolution=0.1, unknown=np.zeros((3, 2))),
                dict(occupied=np.zeros((2, 2)), resolution=0.1, origin=(0, 0, 0.1)),
                dict(occupied=np.zeros((0, 2)), resolution=0.1)]:
        with pytest.raises(ValueError):
            Grid.from_array(**bad)


# -- bad files ----------------------------------------------------------------------------------

GOOD = pgm([[254, 0]])
BAD_YAML = [
    (with_keys(resolution=None), GOOD, "m.yaml: missing `resolution`"),
    (with_keys(image=None, negate=None), GOOD, "missing `image`, `negate`"),
    (YAML + "colour: red\n", GOOD, "m.yaml:7: unknown key `colour`; a map file has image,"),
    (with_keys(resolution="0"), GOOD, "m.yaml:2: resolution 0 must be above 0"),
    (with_keys(resolution="-0.05"), GOOD, "resolution -0.05 must be above 0"),
    (with_keys(resolution=".nan"), GOOD, "resolution must be a finite number, not nan"),
    (with_keys(resolution=".inf"), GOOD, "resolution must be a finite number, not inf"),
    (with_keys(resolution="fine"), GOOD, "resolution must be a number, not fine"),
    (with_keys(resolution="true"), GOOD, "resolution must be a number, not True"),
    (with_keys(resolution="1" + "0" * 400), GOOD, "resolution must be a finite number, not inf"),
    (with_keys(resolution="[" + "1, " * 100 + "1]"), GOOD, "must be a number, not [1, 1, 1,"),
    (with_keys(origin="[0, 0]"), GOOD, "m.yaml:3: origin must be [x, y, yaw]"),
    (with_keys(origin="[0, .nan, 0]"), GOOD, "origin must be a finite number"),
    (with_keys(origin="[0, 0, 0.5]"), GOOD, "origin yaw 0.5: only 0 is supported"),
    (with_keys(occupied_thresh="1.5"), GOOD, "occupied_thresh 1.5 must be within 0..1"),
    (with_keys(free_thresh="-0.1"), GOOD, "free_thresh -0.1 must be within 0..1"),
    (with_keys(free_thresh="0.65"), GOOD, "free_thresh 0.65 must be below occupied_thresh 0.65"),
    (with_keys(negate="2"), GOOD, "negate must be 0 or 1 (or false, true), not 2"),
    (with_keys(negate="maybe"), GOOD, "negate must be 0 or 1 (or false, true), not maybe"),
    (YAML + "mode: fuzzy\n", GOOD, "m.yaml:7: mode must be one of trinary, scale, raw"),
    (with_keys(negate="1") + "mode: raw\n", GOOD, "negate with mode raw"),
    (with_keys(image="5"), GOOD, "image must be the image's file name"),
    (with_keys(image="gone.pgm"), None, "gone.pgm: no such file"),
    (with_keys(image='"a\\0b.pgm"'), None, "b.pgm: not a file name (it holds a NUL character)"),
    ("- 1\n- 2\n", GOOD, "m.yaml:1: a map file is a mapping of keys"),
    ("", GOOD, "a map file is a mapping of keys"),
    ("image: [\n", GOOD, "m.yaml:2: not valid YAML"),
    ("a: &x 1\nb: *x\n", GOOD, "m.yaml:2: YAML aliases"),
    (YAML + "negate: 1\n", GOOD, "m.yaml:7: duplicate key `negate`"),
]
BAD_IMAGES = [
    (b"GIF89a....", "not a PGM (P5 or P2) or PNG image"),
    (b"P6\n1 1\n255\n\0\0\0", "a PBM or PPM image (P6)"),
    (b"", "not a PGM"),
    (b"P5\n2", "the PGM header ends before its height (truncated?)"),
    (b"P5\n2 1\n255", "the PGM header ends before its samples (truncated?)"),
    (b"P5\n2 1\n255\n\0", "truncated: 2 x 1 samples need 2 bytes, the file has 1"),
    (b"P5\n2 1\n255\n\0\0\0", "1 bytes after the 2 x 1 samples"),
    (b"P5\n2 1\n65535\n\0\0\0", "truncated: 2 x 1 samples need 4 bytes"),
    (b"P5\nx 1\n255\n\0", "the PGM header's width is not a whole number: x"),
    (b"P5\n-2 1\n255\n\0", "width is not a whole number: -2"),
    (b"P5\n2 1\n0\n\0\0", "maxval 0 must be within 1..65535"),
    (b"P5\n2 1\n65536\n\0\0", "maxval 65536 must be within 1..65535"),
    (b"P5\n0 1\n255\n", "width 0: a map is 1 to 10,000 cells on a side"),
    (b"P5\n10001 1\n255\n", "width 10001: a map is 1 to 10,000 cells on a side"),
    (b"P5\n1 99999999999999999999\n255\n", "height 1000000000000: a map is 1 to 10,000"),
    (b"P5\n2 1\n100\n\x00\x65", "sample 101 at row 1 (from the top), column 2 is above maxval 100"),
    (b"P2\n2 1\n255\n0 300\n", "sample 300 at row 1 (from the top), column 2 is above maxval"),
    (b"P2\n2 1\n255\n0 x\n", "a P2 sample is not a whole number: x"),
    (b"P2\n2 1\n255\n0\n", "2 x 1 samples expected, the file has 1 (truncated?)"),
    (b"P2\n2 1\n255\n0 0 0\n", "2 x 1 samples expected, the file has 3"),
    (b"P2\n1 1\n255\n0000000000000000001\n", "a sample is above maxval 255"),
    (b"\x89PNG\r\n\x1a\n", "truncated PNG (no IHDR header)"),
    (b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\0\x02\0\0\0\x02\x08\0\0\0\0" + b"\0" * 9,
     "not a readable PNG"),
    (b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x27\x12\0\0\0\x02\x08\0\0\0\0" + b"\0" * 9,
     "10002 x 2: a map is 1 to 10,000 cells on a side"),
]


@pytest.mark.parametrize("yaml, image, message", BAD_YAML)
def test_bad_map_files_are_refused_by_line(tmp_path, yaml, image, message):
    with pytest.raises(MapError) as caught:
        load(write_map(tmp_path, image, yaml))
    assert message in str(caught.value)
    assert str(caught.value).startswith(str(tmp_path / "m.yaml"))


@pytest.mark.parametrize("image, message", BAD_IMAGES)
def test_bad_images_are_refused_naming_the_image(tmp_path, image, message):
    with pytest.raises(MapError) as caught:
        load(write_map(tmp_path, image))
    assert str(caught.value).startswith(f"{tmp_path / 'm.pgm'}: ")
    assert message in str(caught.value)


def test_a_missing_image_is_named_at_its_key(tmp_path):
    with pytest.raises(MapError) as caught:
        load(write_map(tmp_path, None, "\n" + YAML))
    assert str(caught.value) == f"{tmp_path / 'm.yaml'}:2: image {tmp_path / 'm.pgm'}: no such file"


@pytest.mark.parametrize("make, kind", [(os.mkfifo, "a named pipe"), (os.mkdir, "a directory")])
def test_an_image_or_map_that_is_not_a_regular_file_is_refused_without_reading(tmp_path, make,
                                                                               kind):
    make(tmp_path / "m.pgm")
    with pytest.raises(MapError, match=f"image .*m.pgm: not a regular file \\({kind}\\)"):
        load(write_map(tmp_path, None))
    make(tmp_path / "other.yaml")
    with pytest.raises(MapError, match=f"other.yaml: not a regular file \\({kind}\\)"):
        load(tmp_path / "other.yaml")


def test_devices_missing_huge_and_binary_map_files_are_refused(tmp_path):
    with pytest.raises(MapError, match="^/dev/zero: not a regular file"):
        load(Path("/dev/zero"))
    with pytest.raises(MapError, match="nothing.yaml: no such file"):
        load(tmp_path / "nothing.yaml")
    with open(tmp_path / "huge.pgm", "wb") as handle:
        handle.truncate(9 * 1024 * 1024)
    with pytest.raises(MapError, match="image .*huge.pgm: file is too large"):
        load(write_map(tmp_path, None, with_keys(image="huge.pgm")))
    (tmp_path / "bin.yaml").write_bytes(b"\xff\xfe")
    with pytest.raises(MapError, match="bin.yaml: not a UTF-8 text file"):
        load(tmp_path / "bin.yaml")


def test_a_map_too_large_for_the_memory_is_refused_before_it_is_decoded(tmp_path):
    """A 5000 x 5000 PNG of one colour compresses to a few kB: refused by its header."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(
            ">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + b"\xff" * 5000 for _ in range(5000))
    (tmp_path / "big.png").write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 5000, 5000, 8, 0, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    (tmp_path / "big.yaml").write_text("image: big.png\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n")
    with pytest.raises(MapError, match="a map has at most 16,000,000"):
        load(tmp_path / "big.yaml")
