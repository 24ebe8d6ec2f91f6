"""seatedwalk_dsl: the `.sw` motion language of the constrained teaching method.

Pipeline, one module per stage: `source` (text) -> `syntax` (lark tree -> `nodes`)
-> `lower` (names and units resolved into the `ir`) -> `check` (diagnostics), with
`loader` the front door (files, `use`, robots, thresholds: a checked `ir.Program`) ->
`runtime` (program tables, engine, session, backends, boards). On top: `commands`
(one module per `sw` command), `panel` (the teaching operators), `report` (logs read back).
"""

__version__ = "0.1.0"

# Commands that, once they return, hold no open file, thread or device: nothing of theirs
# needs a finaliser at exit (see `main`).
_READ_ONLY = ("lint", "compile")


def main() -> int:
    """The `sw` command. Ctrl-C while the modules load exits 130 quietly, as it does later:
    the signal is held until they are loaded (an interrupt inside a compiled extension's
    start-up cannot be caught, and aborts the process).

    The collector runs with `commands.main`'s thresholds from the start: the modules' import
    makes tens of thousands of objects that live until the end. After a read-only command
    everything left is frozen out of the collector, so that the interpreter's exit does not
    scan it all once more (about 40 ms of a one-file lint on the project's machine). Only
    the collection of reference cycles at exit is skipped: atexit handlers run and the
    standard streams are flushed as ever.

    Pydantic's plugins are off (`PYDANTIC_DISABLE_PLUGINS=__all__`, unless the variable is
    set): looking for them scans every installed distribution's entry points the first
    time a model is validated, about 3 ms of each `sw lint` on the project's machine, and
    `sw` uses none. To have them, set the variable to an empty string. Processes `sw`
    starts inherit the setting.
    """
    import gc
    import os
    import signal
    import sys

    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    gc.set_threshold(100_000, 50, 100)
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        # started in the background by a shell, which ignores SIGINT for it: an interrupt
        # sent all the same (`kill -INT`) still stops `sw`, as a run's e-stop always has
        signal.signal(signal.SIGINT, signal.default_int_handler)
    held: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: held.append(signum))
    try:
        from .commands import main as run
    finally:
        signal.signal(signal.SIGINT, previous)
    if held:
        from .usage import EXIT_INTERRUPTED

        return EXIT_INTERRUPTED
    status = run()
    if sys.argv[1:2] and sys.argv[1] in _READ_ONLY:
        gc.freeze()
    return status
