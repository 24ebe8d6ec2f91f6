"""The model file: what one loop of each motion does, per parameter value.

    # motions/models/mock.yaml
    format: 1
    backend: mock
    robot: musashi_olegs
    thresholds: null            # the profile folder the loops ran with (relative to this file)
    motions:
      move_forward:
        file: ../move_forward.sw  # relative to this file
        param: {name: shorten, unit: deg, lower: 0.0, upper: 30.0}   # null: no parameter
        samples:                # one per parameter value run
          - value: 0.0
            loops: 5
            mean: [0.2012, 0.0, 0.0]    # dx, dy (m), dyaw (deg), chair frame at loop start
            cov: [[1.0e-06, 0, 0], [0, 0, 0], [0, 0, 0]]   # of the same, in m and deg
            duration_s: 16.2
            duration_std_s: 0.4
        fit: {degree: 2, dx: [...], dy: [...], dyaw: [...], duration_s: [...],
              rms: [0.001, 0.0, 0.0, 0.2]}   # polynomials in the value, highest power first

`Action` is one loop of one motion at one value, as the planner composes them.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import (AfterValidator, BaseModel, ConfigDict, Field, ValidationError,
                      field_validator, model_validator)

FORMAT = 1
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(-[A-Za-z_][A-Za-z0-9_]*)*")  # the language's names


@dataclass(frozen=True, slots=True)
class Action:
    """One loop of `motion` with its parameter at `value` (None: a motion without one)."""

    motion: str
    param: str | None
    unit: str | None
    value: float | None
    mean: tuple[float, float, float]  # dx, dy (m), dyaw (deg), chair frame at the loop's start
    cov: tuple[tuple[float, float, float], ...]  # 3x3, of (dx, dy, dyaw)
    duration_s: float

    def label(self) -> str:
        """`move_forward(shorten = 9 deg)`, or the bare name at no parameter."""
        if self.param is None:
            return self.motion
        return f"{self.motion}({self.param} = {self.value:g} {self.unit})"


# -- the file ----------------------------------------------------------------------------

class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


def _finite(values):
    flat = np.asarray(values, dtype=float).ravel()
    if not np.all(np.isfinite(flat)):
        raise ValueError("must be finite numbers")
    return values


def _name(text: str) -> str:
    if not NAME.fullmatch(text):
        raise ValueError(f"`{text[:40]}` is not a name (letters, digits, _ and -)")
    return text


def _unit(text: str) -> str:
    from ..units import UNITS

    if text not in UNITS:
        raise ValueError(f"`{text[:40]}` is not a unit (one of {', '.join(UNITS)})")
    return text


class Param(_Model):
    name: Annotated[str, AfterValidator(_name)]
    unit: Annotated[str, AfterValidator(_unit)]
    lower: float
    upper: float

    @model_validator(mode="after")
    def _range(self) -> "Param":
        _finite([self.lower, self.upper])
        if self.lower > self.upper:
            raise ValueError(f"lower {self.lower:g} is above upper {self.upper:g}")
        return self


class Sample(_Model):
    value: float | None = None
    loops: int = Field(ge=1)
    mean: tuple[float, float, float]
    cov: tuple[tuple[float, float, float], tuple[float, float, float],
               tuple[float, float, float]]
    duration_s: float = Field(gt=0, le=3600)
    duration_std_s: float = Field(0.0, ge=0, le=3600)

    @field_validator("mean", "cov")
    @classmethod
    def _numbers(cls, v):
        return _finite(v)

    @field_validator("mean")
    @classmethod
    def _a_loop(cls, v):  # a loop of a seated walk: metres and a turn, not kilometres
        if abs(v[0]) > 10 or abs(v[1]) > 10 or abs(v[2]) > 360:
            raise ValueError("is not one loop's displacement (|dx|, |dy| at most 10 m, "
                             "|dyaw| at most 360 deg)")
        return v

    @field_validator("cov")
    @classmethod
    def _covariance(cls, v):
        c = np.asarray(v, dtype=float)
        if not np.allclose(c, c.T, atol=1e-9) or np.any(np.linalg.eigvalsh((c + c.T) / 2)
                                                        < -1e-9):
            raise ValueError("is not a covariance (symmetric, no negative variance)")
        return v


class Fit(_Model):
    degree: int = Field(ge=0, le=3)
    dx: list[float]
    dy: list[float]
    dyaw: list[float]
    duration_s: list[float]
    rms: tuple[float, float, float, float]

    @model_validator(mode="after")
    def _sizes(self) -> "Fit":
        for name in ("dx", "dy", "dyaw", "duration_s"):
            coefficients = getattr(self, name)
            _finite(coefficients)
            if len(coefficients) != self.degree + 1:
                raise ValueError(f"{name} has {len(coefficients)} coefficients, degree "
                                 f"{self.degree} needs {self.degree + 1}")
        return self


class MotionModel(_Model):
    file: str = Field(min_length=1)
    param: Param | None = None
    samples: list[Sample] = Field(min_length=1)
    fit: Fit | None = None

    @model_validator(mode="after")
    def _values(self) -> "MotionModel":
        values = [s.value for s in self.samples]
        if self.param is None:
            if any(v is not None for v in values) or len(values) != 1 or self.fit is not None:
                raise ValueError("a motion without a parameter has one sample, without a value "
                                 "and without a fit")
            return self
        if any(v is None or not math.isfinite(v) for v in values):
            raise ValueError(f"every sample needs a value of `{self.param.name}`")
        if len(set(values)) != len(values):
            raise ValueError("two samples have the same value")
        p = self.param
        outside = [v for v in values if not p.lower - 1e-9 <= v <= p.upper + 1e-9]
        if outside:
            raise ValueError(f"sample value {outside[0]:g} is outside {p.lower:g}..{p.upper:g}")
        return self


class ModelFile(_Model):
    format: Literal[1]
    backend: str = Field(min_length=1)
    robot: str = Field(min_length=1)
    thresholds: str | None = None
    motions: dict[Annotated[str, AfterValidator(_name)], MotionModel] = Field(min_length=1)


class ModelError(Exception):
    """A model file that cannot be used: `FILE: what`."""


# -- using it ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Model:
    """A model file, read and checked; `path` is where it was read from (its `file`s and
    `thresholds` are relative to its folder)."""

    data: ModelFile
    path: Path | None = None

    @property
    def folder(self) -> Path:
        return self.path.parent if self.path is not None else Path(".")

    def motion_file(self, motion: str) -> Path:
        return self.folder / self.data.motions[motion].file

    def thresholds(self) -> Path | None:
        t = self.data.thresholds
        return None if t is None else self.folder / t

    def actions(self) -> list[Action]:
        """Every motion at every value it was measured at: the planner's repertoire."""
        out = []
        for name, m in self.data.motions.items():
            for s in m.samples:
                out.append(_action(name, m.param, s.value, s.mean, s.cov, s.duration_s))
        return out

    def predict(self, motion: str, value: float | None = None) -> Action:
        """One loop of `motion` at `value`: the fit's mean and duration, the covariance of
        the measured values either side (linear between them). `ValueError` outside the
        range measured."""
        m = self.data.motions[motion]
        if m.param is None or value is None:
            s = m.samples[0] if m.param is None else _nearest(m, m.param.lower)
            return _action(motion, m.param, s.value, s.mean, s.cov, s.duration_s)
        p = m.param
        if not p.lower - 1e-9 <= value <= p.upper + 1e-9:
            raise ValueError(f"{motion}: {p.name} = {value:g} {p.unit} is outside the range "
                             f"measured, {p.lower:g}..{p.upper:g} {p.unit}")
        ordered = sorted(m.samples, key=lambda s: s.value)
        xs = [s.value for s in ordered]
        cov = [[float(np.interp(value, xs, [s.cov[i][j] for s in ordered])) for j in range(3)]
               for i in range(3)]
        if m.fit is None:
            mean = [float(np.interp(value, xs, [s.mean[i] for s in ordered])) for i in range(3)]
            duration = float(np.interp(value, xs, [s.duration_s for s in ordered]))
        else:
            f = m.fit
            mean = [float(np.polyval(f.dx, value)), float(np.polyval(f.dy, value)),
                    float(np.polyval(f.dyaw, value))]
            duration = max(float(np.polyval(f.duration_s, value)), 1e-3)
        return _action(motion, p, value, mean, cov, duration)


def _nearest(m: MotionModel, value: float) -> Sample:
    return min(m.samples, key=lambda s: abs(s.value - value))


def _action(motion, param, value, mean, cov, duration) -> Action:
    return Action(motion, param.name if param else None, param.unit if param else None,
                  value, tuple(float(v) for v in mean),
                  tuple(tuple(float(v) for v in row) for row in cov), float(duration))


def fit(samples: list[Sample], degree: int = 2) -> Fit | None:
    """The parameter's effect: least-squares polynomials (weighted by loops) of the mean
    displacement and the duration in the value; None with fewer than two values."""
    if len(samples) < 2:
        return None
    degree = min(degree, len(samples) - 1)
    xs = np.array([s.value for s in samples], dtype=float)
    w = np.sqrt(np.array([s.loops for s in samples], dtype=float))
    columns = {"dx": [s.mean[0] for s in samples], "dy": [s.mean[1] for s in samples],
               "dyaw": [s.mean[2] for s in samples],
               "duration_s": [s.duration_s for s in samples]}
    out, rms = {}, []
    for name, ys in columns.items():
        ys = np.array(ys, dtype=float)
        coefficients = np.polyfit(xs, ys, degree, w=w)
        out[name] = [round(float(c), 9) for c in coefficients]
        rms.append(round(float(np.sqrt(np.mean((np.polyval(coefficients, xs) - ys) ** 2))), 6))
    return Fit(degree=degree, rms=tuple(rms), **out)


# -- reading and writing -----------------------------------------------------------------

def load(path: Path) -> Model:
    """The model file at `path`, checked: `ModelError` naming the file (and the line, or
    the field), never its content."""
    from ..source import SourceError, YAMLProblem, load_yaml, read_bytes

    try:
        data, _ = load_yaml(read_bytes(path).decode("utf-8"))
    except OSError as err:
        raise ModelError(f"model {path}: {err.strerror or err}") from None
    except UnicodeDecodeError:
        raise ModelError(f"model {path}: not a UTF-8 text file") from None
    except (SourceError, YAMLProblem) as err:
        raise ModelError(f"model {path}: {getattr(err, 'message', err)}") from None
    try:
        return Model(ModelFile.model_validate(data), Path(path))
    except ValidationError as err:
        first = err.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "(top level)"
        raise ModelError(f"model {path}: `{where}`: {first['msg']}") from None
