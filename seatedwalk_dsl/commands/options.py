"""What several commands share: the motion files named, the program they hold, argument types."""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

from .. import units
from ..loader import Loader
from ..paths import input_path
from ..render import printable
from ..usage import UsageError


def motion_files(paths: list[str]) -> list[Path]:
    """Files as given, and the `*.sw` files under directories, sorted."""
    files: list[Path] = []
    for text in paths:
        path = Path(text)
        if path.is_dir():
            found = sorted(p for p in path.rglob("*.sw") if p.is_file())
            if not found:
                print(printable(f"sw: warning: no .sw files under {text}"), file=sys.stderr)
            files.extend(found)
        elif path.exists():
            files.append(path)
        else:
            raise UsageError(f"no such file or directory: {text}")
    return files


def add_panel_server(parser) -> None:
    """--host, --port, --token: where the web panel listens and the token it asks for."""
    parser.add_argument("--host", default="127.0.0.1", help="web panel address (default 127.0.0.1)")
    parser.add_argument("--port", type=port, default=0, help="web panel port (default: a free one)")
    parser.add_argument("--token", type=token,
                        help="web panel access token (default: a random one per session; "
                        "always required, printed in the address)")


def add_param(parser, sequences: bool = True) -> None:
    """`--param NAME=QUANTITY`, for the commands that run a motion (`sequences`: and run
    sequences, whose own arguments win)."""
    parser.add_argument("--param", action="append", default=[], metavar="NAME=QUANTITY",
                        help="a motion parameter's value instead of its default, e.g. "
                        "--param knee=55deg (repeatable; every motion with a parameter of "
                        "that name takes it" + ("; a sequence's own arguments win)"
                                                if sequences else ")"))


def params_of(texts: list[str]) -> dict[str, tuple[float, str]]:
    """`--param NAME=QUANTITY`s as name -> (value, unit)."""
    found: dict[str, tuple[float, str]] = {}
    for text in texts:
        name, sep, quantity = text.partition("=")
        name = name.strip()
        if not sep or not name:
            raise UsageError(f"--param {text}: write NAME=QUANTITY, e.g. knee=55deg")
        try:
            value, unit = units.parse_quantity(quantity.strip())
        except ValueError as err:
            raise UsageError(f"--param {text}: {err}") from None
        if not math.isfinite(value):
            raise UsageError(f"--param {text}: not a finite quantity")
        if name in found:
            raise UsageError(f"--param {name} is given twice")
        found[name] = (value, unit)
    return found


def load_program(file: str, thresholds: str | None, with_thresholds: bool = True,
                 rate_hz: float | None = None, params: list[str] | None = None):
    """Check `file` as `sw compile` and `sw run` do: (loader, program or None, diagnostics).

    `rate_hz` (`--rate`) is every motion's rate instead of its own, checked as a `rate`
    line is (SW204, SW303) and compiled in: durations stay durations. `params`
    (`--param NAME=QUANTITY`) set the parameters of that name of every motion; one that
    no motion of the file declares is a usage error.
    """
    path = input_path("the motion file", file)
    given = params_of(params or [])
    loader = Loader(rate_hz=rate_hz, params=given)
    try:
        program, diagnostics = loader.program(path, Path(thresholds) if thresholds else None,
                                                with_thresholds=with_thresholds)
    except OSError as err:
        raise UsageError(f"cannot read {path}: {err.strerror or err}") from None
    declared = {p.name for u in loader.units.values() for m in u.lowered.values()
                for p in m.params}
    for name in given:
        if name not in declared:
            raise UsageError(f"--param {name}: no motion of {file} has a parameter `{name}`"
                             + (f" (parameters: {', '.join(sorted(declared))})" if declared
                                else ""))
    return loader, program, diagnostics


def motions_by_name(program) -> dict:
    """The program's motions as written, by name: not the copies a sequence lowers with its
    arguments (`NAME(P = Q)`), which only that sequence runs."""
    return {key: m for key, m in program.motions.items() if key == m.name}


def default_target(program, file: str) -> str:
    """The file's only, or last, motion or sequence (of the file itself, not its `use`s)."""
    own = [(m.span[0], name) for name, m in motions_by_name(program).items() if m.file == file]
    own += [(s.span[0], name) for name, s in program.sequences.items() if s.file == file]
    if not own:
        raise UsageError(f"{file} defines no motion or sequence to run")
    return max(own)[1]


def robot_description(name: str):
    """`--robot-description NAME|FILE`: a built-in description or a user's file."""
    from ..robot import RobotError, builtin, load

    try:
        return builtin(name) if not name.endswith((".yaml", ".yml")) else load(Path(name))
    except (RobotError, OSError) as err:
        raise UsageError(f"robot description {name}: {err}") from None


def integer(text: str, low: int, high: int) -> int:
    if not re.fullmatch(r"[+-]?[0-9]{1,20}", text.strip()):
        raise argparse.ArgumentTypeError(f"not a whole number from {low} to {high}: {text!r}")
    value = int(text)
    if value < low:
        raise argparse.ArgumentTypeError(f"must be at least {low}, not {value}")
    if value > high:
        raise argparse.ArgumentTypeError(f"must be at most {high}, not {value}")
    return value


def positive_int(text: str) -> int:
    return integer(text, 1, 10**9)


def seed(text: str) -> int:
    return integer(text, 0, 2**63 - 1)


def port(text: str) -> int:
    return integer(text, 0, 65535)


def seconds(text: str) -> float:
    """A duration in seconds: a finite number above 0, at most a day."""
    return _positive(text, "s", "seconds", 86_400)


def control_rate(text: str) -> float:
    """`--rate`: a control rate in Hz, within the bounds of a `rate` line."""
    from ..units import rate_problem

    value = rate(text)
    problem = rate_problem(value)
    if problem:
        raise argparse.ArgumentTypeError(f"{text} Hz {problem}")
    return value


def token(text: str) -> str:
    """A web panel token: 1 to 256 printable ASCII characters, no spaces."""
    if not re.fullmatch(r"[!-~]{1,256}", text):
        raise argparse.ArgumentTypeError("a token is 1 to 256 printable ASCII characters, "
                                         "without spaces")
    return text


def rate(text: str) -> float:
    """A rate in Hz: a finite number above 0 and at most 10 kHz."""
    return _positive(text, "Hz", "Hz", 10_000)


def _positive(text: str, suffix: str, unit: str, high: float) -> float:
    """A finite number above 0 and at most `high`, maybe written with its `suffix`."""
    try:
        value = float(text.removesuffix(suffix).strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of {unit}: {text!r}") from None
    if not 0 < value <= high:  # also false for NaN
        raise argparse.ArgumentTypeError(f"must be above 0 and at most {high:g} {suffix}, "
                                         f"not {text}")
    return value
