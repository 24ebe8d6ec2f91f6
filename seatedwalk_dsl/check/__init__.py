"""Checks, one module per thing checked: resolved motions (`motion`: limits, speeds,
directions, the balancer, where exits lead), sequences (`sequence`: items, repeat counts,
cycles, depth), a motion's entry in a thresholds file (`entry`: where it was taught, which
states it has values for).

Each check appends coded diagnostics and carries on. Name and unit errors were reported
while lowering; `thresholds.apply` reports what it finds filling in values (a value
missing, its unit, its range). The sequence checks take what `loader` resolved, since only
it knows every file: the names in a file's scope and the nesting of its sequences.
"""

from .entry import check_thresholds_entry
from .motion import check_flow, check_motion
from .sequence import MAX_REPEAT, MAX_SEQUENCE_DEPTH, check_nesting, check_sequence

__all__ = ["MAX_REPEAT", "MAX_SEQUENCE_DEPTH", "check_flow", "check_motion", "check_nesting",
           "check_sequence", "check_thresholds_entry"]
