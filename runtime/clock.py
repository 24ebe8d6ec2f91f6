"""Clocks the engine is given (sismic's way): simulated for tests and `--fast`, or the wall.

The scheduler asks a clock for the time and to wait until a deadline. A late
tick is counted, never caught up in a burst: the next deadline is always in the
future.
"""

from __future__ import annotations

import time


class SimulatedClock:
    """Time that moves only when the engine waits: runs as fast as the machine allows."""

    simulated = True

    def __init__(self, start: float = 0.0):
        self._now = start

    def now(self) -> float:
        return self._now

    def sleep_until(self, deadline: float) -> None:
        self._now = max(self._now, deadline)


class MonotonicClock:
    """The machine's monotonic clock (`time.monotonic`), seconds from the first reading."""

    simulated = False

    def __init__(self) -> None:
        self._origin = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self._origin

    def sleep_until(self, deadline: float) -> None:
        delay = deadline - self.now()
        if delay > 0:
            time.sleep(delay)


class Scheduler:
    """Fixed-rate ticks against a clock; late ticks are counted, never bunched."""

    def __init__(self, clock, rate_hz: float, keep_lateness: bool = False):
        self.clock = clock
        self.period = 1.0 / rate_hz
        self.next = clock.now()
        self.late = 0  # ticks that started a whole period or more after their deadline
        self.lateness: list[float] | None = [] if keep_lateness else None  # s past each deadline

    def wait(self) -> float:
        """Wait for the next tick; its start time."""
        self.clock.sleep_until(self.next)
        now = self.clock.now()
        behind = now - self.next
        if self.lateness is not None:
            self.lateness.append(behind)
        if behind > self.period:
            # A tick that overran whole periods: count it and start the grid again from
            # now, so that the next tick is a full period away (two steps never come
            # closer together than the rate allows, and nothing is caught up).
            self.late += 1
            self.next = now + self.period
        else:
            self.next += self.period
        return now

    def set_rate(self, rate_hz: float) -> None:
        self.period = 1.0 / rate_hz
