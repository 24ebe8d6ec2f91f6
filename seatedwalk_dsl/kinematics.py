"""The robot's kinematic model, from its description's `body`: links, named points, FK, IK.

One model for the checker, the runtime, the mock and the simulator: the MuJoCo scene
(`runtime/backends/scene.py`) places its bodies with `links` and the constants here, and a
test holds the two together on random postures. Frame (docs/conventions.md): the seat's,
x forward, y left, z up, with the pelvis resting on the seat (origin at the seat's centre).

The tree is the scene's: the pelvis on the seat; the torso `T-r -> T-p -> T-y` on it; each
leg `H-y -> H-r -> H-p -> K-p -> K-y` (a joint's axis is its name's last letter: r x,
p y, y z). A joint's link angle is its description angle minus its `body.zero` (the
thigh is horizontal at H-p = -90 deg, the shank vertical at K-p = 90 deg).

A named point (`body.points`) is a spot on a link (`lfoot`, the sole under the foot) or
the centre of mass (`link: com`), with the joints IK may move (`chain`) and the
coordinates that chain controls (`axes`): a target `lfoot.x := u step ...` moves x and
holds the point's other axes where they were when its state began. The solver (`Solver`)
is damped least squares in plain floats (a tick calls it): deterministic, within the
joint limits, at most the joints' speeds per tick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # numpy is imported where arrays are made: `sw lint` never needs it
    import numpy as np

AXES = ("x", "y", "z")
AXIS = {"r": 0, "p": 1, "y": 2}  # a joint's axis from its name's last letter

# The scene's geometry beyond the description's lengths (metres, in the parent link's frame).
PELVIS_Z = 0.045  # the pelvis above the seat's centre
TORSO_Z = 0.12  # the torso's joints above the pelvis
HIP_X, HIP_Z = 0.02, 0.06  # the hip joints forward of and above the pelvis (y: hip_spacing/2)
PELVIS_BOX = (0.0, 0.0, 0.07)  # where the pelvis's mass sits
FOOT_BOX = (0.04, 0.0, -0.03)  # where the foot's mass sits, in the foot's frame
PAD_Z = -0.045  # the foot pads' centres below the ankle
FOOT_PADS = ((0.13, 0.04), (0.13, -0.04), (-0.05, 0.04), (-0.05, -0.04))
BUTTOCK_PADS = ((0.03, 0.06), (0.03, 0.11), (-0.05, 0.06), (-0.05, 0.11))  # left; y mirrored
JOINT_MASS = 0.05  # the small body each joint of the torso and legs sits in
PAD_MASS = 0.01  # each foot pad and buttock pad
TORSO = ("T-r", "T-p", "T-y")
LEG = ("H-y", "H-r", "H-p", "K-p", "K-y")

# The solver: done within TOLERANCE, out of reach beyond REACH (metres).
TOLERANCE = 1e-5
REACH = 1e-3
DAMPING = 0.01  # λ of damped least squares, metres (per radian of the chain)
MAX_ITERATIONS = 30
HALVINGS = 6  # a step that does not lower the error is cut in half at most this often
NUDGE_RAD = 0.2  # a stalled solve starts again this far towards the middle of each range
SHORTER_STEPS = 4  # a step too fast for a joint is tried this often, shorter each time
MAX_STEP_RAD = 0.2  # one iteration moves a joint at most this far


class KinematicsError(Exception):
    """A robot description without what the kinematic model needs."""


@dataclass(frozen=True)
class Link:
    """One body of the tree: where it sits on its parent, the joint that turns it there."""

    name: str
    parent: int  # index into the links, -1: the seat
    pos: tuple[float, float, float]
    joint: str | None = None
    masses: tuple[tuple[tuple[float, float, float], float], ...] = ()  # (where, kg)

    @property
    def axis(self) -> int:
        return AXIS[self.joint[-1]] if self.joint else -1


def links(robot) -> tuple[Link, ...]:
    """The tree of the seated robot, parents first, from the description's `body`."""
    body = robot.body
    if body is None:
        raise KinematicsError(f"robot `{robot.name}` has no `body` section: its links' lengths "
                              "and masses are unknown")
    m, length = body.masses, body.lengths
    for joint in (*TORSO, *(s + j for s in "lr" for j in LEG)):
        if joint not in robot.joints:
            raise KinematicsError(f"the kinematic model needs joint `{joint}`; robot "
                                  f"`{robot.name}` has none")
    butt = tuple(((x, y * sy, 0.0), PAD_MASS) for sy in (1, -1) for x, y in BUTTOCK_PADS)
    tree = [Link("pelvis", -1, (0.0, 0.0, PELVIS_Z), None, ((PELVIS_BOX, m["pelvis"]), *butt)),
            Link("torso_roll", 0, (0.0, 0.0, TORSO_Z), "T-r", (((0, 0, 0), JOINT_MASS),)),
            Link("torso_pitch", 1, (0.0, 0.0, 0.0), "T-p", (((0, 0, 0), JOINT_MASS),)),
            Link("torso", 2, (0.0, 0.0, 0.0), "T-y", (((0, 0, length["torso_com"]),
                                                       m["torso"]),))]
    for side, sy in (("l", 1), ("r", -1)):
        base = len(tree)
        pads = tuple(((x, y, PAD_Z), PAD_MASS) for x, y in FOOT_PADS)
        tree += [
            Link(f"{side}_hip_yaw", 0, (HIP_X, sy * length["hip_spacing"] / 2, HIP_Z),
                 f"{side}H-y", (((0, 0, 0), JOINT_MASS),)),
            Link(f"{side}_hip_roll", base, (0.0, 0.0, 0.0), f"{side}H-r",
                 (((0, 0, 0), JOINT_MASS),)),
            Link(f"{side}_thigh", base + 1, (0.0, 0.0, 0.0), f"{side}H-p",
                 (((length["thigh"] / 2, 0, 0), m["thigh"]),)),
            Link(f"{side}_knee", base + 2, (length["thigh"], 0.0, 0.0), f"{side}K-p",
                 (((0, 0, 0), JOINT_MASS),)),
            Link(f"{side}_shank", base + 3, (0.0, 0.0, 0.0), f"{side}K-y",
                 (((0, 0, -length["shank"] / 2), m["shank"]),)),
            Link(f"{side}_foot", base + 4, (0.0, 0.0, -length["shank"]), None,
                 ((FOOT_BOX, m["foot"]), *pads)),
        ]
    return tuple(tree)


@dataclass(frozen=True)
class Point:
    """A named point: on `link` at `at` (its frame), or the centre of mass (`link` "com")."""

    name: str
    link: str
    at: tuple[float, float, float]
    chain: tuple[str, ...]
    axes: tuple[str, ...]


class Model:
    """The kinematic model of one robot description. Postures are sequences in the
    description's joint order and angle unit (a dict of every joint converts: `vector`)."""

    def __init__(self, robot):
        self.robot = robot
        self.joints = tuple(robot.joints)
        self.jindex = {name: i for i, name in enumerate(self.joints)}
        self.links = links(robot)
        self.lindex = {link.name: i for i, link in enumerate(self.links)}
        self.unit = math.pi / 180 if robot.angle_unit == "deg" else 1.0  # rad per angle unit
        zero = robot.body.zero
        # per link: (parent, pos (None: at its parent's origin), joint index or -1, axis, zero)
        self._rows = tuple((k.parent, k.pos if any(k.pos) else None,
                            self.jindex[k.joint] if k.joint else -1, k.axis,
                            zero.get(k.joint, 0.0) if k.joint else 0.0) for k in self.links)
        self.mass = sum(w for k in self.links for _, w in k.masses)
        self.points = {name: self._point(name, p) for name, p in robot.body.points.items()}

    def _point(self, name: str, p) -> Point:
        if p.link != "com" and p.link not in self.lindex:
            raise KinematicsError(f"point `{name}`: no link `{p.link}` (links: com, "
                                  f"{', '.join(self.lindex)})")
        above = set(self.joints) if p.link == "com" else {
            self.links[i].joint for i in self._path(self.lindex[p.link]) if self.links[i].joint}
        for joint in p.chain:
            if joint not in above:
                raise KinematicsError(f"point `{name}`: joint `{joint}` of its chain does not "
                                      f"move link `{p.link}`")
        return Point(name, p.link, tuple(p.at), tuple(p.chain), tuple(p.axes))

    def _path(self, link: int) -> list[int]:
        """The links from the root down to `link`."""
        path = []
        while link >= 0:
            path.append(link)
            link = self.links[link].parent
        return path[::-1]

    def vector(self, posture: dict[str, float]) -> list[float]:
        return [float(posture[name]) for name in self.joints]

    def frames(self, q, which=None, out=None) -> list:
        """Every link's (rotation as three columns, origin) in the seat's frame; with
        `which` (link indices, parents first) only those, into `out` (the others kept)."""
        if out is None:
            out = [None] * len(self._rows)
        rows, unit = self._rows, self.unit
        for i in range(len(rows)) if which is None else which:
            parent, pos, j, axis, zero = rows[i]
            r, p = out[parent] if parent >= 0 else (_IDENTITY, (0.0, 0.0, 0.0))
            if pos is not None:
                p = _add(p, _apply(r, pos))
            if j >= 0:
                r = _turn(r, axis, (q[j] - zero) * unit)
            out[i] = (r, p)
        return out

    def weights(self, point: str) -> tuple[tuple[int, tuple, float], ...]:
        """What a point averages: (link, where, weight); one spot, or every mass."""
        p = self.points[point]
        if p.link == "com":
            return tuple((i, at, w) for i, k in enumerate(self.links) for at, w in k.masses)
        return ((self.lindex[p.link], p.at, 1.0),)

    def position(self, point: str, q) -> "np.ndarray":
        """A point's (x, y, z) in metres at posture `q`."""
        import numpy as np

        frames = self.frames(q)
        return np.array(_average(frames, self.weights(point)))

    def jacobian(self, point: str, q) -> "np.ndarray":
        """d(x, y, z) / d(each joint of the point's chain), metres per angle unit."""
        import numpy as np

        return np.array(Solver(self, point, "x")._jacobian(self.frames(q))).T * self.unit

    def solver(self, point: str, axis: str) -> "Solver":
        return Solver(self, point, axis)

    def reach(self, point: str, axis: str, q, resolution: float = 0.005) -> tuple[float, float]:
        """How far `point.axis` goes each way from posture `q` with its other axes held:
        the range a stream of steps from `q` travels (a motion's target), to within
        `resolution` metres. (A single solve to a value beyond it may land in another part
        of the workspace that a joint limit splits off; a motion never jumps there.)"""
        solver = Solver(self, point, axis)
        start = solver.position(q)
        hold = solver.held(start)
        ends = []
        for sign in (-1.0, 1.0):
            cmd, value, step = list(q), start[AXES.index(axis)], resolution
            for _ in range(int(4.0 / resolution)):  # no chain here reaches 2 m either way
                if solver.solve(cmd, value + sign * step, hold) is not None:
                    break
                value += sign * step
            ends.append(value)
        return ends[0], ends[1]


_IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def _apply(r, v):
    c0, c1, c2 = r
    return (c0[0] * v[0] + c1[0] * v[1] + c2[0] * v[2],
            c0[1] * v[0] + c1[1] * v[1] + c2[1] * v[2],
            c0[2] * v[0] + c1[2] * v[1] + c2[2] * v[2])


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _scale(a, k):
    return (a[0] * k, a[1] * k, a[2] * k)


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _turn(r, axis: int, angle: float):
    """`r` followed by a turn of `angle` radians about its own axis `axis`: two columns mix
    (written out: a tick runs this several times per IK iteration)."""
    c, s = math.cos(angle), math.sin(angle)
    if axis == 0:
        keep, (a0, a1, a2), (b0, b1, b2) = r
        return (keep, (c * a0 + s * b0, c * a1 + s * b1, c * a2 + s * b2),
                (c * b0 - s * a0, c * b1 - s * a1, c * b2 - s * a2))
    if axis == 1:
        (a0, a1, a2), keep, (b0, b1, b2) = r
        return ((c * a0 - s * b0, c * a1 - s * b1, c * a2 - s * b2), keep,
                (s * a0 + c * b0, s * a1 + c * b1, s * a2 + c * b2))
    (a0, a1, a2), (b0, b1, b2), keep = r
    return ((c * a0 + s * b0, c * a1 + s * b1, c * a2 + s * b2),
            (c * b0 - s * a0, c * b1 - s * a1, c * b2 - s * a2), keep)


def _average(frames, weights):
    x = y = z = total = 0.0
    for link, at, w in weights:
        r, p = frames[link]
        v = _apply(r, at)
        x += w * (p[0] + v[0])
        y += w * (p[1] + v[1])
        z += w * (p[2] + v[2])
        total += w
    return (x / total, y / total, z / total)


class Solver:
    """IK of one target `POINT.AXIS`: moves the point's chain so the axis reaches a value
    and the point's other axes (`held`) stay; plain floats, for a tick.

    `solve(cmd, value, hold)` changes the chain's joints of posture `cmd` in place (the
    axis's value it reached then in `reached`), or leaves `cmd` as it was and says why not
    ("out of reach")."""

    def __init__(self, model: Model, point: str, axis: str):
        if point not in model.points:
            raise KinematicsError(f"robot `{model.robot.name}` has no point `{point}`")
        p = model.points[point]
        if axis not in AXES:
            raise KinematicsError(f"`{point}.{axis}`: an axis is x, y or z")
        self.model, self.point, self.axis = model, point, axis
        self.reached = math.nan  # the axis's value after the last solve that moved
        self.task = (AXES.index(axis), *(AXES.index(a) for a in p.axes if a != axis))
        self.chain = tuple(model.jindex[j] for j in p.chain)
        joints = model.robot.joints
        self.limits = tuple((joints[j].lower, joints[j].upper) for j in p.chain)
        self.weights = model.weights(point)
        self.total = sum(w for _, _, w in self.weights)
        # each chain joint's link, and which weighted spots it moves
        owner = {row[2]: i for i, row in enumerate(model._rows) if row[2] >= 0}
        self.links = tuple(owner[j] for j in self.chain)
        self.below = tuple(tuple(k for k, (link, _, _) in enumerate(self.weights)
                                 if i in model._path(link)) for i in self.links)
        # the links the point depends on, and those of them the chain moves (parents first)
        needed = sorted({i for link, _, _ in self.weights for i in model._path(link)})
        self.needed = tuple(needed)
        self.moving = tuple(i for i in needed if any(c in model._path(i) for c in self.links))
        self.fixed = tuple(i for i in needed if i not in self.moving)

    def position(self, q) -> tuple[float, float, float]:
        return self._at(self._spots(self.model.frames(q, self.needed)))

    def value(self, q) -> float:
        return self.position(q)[self.task[0]]

    def held(self, position) -> tuple[float, ...]:
        """The coordinates a target holds, taken from a position (`position(q)`)."""
        return tuple(position[a] for a in self.task[1:])

    def _spots(self, frames) -> list[tuple[float, float, float]]:
        """Where each weighted spot of the point is."""
        out = []
        for link, at, _ in self.weights:
            r, p = frames[link]
            v = _apply(r, at)
            out.append((p[0] + v[0], p[1] + v[1], p[2] + v[2]))
        return out

    def _at(self, spots) -> tuple[float, float, float]:
        if len(spots) == 1:
            return spots[0]
        x = y = z = 0.0
        for (sx, sy, sz), (_, _, w) in zip(spots, self.weights):
            x, y, z = x + w * sx, y + w * sy, z + w * sz
        return (x / self.total, y / self.total, z / self.total)

    def _jacobian(self, frames, spots=None) -> list[tuple[float, float, float]]:
        """Per chain joint: d(position)/d(angle), metres per radian."""
        spots = self._spots(frames) if spots is None else spots
        columns = []
        for link, below in zip(self.links, self.below):
            r, (ox, oy, oz) = frames[link]
            axis = r[self.model._rows[link][3]]
            lx = ly = lz = 0.0
            for k in below:
                (sx, sy, sz), w = spots[k], self.weights[k][2]
                lx, ly, lz = lx + w * (sx - ox), ly + w * (sy - oy), lz + w * (sz - oz)
            columns.append(_scale(_cross(axis, (lx, ly, lz)), 1.0 / self.total))
        return columns

    def solve(self, cmd: list[float], value: float, hold: tuple[float, ...],
              max_step: tuple[float, ...] | None = None) -> str | None:
        """Move the chain so the target axis is `value` and the held axes `hold`; with
        `max_step` (angle units, per chain joint) no joint moves further than that: the
        point then gets part of the way along its axis (`_part_way`), the others held. None
        when done, else why not (cmd unchanged).

        Gauss-Newton steps, damped (`DAMPING`) and clamped to the joints' limits, each cut
        in half until it lowers the error (near a straight leg the first guess overshoots),
        until within `TOLERANCE` or until no step lowers it (a limit, or the end of the
        reach): then within `REACH` is done and beyond it out of reach."""
        model, task, chain, unit, limits = self.model, self.task, self.chain, \
            self.model.unit, self.limits
        goal = (value, *hold)
        start = [cmd[j] for j in chain]
        frames = model.frames(cmd, self.fixed)  # the links above the chain stay put
        moving = self.moving

        def error_at(q):
            for j, x in zip(chain, q):
                cmd[j] = x
            model.frames(cmd, moving, frames)
            spots = self._spots(frames)
            at = self._at(spots)
            error = [g - at[a] for g, a in zip(goal, task)]
            return max(map(abs, error)), error, spots, at

        # from where the chain is; if that stalls beyond reach (at a straight leg the
        # linear guess points nowhere), once more from a start nudged towards the middle
        # of each joint's range
        middle = [(lo + hi) / 2 for lo, hi in limits]
        nudge = NUDGE_RAD / unit
        starts = (start, [x + max(-nudge, min(nudge, m - x)) for x, m in zip(start, middle)])
        for q in starts:
            worst, error, spots, at = error_at(q)
            for _ in range(MAX_ITERATIONS):
                if worst < TOLERANCE:
                    break
                columns = self._jacobian(frames, spots)
                step = _dls([[col[a] for col in columns] for a in task], error)
                step = [max(-MAX_STEP_RAD, min(MAX_STEP_RAD, d)) / unit for d in step]
                for _half in range(HALVINGS):
                    trial = [min(hi, max(lo, x + d)) for x, d, (lo, hi) in zip(q, step, limits)]
                    found = error_at(trial)
                    if found[0] < worst:
                        q, (worst, error, spots, at) = trial, found
                        break
                    step = [d / 2 for d in step]
                else:  # no step lowers the error: put back the best found, and stop
                    worst, error, spots, at = error_at(q)
                    break
            if worst <= REACH:
                break
        if worst > REACH:
            for j, q in zip(chain, start):
                cmd[j] = q
            return "out of reach"
        self.reached = at[task[0]]
        if max_step is not None and not self._within(cmd, start, max_step):
            self._part_way(cmd, start, value, hold, max_step)
        return None

    def _within(self, cmd, start, max_step) -> bool:
        return all(abs(cmd[j] - q) <= m for j, q, m in zip(self.chain, start, max_step))

    def _part_way(self, cmd, start, value, hold, max_step) -> None:
        """The joints faster than `max_step` to `value`: a shorter step of the axis, its
        other axes still held (a fraction of the way, from the joints' ratio, then less);
        failing that, part of the way on the line to the solution in joint space."""
        chain = self.chain
        solution = [cmd[j] for j in chain]
        scale = min(m / abs(x - q) for x, q, m in zip(solution, start, max_step)
                    if abs(x - q) > m)
        for j, q in zip(chain, start):
            cmd[j] = q
        begin = self.value(cmd)
        for _ in range(SHORTER_STEPS):
            if self.solve(cmd, begin + scale * (value - begin), hold) is None and \
                    self._within(cmd, start, max_step):
                return
            for j, q in zip(chain, start):
                cmd[j] = q
            scale *= 0.7
        for j, q, x in zip(chain, start, solution):
            cmd[j] = q + scale * (x - q)
        self.reached = self.value(cmd)


def _dls(rows: list[list[float]], error: list[float]) -> list[float]:
    """Damped least squares: Jᵀ (J Jᵀ + λ² I)⁻¹ e, for a J of one to three rows (one
    and two, the points' usual, in closed form)."""
    m, damp = len(rows), DAMPING * DAMPING
    if m == 1:
        (r,) = rows
        y = error[0] / (sum(x * x for x in r) + damp)
        return [x * y for x in r]
    if m == 2:
        r0, r1 = rows
        a = sum(x * x for x in r0) + damp
        b = sum(x * y for x, y in zip(r0, r1))
        d = sum(y * y for y in r1) + damp
        det = a * d - b * b
        y0 = (d * error[0] - b * error[1]) / det
        y1 = (a * error[1] - b * error[0]) / det
        return [x * y0 + y * y1 for x, y in zip(r0, r1)]
    a = [[sum(x * y for x, y in zip(rows[i], rows[k])) + (damp if i == k else 0.0)
          for k in range(m)] for i in range(m)]
    y = _solve(a, list(error))
    return [sum(rows[i][k] * y[i] for i in range(m)) for k in range(len(rows[0]))]


def _solve(a: list[list[float]], b: list[float]) -> list[float]:
    """a x = b for a small symmetric positive definite a (Gaussian elimination)."""
    m = len(b)
    for i in range(m):
        pivot = a[i][i]
        for k in range(i + 1, m):
            f = a[k][i] / pivot
            for c in range(i, m):
                a[k][c] -= f * a[i][c]
            b[k] -= f * b[i]
    x = [0.0] * m
    for i in reversed(range(m)):
        x[i] = (b[i] - sum(a[i][c] * x[c] for c in range(i + 1, m))) / a[i][i]
    return x


_MODELS: dict[int, tuple[object, Model]] = {}


def model(robot) -> Model:
    """The model of a robot description (built once per description object)."""
    found = _MODELS.get(id(robot))
    if found is None or found[0] is not robot:
        found = _MODELS[id(robot)] = (robot, Model(robot))
    return found[1]
