"""seatedwalk_dsl: the `.sw` motion language of the constrained teaching method.

Pipeline, one module per stage: `source` (text) -> `syntax` (lark tree -> `nodes`)
-> `lower` (names and units resolved into the `ir`) -> `check` (diagnostics) ->
`compiler` (files, `use`, thresholds) -> `runtime` (engine and drivers).
"""

__version__ = "0.1.0"


def main() -> int:
    """The `sw` command. Ctrl-C while the modules load exits 130 quietly, as it does later:
    the signal is held until they are loaded (an interrupt inside a compiled extension's
    start-up cannot be caught, and aborts the process)."""
    import signal

    held: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: held.append(signum))
    try:
        from .cli import main as run
    finally:
        signal.signal(signal.SIGINT, previous)
    if held:
        return 130
    return run()
