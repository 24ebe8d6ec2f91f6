"""The map as the planner's search reads it: the chair's blocked cells as bytes, a loop's
straight path checked against them, and the wavefront from the goal that bounds the
distance still to go around the obstacles (and says which way to go)."""

from __future__ import annotations

import math

import numpy as np

COARSE_SIDE = 100  # the wavefront runs on at most this many cells a side
OCTILE = 1.0824  # 8-neighbour distances overstate a straight line by up to this factor
LOOKAHEAD = 8  # coarse cells down the wavefront: the way to go


class Free:
    """Grid.blocked(radius) as a flat byte string, and the grid's world -> cell rule."""

    def __init__(self, grid, radius: float):
        blocked = grid.blocked(radius)
        self.rows, self.cols = blocked.shape
        self.blocked = blocked
        self.flat = np.ascontiguousarray(blocked, dtype=np.uint8).tobytes()
        self.x0, self.y0 = grid.origin[0], grid.origin[1]
        self.res = grid.resolution

    def index(self, x: float, y: float) -> int:
        """The flat cell index of (x, y), -1 off the map (as `Grid._cells`: floor)."""
        fc = math.floor((x - self.x0) / self.res)
        fr = math.floor((y - self.y0) / self.res)
        if 0 <= fc < self.cols and 0 <= fr < self.rows:
            return fr * self.cols + fc
        return -1

    def free(self, x0: float, y0: float, ex: float, ey: float) -> bool:
        """The straight path from (x0, y0) by (ex, ey), as `path_points` samples it (the
        start left out: it is where the last loop ended)."""
        n = max(1, math.ceil(math.hypot(ex, ey) / self.res))
        flat, X0, Y0, res, cols, rows = self.flat, self.x0, self.y0, self.res, self.cols, self.rows
        for j in range(1, n + 1):
            t = j / n
            fc = math.floor((x0 + t * ex - X0) / res)
            fr = math.floor((y0 + t * ey - Y0) / res)
            if not (0 <= fc < cols and 0 <= fr < rows) or flat[fr * cols + fc]:
                return False
        return True


def distance_field(free: Free, gx: float, gy: float):
    """A lower bound of the free distance from each coarse cell to the goal (flat list, m;
    inf where the goal cannot be reached), the coarse cell size k (fine cells) and width.

    A coarse cell is free when any of its fine cells is (so the bound stays a bound); the
    8-neighbour wavefront is relaxed with numpy until it settles."""
    rows, cols = free.rows, free.cols
    k = max(1, math.ceil(max(rows, cols) / COARSE_SIDE))
    R, C = -(-rows // k), -(-cols // k)
    padded = np.ones((R * k, C * k), dtype=bool)
    padded[:rows, :cols] = free.blocked
    blocked = padded.reshape(R, k, C, k).all(axis=(1, 3))
    cell = k * free.res
    d = np.full((R + 2, C + 2), np.inf)
    inner = d[1:-1, 1:-1]
    gr = min(int((gy - free.y0) / cell), R - 1)
    gc = min(int((gx - free.x0) / cell), C - 1)
    inner[gr, gc] = 0.0
    wall = np.where(blocked, np.inf, 0.0)
    moves = [(dr, dc, wall + cell * math.hypot(dr, dc))
             for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    cand = np.empty((R, C))
    while True:
        before = inner.copy()
        for dr, dc, cost in moves:
            np.add(d[1 + dr:R + 1 + dr, 1 + dc:C + 1 + dc], cost, out=cand)
            np.minimum(inner, cand, out=inner)
        if np.array_equal(before, inner):
            break
    # cell centres to points within them, about two corners of the detour: 3 cell diagonals
    bound = np.maximum(inner / OCTILE - 3 * math.sqrt(2) * cell, 0.0)
    # the way to go: towards the cell LOOKAHEAD steps down the wavefront
    total = np.full((8, R, C), np.inf)
    for m, (dr, dc, cost) in enumerate(moves):
        total[m] = d[1 + dr:R + 1 + dr, 1 + dc:C + 1 + dc] + cost
    down = np.argmin(total, axis=0)
    ahead = np.arange(R * C).reshape(R, C)
    step = np.array([dr * C + dc for dr, dc, _ in moves])
    moving = np.isfinite(inner) & (inner > 0)
    parent = np.where(moving, ahead + step[down], ahead).ravel()
    at = parent
    for _ in range(LOOKAHEAD - 1):
        at = parent[at]
    here = np.arange(R * C)
    way = np.degrees(np.arctan2(at // C - here // C, at % C - here % C))
    way[at == here] = np.nan
    return bound.ravel().tolist(), way.tolist(), k, C
