"""Checks on a motion's entry in a thresholds file: where it was taught, which states it
has values for."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .. import ir
from ..diagnostic import Diagnostic, make

if TYPE_CHECKING:  # for annotations only: `thresholds` imports this package
    from ..thresholds import Loaded, MotionThresholds


def check_thresholds_entry(motion: ir.Motion, entry: MotionThresholds, loaded: Loaded,
                           base: tuple, filename: str, declared: set[str] | None,
                           out: list[Diagnostic]) -> None:
    """A motion's entry in a thresholds file (`base`: its path in the YAML document): where
    it was taught (SW706, SW704), and values for states the motion does not have (SW703)
    or does not teach (SW707). `declared` names every state of the source."""
    if entry.robot is not None and entry.robot != motion.robot and \
            Path(entry.robot).name != Path(motion.robot).name:
        out.append(make("SW706", f"thresholds were taught on robot `{entry.robot}`, the motion "
                        f"runs on `{motion.robot}`", filename,
                        loaded.span(*base, "robot", value=True)))
    if entry.source_sha256 is not None and entry.source_sha256 != motion.source_sha256:
        out.append(make("SW704", f"thresholds were taught from another version of "
                        f"`{motion.file}` (sha256 differs)", filename,
                        loaded.span(*base, "source_sha256", value=True),
                        "re-teach the states you changed, or update `source_sha256` if the "
                        "change does not affect them"))
    by_name = {s.name: s for s in motion.states}
    for name in entry.thresholds:
        if name not in by_name and declared is not None and name in declared:
            continue  # the state has errors of its own
        if name not in by_name:
            out.append(make("SW703", f"motion `{motion.name}` has no state `{name}`", filename,
                            loaded.span(*base, "thresholds", name), "remove the entry"))
        elif by_name[name].primary.threshold.kind == "fixed":
            out.append(make("SW707", f"state `{name}` has a fixed threshold; this value is "
                            "ignored", filename, loaded.span(*base, "thresholds", name)))
