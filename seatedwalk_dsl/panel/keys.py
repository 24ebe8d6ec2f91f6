"""The keyboard teaching panel (`--panel keys`): a terminal, one live line.

Right/Up raise `u` by one step, Left/Down lower it (by the size of the state's step,
in the target's own unit, whatever the step's sign); the number keys 1-9 choose the
exit demonstrated (the state's `until` exits, in order); Enter is *next*, Backspace
*back*, Esc *e-stop*, `q` *stop*. The terminal is put in cbreak mode while teaching
and restored afterwards, whatever happens.
"""

from __future__ import annotations

import os
import select
import sys
import termios
import threading
import tty

KEYS = {b"\x1b[C": +1, b"\x1b[A": +1, b"\x1b[D": -1, b"\x1b[B": -1}
DIGITS = tuple(bytes([c]) for c in b"123456789")  # choose the exit demonstrated


class KeysOperator:
    def __init__(self, view, stdin=None, stdout=None):
        self.view = view
        self.fd = (stdin or sys.stdin).fileno()
        self.out = stdout or sys.stderr
        if not os.isatty(self.fd):
            raise OSError("--panel keys needs a terminal")
        self._saved = termios.tcgetattr(self.fd)
        tty.setcbreak(self.fd)
        self._lock = threading.Lock()
        self._pending: list[tuple] = []
        self._stop = False
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        buffer = b""
        while not self._stop:
            ready, _, _ = select.select([self.fd], [], [], 0.05)
            if not ready:
                if buffer == b"\x1b":  # a lone Esc, not the start of an arrow
                    self._push(("estop",))
                    buffer = b""
                continue
            buffer += os.read(self.fd, 16)
            while buffer:
                if buffer[:3] in KEYS:
                    self._push(("step", KEYS[buffer[:3]]))
                    buffer = buffer[3:]
                elif buffer[:1] in (b"\r", b"\n"):
                    self._push(("next",))
                    buffer = buffer[1:]
                elif buffer[:1] in (b"\x7f", b"\x08"):
                    self._push(("back",))
                    buffer = buffer[1:]
                elif buffer[:1] in DIGITS:
                    self._push(("exit", int(buffer[:1]) - 1))
                    buffer = buffer[1:]
                elif buffer[:1] in (b"q", b"Q"):
                    self._push(("stop",))
                    buffer = buffer[1:]
                elif buffer == b"\x1b" or (buffer[:1] == b"\x1b" and len(buffer) < 3
                                           and b"\x1b["[:len(buffer)] == buffer):
                    break  # wait for the rest of an escape sequence
                elif buffer[:1] == b"\x1b" and buffer[1:2] != b"[":
                    self._push(("estop",))
                    buffer = buffer[1:]
                else:
                    buffer = buffer[1:]

    def _push(self, command) -> None:
        with self._lock:
            self._pending.append(command)

    def poll(self, view) -> list[tuple]:
        with self._lock:
            pending, self._pending = self._pending, []
        state = view.states[view.index]
        out = []
        target = view.target_u
        for command in pending:
            if command[0] == "step":
                target += command[1] * abs(state["step"])
                out.append(("u", target))
            else:
                out.append(command)
        said = f"! {view.message}  " if view.message else ""  # first: the line is cut short
        line = f"[{view.index + 1}/{len(view.states)}] {state['name']}: {said}" + (
            self._running(state, view) if state["alone"] else self._teaching(state, view, target))
        try:  # one line, never wrapped: cut to the terminal's width (0: not known)
            width = os.get_terminal_size(self.fd).columns or 80
        except OSError:
            width = 80
        self.out.write(f"\r\x1b[K{line[:width - 1]}")
        self.out.flush()
        return out

    @staticmethod
    def _teaching(state, view, target) -> str:
        """The line's middle while a state is taught: u, the demonstrated exit's reading."""
        exits, k = state["exits"], view.exit
        watch = exits[k]["taught"][0] if k is not None and exits[k]["taught"] else {
            "key": state["key"], "sensor": state["sensor"], "op": state["op"],
            "unit": state["unit"]}
        name = watch["key"].partition(".")[2] or "C" if watch["key"] else "C"
        was = state["values"].get(watch["key"]) if watch["key"] else None
        others = "".join(f" {t['name']}={x:.{_digits(t['unit'])}f}"
                         for t, x in zip(state["targets"][1:], view.drives[1:]))
        chosen = f"exit {k + 1}/{len(exits)}  " if len(exits) > 1 and k is not None else ""
        d = _digits(state["target_unit"])
        return (f"{state['target']} u={view.u:.{d}f} (-> {target:.{d}f}) {state['target_unit']}"
                f"{others}  {chosen}{watch['sensor']}={view.s:.3f} {watch['unit']} waiting for "
                f"{watch['op']} {name}"
                + (f"  ({name} was {was:.3f} {watch['unit']})" if was is not None else "")
                + "   <-/-> u  " + ("1-9 exit  " if len(exits) > 1 else "")
                + "Enter next  Bksp back  q stop  Esc E-STOP")

    @staticmethod
    def _running(state, view) -> str:
        """The line's middle while a state runs by itself."""
        return (f"runs by itself ({'go' if state['go'] else 'nothing to teach'}) "
                f"u={view.u:.{_digits(state['target_unit'])}f} {state['target_unit']}   q stop  "
                "Esc E-STOP")

    def close(self) -> None:
        self._stop = True
        self._thread.join(timeout=1)
        termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
        self.out.write("\n")
        self.out.flush()


def _digits(unit: str) -> int:
    """Decimals of a target's value on the line: millimetres for a point's metres."""
    return 3 if unit == "m" else 2
