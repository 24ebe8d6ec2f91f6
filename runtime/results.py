"""What a run returns: its transitions, its loops (with the chair's displacement) and its
faults, as data that tests assert on and commands print."""

from __future__ import annotations

from dataclasses import dataclass, field

from .protocols import Pose


@dataclass(slots=True)
class Transition:
    motion: str
    loop: int
    state: str
    tick: int
    time: float
    s: float
    u: float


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
