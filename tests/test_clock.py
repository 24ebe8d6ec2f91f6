"""Clocks and the fixed-rate scheduler: late ticks are counted, never caught up in a burst."""

from __future__ import annotations

import time

from seatedwalk_dsl.runtime.clock import MonotonicClock, Scheduler, SimulatedClock


def test_simulated_clock_moves_only_when_waiting():
    clock = SimulatedClock()
    scheduler = Scheduler(clock, 5.0)
    starts = [scheduler.wait() for _ in range(4)]
    assert [round(t, 9) for t in starts] == [0.0, 0.2, 0.4, 0.6]
    assert scheduler.late == 0


class SlowOnce(SimulatedClock):
    """A tick that takes 0.5 s (2.5 periods at 5 Hz), as a stalled driver would."""

    def __init__(self):
        super().__init__()
        self.waits = 0

    def sleep_until(self, deadline):
        super().sleep_until(deadline)
        self.waits += 1
        if self.waits == 3:
            self._now += 0.5


def test_late_tick_is_counted_and_not_caught_up():
    clock = SlowOnce()
    scheduler = Scheduler(clock, 5.0, keep_lateness=True)
    starts = [round(scheduler.wait(), 3) for _ in range(6)]
    # tick 3 starts 0.5 s late; the deadlines it overran are dropped and the next tick
    # is a whole period later, not run back to back to catch up
    assert starts == [0.0, 0.2, 0.9, 1.1, 1.3, 1.5]
    assert scheduler.late == 1
    assert [round(x, 3) for x in scheduler.lateness] == [0.0, 0.0, 0.5, 0.0, 0.0, 0.0]


def test_monotonic_clock_keeps_the_rate():
    clock = MonotonicClock()
    scheduler = Scheduler(clock, 100.0)
    start = time.monotonic()
    for _ in range(21):
        scheduler.wait()
    assert 0.18 <= time.monotonic() - start < 1.0  # 20 periods of 10 ms, on a shared machine
