"""Latency across machines over Zenoh (on loopback), beside the direct serial path.

Prints one JSON object: p50 and p99 latency (ms) and sample counts of two paths, each
measured beside its peer, the same bytes through a pseudo-terminal (the direct serial path
the product has without a network):

- `telemetry`: a real `Session` on the mock robot on the wall clock (`realtime`), the
  paper's move_forward compiled at 50 Hz (as `sw run --rate 50`), with a `RobotLink`
  attached as `sw run --zenoh-listen` attaches it: each tick's record published on
  `sw/<robot>/telemetry`. A listener attached just before the link notes
  `time.monotonic()` per tick; a subscriber in another process (a peer session connected
  to the robot's endpoint, as `sw panel` is) notes it when the record arrives. Beside it,
  a listener attached before those two writes the same JSON line (the link's encoding, a
  newline after it) to a pseudo-terminal, noting the time first; a third process reads
  it with pyserial (as a board driver reads: whatever is waiting, at once) and notes the
  time each whole line arrived (one process a path, so that neither waits on the other's
  reading). `zenoh` and `serial` are from one run: the same ticks, the same moments.
- `frames`: FSR SAMPLES frames (runtime/boards/wire.py; a counter in the first two
  channels matches them) written to a pseudo-terminal at 100 Hz, the time noted before
  each write, and decoded by an `FsrBoard` that notes the time it decodes each:
  `serial`, the driver on the pty's other end; `bridged`, a `BoardBridge` in another
  process serving that pty on a loopback endpoint (as `sw bridge --zenoh-listen`), and
  the driver's port `zenoh:fsr` through a Network connected to it (as `sw run
  --zenoh-connect` with a `zenoh:fsr` port). The two run one after the other, each alone;
  the frames written before a driver was reading are not counted.
- `ratios`: zenoh over serial (telemetry) and bridged over serial (frames), p50 and p99.

The clocks compare: `time.monotonic()` is CLOCK_MONOTONIC, one clock for the whole
system on Linux, so a time noted in one process and one noted in another are on the same
clock. Every peer is on this machine: loopback TCP (`tcp/127.0.0.1:<free port>`),
multicast scouting off, the leases the product's commands set (half the robot's
`stale_after`), the board's bytes signed as `sw bridge` signs them. What a network adds
beyond loopback (a switch, a cable, Wi-Fi) is not measured; nor is a real UART's wire
time, which a pty does not have (`bytes` is given: a telemetry line at 115200 baud is
about 47 ms of wire by itself, an FSR frame at 1 Mbaud 0.25 ms).

Targets, as fractions of the robot's `stale_after` (0.5 s):
- `frame_bridged_p99_ms` <= stale_after / 50 (10 ms, the FSR board's period at 100 Hz):
  a bridged frame reaches the driver before the board sends the next one, so the
  engine's snapshot is at most one frame behind the direct path's, and the bridge's
  jitter stays fifty times inside the staleness the driver faults on (a driver stamps a
  frame when it decodes it: delay across the network is not counted as staleness);
- `telemetry_zenoh_p99_ms` <= stale_after / 25 (20 ms, one tick at 50 Hz): an operator
  elsewhere sees each tick before the next one is made.
Both leave a wide margin over loopback for a real network between the machines. The
ratios have no target: the pty path has no wire, its latency is the floor of the OS and
the interpreter, and a ratio over it says what Zenoh costs, not whether it is enough.

Usage: python bench/network.py [--samples N] [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import secrets
import socket
import statistics
import sys
import threading
import time
import tty
from contextlib import ExitStack
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
BENCH = Path(__file__).resolve().parent

ROBOT_NAME = "musashi_olegs"
TICK_HZ = 50.0
BOARD_HZ = 100.0
CHANNELS = 8
STALE_FRACTIONS = {"frame_bridged_p99_ms": 50, "telemetry_zenoh_p99_ms": 25}
SETTLE_S = 0.2  # after a driver starts reading, before frames are counted
DRAIN_S = 0.3  # after the last counted message, for it to arrive


# -- helpers ------------------------------------------------------------------------------

def free_endpoint() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


def pty_pair() -> tuple[int, int, str]:
    """(leader, follower, follower's path): raw, bytes through unchanged."""
    leader, follower = os.openpty()
    tty.setraw(follower)
    return leader, follower, os.ttyname(follower)


def write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def latencies(sent: dict, arrived: dict) -> dict:
    """p50, p99 (ms) of arrival minus sending, over the messages sent; how many were lost."""
    delays = sorted(arrived[k] - t for k, t in sent.items() if k in arrived)
    if not delays:
        return {"samples": 0, "lost": len(sent), "p50_ms": None, "p99_ms": None}
    return {"samples": len(delays), "lost": len(sent) - len(delays),
            "p50_ms": round(statistics.median(delays) * 1000, 3),
            "p99_ms": round(delays[int(0.99 * (len(delays) - 1))] * 1000, 3),
            "max_ms": round(delays[-1] * 1000, 3)}


def ratio(a: dict, b: dict) -> dict:
    return {q: round(a[f"{q}_ms"] / b[f"{q}_ms"], 2) if a[f"{q}_ms"] and b[f"{q}_ms"] else None
            for q in ("p50", "p99")}


def machine() -> dict:
    if str(BENCH) not in sys.path:  # bench/ik.py's description of the machine
        sys.path.insert(0, str(BENCH))
    from ik import machine as describe

    return describe()


class Peer:
    """A function run in another process (spawned: a fresh interpreter, nothing shared),
    talked to through a pipe: it says "ready", is told "stop", answers what it noted."""

    def __init__(self, target, *args):
        ctx = multiprocessing.get_context("spawn")
        self.conn, theirs = ctx.Pipe()
        self.process = ctx.Process(target=target, args=(*args, theirs), daemon=True)
        self.process.start()
        theirs.close()
        self.stopped = False

    def ready(self, timeout: float = 30.0) -> None:
        if not self.conn.poll(timeout):
            raise RuntimeError(f"{self.process.name}: not ready within {timeout} s")
        said = self.conn.recv()
        if said != "ready":
            raise RuntimeError(f"{self.process.name}: {said}")

    def stop(self, timeout: float = 10.0):
        self.stopped = True
        self.conn.send("stop")
        if not self.conn.poll(timeout):
            raise RuntimeError(f"{self.process.name}: no answer within {timeout} s")
        return self.conn.recv()

    def close(self) -> None:
        self.process.join(timeout=5 if self.stopped else 0)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(timeout=5)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


def _wait_stop(conn) -> None:
    while conn.recv() != "stop":
        pass


# -- the other processes ------------------------------------------------------------------

def telemetry_peer(kind: str, where: str, robot: str, stale: float, conn) -> None:
    """Another machine's viewer of one path (`kind`): the robot's telemetry over Zenoh
    (`where` the robot's endpoint), or the same lines on the pty (`where` its path), the
    arrival of each tick noted. One process a path: neither waits on the other's reading."""
    import serial

    from seatedwalk_dsl.runtime.network import Endpoints, Network

    arrived: dict[int, float] = {}
    errors: list[str] = []
    stop = threading.Event()

    def on_sample(sample) -> None:
        t = time.monotonic()
        try:
            arrived.setdefault(json.loads(sample.payload.to_bytes())["tick"], t)
        except Exception as err:
            errors.append(f"zenoh: {err!r}")

    def read_lines(link) -> None:  # as a board driver reads: what is waiting, at once
        buffer = b""
        while not stop.is_set():
            try:
                data = link.read(max(1, min(4096, link.in_waiting)))
            except (serial.SerialException, OSError) as err:
                if not stop.is_set():
                    errors.append(f"serial: {err}")
                return
            if not data:
                continue
            t = time.monotonic()
            buffer += data
            while b"\n" in buffer:
                line, buffer = buffer.split(b"\n", 1)
                try:
                    arrived.setdefault(json.loads(line)["tick"], t)
                except Exception as err:
                    errors.append(f"serial: {err!r}")

    network = link = reader = subscriber = None
    try:
        if kind == "zenoh":
            network = Network(Endpoints(connect=(where,)), robot, stale_after=stale,
                              make_secret=False)
            subscriber = network.session.declare_subscriber(network.keys.of("telemetry"),
                                                            on_sample)
        else:
            link = serial.Serial(where, 1_000_000, timeout=0.02)
            reader = threading.Thread(target=read_lines, args=(link,), daemon=True)
            reader.start()
    except Exception as err:
        conn.send(f"the {kind} viewer cannot start: {err}")
        return
    try:
        conn.send("ready")
        _wait_stop(conn)
    finally:
        stop.set()
        if reader is not None:
            reader.join(timeout=2)
        if link is not None:
            link.close()
        if subscriber is not None:
            subscriber.undeclare()
        if network is not None:
            network.close()
    conn.send({"arrived": arrived, "errors": errors[:5]})


def bridge_peer(endpoint: str, robot: str, stale: float, tty_path: str, conn) -> None:
    """`sw bridge` beside the board: the pty served as `zenoh:fsr`, listening."""
    from seatedwalk_dsl.runtime.boards.bridge import BoardBridge
    from seatedwalk_dsl.runtime.network import Endpoints, Network

    try:
        network = Network(Endpoints(listen=(endpoint,)), robot, stale_after=stale,
                          make_secret=False)
    except Exception as err:
        conn.send(f"cannot open the bridge's session: {err}")
        return
    bridge = None
    try:
        bridge = BoardBridge(network, "fsr", tty_path, 1_000_000).start()
        conn.send("ready")
        _wait_stop(conn)
    except Exception as err:
        conn.send(f"bridge: {err}")
        return
    finally:
        if bridge is not None:
            bridge.close()
        network.close()
    conn.send({"puts": bridge.reads_out, "unsigned": bridge.unsigned})


# -- telemetry ----------------------------------------------------------------------------

def telemetry(samples: int) -> dict:
    from seatedwalk_dsl.commands.options import load_program
    from seatedwalk_dsl.runtime.network import Endpoints, Network
    from seatedwalk_dsl.runtime.remote import RobotLink
    from seatedwalk_dsl.runtime.session import Session
    from seatedwalk_dsl.runtime.telemetry import _clean

    cwd = os.getcwd()
    os.chdir(REPO)
    try:
        _, program, _ = load_program("motions/move_forward.sw", None, rate_hz=TICK_HZ)
    finally:
        os.chdir(cwd)
    if program is None:
        raise RuntimeError("motions/move_forward.sw does not compile")
    robot = program.robots[ROBOT_NAME]
    with Session(robot, "mock") as session:  # a loop's ticks, on the simulated clock
        per_loop = session.run(session.plan(program, "move_forward", 1)).ticks
    loops = max(1, math.ceil(samples / per_loop))
    stale = robot.safety.stale_after_s  # as the product's commands give it

    endpoint = free_endpoint()
    leader, follower, tty_path = pty_pair()
    serial_sent: dict[int, float] = {}
    zenoh_sent: dict[int, float] = {}
    sizes: list[int] = []

    def to_serial(record: dict) -> None:  # first: the direct path's moment, then its line
        t = time.monotonic()
        line = (json.dumps(_clean(record), separators=(",", ":"), allow_nan=False)
                + "\n").encode()
        serial_sent[record["tick"]] = t
        sizes.append(len(line) - 1)
        write_all(leader, line)

    def before_link(record: dict) -> None:  # just before the link: Zenoh's moment
        zenoh_sent[record["tick"]] = time.monotonic()

    with ExitStack() as stack:
        stack.callback(os.close, follower)
        stack.callback(os.close, leader)
        network = Network(Endpoints(listen=(endpoint,)), robot.name, stale_after=stale)
        stack.callback(network.close)  # the session closes it too; twice is once
        session = stack.enter_context(Session(robot, "mock", realtime=True, network=network))
        peers = {kind: Peer(telemetry_peer, kind, where, robot.name, stale)
                 for kind, where in (("zenoh", endpoint), ("serial", tty_path))}
        for peer in peers.values():
            stack.callback(peer.close)
        for peer in peers.values():
            peer.ready()
        matched(network, network.keys.of("telemetry"))
        plan = session.plan(program, "move_forward", loops)
        session.attach(to_serial)
        session.attach(before_link)
        link = RobotLink(network)
        session.on_exit(link.close)
        session.watch(link.check)
        link.start({"bench": "network"})
        session.attach(link)
        result = session.run(plan)
        if result.faults:
            raise RuntimeError(f"the run stopped: {result.faults}")
        time.sleep(DRAIN_S)
        got = {kind: peer.stop() for kind, peer in peers.items()}
    for kind, answer in got.items():
        if answer["errors"]:
            raise RuntimeError(f"the {kind} viewer: {answer['errors']}")
    return {"rate_hz": TICK_HZ, "ticks": result.ticks, "loops": loops,
            "bytes": round(statistics.median(sizes)),
            "zenoh": latencies(zenoh_sent, got["zenoh"]["arrived"]),
            "serial": latencies(serial_sent, got["serial"]["arrived"])}


def matched(network, key: str, timeout: float = 10.0) -> None:
    """Wait until the peer's subscriber on `key` is known here (else the first ticks would
    go to no one)."""
    probe = network.session.declare_publisher(key)
    try:
        deadline = time.monotonic() + timeout
        while not probe.matching_status.matching:
            if time.monotonic() > deadline:
                raise RuntimeError(f"no subscriber on {key} within {timeout} s")
            time.sleep(0.01)
    finally:
        probe.undeclare()


# -- frames -------------------------------------------------------------------------------

class Writer:
    """A board: SAMPLES frames at BOARD_HZ on the pty's leader, frame k's time noted before
    it is written; k in the first two channels (10 bits each)."""

    def __init__(self, leader: int):
        from seatedwalk_dsl.runtime.boards import wire

        self.leader, self.wire = leader, wire
        self.sent: dict[int, float] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True, name="board")
        self.problem: str | None = None

    def start(self) -> "Writer":
        self._thread.start()
        return self

    def _run(self) -> None:
        start, k = time.monotonic(), 0
        try:
            while not self._stop.is_set():
                wait = start + k / BOARD_HZ - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
                data = self.wire.samples(k, [k & 1023, (k >> 10) & 1023]
                                         + [0] * (CHANNELS - 2))
                self.sent[k] = time.monotonic()
                write_all(self.leader, data)
                k += 1
        except OSError as err:
            self.problem = str(err)

    def window(self, begin: float, count: int, timeout: float) -> dict[int, float]:
        """The first `count` frames written from `begin` on, once they all are."""
        deadline = time.monotonic() + timeout
        while True:
            chosen = {k: t for k, t in list(self.sent.items()) if t >= begin}
            if len(chosen) >= count:
                return dict(sorted(chosen.items())[:count])
            if self.problem or time.monotonic() > deadline:
                raise RuntimeError(f"the board wrote {len(chosen)} of {count} frames "
                                   f"({self.problem or 'too slowly'})")
            time.sleep(0.02)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)


def timed_board(port: str, robot, network=None):
    """The product's FSR driver, noting when it decodes each frame."""
    from seatedwalk_dsl.runtime.boards import wire
    from seatedwalk_dsl.runtime.boards.fsr import FsrBoard
    from seatedwalk_dsl.runtime.clock import MonotonicClock

    class Timed(FsrBoard):
        def decode(self, kind, payload):
            t = time.monotonic()
            values = wire.decode_samples(payload)
            self.decoded.setdefault(values[0] | values[1] << 10, t)
            return super().decode(kind, payload)

    board = Timed(port, [0, 1, 2, 3], [4, 5, 6, 7], robot.fsr, MonotonicClock(),
                  stale_after=robot.safety.stale_after_s, network=network)
    board.decoded = {}
    return board


def frames(samples: int, bridged: bool) -> dict:
    from seatedwalk_dsl.robot import builtin
    from seatedwalk_dsl.runtime.network import Endpoints, Network

    robot = builtin(ROBOT_NAME)
    stale = robot.safety.stale_after_s
    leader, follower, tty_path = pty_pair()
    with ExitStack() as stack:
        stack.callback(os.close, follower)
        stack.callback(os.close, leader)
        peer = network = None
        if bridged:
            endpoint = free_endpoint()
            peer = Peer(bridge_peer, endpoint, robot.name, stale, tty_path)
            stack.callback(peer.close)
            peer.ready()
        writer = Writer(leader).start()
        stack.callback(writer.stop)
        if bridged:
            network = Network(Endpoints(connect=(endpoint,)), robot.name, stale_after=stale)
            stack.callback(network.close)
        board = timed_board("zenoh:fsr" if bridged else tty_path, robot, network)
        board.start(timeout=10.0)
        stack.callback(board.close)  # before the network closes: last opened, first closed
        begin = time.monotonic() + SETTLE_S
        sent = writer.window(begin, samples, timeout=SETTLE_S + 2 * samples / BOARD_HZ + 10)
        time.sleep(DRAIN_S)
        fault = board.fault()
        decoded = dict(board.decoded)
        health = board.health()
        if peer is not None:
            peer.stop()
    if fault:
        raise RuntimeError(fault)
    out = latencies(sent, decoded)
    out["crc_errors"], out["gaps"] = health["crc_errors"], health["gaps"]
    return out


# -- the bench ----------------------------------------------------------------------------

def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000,
                        help="ticks of telemetry, frames of each board path")
    parser.add_argument("--quick", action="store_true",
                        help="100 samples each (checks the bench runs, not a figure)")
    args = parser.parse_args(argv)
    if args.quick:
        args.samples = 100
    if args.samples < 1:
        parser.error("--samples: at least 1")
    # the bench's own network: a secret of its own, inherited by its other processes
    from seatedwalk_dsl.robot import builtin
    from seatedwalk_dsl.runtime.network import SECRET_ENV

    os.environ[SECRET_ENV] = secrets.token_urlsafe(24)
    stale = builtin(ROBOT_NAME).safety.stale_after_s

    tele = telemetry(args.samples)
    serial_frames = frames(args.samples, bridged=False)
    bridged_frames = frames(args.samples, bridged=True)
    from seatedwalk_dsl.runtime.boards import wire

    result = {
        "bench": "network",
        "machine": machine(),
        "transport": ("Zenoh peers on tcp/127.0.0.1 (loopback), multicast scouting off, "
                      "lease stale_after/2; every peer another process"),
        "peer": ("the direct serial path: the same bytes through a pseudo-terminal "
                 "(pyserial, no baud limit, no wire)"),
        "samples": args.samples,
        "telemetry": tele,
        "frames": {"rate_hz": BOARD_HZ,
                   "bytes": len(wire.samples(0, [0] * CHANNELS)),
                   "serial": serial_frames, "bridged": bridged_frames},
        "ratios": {
            "frame_bridged_vs_serial": ratio(bridged_frames, serial_frames),
            "telemetry_zenoh_vs_serial": ratio(tele["zenoh"], tele["serial"]),
        },
        "targets": {"stale_after_s": stale,
                    **{name: round(stale * 1000 / k, 3) for name, k in STALE_FRACTIONS.items()}},
    }
    figures = {"frame_bridged_p99_ms": bridged_frames["p99_ms"],
               "telemetry_zenoh_p99_ms": tele["zenoh"]["p99_ms"]}
    result["meets"] = {name: figures[name] is not None
                       and figures[name] <= result["targets"][name] for name in figures}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
