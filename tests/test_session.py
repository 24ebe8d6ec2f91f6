"""The one path from a checked program to a robot: a session opens the backend, plans,
runs with listeners and signals, and closes everything on every path."""

from __future__ import annotations

import signal

import pytest

from helpers import MOTION, MOTIONS, check_files
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.runtime.backends.mock import MockRobot
from seatedwalk_dsl.runtime.session import Session, SessionError


def _program(path=MOTIONS / "move_forward.sw", **kw):
    program, _ = Loader().program(path, **kw)
    return program, program.robots["musashi_olegs"]


class Recording(MockRobot):
    """The mock, noting when it is closed."""

    closed = 0

    def close(self):
        Recording.closed += 1
        super().close()


def test_a_run_through_a_session_is_the_paper_s_loop_and_closes_the_backend():
    program, robot = _program()
    closed, heard = [], []
    with Session(robot, "mock") as session:
        session.attach(heard.append)
        session.on_exit(lambda: closed.append("mine"))
        result = session.run(session.plan(program, "move_forward", loops=2))
        assert result.loops == 2 and result.faults == [] and not result.interrupted
        assert 0.19 < result.per_loop[0].dx < 0.21
    assert closed == ["mine"] and [r["tick"] for r in heard] == list(range(result.ticks))


def test_everything_opened_is_closed_in_reverse_order_when_the_body_fails():
    program, robot = _program()
    order = []
    Recording.closed = 0
    with pytest.raises(RuntimeError, match="boom"):
        clock = _clock()
        with Session(robot, Recording(robot, clock), clock=clock) as session:
            session.on_exit(lambda: order.append("first"))
            session.on_exit(lambda: order.append("second"))
            raise RuntimeError("boom")
    assert order == ["second", "first"] and Recording.closed == 1


def _clock():
    from seatedwalk_dsl.runtime.clock import SimulatedClock
    return SimulatedClock()


def test_a_plan_that_cannot_run_is_a_session_error_and_the_backend_is_closed(tmp_path):
    program, found = check_files(tmp_path, {"m.sw": MOTION.replace("<= 51.3 deg", "<= C")},
                                 "m.sw")
    robot = next(iter(program.robots.values()))
    clock = _clock()
    Recording.closed = 0
    with pytest.raises(SessionError, match="extend"):
        with Session(robot, Recording(robot, clock), clock=clock) as session:
            session.plan(program, "m")  # a taught threshold without a value
    assert Recording.closed == 1


def test_a_backend_that_cannot_start_is_a_session_error():
    _, robot = _program()
    with pytest.raises(SessionError, match="needs --config"):
        with Session(robot, "hardware"):
            pass


def test_signals_are_the_session_s_only_while_it_lasts():
    program, robot = _program()
    before = signal.getsignal(signal.SIGTERM)
    with Session(robot, "mock") as session:
        session.run(session.plan(program, "move_forward"))
        assert signal.getsignal(signal.SIGTERM) is not before  # still ignoring late ones
    assert signal.getsignal(signal.SIGTERM) is before
