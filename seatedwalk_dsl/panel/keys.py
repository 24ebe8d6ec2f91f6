"""The keyboard teaching panel (`--panel keys`): a terminal, one live line.

Right/Up raise `u` by one step, Left/Down lower it (by the size of the state's step,
in the target's own unit, whatever the step's sign); Enter is *next*, Backspace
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
        taught = state["taught"]
        line = (f"[{view.index + 1}/{len(view.states)}] {state['name']}: "
                f"{state['target']} u={view.u:.2f} (-> {target:.2f}) {state['target_unit']}  "
                f"{state['sensor']}={view.s:.3f} {state['unit']} waiting for {state['op']} C"
                + (f"  (C was {taught:.3f} {state['unit']})" if taught is not None else "")
                + "   <-/-> u  Enter next  Bksp back  q stop  Esc E-STOP")
        try:  # one line, never wrapped: cut to the terminal's width (0: not known)
            width = os.get_terminal_size(self.fd).columns or 80
        except OSError:
            width = 80
        self.out.write(f"\r\x1b[K{line[:width - 1]}")
        self.out.flush()
        return out

    def close(self) -> None:
        self._stop = True
        self._thread.join(timeout=1)
        termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
        self.out.write("\n")
        self.out.flush()
