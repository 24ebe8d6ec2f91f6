"""The one path from a checked program to a robot: a session opens the backend, plans,
runs with listeners and signals, and closes everything on every path."""

from __future__ import annotations

import signal

import pytest

from helpers import MOTION, MOTIONS, check_files
from seatedwalk_dsl import ir
from seatedwalk_dsl.loader import Loader
from seatedwalk_dsl.runtime.backends.mock import MockRobot
from seatedwalk_dsl.runtime.engine import EStop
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


def _with_exits(program, lean_back=None, on_exits=()):
    """move_forward with lean_back's exits and the motion's `on` exits replaced."""
    m = program.motions["move_forward"]
    states = (m.states[0].model_copy(update={"exits": lean_back or m.states[0].exits}),
              *m.states[1:])
    motion = m.model_copy(update={"states": states, "on_exits": tuple(on_exits)})
    return program.model_copy(update={"motions": {**program.motions, "move_forward": motion}})


def _hips_at_most(raw: float) -> ir.Junction:
    """Both buttocks read at most `raw`: the robot left the seat."""
    return ir.Junction(kind="and", span=(1, 1, 1, 2), parts=tuple(
        ir.Comparison(sensor=ir.SensorRef(name=name, kind="sensor", unit="raw"), op="<=",
                      span=(1, 1, 1, 2),
                      threshold=ir.FixedThreshold(value=ir.Quantity(value=raw, unit="raw")))
        for name in ("F_lhip", "F_rhip")))


def test_a_motion_with_a_dwell_and_a_guard_runs_through_a_session_on_the_mock():
    program, robot = _program()
    lean_back = program.motions["move_forward"].states[0].exits[0]
    dwell = lean_back.model_copy(update={"dwell_s": 0.4, "dwell_ticks": 2})
    guard = ir.Exit(condition=_hips_at_most(0.05), dwell_s=0.4, dwell_ticks=2, goto="fail",
                    span=(1, 1, 1, 2))
    second = _with_exits(program, (dwell,), (guard,))
    with Session(robot, "mock") as session:
        paper = session.run(session.plan(program, "move_forward", loops=2))
    with Session(robot, "mock") as session:
        result = session.run(session.plan(second, "move_forward", loops=2))
    assert result.faults == [] and result.loops == 2
    assert result.transitions[0].dwell == 2 and 0.19 < result.per_loop[0].dx < 0.21
    # the dwell's second reading, and the step back taken meanwhile, which lean_fwd undoes
    assert [lp.ticks for lp in result.per_loop] == [lp.ticks + 2 for lp in paper.per_loop]
    # the guard holds from the start when the seat reads light: the run fails at once
    tripped = _with_exits(program, on_exits=(guard.model_copy(update={
        "condition": _hips_at_most(4.0)}),))
    with Session(robot, "mock") as session:
        result = session.run(session.plan(tripped, "move_forward"))
    assert result.faults == ["exit `on F_lhip <= 4 raw and F_rhip <= 4 raw for 0.4 s` of "
                             "`move_forward` leads to fail in state `lean_back`"]
    assert result.ticks == 2  # the ramp's tick and the first reading; the second fails


def test_a_taught_c_without_a_value_in_a_compound_condition_is_a_session_error():
    program, robot = _program()
    lean_back = program.motions["move_forward"].states[0]
    untaught = lean_back.primary.model_copy(update={"threshold": ir.TaughtThreshold()})
    both = ir.Junction(kind="and", parts=(untaught, *_hips_at_most(4.0).parts),
                       span=(1, 1, 1, 2))
    second = _with_exits(program, (lean_back.exits[0].model_copy(update={"condition": both}),))
    with Session(robot, "mock") as session:
        with pytest.raises(SessionError, match="state `lean_back` of `move_forward` has no "
                                               "taught threshold"):
            session.plan(second, "move_forward")
        assert session.plan(second, "move_forward", overrides={"lean_back": 0.0}).items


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


@pytest.mark.parametrize("kind,raised", [(signal.SIGINT, KeyboardInterrupt),
                                         (signal.SIGTERM, EStop)])
def test_a_signal_noted_between_runs_stops_the_next_one_before_it_moves(kind, raised):
    """`sw go` plans between loops: a signal then is noted, and the next run raises it
    before its first tick; later signals never raise outside a run."""
    import os

    program, robot = _program()
    with Session(robot, "mock") as session:
        session.note_signals()
        os.kill(os.getpid(), kind)  # while nothing runs: noted
        assert session.signalled == signal.Signals(kind).name
        with pytest.raises(raised):
            session.run(session.plan(program, "move_forward"))
        assert session.engine.tick == 0  # nothing moved
        os.kill(os.getpid(), kind)  # the e-stop was raised: only noted from now on
        result = session.run(session.plan(program, "move_forward"))
        assert result.loops == 1
