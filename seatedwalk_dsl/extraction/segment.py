"""Segments of a recording: the stretches of ticks in which the operator moved one thing.

Input is the commanded joints, tick by tick (a `T x J` array): commands carry no noise,
so "moved" is exact. A tick moved if any joint's command differs from the tick before.
Ticks in which nothing moved (pauses) separate segments and are dropped. Within a
stretch of moving ticks, a *piece* is a run of ticks whose change has one direction (the
same joints, in the same ratio and sign; the speed may vary). Then:

- a short reversal right after a piece (the same joints, the opposite direction, at most
  a third of its travel, after at most `HESITATION_S` of pause) is an overshoot the
  operator corrected: it is merged into the piece, whose stop is where the correction
  ended. Merging keeps the states the operator meant (the paper's motions have no
  correction states), and the stop where they moved on;
- pieces next to each other that share no joint are states of their own (one target was
  let go and another taken up without a pause);
- pieces that share a joint and are not a reversal (joints arriving one by one, or moving
  in a changing ratio) are one posture (`go`) segment.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

HESITATION_S = 1.0  # the longest pause between an overshoot and its correction
OVERSHOOT = 1 / 3  # the longest correction, as a share of the travel it corrects
_TOL = 1e-6  # directions compare within this (unit vectors)


@dataclass(frozen=True)
class Target:
    """A control target of a segment: a joint or a group, its members (joint index, sign)
    and its change per unit of the segment's direction (first member's, times its sign)."""

    name: str
    members: tuple[tuple[int, int], ...]
    ratio: float


@dataclass(frozen=True)
class Segment:
    start: int  # the first moving tick
    end: int  # the last moving tick (the stop's posture is the command after it)
    kind: str  # "drive" or "go"
    targets: tuple[Target, ...] = ()  # drive: in the robot's joint order
    moved: tuple[int, ...] = field(default=())  # the joints that moved (indices)

    @property
    def signature(self) -> tuple:
        """What identifies the segment's state across repetitions."""
        if self.kind == "go":
            return ("go", self.moved)
        return ("drive", tuple((t.name, t.ratio > 0) for t in self.targets))


def moving(cmd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(delta per tick, whether the tick moved): tick 0 never moved."""
    delta = np.zeros_like(cmd)
    delta[1:] = cmd[1:] - cmd[:-1]
    scale = np.maximum(1.0, np.abs(cmd))
    moved = (np.abs(delta) > 1e-9 * scale).any(axis=1)
    return delta, moved


def _unit(delta: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(delta, axis=1, keepdims=True)
    return np.divide(delta, norm, out=np.zeros_like(delta), where=norm > 0)


def _pieces(delta: np.ndarray, moved: np.ndarray) -> list[tuple[int, int]]:
    """Runs of consecutive moving ticks of one direction, as (first, last) ticks."""
    unit = _unit(delta)
    same = np.zeros(len(moved), dtype=bool)
    same[1:] = moved[1:] & moved[:-1] & (np.abs(unit[1:] - unit[:-1]).max(axis=1) < _TOL)
    starts = np.flatnonzero(moved & ~same)
    out = []
    for s in starts:
        e = s
        while e + 1 < len(moved) and same[e + 1]:
            e += 1
        out.append((int(s), int(e)))
    return out


def _support(delta: np.ndarray, piece: tuple[int, int]) -> np.ndarray:
    return (np.abs(delta[piece[0]:piece[1] + 1]) > 0).any(axis=0)


def _travel(cmd: np.ndarray, piece: tuple[int, int]) -> np.ndarray:
    return cmd[piece[1]] - cmd[piece[0] - 1]


def _reverses(cmd, delta, a, b, times) -> bool:
    """Whether piece b corrects an overshoot of piece a."""
    if times[b[0]] - times[a[1]] > HESITATION_S + 1e-9:
        return False
    ta, tb = _travel(cmd, a), _travel(cmd, b)
    na, nb = np.linalg.norm(ta), np.linalg.norm(tb)
    if na == 0 or nb == 0 or nb > OVERSHOOT * na:
        return False
    return bool(np.abs(ta / na + tb / nb).max() < 1e-4)


def segments(cmd: np.ndarray, times: np.ndarray, groups: dict[str, tuple[tuple[int, int], ...]],
             names: tuple[str, ...]) -> list[Segment]:
    """The segments of a recording's commanded joints `cmd` (ticks x joints) at `times`;
    `groups` maps a group to its (joint index, sign) members, `names` the joints."""
    delta, moved = moving(cmd)
    pieces = _pieces(delta, moved)
    # merge overshoot corrections into the piece they correct
    merged: list[list[tuple[int, int]]] = []
    for piece in pieces:
        if merged and _reverses(cmd, delta, merged[-1][0], piece, times) \
                and len(merged[-1]) == 1:
            merged[-1].append(piece)
        else:
            merged.append([piece])
    # stretches without a pause between them: pieces that share a joint make one posture
    out: list[Segment] = []
    run: list[list[tuple[int, int]]] = []
    for item in merged + [None]:
        if run and (item is None or item[0][0] > run[-1][-1][1] + 1):
            out.extend(_run(cmd, delta, run, groups, names))
            run = []
        if item is not None:
            run.append(item)
    return out


def _run(cmd, delta, run, groups, names) -> list[Segment]:
    supports = [np.logical_or.reduce([_support(delta, p) for p in item]) for item in run]
    shared = any((a & b).any() for a, b in zip(supports, supports[1:]))
    if len(run) > 1 and shared:
        moved = tuple(int(i) for i in np.flatnonzero(np.logical_or.reduce(supports)))
        return [Segment(run[0][0][0], run[-1][-1][1], "go", (), moved)]
    out = []
    for item, support in zip(run, supports):
        main = item[0]
        direction = _travel(cmd, main)
        out.append(Segment(main[0], item[-1][1], "drive", targets(direction, groups, names),
                           tuple(int(i) for i in np.flatnonzero(support))))
    return out


def targets(direction: np.ndarray, groups, names) -> tuple[Target, ...]:
    """The targets a direction of change moves: each mirrored or plain group whose members
    all move in its signs' ratio, the remaining joints alone; in the robot's joint order."""
    scale = np.abs(direction).max()
    d = direction / scale
    left = {int(i) for i in np.flatnonzero(np.abs(d) > 1e-9)}
    found = []
    for name, members in groups.items():
        indices = [j for j, _ in members]
        if len(members) < 2 or not set(indices) <= left:
            continue
        first, sign = members[0]
        u = d[first] * sign
        if all(abs(d[j] - u * s) < 1e-6 for j, s in members):
            found.append(Target(name, tuple(members), float(u)))
            left -= set(indices)
    found += [Target(names[j], ((j, 1),), float(d[j])) for j in sorted(left)]
    return tuple(sorted(found, key=lambda t: t.members[0][0]))
