"""Data files of the runtime read as data: model parameters (`mock.yaml`, `sim.yaml`),
the hardware config, teaching scripts.

`read_yaml` reads a regular file only, within the source size limit, without YAML
aliases; its errors (`DataFileError`) name the file and the line, never its content.
A user's parameters file must have the shape of the shipped one (the same keys, a
finite number wherever the shipped file has a number), so that a wrong file is refused
before anything moves rather than found out mid-run.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from seatedwalk_dsl.source import SourceError, YAMLProblem, load_yaml, read_bytes


class DataFileError(ValueError):
    """A data file that cannot be used; the message names the file and says why."""


def read_yaml(path: Path | str, what: str = "file"):
    """The data of the YAML file `path` (see the module docstring)."""
    return read_yaml_nodes(path, what)[0]


def read_yaml_nodes(path: Path | str, what: str = "file"):
    """(data, root node) of the YAML file `path`, read as `read_yaml` reads it: the nodes
    carry the lines that a file's later checks name."""
    try:
        text = read_bytes(path).decode("utf-8")
        data, root = load_yaml(text)
    except OSError as err:
        raise DataFileError(f"{what} {path}: {err.strerror or err}") from None
    except UnicodeDecodeError:
        raise DataFileError(f"{what} {path}: not a UTF-8 text file") from None
    except SourceError as err:
        raise DataFileError(f"{what} {path}: {err.message}") from None
    except YAMLProblem as err:
        raise DataFileError(f"{what} {path}:{err.line}:{err.column}: {err.message}") from None
    return data, root


def validation_message(err) -> str:
    """The first problem of a pydantic ValidationError, without the input it was given."""
    first = err.errors()[0]
    where = ".".join(str(p) for p in first["loc"]) or "(top level)"
    return f"`{where}`: {first['msg']}"


def load_params(shipped: str, path: Path | None = None) -> dict:
    """The package's own `shipped` file beside this module, or the user's `path`,
    checked against the shipped file's shape."""
    own = read_yaml(Path(str(resources.files("seatedwalk_dsl.runtime.backends").joinpath(shipped))))
    if path is None:
        return own
    data = read_yaml(path, "parameters file")
    problem = _shape(own, data, "")
    if problem:
        raise DataFileError(f"parameters file {path}: {problem} (compare with the shipped "
                            f"{shipped})")
    return data


def _shape(own, data, where: str) -> str | None:
    """Why `data` does not have the shape of `own`, or None."""
    here = where or "the top level"
    if isinstance(own, dict):
        if not isinstance(data, dict):
            return f"{here} must be a mapping"
        missing = [k for k in own if k not in data]
        if missing:
            return f"`{where + '.' if where else ''}{missing[0]}` is missing"
        for key, value in own.items():
            problem = _shape(value, data[key], f"{where}.{key}" if where else str(key))
            if problem:
                return problem
        return None
    if isinstance(own, bool) or own is None:
        return None if data is None or isinstance(data, bool) == isinstance(own, bool) \
            else f"`{where}` must be true or false"
    if isinstance(own, (int, float)):
        if isinstance(data, bool) or not isinstance(data, (int, float)) \
                or not math.isfinite(data):
            return f"`{where}` must be a finite number"
        return None
    if isinstance(own, list):
        if not isinstance(data, list):
            return f"`{where}` must be a list"
        return next((p for i, item in enumerate(data) if own
                     for p in [_shape(own[0], item, f"{where}[{i}]")] if p), None)
    if isinstance(own, str) and not isinstance(data, str):
        return f"`{where}` must be text"
    return None
