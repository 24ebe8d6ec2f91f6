"""The extraction's report: per state, the candidates weighed and why the winner won (text),
and with `--plots DIR` a PNG per state (each repetition's control and the winner's reading
against its threshold)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..logs import shown
from .exits import ZERO_SIGMA
from .motion import Extraction
from .write import num


def _cell(x: float, digits: int = 2) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{digits}f}"


def text(ex: Extraction) -> str:
    reps = ex.alignment.repetitions
    out = [f"sw extract: {ex.name} from {len(ex.recordings)} recording(s), {len(reps)} "
           f"repetition(s) of {len(ex.states)} state(s)"]
    for r, rec in enumerate(ex.recordings):
        n = sum(1 for rep in reps if rep.recording == r)
        out.append(f"  {shown(rec.name)}: {len(rec.times)} ticks at {num(rec.rate)} Hz, "
                   f"{len(ex.segments[r])} segments, {n} repetition(s)")
    if ex.alignment.skipped:
        out.append(f"  set aside (in no repetition): {len(ex.alignment.skipped)} segment(s): "
                   + ", ".join(f"{shown(Path(ex.recordings[r].name).name)} ticks "
                               f"{s.start}-{s.end}" for r, s in ex.alignment.skipped[:8])
                   + (" ..." if len(ex.alignment.skipped) > 8 else ""))
    noise = ", ".join(f"{k} {'not measured' if v is None else f'{v:.3g}'} ({n} pairs)"
                      for k, (v, n) in ex.noise.items())
    out.append(f"  noise (std of a reading, measured over still ticks): {noise}")
    out.append(f"  balancer: {ex.balance_fit}")
    for state in ex.states:
        out.append("")
        e = state.exit
        if state.kind == "go":
            posture = ", ".join(f"{t} = {num(v)}" for t, v in state.posture)
            out.append(f"state {state.name}: a posture ({posture}) "
                       f"in {num(state.duration_s)} s: the joints moved in a changing ratio; "
                       "it ends on arrival")
            continue
        steps = ", ".join(f"{t} {num(q)}" for t, q in state.steps)
        speeds = ", ".join(num(s.speed) for s in e.stops)
        out.append(f"state {state.name}: step {steps} per tick (median of the repetitions' paces "
                   f"{speeds} per s, at {num(ex.rate)} Hz)")
        out.append(f"  {'candidate':<16} {'C':>10} {'spread':>8} {'in u':>7} {'noise':>7} "
                   f"{'travel/σ':>9} {'early':>5}  verdict")
        ranked = sorted(e.candidates, key=lambda c: (c is not e.winner, not c.good,
                                                    c.u_spread))
        for c in ranked:
            mark = "*" if c is e.winner else " "
            noise = "command" if c.kind == "joint" else (
                "?" if c.noise is None else f"{c.noise:.3g}")
            travel = "-" if c.kind == "joint" else _cell(c.travel_sigma, 1)
            out.append(f" {mark}{c.reading + ' ' + c.op:<16} {num(c.threshold):>10} "
                       f"{_cell(c.spread, 3):>8} {_cell(c.u_spread):>7} {noise:>7} "
                       f"{travel:>9} {c.early:>5}  {c.verdict}"
                       + (f" (C kept at the bottom of its range: the stops' mean "
                          f"{num(float(np.mean(c.stops)))} is within {ZERO_SIGMA:g} noise "
                          "widths of it)" if c.zero_kept else ""))
        if e.winner is not None:
            out.append(f"  chosen: {e.winner.reading} {e.winner.op} {num(e.winner.threshold)} "
                       f"{e.winner.unit}: {e.why}")
        else:
            out.append(f"  no exit: {e.why}")
    return "\n".join(out) + "\n"
