"""`sw extract` on three 30-minute recordings at 5 Hz, beside the time to read them.

The recordings are mock runs of move_forward at three speeds (its steps as written, x0.7
and x0.5), each with its own sensor noise (`--seed`) and as many loops as fill 30 minutes
(9,000 ticks: the run's log cut there, its last repetition left unfinished), made once
into the temporary folder's `sw-bench-extract/` (a mock run is what an operator who did
those moves would leave; `--loops` concatenates the repetitions). Prints JSON: the ticks,
the time to read the logs (`logs.load`, the peer), the extraction's time after reading
(recordings as arrays, segments, repetitions, exits, the motion's text) and both together;
the target is extraction under 2 s. `--quick`: two minutes a recording.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import platform
import re
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from seatedwalk_dsl.commands import main  # noqa: E402
from seatedwalk_dsl.extraction import motion, recording, write  # noqa: E402
from seatedwalk_dsl.logs import load  # noqa: E402

FOLDER = Path(tempfile.gettempdir()) / "sw-bench-extract"
TICKS = 30 * 60 * 5
SPEEDS = ((1.0, 1, 110), (0.7, 2, 80), (0.5, 3, 60))  # (step scale, seed, loops): > 9,000 ticks


def _make(ticks: int) -> list[Path]:
    FOLDER.mkdir(parents=True, exist_ok=True)
    text = (REPO / "motions" / "move_forward.sw").read_text()
    logs = []
    for scale, seed, loops in SPEEDS:
        log = FOLDER / f"forward-x{scale:g}-{ticks}.jsonl"
        logs.append(log)
        if log.exists():
            continue
        sw = FOLDER / f"forward-x{scale:g}.sw"
        sw.write_text(re.sub(r"step ([+-]?\d+(?:\.\d+)?) deg",
                             lambda m: f"step {float(m.group(1)) * scale:+.4g} deg", text))
        with contextlib.redirect_stdout(io.StringIO()):
            status = main(["run", str(sw), "--thresholds",
                           str(REPO / "motions" / "move_forward.thresholds.yaml"), "--seed",
                           str(seed), "--loops", str(max(3, loops * ticks // TICKS + 1)),
                           "--no-mcap", "--json", "--log", str(log)])
        assert status == 0, f"the mock run for {log} failed"
        lines = log.read_text().splitlines(keepends=True)
        assert len(lines) > ticks + 1, f"{log}: too few ticks"
        log.write_text("".join(lines[:ticks + 1]))  # the header and 30 minutes of ticks
    return logs


def main_() -> None:
    quick = "--quick" in sys.argv[1:]  # two minutes a recording: the script runs, for tests
    logs = _make(600 if quick else TICKS)
    t0 = time.perf_counter()
    loaded = [load(str(p)) for p in logs]
    t1 = time.perf_counter()
    recs = [recording.from_log(log) for log in loaded]
    ex = motion.extract(recs, "forward")
    write.text(ex, FOLDER / "forward.sw", "forward.thresholds.yaml")
    t2 = time.perf_counter()
    print(json.dumps({
        "bench": "extract", "quick": quick,
        "machine": {"python": platform.python_version(), "cpu_count": os.cpu_count()},
        "recordings": len(logs), "ticks": [len(log.ticks) for log in loaded],
        "minutes_at_5_hz": [round(len(log.ticks) / 5 / 60, 1) for log in loaded],
        "repetitions": len(ex.alignment.repetitions), "states": len(ex.states),
        "read_s": round(t1 - t0, 3), "extract_s": round(t2 - t1, 3),
        "total_s": round(t2 - t0, 3), "extract_target_s": 2.0,
        "extract_ok": t2 - t1 < 2.0}, indent=2))


if __name__ == "__main__":
    main_()
