"""The chair's odometry: its pose from a tracking camera, read like a board.

The paper measured the chair's pose with an Intel RealSense T265 (visual-inertial SLAM)
on the back of the chair. A forwarder beside the camera reduces its 6-DoF pose to the
floor plane and sends it as frames of the boards' wire format (runtime/boards/wire.py:
sync marker, type, sequence number, length, CRC-16), over a serial port or a TCP
connection (the host connects; the forwarder listens) — the same bytes either way:

    0x07 POSE   forwarder -> host, payload 25 bytes, little-endian:
                x float64 (m), y float64 (m): the camera's position, x forward, y left
                yaw float64 (rad), counter-clockwise; wrapped to (-pi, pi] or not: the
                    driver unwraps it (less than half a turn between two frames)
                confidence uint8: the T265's tracker confidence, 0 failed, 1 low,
                    2 medium, 3 high

in the camera's world frame (where it started tracking; the engine takes the pose at a
run's start as its frame, so only differences matter). The forwarder sends at its own
rate (the T265 gives 200 Hz; 50-200 Hz is right) and needs to answer nothing. Over TCP
it should set TCP_NODELAY, so that a frame is not held back.

The camera sits off the chair's centre (behind it, on the backrest): the configuration's
`offset: [dx, dy, dyaw_deg]` is where the camera is in the chair's frame (dx forward,
dy left in m; dyaw_deg its heading relative to the chair's), and the driver reports the
chair's centre: yaw = yaw_camera - dyaw, (x, y) = camera - R(yaw) (dx, dy).

Faults, each latched and named with the link like a board's (`SerialBoard`): an
integrity error beyond `max_errors` (bad CRC, garbage, truncated frame, sequence gap),
a payload that cannot be a pose (wrong length, NaN, confidence past 3), a confidence
below `min_confidence` (by default 1: lost tracking, confidence 0, stops a run), no
frame within `stale_after`, the port vanishing or the TCP connection closing.
"""

from __future__ import annotations

import fcntl
import ipaddress
import math
import re
import select
import socket
import struct
import termios


from .port import BoardError, SerialBoard

POSE = 0x07
_POSE = struct.Struct("<dddB")
CONFIDENCE = ("failed", "low", "medium", "high")


def payload(x: float, y: float, yaw_rad: float, confidence: int) -> bytes:
    """A POSE frame's payload (what a forwarder sends)."""
    return _POSE.pack(x, y, yaw_rad, confidence)


def wrap(deg: float) -> float:
    """An angle in [-180, 180)."""
    return (deg + 180.0) % 360.0 - 180.0


def chair_pose(camera: tuple[float, float, float], offset) -> tuple[float, float, float]:
    """The chair's (x, y, yaw_deg) from the camera's, the camera at `offset` on the chair."""
    dx, dy, dyaw = offset
    yaw = camera[2] - dyaw
    c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
    return camera[0] - (c * dx - s * dy), camera[1] - (s * dx + c * dy), yaw


def camera_pose(chair: tuple[float, float, float], offset) -> tuple[float, float, float]:
    """The inverse: where the camera at `offset` is when the chair is at `chair`."""
    dx, dy, dyaw = offset
    c, s = math.cos(math.radians(chair[2])), math.sin(math.radians(chair[2]))
    return chair[0] + c * dx - s * dy, chair[1] + s * dx + c * dy, chair[2] + dyaw


class SocketLink:
    """A TCP connection offering the calls of a serial port that `Odometry` makes."""

    def __init__(self, address: tuple[str, int], timeout: float):
        self._socket = socket.create_connection(address, timeout=1.0)
        self._timeout = timeout

    @property
    def in_waiting(self) -> int:
        count = fcntl.ioctl(self._socket, termios.FIONREAD, b"\0\0\0\0")
        return struct.unpack("i", count)[0]

    def read(self, size: int) -> bytes:
        ready, _, _ = select.select([self._socket], [], [], self._timeout)
        if not ready:
            return b""
        data = self._socket.recv(size)
        if not data:
            raise OSError("the forwarder closed the connection")
        return data

    def write(self, data: bytes) -> None:
        self._socket.sendall(data)

    def close(self) -> None:
        self._socket.close()


class Odometry(SerialBoard):
    """The pose stream: on a serial `port`, or over TCP to `address` (host, port)."""

    data_types = (POSE,)

    def __init__(self, port: str | None, clock, address: tuple[str, int] | None = None,
                 offset=(0.0, 0.0, 0.0), min_confidence: int = 1, name: str = "odometry",
                 **link):
        shown = port if address is None else f"tcp {_address(address)}"
        super().__init__(shown, clock, name=name, **link)
        self.address, self.offset, self.min_confidence = address, tuple(offset), min_confidence
        self.confidence: int | None = None
        self._yaw: float | None = None  # the camera's yaw, unwrapped (deg)

    def start(self, timeout: float = 2.0) -> "Odometry":
        try:
            return super().start(timeout)
        except OSError:
            raise OSError(f"{self.name} ({self.port}): no pose within {timeout:g} s ("
                          f"{self._fault or 'is the tracking camera forwarder running?'})") \
                from None

    def decode(self, kind: int, payload: bytes) -> list[float]:
        if len(payload) != _POSE.size:
            raise BoardError(f"pose payload of {len(payload)} bytes (a pose has {_POSE.size})")
        x, y, yaw, confidence = _POSE.unpack(payload)
        if not all(math.isfinite(v) for v in (x, y, yaw)) or confidence > 3:
            raise BoardError(f"not a pose: x {x}, y {y}, yaw {yaw} rad, confidence "
                             f"{confidence} (0..3)")
        self.confidence = confidence
        if confidence < self.min_confidence:
            raise BoardError(f"tracking lost (confidence {confidence}, "
                             f"{CONFIDENCE[confidence]}; min_confidence {self.min_confidence})")
        yaw = math.degrees(yaw)
        self._yaw = yaw if self._yaw is None else self._yaw + wrap(yaw - self._yaw)
        return [*chair_pose((x, y, self._yaw), self.offset), float(confidence)]

    def health(self) -> dict:
        out = super().health()
        latest = self.latest()
        if latest is not None:
            out["age_s"] = round(self.clock.now() - latest[0], 3)
        if self.confidence is not None:
            out["confidence"] = self.confidence
        return out

    def _connect(self):
        """A serial port like the boards', or the forwarder's TCP stream."""
        if self.address is None:
            return super()._connect()
        return SocketLink(self.address, timeout=0.02)

    @property
    def LOST(self) -> str:  # noqa: N802  (SerialBoard's name for losing the link)
        return super().LOST if self.address is None else "connection lost"



_HOST = re.compile(r"^(?=.{1,253}$)[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?"
                   r"(\.[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*$")


def parse_address(text: str) -> tuple[str, int]:
    """`host:port` (a name, an IPv4 address, or `[IPv6]:port`) as (host, port); a
    ValueError saying what is wrong. Any host: a forwarder may run on another computer."""
    host, colon, port = text.strip().rpartition(":")
    if not colon or not host:
        raise ValueError(f"`{text}` is not HOST:PORT (e.g. 127.0.0.1:7010)")
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
        try:
            ipaddress.IPv6Address(host)
        except ValueError:
            raise ValueError(f"`{host}` is not an IPv6 address") from None
    elif re.fullmatch(r"[0-9.]+", host):
        try:
            ipaddress.IPv4Address(host)
        except ValueError:
            raise ValueError(f"`{host}` is not an IPv4 address") from None
    elif not _HOST.match(host):
        raise ValueError(f"`{host}` is not a host name or an address "
                         f"(an IPv6 address goes in brackets: [::1]:7010)")
    if not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ValueError(f"port `{port}` is not a number 1..65535")
    return host, int(port)


def _address(address: tuple[str, int]) -> str:
    host, port = address
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"
