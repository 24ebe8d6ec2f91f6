"""Repetitions: which segment of which recording is state i of the motion.

With marks (a recording's ticks that start a repetition), each mark starts one (if the
marked spans repeat one sequence of states at least twice). Without (or when they do not:
marks only where the demonstration starts and ends, which then bound it),
the repetitions are found as the sequence of segment signatures (what moved, which way)
that repeats most: every window of consecutive signatures of every recording is a
candidate cycle, and a recording is read from its start, taking the cycle wherever it
matches. Of the cycles found at least twice, the one that describes the recordings
shortest wins: its states (each counted twice: a state has an exit to say) plus the
segments it leaves over (so a cycle twice as long, or one that swallows a first loop that
skipped a state, loses to the motion's own); then the one found most often, the one that
covers most, the one that starts where the recordings start. When nothing repeats, the
longest recording is one repetition. Segments outside every
repetition (a first loop that skipped a state, a half-finished last one) are set aside
and named in the report.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .segment import Segment

MAX_STATES = 24
STATE_COST = 2  # a state costs more to describe than a segment left over (it has an exit)


@dataclass(frozen=True)
class Repetition:
    recording: int  # index of the recording
    segments: tuple[Segment, ...]  # segment i is state i


@dataclass(frozen=True)
class Alignment:
    cycle: tuple  # the signatures of the states, in order
    repetitions: tuple[Repetition, ...]
    skipped: tuple[tuple[int, Segment], ...]  # (recording, segment) in no repetition


def _take(sigs: list, cycle: tuple) -> list[int]:
    """Where `cycle` matches `sigs`, read from the start without overlaps."""
    p, i, found = len(cycle), 0, []
    while i + p <= len(sigs):
        if tuple(sigs[i:i + p]) == cycle:
            found.append(i)
            i += p
        else:
            i += 1
    return found


def by_marks(per_rec: list[list[Segment]], marks: list[np.ndarray]) -> Alignment | None:
    """Repetitions from marks, if any recording has them: each segment belongs to the
    repetition of the last mark at or before its start. The cycle is the most common
    sequence of signatures among them; the others are set aside. Marks whose spans never
    repeat one sequence (a demonstration marked only where it starts and ends, as a
    script without `repeat` is) say nothing of the repetitions: None, and the cycle is
    found as without marks."""
    if not any(m.any() for m in marks):
        return None
    groups: list[tuple[int, list[Segment]]] = []
    skipped = []
    for r, (segs, mark) in enumerate(zip(per_rec, marks)):
        starts = np.flatnonzero(mark)
        current: dict[int, list[Segment]] = {}
        for seg in segs:
            k = np.searchsorted(starts, seg.start, side="right") - 1
            if k < 0:
                skipped.append((r, seg))
            else:
                current.setdefault(int(k), []).append(seg)
        groups += [(r, current[k]) for k in sorted(current)]
    counts: dict[tuple, int] = {}
    for _, segs in groups:
        key = tuple(s.signature for s in segs)
        counts[key] = counts.get(key, 0) + 1
    cycle = max(counts, key=lambda c: (counts[c], len(c)))
    if counts[cycle] < 2:  # marks around the whole demonstration, not each repetition
        return None
    reps = []
    for r, segs in groups:
        if tuple(s.signature for s in segs) == cycle:
            reps.append(Repetition(r, tuple(segs)))
        else:
            skipped += [(r, s) for s in segs]
    return Alignment(cycle, tuple(reps), tuple(skipped))


def by_cycle(per_rec: list[list[Segment]]) -> Alignment:
    sigs = [[s.signature for s in segs] for segs in per_rec]
    first = next((s[0] for s in sigs if s), None)
    candidates = {tuple(seq[i:i + p]) for seq in sigs
                  for p in range(1, min(len(seq), MAX_STATES) + 1)
                  for i in range(len(seq) - p + 1)}
    best, best_key = None, None
    total = sum(len(seq) for seq in sigs)
    for cycle in candidates:
        places = [_take(seq, cycle) for seq in sigs]
        found = sum(len(p) for p in places)
        earliest = min((p[0] for p in places if p), default=0)
        covered = found * len(cycle)
        # the shortest description: the cycle's states plus the segments it leaves over
        key = (-(total - covered + STATE_COST * len(cycle)), found, covered,
               cycle[0] == first, -earliest, -len(cycle))
        if found >= 2 and (best_key is None or key > best_key):
            best, best_key = cycle, key
    if best is None:  # nothing repeats: the longest recording is one repetition
        best = tuple(max(sigs, key=len))
    reps, skipped = [], []
    for r, (segs, seq) in enumerate(zip(per_rec, sigs)):
        used = set()
        for i in _take(seq, best) if best else []:
            reps.append(Repetition(r, tuple(segs[i:i + len(best)])))
            used.update(range(i, i + len(best)))
        skipped += [(r, s) for i, s in enumerate(segs) if i not in used]
    return Alignment(best or (), tuple(reps), tuple(skipped))


def within_marks(per_rec: list[list[Segment]], marks: list[np.ndarray]):
    """Each recording's segments from its first mark to its last (to its end with one
    mark; all of them with none), and the (recording, segment) outside: the marks bound
    the demonstration, so going to its initial posture is not part of it."""
    inside, outside = [], []
    for r, (segs, mark) in enumerate(zip(per_rec, marks)):
        at = np.flatnonzero(mark)
        first = at[0] if len(at) else -1
        last = at[-1] if len(at) > 1 else np.inf
        inside.append([s for s in segs if first <= s.start < last])
        outside += [(r, s) for s in segs if not first <= s.start < last]
    return inside, outside


def align(per_rec: list[list[Segment]], marks: list[np.ndarray]) -> Alignment:
    found = by_marks(per_rec, marks)
    if found is not None:
        return found
    inside, outside = within_marks(per_rec, marks)
    found = by_cycle(inside)
    return Alignment(found.cycle, found.repetitions, tuple(outside) + found.skipped)
