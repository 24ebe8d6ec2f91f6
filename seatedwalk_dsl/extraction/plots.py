"""`sw extract --plots DIR`: a PNG per state, drawn in memory first (the paths checked
and written by `seatedwalk_dsl.plots.write`): each repetition's control u over the ticks
from the state's start, and the chosen reading against its threshold C."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .motion import Extraction


def render(ex: Extraction, folder: Path) -> list[tuple[Path | None, bytes | None, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plots import _png

    out = []
    for k, state in enumerate(ex.states):
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        e = state.exit
        w = e.winner
        for stop in e.stops:
            rec = ex.recordings[stop.recording]
            seg = stop.segment
            ticks = np.arange(seg.start - 1, min(seg.end + 2, len(rec.times)))
            x = rec.times[ticks] - rec.times[seg.start - 1]
            moved = seg.targets[0].members[0] if seg.targets else (seg.moved[0], 1)
            top.plot(x, rec.cmd[ticks, moved[0]] * moved[1], linewidth=1)
            if w is not None:
                values = rec.readings[w.reading] if w.kind == "sensor" else None
                if values is not None:  # a sensor reads the posture of the tick before
                    bottom.plot(x[1:], values[ticks[1:]], linewidth=1)
                else:
                    bottom.plot(x, rec.cmd[ticks, moved[0]] * moved[1], linewidth=1)
        what = seg_name = state.name
        top.set_ylabel(f"u [{ex.recordings[0].robot.angle_unit}]")
        top.set_title(f"{ex.name}.{what}: each repetition (one line each)")
        if w is not None and math.isfinite(w.threshold):
            bottom.axhline(w.threshold, color="black", linestyle="--", linewidth=1.2,
                           label=f"C = {w.threshold:.4g} {w.unit}")
            bottom.set_ylabel(f"{w.reading} [{w.unit}]")
            bottom.legend(loc="best", fontsize=8)
        else:
            bottom.set_ylabel("(a posture: no reading)")
        bottom.set_xlabel("time from the state's start [s]")
        fig.tight_layout()
        out.append((folder / f"state-{k + 1:02d}-{seg_name}.png", _png(plt, fig), ""))
    return out
