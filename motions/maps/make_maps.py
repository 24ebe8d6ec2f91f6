"""Make the shipped maps: `python motions/maps/make_maps.py` rewrites lab.pgm and lab.yaml
beside it, byte for byte the same each time (nothing random).

lab: an 8 m x 8 m room at 0.05 m per cell (160 x 160 cells), x -3..5 m, y -4..4 m, so the
robot's start (0, 0, yaw 0) is near the middle with more room ahead. A cell is drawn as
what holds its centre:

- walls 0.10 m thick all round;
- a table, x 0.5..1.7 m, y 0.6..1.2 m: a goal such as (1.0, 1.7) is behind it;
- a cabinet, x -1.4..-1.0 m, y -1.2..0.6 m: (-1.9, -0.3) is behind it;
- a pillar, 0.2 m in radius at (0, -1.2): (0, -1.9) is behind it;
- an unmapped alcove (unknown, grey) in the far corner, x 3.8..4.9 m, y 2.8..3.9 m.

Every gap between them and the walls is over 1 m, so the free space the chair (a disc of
0.45 m, margin included) can reach within 2.2 m of the start is one piece, and the paper's
carry_bag run (to about x 1.14 m, y -0.18 m, yaw -23 deg) stays clear of everything.
The pixels are map_saver's: 254 free, 0 occupied, 205 unknown; with its thresholds
(occupied 0.65, free 0.196) 205 reads as unknown.
"""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent
RESOLUTION = 0.05
X0, Y0 = -3.0, -4.0  # the map's lower-left corner (the YAML's origin)
COLS = ROWS = 160
FREE, OCCUPIED, UNKNOWN = 254, 0, 205

WALL = 0.10
TABLE = (0.5, 1.7, 0.6, 1.2)  # xmin, xmax, ymin, ymax
CABINET = (-1.4, -1.0, -1.2, 0.6)
PILLAR = (0.0, -1.2, 0.2)  # x, y, radius
ALCOVE = (3.8, 4.9, 2.8, 3.9)


def inside(box, x: float, y: float) -> bool:
    xmin, xmax, ymin, ymax = box
    return xmin <= x <= xmax and ymin <= y <= ymax


def pixel(x: float, y: float) -> int:
    """The pixel of the cell whose centre is (x, y)."""
    if not inside((X0 + WALL, X0 + COLS * RESOLUTION - WALL,
                   Y0 + WALL, Y0 + ROWS * RESOLUTION - WALL), x, y):
        return OCCUPIED
    px, py, pr = PILLAR
    if inside(TABLE, x, y) or inside(CABINET, x, y) or (x - px) ** 2 + (y - py) ** 2 <= pr ** 2:
        return OCCUPIED
    if inside(ALCOVE, x, y):
        return UNKNOWN
    return FREE


def lab_pgm() -> bytes:
    """P5, the first row the top of the map (y highest), as map_server reads it."""
    rows = []
    for r in range(ROWS):
        y = Y0 + (ROWS - r - 0.5) * RESOLUTION
        rows.append(bytes(pixel(X0 + (c + 0.5) * RESOLUTION, y) for c in range(COLS)))
    header = f"P5\n# motions/maps/lab.pgm, made by make_maps.py\n{COLS} {ROWS}\n255\n"
    return header.encode("ascii") + b"".join(rows)


LAB_YAML = f"""\
# The lab: an 8 m x 8 m room with a table, a cabinet and a pillar (made by make_maps.py,
# which says where each is). ROS map_server's format.
image: lab.pgm             # the picture, relative to this file; its first row is the top
resolution: {RESOLUTION}           # m per cell (pixel)
origin: [{X0}, {Y0}, 0.0]    # x, y (m) of the picture's lower-left corner, and yaw (rad, 0)
occupied_thresh: 0.65      # p = (255 - pixel) / 255 above this: occupied
free_thresh: 0.196         # p below this: free; between the two: unknown
negate: 0                  # 1: p = pixel / 255 (white is occupied)
mode: trinary              # free, occupied or unknown (scale, raw: see grid.py)
"""


def main() -> None:
    (HERE / "lab.pgm").write_bytes(lab_pgm())
    (HERE / "lab.yaml").write_text(LAB_YAML, encoding="utf-8")


if __name__ == "__main__":
    main()
