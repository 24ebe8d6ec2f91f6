"""seatedwalk_dsl: the `.sw` motion language of the constrained teaching method.

Pipeline, one module per stage: `source` (text) -> `syntax` (lark tree -> `nodes`)
-> `lower` (names and units resolved into the `ir`) -> `check` (diagnostics) ->
`compiler` (files, `use`, thresholds) -> `runtime` (engine and drivers).
"""

__version__ = "0.1.0"


def main() -> int:
    """The `sw` command. Ctrl-C while the modules load exits 130 quietly, as it does later."""
    try:
        from .cli import main as run
    except KeyboardInterrupt:
        return 130
    return run()
