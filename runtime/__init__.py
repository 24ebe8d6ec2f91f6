"""The runtime: the engine that ticks a checked motion, and the backends it runs against.

Imported as `seatedwalk_dsl.runtime`. It consumes the IR (`seatedwalk_dsl.ir`) and never
the parser or the checker; nothing on the `sw lint` path imports it.

- `drivers` (the protocols), `clock`, `program` (IR -> tables), `engine`, `teach`,
  `teach_script`, `telemetry`;
- backends: `mock`, `hardware` with its boards (`wire`, `board`, `fsr`,
  `loadcell`, `muscles`), and the emulated boards behind `sw emulate` (`emulator`,
  `emulated`), `sim` on `scene`; `params` reads `mock.yaml` and `sim.yaml`; `backends`
  picks one for `--robot`.
"""
