"""A model from run logs: every whole loop's displacement in the chair's frame at the
loop's start, and its duration, gathered per motion and parameter value.

A loop starts where the tick before its first one left the chair (the last tick of going
to p_init, or the transition that ended the loop before) and ends on the transition tick
that ends it (`exit.to == "loop"`). A loop that a fault or a stop cut off is not a loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..logs import Log, shown
from .geometry import Pose2, relative
from .model import FORMAT, Fit, ModelFile, MotionModel, Param, Sample, fit


class LearnError(Exception):
    """Logs that cannot teach a model: a sentence naming the log."""


@dataclass(frozen=True)
class Loop:
    motion: str
    params: dict[str, tuple[float, str]]  # the motion's parameters as the loop ran
    moved: tuple[float, float, float]  # dx, dy (m), dyaw (deg), chair frame at the start
    duration_s: float
    log: str


def _pose(tick: dict) -> Pose2 | None:
    p = tick["pose"]
    return None if p is None else Pose2(p["x"], p["y"], p["yaw_deg"])


def _items(log: Log) -> list[dict]:
    """What each item of the log ran: the header's items, or for `sw go` (which chooses
    each loop as it goes) the summary's."""
    items = log.run.get("items")
    if "go" in log.run:  # its loops are chosen as it goes: the summary says which ran
        if not (log.summary and isinstance(log.summary.get("items"), list)):
            raise LearnError(f"{shown(log.name)} is a sw go log without its summary (cut off): "
                             "the parameter each loop ran with is in the summary")
        items = log.summary["items"]
    return [i if isinstance(i, dict) else {} for i in (items or [])]


def loops(log: Log) -> list[Loop]:
    """Every whole loop of a run's log. `LearnError` for a log that cannot say what a loop
    moved: a teaching session, a recording, or a run without the chair's pose."""
    name = shown(log.name)
    if log.teaching or log.recording:
        raise LearnError(f"{name} is a {'teaching session' if log.teaching else 'recording'}"
                         ": a model learns from runs (sw run, sw sweep, sw go)")
    if not log.pose_known:
        raise LearnError(f"{name} has no chair pose (a run on hardware without an `odometry:` "
                         "source): it cannot say how far a loop moved")
    items = _items(log)
    out: list[Loop] = []
    before = None  # the tick before the current loop's first one
    current = None  # (item, loop) of the loop under way
    for tick in log.ticks:
        if tick["fault"] is not None:
            current = None
            before = None
            continue
        key = (tick["item"], tick["loop"])
        if tick["state"] == "p_init":
            before, current = tick, None
            continue
        if current != key:
            current, first = key, before
        exit_ = tick.get("exit")
        if exit_ is not None and exit_["to"] == "loop" and first is not None:
            start, end = _pose(first), _pose(tick)
            if start is not None and end is not None:
                item = items[tick["item"]] if tick["item"] < len(items) else {}
                out.append(Loop(tick["motion"], _params(item), relative(start, end),
                                tick["time"] - first["time"], name))
            before, current = tick, None
    return out


def _params(item: dict) -> dict[str, tuple[float, str]]:
    params = item.get("params")
    if not isinstance(params, dict):
        return {}
    out = {}
    for key, value in params.items():
        if (isinstance(value, list) and len(value) == 2 and isinstance(value[1], str)
                and isinstance(value[0], (int, float)) and math.isfinite(value[0])):
            out[str(key)] = (float(value[0]), value[1])
    return out


def model(logs: list[Log], out: Path, degree: int = 2) -> ModelFile:
    """The model of every motion the logs ran whole loops of; its `file`s and `thresholds`
    relative to `out`'s folder, where the model is written."""
    if not logs:
        raise LearnError("no logs given")
    backends = {str(log.run.get("backend")) for log in logs}
    robots = {str(log.run.get("robot")) for log in logs}
    if len(backends) > 1 or len(robots) > 1:
        raise LearnError("the logs come from different robots or backends ("
                         + ", ".join(sorted(backends | robots)) + "): a model is of one")
    profiles = {log.run.get("thresholds") for log in logs}
    if len(profiles) > 1:
        raise LearnError("the logs ran with different thresholds ("
                         + ", ".join(sorted(str(p) for p in profiles)) + "): a model is of one "
                         "set of taught thresholds")
    gathered: dict[str, list[Loop]] = {}
    files: dict[str, str] = {}
    for log in logs:
        found = loops(log)
        if not found:
            raise LearnError(f"{shown(log.name)} has no whole loop (a fault, or a stop, before "
                             "the first loop ended)")
        for loop in found:
            gathered.setdefault(loop.motion, []).append(loop)
            files.setdefault(loop.motion, _motion_file(log, loop.motion))
    for name, file in files.items():
        if not Path(file).is_file():
            raise LearnError(f"the file of `{shown(name)}` the logs name, {shown(file)}, is not "
                             "there (a relative name is read from the folder sw model runs in)")
    folder = out.parent
    motions = {name: _motion(name, found, _relative(files[name], folder), degree)
               for name, found in sorted(gathered.items())}
    profile = next(iter(profiles))
    return ModelFile(format=FORMAT, backend=next(iter(backends)), robot=next(iter(robots)),
                     thresholds=None if profile is None else _relative(profile, folder),
                     motions=motions)


def _motion_file(log: Log, motion: str) -> str:
    """The file that defines `motion`: the header's `files` (`sw go`), else its `file`."""
    files = log.run.get("files")
    if isinstance(files, dict) and isinstance(files.get(motion), str):
        return files[motion]
    file = log.run.get("file")
    if not isinstance(file, str):
        raise LearnError(f"{shown(log.name)} does not name the file of `{shown(motion)}`")
    return file


def _relative(path: str, folder: Path) -> str:
    import os

    return Path(os.path.relpath(Path(path).resolve(), folder.resolve())).as_posix()


def _motion(name: str, found: list[Loop], file: str, degree: int) -> MotionModel:
    """One motion's samples: its loops grouped by the value of the parameter that varies."""
    names = sorted({p for loop in found for p in loop.params})
    varying = [p for p in names if len({loop.params.get(p) for loop in found}) > 1]
    if len(varying) > 1:
        raise LearnError(f"`{shown(name)}` ran with more than one parameter varying "
                         f"({', '.join(varying)}): a model follows one per motion")
    param = (varying or names or [None])[0]
    groups: dict[float | None, list[Loop]] = {}
    unit = None
    for loop in found:
        value = loop.params.get(param) if param else None
        if param and value is None:
            raise LearnError(f"{loop.log}: `{shown(name)}` ran without `{param}`, which other "
                             "logs give it")
        if value is not None:
            unit = value[1] if unit is None else unit
            if value[1] != unit:
                raise LearnError(f"{loop.log}: `{param}` of `{shown(name)}` in {value[1]}, "
                                 f"elsewhere in {unit}")
        groups.setdefault(None if value is None else value[0], []).append(loop)
    samples = [_sample(value, group) for value, group in sorted(
        groups.items(), key=lambda kv: -math.inf if kv[0] is None else kv[0])]
    if param is None:
        return MotionModel(file=file, samples=samples)
    values = [s.value for s in samples]
    effect: Fit | None = fit(samples, degree)
    return MotionModel(file=file, param=Param(name=param, unit=unit, lower=min(values),
                                              upper=max(values)),
                       samples=samples, fit=effect)


def _sample(value: float | None, group: list[Loop]) -> Sample:
    moved = np.array([loop.moved for loop in group], dtype=float)
    durations = np.array([loop.duration_s for loop in group], dtype=float)
    cov = np.cov(moved, rowvar=False, ddof=1) if len(group) > 1 else np.zeros((3, 3))
    return Sample(value=value, loops=len(group),
                  mean=tuple(round(float(v), 6) for v in moved.mean(axis=0)),
                  cov=tuple(tuple(_tiny(float(v)) for v in row) for row in cov),
                  duration_s=round(float(durations.mean()), 3),
                  duration_std_s=round(float(durations.std(ddof=1)) if len(group) > 1
                                       else 0.0, 3))


def _tiny(v: float) -> float:
    """A covariance entry, to a precision that keeps a sub-millimetre variance."""
    return 0.0 if abs(v) < 1e-12 else float(f"{v:.6g}")
