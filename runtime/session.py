"""One path from a checked program to a moving robot.

Every command that moves one (`sw run`, `sw teach`, `sw experiments`), the benchmarks and
the tests go through a `Session`: the clock and the backend chosen, the plan made, the
engine built and its listeners attached, the first Ctrl-C, SIGTERM or SIGHUP turned into
an e-stop, and everything opened closed again on every path, last opened first closed:

    with Session(robot, "mock", balance=True) as session:
        plan = session.plan(program, "carry_bag")
        session.attach(log)
        result = session.run(plan)
        log.close(summary)       # still in the session: a late signal cannot cut it short

A problem found before anything moved is a `SessionError` (for a command, a usage error).
"""

from __future__ import annotations

import signal
import threading
from pathlib import Path

from .backends import BackendUnavailable, make_backend
from .clock import MonotonicClock, SimulatedClock
from .engine import Engine, EStop
from .results import RunResult
from .program import Plan, ProgramError, plan as make_plan


class SessionError(Exception):
    """The session cannot start as asked; nothing has moved."""


class Session:
    """A robot (`backend`: "mock", "sim", "hardware", or a backend object of one's own) on
    a clock (the wall clock if `realtime`, else a simulated one), driven by one engine."""

    def __init__(self, robot, backend="mock", *, realtime: bool = False, clock=None,
                 seed: int | None = None, mock_params: Path | None = None,
                 config: Path | None = None, sim_params: dict | None = None,
                 balance: bool = True, keep_lateness: bool = False, network=None):
        self.robot = robot
        self.network = network  # a `network.Network` the session closes last, or None
        self._backend_asked = backend
        self._backend_options = dict(seed=seed, mock_params=mock_params, config=config,
                                     sim_params=sim_params, network=network)
        self.clock = clock or (MonotonicClock() if realtime else SimulatedClock())
        self._engine_options = dict(balance=balance, keep_lateness=keep_lateness)
        self._on_exit: list = []
        self._signals = _Signals()
        self.backend = self.engine = None

    # -- the session's life -------------------------------------------------------------

    def __enter__(self) -> "Session":
        if self.network is not None:
            self.on_exit(self.network.close)  # after everything that uses it
        if isinstance(self._backend_asked, str):
            try:
                self.backend = make_backend(self._backend_asked, self.robot, self.clock,
                                            **self._backend_options)
            except BackendUnavailable as err:
                self.__exit__(None, None, None)
                raise SessionError(str(err)) from None
        else:
            self.backend = self._backend_asked
        self.on_exit(self.backend.close)
        self.engine = Engine(self.robot, self.backend, self.clock, **self._engine_options)
        return self

    def __exit__(self, *exc) -> None:
        problems = []
        while self._on_exit:
            close = self._on_exit.pop()
            try:
                close()
            except Exception as err:  # close the rest all the same
                problems.append(err)
        self._signals.restore()
        if problems and exc[0] is None:
            raise problems[0]

    def on_exit(self, close) -> None:
        """Call `close()` when the session ends, before what was opened earlier."""
        self._on_exit.append(close)

    def watch(self, check) -> None:
        """`check()` with every snapshot the engine reads: a fault it returns (a remote
        operator gone) is the snapshot's, a safe stop; an `EStop` it raises (a remote
        e-stop) is an e-stop. Before the first run."""
        from .protocols import Sensors

        sensors = self.backend.sensors
        read = sensors.read

        def watched():
            snap = read()
            fault = check()
            if fault is not None and snap.fault is None:
                snap.fault = fault
            return snap

        self.backend.sensors = Sensors(sensors.names, watched)

    # -- what runs ----------------------------------------------------------------------

    def plan(self, program, target: str, loops: int | None = None,
             overrides: dict[str, float] | None = None) -> Plan:
        """The plan of a motion or sequence, bound to this backend's sensors."""
        try:
            return make_plan(program, target, self.backend.sensors.names, loops, overrides)
        except ProgramError as err:
            raise SessionError(str(err)) from None

    def attach(self, listener, close=None):
        """A listener for every tick's record; `close` called when the session ends."""
        self.engine.attach(listener)
        if close is not None:
            self.on_exit(close)
        return listener

    def run(self, plan: Plan, resume: bool = False) -> RunResult:
        """Run the plan (`resume`: on from the run before, `Engine.run`); the first signal
        is an e-stop, later ones are ignored."""
        return self.drive(self.engine.run, plan, resume)

    def note_signals(self) -> None:
        """From now on Ctrl-C, SIGTERM and SIGHUP are noted (`signalled`) while nothing
        runs, and an e-stop while a run does: for a command that plans between runs."""
        self._signals.install()
        self._signals.armed = False

    @property
    def signalled(self) -> str | None:
        """The first Ctrl-C, SIGTERM or SIGHUP since the session's first run, by name: one
        that came between runs (while nothing moved) is an e-stop all the same for a
        command that runs again (`sw go`)."""
        fired = self._signals.fired
        return signal.Signals(fired[0]).name if fired else None

    def drive(self, moves, *args):
        """Call `moves(*args)`, which moves the robot through this session's engine (a
        run, a teaching session), with the signals armed while it does."""
        self._signals.install()
        try:
            self._signals.raise_noted()  # one noted while nothing ran: nothing moves now
            return moves(*args)
        finally:
            self._signals.armed = False  # from now on a signal is noted, never raised


class _Signals:
    """Ctrl-C, SIGTERM and SIGHUP (the terminal closed) as an e-stop: only the first one,
    while armed, raises; later ones cannot cut short the safe stop it began, nor the
    closing of the log."""

    def __init__(self):
        self.fired: list[int] = []
        self.armed = False
        self.raised = False  # the e-stop has been raised: later signals are only noted
        self._previous: dict = {}

    def install(self) -> None:
        self.armed = True
        if self._previous or threading.current_thread() is not threading.main_thread():
            return  # handlers are the main thread's to set
        kinds = [signal.SIGINT, signal.SIGTERM] + ([signal.SIGHUP] if hasattr(signal, "SIGHUP")
                                                     else [])
        self._previous = {kind: signal.signal(kind, self._handle) for kind in kinds}

    def _handle(self, signum, frame) -> None:
        self.fired.append(signum)
        if self.armed and not self.raised:
            self._raise(signum)

    def raise_noted(self) -> None:
        """A signal noted while disarmed (between runs) and not raised yet, raised now."""
        if self.fired and not self.raised:
            self._raise(self.fired[0])

    def _raise(self, signum: int) -> None:
        self.raised = True
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise EStop(signal.Signals(signum).name)

    def restore(self) -> None:
        for kind, previous in self._previous.items():
            signal.signal(kind, previous)
        self._previous = {}
