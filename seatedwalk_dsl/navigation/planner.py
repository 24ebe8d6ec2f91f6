"""The search for the fastest sequence of loops that reaches a goal on a map.

A plan is a sequence of `Action`s (one loop of a motion at a parameter value each); its
cost is the sum of their predicted durations; it reaches the goal when the predicted end
pose is within `tol_m` and `tol_deg` (the yaw wrapped); it is free when every loop's
predicted path (`path_points`: its start and end joined by a straight line, points at most
a cell apart; the yaw does not matter for a disc) keeps the chair's disc off every cell that
`Grid.blocked(radius)` marks.

The search is a hybrid A*:

- poses are continuous; two poses in the same lattice cell (squares of 2 `tol_m`, `tol_deg`
  yaw bins) are one for the closed set, the first one expanded kept;
- the bulk of the search expands each motion's largest loop only (forward, back, a turn
  each way: four successors);
- from every expanded pose that sees the goal (no detour on the distance map below) an
  analytic shot is tried: turn, drive, turn, each the fastest combination of loops of one
  kind (left, right, forward, back: any number of a kind's fastest loop and up to three of
  its others) that fits the remaining turn or distance. The displacements are composed as
  predicted, whatever dx, dy or dyaw a loop has, and the aim point is corrected twice by
  the miss; a shot that lands within tolerance and is free is a plan;
- the heuristic: the distance left (the larger of the straight line and an 8-neighbour
  wavefront from the goal over a coarser copy of the blocked grid, at most 100 cells a
  side, a coarse cell free if any of its cells is) and the turn left (to the goal's yaw;
  on a detour, to the way the wavefront goes if that is more than 20 deg off, forward or
  back), each less its tolerance, timed by the fastest mix of loops (the gauge of the
  convex hull of the loops' speeds in m/s and deg/s: D/v + Θ/w for pure drives and pure
  turns); weighted 1.2;
- the best plan found bounds the search: it ends when no open pose's weighted bound is
  below it (or at `max_expansions`, returning the best found if any).

Where it is not the fastest: the weight (a plan at most 20% slower than the lattice's
fastest; within 1% on bench/plan.py's goals); the turn to the wavefront's way is an
estimate, not a bound (two equal ways round an obstacle: the other one looks dearer); the
lattice keeps one pose per cell (a slower pose there could have had the better shot);
only the largest loops move between shots; a shot is turn-drive-turn, its combinations
chosen one leg at a time. Narrow passages that only smaller loops fit through are not
searched.
"""

from __future__ import annotations

import bisect
import heapq
import math
from dataclasses import dataclass
from itertools import combinations_with_replacement

import numpy as np

from .geometry import Pose2, compose, wrap
from .model import Action
from .wavefront import Free, distance_field

LEVER_M = 0.5  # a loop turns rather than drives when its yaw x this arm beats its travel
COMBO_LOOPS = 3  # a shot's leg: n of the fastest loop and up to this many others
WEIGHT = 1.2  # the heuristic inflated: a plan at most 20% slower than the lattice's fastest
LATTICE = 2.0  # the closed set's cells: this many tol_m a side (yaw bins: tol_deg)
ALIGN_SLACK_DEG = 20.0  # the way is rough: only a turn beyond this counts


MAX_LOOPS = 1000  # a plan's loops at most: a day of walking, and a search that fits in memory


class PlanError(Exception):
    """No plan: a sentence saying why (start or goal off the map or in an obstacle, or the
    goal out of reach)."""


@dataclass(frozen=True)
class Plan:
    steps: tuple[Action, ...]  # one loop each, in order
    poses: tuple[Pose2, ...]  # the start, then the predicted pose after each step (yaw wrapped)
    time_s: float  # the steps' durations summed
    cov: tuple[tuple[float, ...], ...]  # 3x3 (x m, y m, yaw deg) of the final pose, world frame
    expansions: int  # poses expanded by the search


def path_points(start: Pose2, step: Action, spacing: float) -> np.ndarray:
    """One loop's predicted path from `start` (N, 2: x, y): its start and end joined by a
    straight line, points at most `spacing` apart, both ends included."""
    end = compose(start, *step.mean)
    ex, ey = end.x - start.x, end.y - start.y
    n = max(1, math.ceil(math.hypot(ex, ey) / spacing))
    t = np.arange(n + 1) / n
    return np.column_stack([start.x + t * ex, start.y + t * ey])


def _step(x, y, yaw, dx, dy, dyaw):
    """`compose`, its yaw wrapped: the search's and the plan's poses alike."""
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    return x + c * dx - s * dy, y + s * dx + c * dy, wrap(yaw + dyaw)


# -- the loops ---------------------------------------------------------------------------

def _rate_facets(actions: list[Action]) -> tuple[list[tuple[float, float]], float, float]:
    """(a, b) pairs with time >= a * distance + b * |yaw| for any sequence of the loops,
    and the fastest travel (m/s) and turn (deg/s): the facets of the convex hull of the
    loops' (travel, turn) speeds."""
    speeds = sorted({(math.hypot(a.mean[0], a.mean[1]) / a.duration_s,
                      abs(a.mean[2]) / a.duration_s) for a in actions})
    vmax = max(v for v, _ in speeds)
    wmax = max(w for _, w in speeds)
    facets = []
    if vmax > 0:
        facets.append((1.0 / vmax, 0.0))
    if wmax > 0:
        facets.append((0.0, 1.0 / wmax))
    if vmax > 0 and wmax > 0:
        hull = []  # the upper hull, from (0, wmax) to (vmax, 0)
        for p in [(0.0, wmax), *speeds, (vmax, 0.0)]:
            while len(hull) >= 2 and ((hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1])
                                      - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])
                                      >= 0):
                hull.pop()
            hull.append(p)
        for (pv, pw), (qv, qw) in zip(hull, hull[1:]):
            det = pv * qw - pw * qv
            if abs(det) > 1e-15:
                a, b = (qw - pw) / det, (pv - qv) / det
                if a >= 0 and b >= 0:
                    facets.append((a, b))
    return facets, vmax, wmax


class _Kind:
    """The loops of one kind (turn left, turn right, drive forward, drive back), for a
    shot's leg: the fastest combination that adds up to a turn (deg) or a distance (m)."""

    def __init__(self, actions: list[Action], members: list[int], size):
        self.actions = actions
        best = max(members, key=lambda i: (size(actions[i]) / actions[i].duration_s,
                                           size(actions[i]), -i))
        self.best, self.best_size = best, size(actions[best])
        self.best_time = actions[best].duration_s
        combos = [()]
        for n in range(1, COMBO_LOOPS + 1):
            combos += combinations_with_replacement(members, n)
        combos.sort(key=lambda c: (sum(size(actions[i]) for i in c), self._time(c)))
        self.combos = combos
        self.sums = [sum(size(actions[i]) for i in c) for c in combos]
        self.times = [self._time(c) for c in combos]
        table = [list(range(len(combos)))]
        while (1 << len(table)) <= len(combos):
            last, half = table[-1], 1 << (len(table) - 1)
            table.append([a if self.times[a] <= self.times[b] else b
                          for a, b in zip(last, last[half:])])
        self._table = table
        self._moves = {}

    def _time(self, combo) -> float:
        return sum(self.actions[i].duration_s for i in combo)

    def choose(self, q: float, eps: float):
        """(n of the best loop, a combination) whose sizes add up to within `eps` of `q` in
        the least time, else the nearest; None for nothing to do."""
        if q <= eps:
            return None
        n0 = int(q // self.best_size)
        found, near = None, None
        sums = self.sums
        for n in range(n0, max(n0 - 3, -1), -1):
            r = q - n * self.best_size
            lo = bisect.bisect_left(sums, r - eps)
            hi = bisect.bisect_right(sums, r + eps)
            if lo < hi:
                i = self._fastest(lo, hi)
                t = n * self.best_time + self.times[i]
                if found is None or t < found[0]:
                    found = (t, n, i)
            elif found is None:
                for i in (lo - 1, hi):
                    if 0 <= i < len(sums):
                        miss = abs(sums[i] - r)
                        if near is None or miss < near[0]:
                            near = (miss, n, i)
        return (found[1], found[2]) if found else (near[1], near[2])

    def _fastest(self, lo: int, hi: int) -> int:
        """The fastest combination among combos[lo:hi] (a sparse table: two look-ups)."""
        j = (hi - lo).bit_length() - 1
        a, b = self._table[j][lo], self._table[j][hi - (1 << j)]
        return a if self.times[a] <= self.times[b] else b

    def move(self, pick) -> tuple[float, float, float, float]:
        """The displacement (dx, dy, dyaw, in the frame at its start) and time of a pick."""
        got = self._moves.get(pick)
        if got is None:
            n, i = pick
            x = y = yaw = 0.0
            for a in self.loops(pick):
                x, y, yaw = _step(x, y, yaw, *self.actions[a].mean)
            got = (x, y, yaw, n * self.best_time + self.times[i])
            self._moves[pick] = got
        return got

    def loops(self, pick) -> list[int]:
        n, i = pick
        return [self.best] * n + list(self.combos[i])


def _kinds(actions: list[Action]) -> dict[str, _Kind]:
    """The loops that turn (left, right) and that drive (forward, back), each kind's."""
    groups = {"left": [], "right": [], "forward": [], "back": []}
    for i, a in enumerate(actions):
        dx, dy, dyaw = a.mean
        travel = math.hypot(dx, dy)
        if abs(math.radians(dyaw)) * LEVER_M > travel:
            groups["left" if dyaw > 0 else "right"].append(i)
        elif travel > 0 and abs(dy) <= abs(dx):  # sideways loops drive nowhere a shot goes
            groups["forward" if dx > 0 else "back"].append(i)
    turn = lambda a: abs(a.mean[2])  # noqa: E731
    drive = lambda a: math.hypot(a.mean[0], a.mean[1])  # noqa: E731
    return {name: _Kind(actions, members, turn if name in ("left", "right") else drive)
            for name, members in groups.items() if members}


def _bulk(actions: list[Action]) -> list[int]:
    """Each motion's largest loop: the moves between shots."""
    largest = {}
    for i, a in enumerate(actions):
        size = math.hypot(a.mean[0], a.mean[1]) + abs(math.radians(a.mean[2])) * LEVER_M
        if size > 0 and (a.motion not in largest or size > largest[a.motion][0]):
            largest[a.motion] = (size, i)
    return [i for _, i in largest.values()]


# -- the search --------------------------------------------------------------------------

class _Search:
    """One plan's search: the goal, the loops, the map and the best plan found so far."""

    def __init__(self, actions, goal: Pose2, free: Free | None, tol_m, tol_deg):
        self.actions, self.goal, self.free = actions, goal, free
        self.tol_m, self.tol_deg = tol_m, tol_deg
        self.kinds = _kinds(actions)
        self.facets, self.vmax, self.wmax = _rate_facets(actions)
        drives = [k for n, k in self.kinds.items() if n in ("forward", "back")]
        turns = [k for n, k in self.kinds.items() if n in ("left", "right")]
        self.drives = drives
        self.turn_rate = max((k.best_size / k.best_time for k in turns), default=0.0)
        if free is not None:
            self.field, self.way, self.k, self.width = distance_field(free, goal.x, goal.y)
        self.reverse = "back" in self.kinds  # driving back aligns too
        self.best = None  # (time, loops) of the best plan found

    def distance(self, x: float, y: float) -> tuple[float, float]:
        """(lower bound of the free distance to the goal, the straight line)."""
        line = math.hypot(self.goal.x - x, self.goal.y - y)
        if self.free is None:
            return line, line
        ahead = self.field[self._coarse(x, y)]
        return max(line, ahead), line

    def _coarse(self, x: float, y: float) -> int:
        f = self.free
        cell = self.k * f.res
        return int((y - f.y0) / cell) * self.width + int((x - f.x0) / cell)

    def bound(self, x: float, y: float, yaw: float) -> float:
        """The time from (x, y, yaw) to the goal, at least (inf: unreachable); the turn
        to the way the wavefront goes is an estimate (see the module's docstring)."""
        dist, line = self.distance(x, y)
        if dist == math.inf:
            return math.inf
        d = max(0.0, dist - self.tol_m)
        turn = max(0.0, abs(wrap(self.goal.yaw_deg - yaw)) - self.tol_deg)
        if self.free is not None and dist > line + 1e-9:  # a detour: face its way first
            way = self.way[self._coarse(x, y)]
            if way == way:  # not nan
                off = abs(wrap(way - yaw))
                if self.reverse:
                    off = min(off, 180.0 - off)
                turn = max(turn, off - ALIGN_SLACK_DEG)
        if (d > 0 and self.vmax == 0) or (turn > 0 and self.wmax == 0):
            return math.inf
        return max(a * d + b * turn for a, b in self.facets)

    # -- the analytic shot ---------------------------------------------------------------

    def _turn(self, theta: float, eps: float):
        """(kind, pick) turning by `theta` deg, the short way if it can; None: no turn
        needed; False: no loop turns that way or the other."""
        if abs(theta) <= eps:
            return None
        name, q = ("left", theta) if theta > 0 else ("right", -theta)
        kind = self.kinds.get(name)
        if kind is None:
            kind, q = self.kinds.get("right" if name == "left" else "left"), 360.0 - q
            if kind is None:
                return False
        pick = kind.choose(q, eps)
        return None if pick is None else (kind, pick)

    def _aim(self, x, y, yaw, ax, ay, drive: _Kind):
        """Turn towards (ax, ay), drive there with `drive`'s loops, turn to the goal's yaw:
        (x, y, yaw, time, legs) as predicted, None if a turn is needed that no loop does."""
        legs, time = [], 0.0

        def apply(leg):
            nonlocal x, y, yaw, time
            kind, pick = leg
            mx, my, myaw, t = kind.move(pick)
            x, y, yaw = _step(x, y, yaw, mx, my, myaw)
            time += t
            legs.append(leg)

        d = math.hypot(ax - x, ay - y)
        pick = drive.choose(d, 0.4 * self.tol_m)
        if pick is not None:
            mx, my, _, _ = drive.move(pick)
            heading = math.degrees(math.atan2(ay - y, ax - x) - math.atan2(my, mx))
            turn = self._turn(wrap(heading - yaw),
                              min(self.tol_deg, math.degrees(0.4 * self.tol_m / d)))
            if turn is False:
                return None
            if turn:
                apply(turn)
                pick = drive.choose(math.hypot(ax - x, ay - y), 0.4 * self.tol_m)
            if pick is not None:
                apply((drive, pick))
        turn = self._turn(wrap(self.goal.yaw_deg - yaw), 0.6 * self.tol_deg)
        if turn is False:
            return None
        if turn:
            apply(turn)
        return x, y, yaw, time, legs

    def shot(self, x: float, y: float, yaw: float, g: float, node: int) -> None:
        """Try turn-drive-turn from search pose `node` (x, y, yaw), reached in `g` s; keep
        it if it lands, is free and beats the best plan."""
        gx, gy, gyaw = self.goal
        best_time = self.best[0] if self.best else math.inf
        landed = []
        for drive in self.drives or [None]:
            ax, ay = gx, gy
            for _ in range(3):
                if drive is None:  # no loop drives: turn on the spot
                    aimed = self._aim_turn_only(x, y, yaw)
                else:
                    aimed = self._aim(x, y, yaw, ax, ay, drive)
                if aimed is None:
                    break
                ex, ey, eyaw, time, legs = aimed
                miss = math.hypot(gx - ex, gy - ey)
                if miss <= self.tol_m - 1e-9:
                    if abs(wrap(gyaw - eyaw)) <= self.tol_deg - 1e-9 and g + time < best_time:
                        landed.append((time, len(landed), legs))
                    break
                if drive is None:
                    break
                ax, ay = ax + gx - ex, ay + gy - ey
        for time, _, legs in sorted(landed):
            loops = [a for kind, pick in legs for a in kind.loops(pick)]
            if self.free_loops(x, y, yaw, loops):
                self.best = (g + time, node, loops)
                return

    def _aim_turn_only(self, x, y, yaw):
        turn = self._turn(wrap(self.goal.yaw_deg - yaw), 0.6 * self.tol_deg)
        if turn is False:
            return None
        if not turn:
            return x, y, yaw, 0.0, []
        kind, pick = turn
        mx, my, myaw, t = kind.move(pick)
        return (*_step(x, y, yaw, mx, my, myaw), t, [turn])

    def shot_bound(self, x: float, y: float, yaw: float) -> float:
        """A quick lower bound of a shot's time from (x, y, yaw): turn, drive, turn."""
        gx, gy, gyaw = self.goal
        d = math.hypot(gx - x, gy - y)
        w = self.turn_rate or math.inf
        if d <= self.tol_m:
            return max(0.0, abs(wrap(gyaw - yaw)) - self.tol_deg) / w
        bearing = math.degrees(math.atan2(gy - y, gx - x))
        out = math.inf
        for drive in self.drives:
            facing = bearing if drive.actions[drive.best].mean[0] > 0 else bearing + 180.0
            turns = (max(0.0, abs(wrap(facing - yaw)) - self.tol_deg)
                     + max(0.0, abs(wrap(gyaw - facing)) - self.tol_deg))
            out = min(out, (d - self.tol_m) * drive.best_time / drive.best_size + turns / w)
        return out

    def free_loops(self, x, y, yaw, loops) -> bool:
        """Whether each loop's path, from (x, y, yaw) on, is free."""
        if self.free is None:
            return True
        for a in loops:
            nx, ny, yaw = _step(x, y, yaw, *self.actions[a].mean)
            if not self.free.free(x, y, nx - x, ny - y):
                return False
            x, y = nx, ny
        return True

    # -- A* --------------------------------------------------------------------------------

    def run(self, start: Pose2, max_expansions: int) -> int:
        """Search from `start`; the best plan is left in `best`; returns the expansions."""
        cell, bin_deg = self.tol_m * LATTICE, self.tol_deg
        bulk = [(i, *self.actions[i].mean, self.actions[i].duration_s)
                for i in _bulk(self.actions)]
        free = self.free
        xs, ys, yaws, gs, parents, moves = [start.x], [start.y], [wrap(start.yaw_deg)], [0.0], \
            [-1], [-1]
        h0 = self.bound(start.x, start.y, start.yaw_deg) * WEIGHT
        opened = [(h0, 0.0, 0)]
        closed = set()
        seen = {}  # lattice key -> the least g pushed
        expansions = 0
        while opened:
            f, neg_g, n = heapq.heappop(opened)
            if self.best and f >= self.best[0] - 1e-9:
                break
            x, y, yaw, g = xs[n], ys[n], yaws[n], gs[n]
            key = (round(x / cell), round(y / cell), round(yaw / bin_deg) % round(360 / bin_deg))
            if key in closed:
                continue
            closed.add(key)
            expansions += 1
            if expansions > max_expansions:
                break
            dist, line = self.distance(x, y)
            if dist <= line + 1e-9 and (self.best is None
                                        or g + self.shot_bound(x, y, yaw) < self.best[0]):
                self.shot(x, y, yaw, g, n)
            c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
            for i, dx, dy, dyaw, duration in bulk:
                nx, ny = x + c * dx - s * dy, y + s * dx + c * dy
                nyaw = wrap(yaw + dyaw)
                nkey = (round(nx / cell), round(ny / cell),
                        round(nyaw / bin_deg) % round(360 / bin_deg))
                ng = g + duration
                if nkey in closed or seen.get(nkey, math.inf) <= ng:
                    continue
                if free is not None and not free.free(x, y, nx - x, ny - y):
                    continue
                h = self.bound(nx, ny, nyaw)
                if h == math.inf:
                    continue
                seen[nkey] = ng
                xs.append(nx), ys.append(ny), yaws.append(nyaw), gs.append(ng)
                parents.append(n), moves.append(i)
                heapq.heappush(opened, (ng + h * WEIGHT, -ng, len(xs) - 1))
        if self.best is not None:
            time, n, loops = self.best
            prefix = []
            while n > 0:
                prefix.append(moves[n])
                n = parents[n]
            self.best = (time, prefix[::-1] + loops)
        return min(expansions, max_expansions)


# -- the front door ----------------------------------------------------------------------

def plan(actions: list[Action], start: Pose2, goal: Pose2, *, grid=None, radius: float,
         tol_m: float = 0.05, tol_deg: float = 5.0, max_expansions: int = 200_000) -> Plan:
    """The fastest sequence of `actions`' loops from `start` whose predicted end is within
    `tol_m` and `tol_deg` of `goal`, every loop's path free for a disc of `radius` on `grid`
    (None: the free plane). An empty plan when the start is already there; `PlanError`
    with a sentence when there is none."""
    if not (tol_m > 0 and tol_deg > 0):
        raise ValueError(f"tolerances must be above 0, not {tol_m!r} m and {tol_deg!r} deg")
    start = Pose2(*(float(v) for v in start))
    goal = Pose2(*(float(v) for v in goal))
    for what, pose in (("start", start), ("goal", goal)):
        if not all(math.isfinite(v) for v in pose):
            raise PlanError(f"the {what} {tuple(pose)} is not a pose of finite numbers")
        if grid is not None:
            _on_the_map(grid, radius, what, pose)
    free = None if grid is None else Free(grid, radius)
    if _within(start, goal, tol_m, tol_deg):
        return _plan(actions, start, [], 0)
    moving = [a for a in actions if any(a.mean) and a.duration_s > 0]
    if not moving:
        raise PlanError("no loop moves the chair: the model has no motion that goes anywhere")
    longest = max(math.hypot(a.mean[0], a.mean[1]) for a in moving)
    far = math.hypot(goal.x - start.x, goal.y - start.y)
    if longest > 0 and far / longest > MAX_LOOPS:  # a search that long would fill the memory
        raise PlanError(f"the goal is {far:.1f} m away: at least {math.ceil(far / longest):,} "
                        f"loops of the longest ({longest:.3f} m); a plan has at most "
                        f"{MAX_LOOPS:,}")
    search = _Search(moving, goal, free, tol_m, tol_deg)
    reach = f"no sequence of loops reaches the goal within {tol_m * 100:g} cm and {tol_deg:g} deg"
    if search.bound(start.x, start.y, start.yaw_deg) == math.inf:
        raise PlanError(f"{reach}: {_why_not(search, start)} (searched 0 poses)")
    expansions = search.run(start, max_expansions)
    if search.best is None:
        why = ("the search reached its limit (max_expansions)" if expansions >= max_expansions
               else "every way the loops can go runs into an obstacle first or ends out of "
               "tolerance")
        raise PlanError(f"{reach}: {why} (searched {expansions:,} poses)")
    return _plan(moving, start, search.best[1], expansions)


def _within(pose: Pose2, goal: Pose2, tol_m: float, tol_deg: float) -> bool:
    return (math.hypot(goal.x - pose.x, goal.y - pose.y) <= tol_m
            and abs(wrap(goal.yaw_deg - pose.yaw_deg)) <= tol_deg)


def _on_the_map(grid, radius: float, what: str, pose: Pose2) -> None:
    """`PlanError` if the start or the goal is off the map or the chair there touches an
    obstacle."""
    name = f"the map {grid.name}" if grid.name else "the map"
    at = f"the {what} ({pose.x:.2f}, {pose.y:.2f})"
    where = grid.cell(pose.x, pose.y)
    if where is None:
        xmin, xmax, ymin, ymax = grid.bounds()
        raise PlanError(f"{at} is off {name}, which covers x {xmin:.2f}..{xmax:.2f}, "
                        f"y {ymin:.2f}..{ymax:.2f}")
    if grid.blocked(radius)[where]:
        if grid.occupied[where]:
            inside = "is inside an obstacle"
        elif grid.unknown[where]:
            inside = "is in a part of the map that is not known to be free"
        else:
            inside = (f"is closer than the chair's footprint {radius:.2f} m to an obstacle (or "
                      "to an unknown part, or the edge, of the map)")
        raise PlanError(f"{at} {inside} on {name}")


def _why_not(search: _Search, start: Pose2) -> str:
    dist, _ = search.distance(start.x, start.y)
    if dist == math.inf:
        return "obstacles wall the goal off from the start"
    if search.vmax == 0:
        return "no loop moves the chair along the ground"
    return "no loop turns the chair"


def _plan(actions: list[Action], start: Pose2, loops: list[int], expansions: int) -> Plan:
    """The plan of `loops` from `start`: its poses, time, and the final pose's covariance
    propagated to first order through each loop's composition."""
    pose = Pose2(start.x, start.y, wrap(start.yaw_deg))
    poses, cov = [pose], np.zeros((3, 3))
    for i in loops:
        a = actions[i]
        dx, dy, _ = a.mean
        c, s = math.cos(math.radians(pose.yaw_deg)), math.sin(math.radians(pose.yaw_deg))
        k = math.pi / 180.0  # the yaw is in degrees
        j_pose = np.array([[1.0, 0.0, (-s * dx - c * dy) * k],
                           [0.0, 1.0, (c * dx - s * dy) * k],
                           [0.0, 0.0, 1.0]])
        j_step = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        cov = j_pose @ cov @ j_pose.T + j_step @ np.array(a.cov) @ j_step.T
        pose = Pose2(*_step(pose.x, pose.y, pose.yaw_deg, *a.mean))
        poses.append(pose)
    return Plan(steps=tuple(actions[i] for i in loops), poses=tuple(poses),
                time_s=float(sum(actions[i].duration_s for i in loops)),
                cov=tuple(tuple(float(v) for v in row) for row in cov), expansions=expansions)
