"""The extracted motion written: the `.sw` text (through the formatter, so `sw fmt` leaves
it as it is), every exit's threshold as a taught `C` in the thresholds file beside it (its
provenance: the logs, the stop ticks, mean and spread across the repetitions), then checked
as `sw lint` checks it."""

from __future__ import annotations

import datetime
import os
import re
from pathlib import Path

import numpy as np

from .. import thresholds as thresholds_file
from ..fmt import format_module
from ..logs import shown
from ..robot import BUILTIN
from ..source import Source
from ..syntax import parse
from .motion import Extraction, round_sig

NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(-[A-Za-z_][A-Za-z0-9_]*)*")


def motion_name(out: Path) -> str:
    """A motion's name from the output file's stem (`forward.sw` -> `forward`)."""
    stem = out.name.removesuffix(".sw")
    name = re.sub(r"[^A-Za-z0-9_]", "_", stem) or "extracted"
    return name if not name[0].isdigit() else f"m_{name}"


def num(x: float) -> str:
    text = f"{x:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _signed(x: float) -> str:
    text = num(x)
    return text if text.startswith("-") else f"+{text}"


def _robot_line(ex: Extraction, out: Path) -> str:
    name = ex.recordings[0].robot_name
    if name in BUILTIN:
        return f"robot {name}"
    path = Path(name)
    if not path.is_file():
        path = Path(ex.recordings[0].name).parent / name
    return f'robot "{os.path.relpath(path.resolve(), out.parent.resolve())}"'


def text(ex: Extraction, out: Path, thresholds_name: str) -> str:
    unit = ex.recordings[0].robot.angle_unit
    reps = len(ex.alignment.repetitions)
    logs = ", ".join(shown(Path(r.name).name) for r in ex.recordings)
    lines = [f"# Extracted by sw extract from {len(ex.recordings)} recording(s), {reps} "
             f"repetition(s): {logs}",
             f"# Thresholds (C) in {shown(thresholds_name)}; the report says why each exit.",
             f"motion {ex.name}", f"    {_robot_line(ex, out)}", f"    rate {num(ex.rate)} Hz"]
    if ex.balance is not None:
        p, i = ex.balance
        lines.append(f"    balance buttock p {num(p)} i {num(i)}  # {ex.balance_fit}")
    if ex.init:
        lines.append("    init " + ", ".join(f"{t} = {num(v)} {unit}" for t, v in ex.init))
    lines.append("")
    for state in ex.states:
        if state.kind == "go":
            posture = ", ".join(f"{t} = {num(v)} {unit}" for t, v in state.posture)
            lines.append(f"    state {state.name}: go {posture} in {num(state.duration_s)} s")
            continue
        drives = ", ".join(f"{t} := u step {_signed(q)} {unit}" for t, q in state.steps)
        w = state.exit.winner
        until = f" until {w.reading} {w.op} C" if w is not None else ""
        lines.append(f"    state {state.name}: {drives}{until}")
    lines.append("end")
    raw = "\n".join(lines) + "\n"
    module, errors = parse(Source(str(out), raw))
    if errors:  # a bug: what is written here always parses
        raise AssertionError(f"extracted text does not parse: {errors[0].message}\n{raw}")
    return format_module(module, Source(str(out), raw))


def entry(ex: Extraction, source_text: str) -> thresholds_file.MotionThresholds:
    values = {}
    for state in ex.states:
        w = state.exit.winner if state.exit else None
        if state.kind == "go" or w is None:
            continue
        ticks: dict[str, list[int]] = {}
        for stop in state.exit.stops:
            ticks.setdefault(ex.recordings[stop.recording].name, []).append(stop.stop_tick)
        value = w.threshold
        values[state.name] = thresholds_file.Value(
            value=float(round_sig(value, 5)) if value else 0.0, unit=w.unit,
            extracted=thresholds_file.Extracted(
                ticks=ticks, mean=float(round_sig(float(np.mean(w.stops)), 5)),
                spread=float(round_sig(w.spread, 4)), repetitions=len(w.stops)))
    logs = " ".join(shown(r.name) for r in ex.recordings)
    backends = {r.backend for r in ex.recordings}
    return thresholds_file.MotionThresholds(
        robot=ex.recordings[0].robot_name, source_sha256=thresholds_file.sha256(source_text),
        taught=thresholds_file.Taught(
            by=f"sw extract {logs}", backend=backends.pop() if len(backends) == 1 else None,
            at=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")),
        thresholds=values)
