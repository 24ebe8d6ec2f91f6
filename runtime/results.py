"""What a run returns: its transitions, its loops (with the chair's displacement) and its
faults, as data that tests assert on and commands print; and the fault that stops one."""

from __future__ import annotations

from dataclasses import dataclass, field

from .protocols import Pose


class SafeStop(Exception):
    """A fault found by a step: the run stops safely, holding its posture (`reason` says
    why). Raised by the engine's steps and by what composes them (teaching)."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclass(slots=True)
class Transition:
    """An exit taken: in `state` (of `loop`), on `tick`, with the state's `s` (NaN in a
    state that compares nothing) and `u`."""

    motion: str
    loop: int
    state: str
    tick: int
    time: float
    s: float
    u: float
    by: str = "until"  # "until", "on", "within", "at limit", "arrive"
    index: int | None = 0  # the exit's place among the state's `until` or the `on` exits
    to: str = ""  # the state it led to, or "loop" (the loop's end), "stop", "fail"
    dwell: int | None = 1  # readings in a row the condition held (until, on)

    def exit(self) -> dict:
        """The telemetry record's `exit` of the tick that took it."""
        return {"by": self.by, "index": self.index, "to": self.to, "dwell": self.dwell}


@dataclass(slots=True)
class LoopResult:
    motion: str
    loop: int  # 1-based, per motion item
    dx: float | None  # None without a chair pose (no odometry)
    dy: float | None
    dyaw_deg: float | None
    ticks: int


@dataclass
class RunResult:
    plan: str
    ticks: int = 0
    duration_s: float = 0.0
    faults: list[str] = field(default_factory=list)
    per_loop: list[LoopResult] = field(default_factory=list)
    transitions: list[Transition] = field(default_factory=list)
    final_pose: Pose | None = None
    late_ticks: int = 0
    lateness: list[float] | None = None  # seconds past each tick's deadline, if kept
    interrupted: bool = False

    @property
    def loops(self) -> int:
        return len(self.per_loop)
