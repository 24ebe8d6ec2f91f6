"""A plan as a `.sw` file: a `use` for each motion's file (relative to where the file is
written) and one `sequence` of the plan's loops, through the formatter, so that `sw fmt`
leaves it as it is and `sw run` runs it."""

from __future__ import annotations

import os
from pathlib import Path

from ..fmt import format_module
from ..source import Source
from ..syntax import parse
from .geometry import Pose2


def _quantity(value: float, unit: str) -> str:
    text = f"{value:.4f}".rstrip("0").rstrip(".")
    return f"{'0' if text in ('-0', '') else text} {unit}"


def items(steps) -> list[tuple[str, int]]:
    """The plan's loops as sequence items, a run of the same loop as one item `xN`."""
    out: list[tuple[str, int]] = []
    for step in steps:
        item = step.motion if step.param is None else \
            f"{step.motion}({step.param} = {_quantity(step.value, step.unit)})"
        if out and out[-1][0] == item:
            out[-1] = (item, out[-1][1] + 1)
        else:
            out.append((item, 1))
    return out


def sequence(plan, files: dict[str, Path], out: Path | None, name: str, start: Pose2,
             goal: Pose2, run_hint: str) -> str:
    """The text of a `.sw` file with the sequence `name` of `plan`'s loops; `files` are the
    motions' files, `out` where the text goes (None: printed, `use` paths from here)."""
    folder = (out.parent if out is not None else Path(".")).resolve()
    lines = [f"# Written by sw plan: from x {start.x:+.3f} m, y {start.y:+.3f} m, yaw "
             f"{start.yaw_deg:+.1f} deg to x {goal.x:+.3f} m, y {goal.y:+.3f} m, yaw "
             f"{goal.yaw_deg:+.1f} deg;",
             f"# {len(plan.steps)} loops, {plan.time_s:.0f} s predicted. Run it with: "
             f"{run_hint}"]
    used = dict.fromkeys(step.motion for step in plan.steps)
    for motion in used:
        lines.append(f'use "{Path(os.path.relpath(files[motion].resolve(), folder)).as_posix()}"')
    lines += ["", f"sequence {name}"]
    lines += [f"    {item} x{count}" for item, count in items(plan.steps)]
    lines.append("end")
    raw = "\n".join(lines) + "\n"
    module, errors = parse(Source(str(out or "plan.sw"), raw))
    if errors:  # the plan's own text: a bug, never the user's
        raise ValueError(f"the plan's .sw text does not parse: {errors[0].message}")
    return format_module(module, Source(str(out or "plan.sw"), raw))
