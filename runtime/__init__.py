"""The runtime: the engine that ticks a checked motion, and the backends it runs against.

Imported as `seatedwalk_dsl.runtime`. It consumes the IR (`seatedwalk_dsl.ir`) and never
the parser or the checker; nothing on the `sw lint` path imports it.

- `protocols` (what a backend is), `clock`, `program` (IR -> flat tables), `engine` (the
  ticks, listeners attached), `session` (the one path from a program to a moving robot),
  `telemetry` (the log), `params` (data files read as data);
- `backends/`: `mock` (+ `mock.yaml`), `sim` on `scene` (+ `sim.yaml`, key `frames`),
  `hardware` composed of boards, `emulated` (the boards on pseudo-terminals behind
  `sw emulate`); `backends.make_backend` picks one for `--robot`;
- `boards/`: the serial `wire` format, a board on its `port`, the `fsr`, `loadcell` and
  `muscles` drivers, and the device `emulators` that speak the same wire;
- `teaching/`: the `teacher`, teaching composed of the engine's steps with an operator
  (a panel) in charge.
"""
