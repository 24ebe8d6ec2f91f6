"""A recording as arrays: what `sw extract` reads of a telemetry log.

Only what an operator's demonstration leaves is read — the commanded joints, every sensor,
the time and the marks of repetition boundaries — never the states a run logged: a log of
`sw run` is read as if an operator had made those moves. The balancer's joint is left out
of the operator's joints when the header says the balancer was on (it moved by itself).

The noise of each reading is measured, not assumed: over the ticks in which nothing was
commanded to move, the posture is the same, so two readings in a row differ by noise
alone; the standard deviation of those differences over sqrt(2) is the noise. Readings at
the bottom of a sensor's range are left out (a clamped reading has no noise to see).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import robot as robots
from ..logs import Log, LogError, shown
from ..robot import RobotDescription


class RecordingError(LogError):
    """A log that cannot be extracted from: `FILE: why` (exit status 1)."""


@dataclass
class Recording:
    name: str
    robot_name: str
    robot: RobotDescription
    rate: float  # Hz
    balance: bool
    backend: str
    times: np.ndarray  # (T,)
    ticks: np.ndarray  # (T,) tick numbers as logged
    joint_names: tuple[str, ...]  # the operator's joints, robot order
    cmd: np.ndarray  # (T, J) commanded angles
    all_joints: dict[str, np.ndarray]  # every joint's command, the balancer's too
    readings: dict[str, np.ndarray]  # sensors and derived sensors, NaN where missing
    marks: np.ndarray  # (T,) bool: a repetition starts at this tick
    gains: tuple[float, float] | None = None  # the balancer's (p, i), if the header says


def describe(name: str, base: Path | None = None) -> RobotDescription:
    """The robot a header names: a built-in name or a description file (relative to the
    working directory, else to the log's folder)."""
    if name in robots.BUILTIN:
        return robots.builtin(name)
    for path in (Path(name), (base or Path(".")) / name):
        if path.is_file():
            try:
                return robots.load(path)
            except (robots.RobotError, OSError) as err:
                raise RecordingError(f"robot {shown(name)}: {getattr(err, 'message', err)}") \
                    from None
    raise RecordingError(f"the log's robot {shown(name)} is neither built in "
                         f"({', '.join(robots.BUILTIN)}) nor a description file found")


def from_log(log: Log) -> Recording:
    where = shown(log.name)
    if not log.ticks:
        raise RecordingError(f"{where}: the log has no ticks: nothing was demonstrated")
    robot_name = log.run.get("robot")
    if not isinstance(robot_name, str):
        raise RecordingError(f"{where}: the header names no robot")
    robot = describe(robot_name, Path(log.name).parent)
    balance = log.run.get("balance") is True
    rates = log.run.get("rates_hz") or [5.0]
    if len(set(rates)) > 1:
        raise RecordingError(f"{where}: the log runs at several rates ({rates}); extract "
                             "from recordings of one rate each")
    skip = robot.buttock.joint if balance and robot.buttock else None
    names = tuple(j for j in robot.joints if j != skip)
    T = len(log.ticks)
    all_joints = {}
    for j in robot.joints:
        column = np.empty(T)
        for k, tick in enumerate(log.ticks):
            value = tick["joints"].get(j)
            if value is None:
                raise RecordingError(f"{where}: tick {tick.get('tick', k)} has no command for "
                                     f"joint {shown(j)} of {shown(robot.name)} (a log of "
                                     "another robot?)")
            column[k] = value
        all_joints[j] = column
    readings = {}
    for s in robot.sensors:
        readings[s] = np.array([_num(t["sensors"].get(s)) for t in log.ticks])
    for d, derived in robot.derived.items():
        readings[d] = np.sum([readings[p] for p in derived.sum], axis=0)
    return Recording(
        name=log.name, robot_name=robot_name, robot=robot, rate=float(rates[0]),
        balance=balance, backend=str(log.run.get("backend", "?")),
        times=np.array([t["time"] for t in log.ticks], dtype=float),
        ticks=np.array([t.get("tick", k) for k, t in enumerate(log.ticks)]),
        joint_names=names, cmd=np.stack([all_joints[j] for j in names], axis=1),
        all_joints=all_joints, readings=readings,
        marks=np.array([t.get("mark") is True for t in log.ticks]),
        gains=_gains(log.run.get("balancer")) if balance else None)


def _gains(balancer) -> tuple[float, float] | None:
    """A header's balancer gains (`sw record` writes `{kind, p, i}`), if it has them."""
    if not isinstance(balancer, dict):
        return None
    p, i = balancer.get("p"), balancer.get("i")
    ok = all(isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
             and v >= 0 for v in (p, i))
    return (float(p), float(i)) if ok else None


def _num(value) -> float:
    return float("nan") if value is None else float(value)


def lower_bound(robot: RobotDescription, reading: str) -> float:
    if reading in robot.sensors:
        return robot.sensors[reading].range[0]
    return sum(robot.sensors[p].range[0] for p in robot.derived[reading].sum)


def unit(robot: RobotDescription, reading: str) -> str:
    if reading in robot.sensors:
        return robot.sensors[reading].unit
    if reading in robot.derived:
        return robot.derived[reading].unit
    return robot.angle_unit


def _still_pairs(rec: Recording, name: str) -> np.ndarray:
    """Differences of two readings in a row of one posture (the tick between them still)."""
    from .segment import moving

    _, moved = moving(rec.cmd)
    still = np.flatnonzero(~moved[1:-1]) + 1 if len(moved) > 2 else np.array([], dtype=int)
    values = rec.readings[name]
    a, b = values[still], values[still + 1]
    floor = lower_bound(rec.robot, name)
    ok = np.isfinite(a) & np.isfinite(b) & (a > floor) & (b > floor)
    return (b - a)[ok]


def pooled_noise(recordings: list[Recording]) -> dict[str, tuple[float | None, int]]:
    """Each reading's noise over every recording: (sigma, pairs it came from). The sensors
    of one source (the loadcells, the FSRs) share one board and one noise, measured over
    all their pairs; a derived sensor's is its parts' added in quadrature."""
    robot = recordings[0].robot
    by_source: dict[str, list[np.ndarray]] = {}
    for name, sensor in robot.sensors.items():
        for rec in recordings:
            by_source.setdefault(sensor.source, []).append(_still_pairs(rec, name))
    sigma = {}
    for source, parts in by_source.items():
        d = np.concatenate(parts)
        sigma[source] = (float(np.std(d) / np.sqrt(2)) if len(d) >= 2 else None, len(d))
    out = {name: sigma[s.source] for name, s in robot.sensors.items()}
    for name, derived in robot.derived.items():
        parts = [out[p] for p in derived.sum]
        known = all(v is not None for v, _ in parts)
        out[name] = (float(np.sqrt(sum(v * v for v, _ in parts))) if known else None,
                     sum(n for _, n in parts))
    return out
