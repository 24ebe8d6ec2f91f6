"""Checks on a motion's entry in a thresholds file: where it was taught, which states it
has values for."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from .. import ir
from ..diagnostic import Diagnostic, did_you_mean, make

if TYPE_CHECKING:  # for annotations only: `thresholds` imports this package
    from ..thresholds import Loaded, MotionThresholds


def check_thresholds_entry(motion: ir.Motion, entry: MotionThresholds, loaded: Loaded,
                           base: tuple, filename: str, declared: set[str] | None,
                           out: list[Diagnostic]) -> None:
    """A motion's entry in a thresholds file (`base`: its path in the YAML document): where
    it was taught (SW706, SW704), keys that are not keys (SW705), and values for states
    the motion does not have or taught values a state does not have (SW703) or a state
    that teaches nothing (SW707). `declared` names every state of the source."""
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
    for key in entry.thresholds:
        span = loaded.span(*base, "thresholds", key)
        problem = key_problem(key)
        if problem is not None:
            out.append(make("SW705", problem, filename, span, _KEY_HELP))
            continue
        name = key.partition(".")[0]
        if name not in by_name and declared is not None and name in declared:
            continue  # the state has errors of its own
        if name not in by_name:
            out.append(_no_state(motion, key, filename, span))
        elif key not in by_name[name].taught():
            out.append(_not_taught(by_name[name], key, filename, span))


_KEY_HELP = ("a key under `thresholds:` is a state's name (its `C`) or `STATE.C_name` (a "
             "named taught value, `C_load`)")


def key_problem(key: str) -> str | None:
    """Why `key` cannot be a key under `thresholds:`, or None."""
    name, dot, taught = key.partition(".")
    if not name:
        return f"`{key}` names no state"
    if not dot:
        return None
    if taught == "C":
        return f"`{key}`: a state's own `C` is keyed by the state's name, `{name}`"
    if not taught:
        return f"`{key}` names no taught value after the `.`"
    if taught == "C_":
        return f"`{key}`: `C_` needs a name (`C_load`)"
    if not ir.TAUGHT_NAME.fullmatch(taught):
        return f"`{key}`: `{taught}` is not a taught value's name (`C` or `C_name`)"
    return None


def _no_state(motion: ir.Motion, key: str, filename: str, span) -> Diagnostic:
    """SW703: a key for a state the motion does not have, with the closest state's key."""
    name, dot, taught = key.partition(".")
    state = did_you_mean(name, [s.name for s in motion.states])
    if state is not None and dot:
        close = state.split("`")[1]
        state = f"did you mean `{close}.{taught}`?"
    where = f" (key `{key}`)" if dot else ""
    return make("SW703", f"motion `{motion.name}` has no state `{name}`{where}", filename, span,
                state or "remove the entry")


def _not_taught(state: ir.State, key: str, filename: str, span) -> Diagnostic:
    """A key of a state that teaches nothing by that name: SW707 if it teaches nothing at
    all (its thresholds are fixed), else SW703 with the closest of its keys."""
    keys = list(state.taught())
    if not keys:
        if key == state.name:
            return make("SW707", f"state `{state.name}` has a fixed threshold; this value is "
                        "ignored", filename, span)
        return make("SW707", f"state `{state.name}` has fixed thresholds only; `{key}` is "
                    "ignored", filename, span)
    what = "`C`" if key == state.name else f"taught value `{key.partition('.')[2]}`"
    return make("SW703", f"state `{state.name}` has no {what}", filename, span,
                did_you_mean(key, keys) or f"its taught values are keyed "
                f"{', '.join(f'`{k}`' for k in keys)}")
