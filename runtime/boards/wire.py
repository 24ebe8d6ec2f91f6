"""The serial wire format of the project's boards (FSR, loadcell, muscle): one place.

Every message, in both directions, is one frame:

    offset  size  field
    0       2     sync marker 0xA5 0x5A
    2       1     type (below)
    3       1     sequence number: +1 per frame sent, wrapping 255 -> 0
    4       2     payload length n, uint16 little-endian (0..1024)
    6       n     payload
    6+n     2     CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) of bytes 2 .. 5+n, big-endian

Types, board -> host:
    0x01 SAMPLES   payload: channel count k, then k values, uint16 little-endian
                   (an ADC's raw counts: 0..1023 for the 10-bit FSR board)
    0x02 PONG      payload: empty (answer to PING)
    0x03 VERSION   payload: ASCII, e.g. "fsr_board 1.0"
    0x04 RATE_OK   payload: uint16 little-endian, the sample rate now in force (Hz)
    0x05 MUSCLES   payload: muscle count k, then per muscle three float32 little-endian:
                   temperature c (deg C), tension f (N), length l (m)
    0x06 SAMPLES32 payload: channel count k, then k values, int32 little-endian
                   (a loadcell amplifier's signed counts, e.g. HX711)
    0x07 POSE      payload: x, y float64 (m), yaw float64 (rad, CCW), confidence uint8
                   0..3, little-endian: the tracking camera's pose (runtime/boards/odometry.py)
Types, host -> board:
    0x10 PING      payload: empty
    0x11 VERSION?  payload: empty
    0x12 SET_RATE  payload: uint16 little-endian, samples per second (1..1000)
    0x20 TARGETS   payload: muscle count k, then k float32 little-endian length targets (m)
    0x21 RELAX     payload: empty: every muscle to its rest tension, targets ignored
                   until the next TARGETS frame

Channel maps (which channel is which FSR, loadcell or muscle) live in the hardware
configuration file (runtime/backends/hardware.py), not on the boards.

The firmware in firmware/fsr_board/ and the emulators in runtime/boards/emulators.py speak it;
`FrameParser` reads it, resynchronising on the sync marker after garbage and counting
every problem it meets.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

SYNC = b"\xa5\x5a"
SAMPLES, PONG, VERSION, RATE_OK, MUSCLES, SAMPLES32 = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
PING, GET_VERSION, SET_RATE, TARGETS, RELAX = 0x10, 0x11, 0x12, 0x20, 0x21
MAX_PAYLOAD = 1024


def crc16(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE."""
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def frame(kind: int, seq: int, payload: bytes = b"") -> bytes:
    if len(payload) > MAX_PAYLOAD:
        raise ValueError(f"payload of {len(payload)} bytes is over {MAX_PAYLOAD}")
    body = bytes((kind, seq & 0xFF)) + struct.pack("<H", len(payload)) + payload
    return SYNC + body + struct.pack(">H", crc16(body))


def samples(seq: int, values) -> bytes:
    return frame(SAMPLES, seq, bytes((len(values),)) + struct.pack(f"<{len(values)}H", *values))


@dataclass
class Counters:
    """What a link has seen; exposed to telemetry as the board's health."""

    frames: int = 0
    crc_errors: int = 0
    skipped_bytes: int = 0  # garbage before a sync marker
    gaps: int = 0  # frames lost, from the sequence numbers
    bad_frames: int = 0  # a length or payload that cannot be

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass
class FrameParser:
    """Bytes in, frames out; never raises on bad input, counts it instead."""

    counters: Counters = field(default_factory=Counters)
    _buffer: bytearray = field(default_factory=bytearray)
    _last_seq: int | None = None
    problems: list[str] = field(default_factory=list)  # newest last; the driver reports them

    def feed(self, data: bytes) -> list[tuple[int, int, bytes]]:
        """(type, seq, payload) of every whole frame now in the buffer."""
        buf = self._buffer
        buf.extend(data)
        out = []
        while True:
            start = buf.find(SYNC)
            if start < 0:
                keep = 1 if buf[-1:] == SYNC[:1] else 0  # half a marker may follow
                self._skip(len(buf) - keep)
                del buf[:len(buf) - keep]
                return out
            if start:
                self._skip(start)
                del buf[:start]
            if len(buf) < 6:
                return out
            n = buf[4] | buf[5] << 8
            if n > MAX_PAYLOAD:
                self.counters.bad_frames += 1
                self.problems.append(f"bad frame length {n}")
                del buf[:2]
                continue
            if len(buf) < 8 + n:
                return out  # wait for the rest
            body, crc = bytes(buf[2:6 + n]), struct.unpack(">H", buf[6 + n:8 + n])[0]
            if crc16(body) != crc:
                self.counters.crc_errors += 1
                self.problems.append("CRC mismatch")
                del buf[:2]  # resynchronise on the next marker
                continue
            del buf[:8 + n]
            kind, seq = body[0], body[1]
            if self._last_seq is not None and seq != (self._last_seq + 1) & 0xFF:
                lost = (seq - self._last_seq - 1) & 0xFF
                self.counters.gaps += lost
                self.problems.append(f"sequence gap: {lost} frame{'s' if lost != 1 else ''} lost")
            self._last_seq = seq
            self.counters.frames += 1
            out.append((kind, seq, body[4:]))

    def restart(self) -> None:
        """A new connection: forget the partial frame and the sequence, keep the counts."""
        self._buffer.clear()
        self._last_seq = None

    def _skip(self, count: int) -> None:
        if count <= 0:
            return
        if self._last_seq is None:
            return  # joining a stream mid-frame (a new connection) is not garbage
        self.counters.skipped_bytes += count
        self.problems.append(f"{count} garbage byte{'s' if count != 1 else ''}")


def decode_samples(payload: bytes) -> list[int]:
    """The values of a SAMPLES payload; ValueError if it is inconsistent."""
    if not payload or len(payload) != 1 + 2 * payload[0]:
        raise ValueError(f"samples payload of {len(payload)} bytes does not match its count")
    return list(struct.unpack(f"<{payload[0]}H", payload[1:]))


def decode_samples32(payload: bytes) -> list[int]:
    if not payload or len(payload) != 1 + 4 * payload[0]:
        raise ValueError(f"samples payload of {len(payload)} bytes does not match its count")
    return list(struct.unpack(f"<{payload[0]}i", payload[1:]))


def floats(values) -> bytes:
    """A count, then float32 little-endian values (TARGETS)."""
    return bytes((len(values),)) + struct.pack(f"<{len(values)}f", *values)


def decode_floats(payload: bytes, per_item: int = 1) -> list[tuple[float, ...]]:
    """TARGETS (per_item 1) or MUSCLES (per_item 3) payloads."""
    if not payload or len(payload) != 1 + 4 * per_item * payload[0]:
        raise ValueError(f"payload of {len(payload)} bytes does not match its count")
    flat = struct.unpack(f"<{payload[0] * per_item}f", payload[1:])
    return [tuple(flat[i:i + per_item]) for i in range(0, len(flat), per_item)]
