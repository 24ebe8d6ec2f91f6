"""`write_mcap`: a finished run's JSON Lines log as an MCAP file, on the live view's
channels, its times the run's start plus each tick's; written whole or not at all."""

from __future__ import annotations

import json
import os
from datetime import datetime, timezone
from pathlib import Path

from ..telemetry import read_log
from .channels import _Channels
from .live import _sdk_log
from .translate import Translator


def robot_of(run: dict):
    """The robot description a log's first line names (a built-in name, or a path as the
    command showed it), or None when it cannot be read."""
    from seatedwalk_dsl import robot as robots

    name = str(run.get("robot") or "")
    try:
        if name in robots.BUILTIN:
            return robots.builtin(name)
        return robots.load(Path(name)) if name else None
    except (OSError, robots.RobotError):
        return None


def _epoch_ns(started) -> int:
    """The run's start as ns since the Unix epoch, from the first line's `started`; 0 when
    the log has none (times are then the run's own, from 0)."""
    if not isinstance(started, str):
        return 0
    try:
        when = datetime.fromisoformat(started.replace("Z", "+00:00"))
    except ValueError:
        return 0
    if when.tzinfo is None:
        when = when.replace(tzinfo=timezone.utc)
    delta = when - datetime(1970, 1, 1, tzinfo=timezone.utc)
    return (delta.days * 86400 + delta.seconds) * 1_000_000_000 + delta.microseconds * 1000


class _Guarded:
    """The file the MCAP writer writes to. The writer only logs a write error (on stderr,
    once per message after it) and goes on: here the first error is kept, and from then on
    nothing is written and nothing fails, so that `write_mcap` stops and raises it; a full
    disk never passes for a whole file."""

    def __init__(self, handle):
        self.handle = handle
        self.error: OSError | None = None
        self._at = 0  # where the writer thinks it is, once the file is given up

    def _failed(self, err: OSError) -> None:
        if self.error is None:
            self.error = err

    def write(self, data) -> int:
        if self.error is None:
            try:
                self.handle.write(data)
            except OSError as err:
                self._failed(err)
        self._at += len(data)
        return len(data)

    def seek(self, offset: int, whence: int = os.SEEK_SET) -> int:
        if self.error is None:
            try:
                self._at = self.handle.seek(offset, whence)
                return self._at
            except OSError as err:
                self._failed(err)
        self._at = offset if whence == os.SEEK_SET else self._at + offset
        return self._at

    def tell(self) -> int:
        return self.seek(0, os.SEEK_CUR)

    def flush(self) -> None:
        if self.error is None:
            try:
                self.handle.flush()
            except OSError as err:
                self._failed(err)


def write_mcap(log: Path, out: Path) -> Path:
    """The run in the JSON Lines `log` as the MCAP file `out`, on the channels of the live
    view (the package's docstring), its times the run's start plus each tick's `time`.

    Written to `.<out's name>.tmp` beside `out` and renamed over it when complete and
    synced: a full disk (any write error) leaves no truncated MCAP behind, an earlier `out`
    stays as it was, the error is raised (the JSON Lines log stays the record of truth)."""
    import foxglove

    run, ticks, summary = read_log(log)
    _sdk_log()  # what the writer would log goes to the error raised, not the terminal
    epoch = _epoch_ns(run.get("started"))
    translator = Translator(robot_of(run), run)
    out = Path(out)
    tmp = out.with_name(f".{out.name}.tmp")

    def stamp(record) -> int:
        return epoch + int(round(float(record.get("time") or 0.0) * 1e9))

    try:
        with open(tmp, "wb") as handle:
            guarded = _Guarded(handle)
            context = foxglove.Context()
            writer = foxglove.open_mcap(guarded, context=context)
            channels = None
            try:
                channels = _Channels(context, translator, ticks[0] if ticks else None)
                start = stamp(ticks[0]) if ticks else epoch
                channels.publish_thresholds(start)
                for record in ticks:
                    if guarded.error is not None:
                        break  # the disk is full: nothing more can reach the file
                    when = stamp(record)
                    channels.publish(record, when, when / 1e9)
                last = stamp(ticks[-1]) if ticks else start
                channels.flush(last)
                if summary is not None:
                    channels.note(translator.m.LogLevel.Error if summary.get("faults")
                                  else translator.m.LogLevel.Info, _ended(run, summary), last)
                _metadata(writer, run, summary, translator)
            finally:
                if channels is not None:
                    channels.close()
                writer.close()
            if guarded.error is not None:
                raise guarded.error
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out


def _ended(run: dict, summary: dict) -> str:
    if "teaching" in summary:
        return f"teaching ended: {summary['teaching'].get('status')}"
    loops, ticks = summary.get("loops"), summary.get("ticks")
    text = (f"{summary.get('motion', run.get('plan'))} ended: {loops} "
            f"loop{'' if loops == 1 else 's'}, {ticks} ticks, {summary.get('duration_s')} s")
    faults = summary.get("faults") or []
    return text + (f"; faults: {'; '.join(map(str, faults))}" if faults else "")


def _metadata(writer, run: dict, summary: dict | None, translator: Translator) -> None:
    """What an MCAP has instead of parameters: metadata records of string values."""
    def text(value):
        return value if isinstance(value, str) else json.dumps(value)

    writer.write_metadata("seatedwalk.run", {k: text(v) for k, v in run.items()})
    writer.write_metadata("seatedwalk.thresholds", {
        k: text(v) for k, v in translator.parameters.items() if v is not None})
    if summary is not None:
        writer.write_metadata("seatedwalk.summary", {k: text(v) for k, v in summary.items()})
