"""seatedwalk_dsl: the `.sw` motion language of the constrained teaching method.

Pipeline, one module per stage: `source` (text) -> `syntax` (lark tree -> `nodes`)
-> `lower` (names and units resolved into the `ir`) -> `check` (diagnostics) ->
`compiler` (files, `use`, thresholds) -> `runtime` (engine and drivers).
"""

__version__ = "0.1.0"
