motion: forward_taskspace
robot: musashi_olegs
source_sha256: e327f3a770f33a949799903ff9a13fa603f8772a4be641bf9f5470c5dca6f7d2
taught: {by: script motions/teach/examples/sim/forward_taskspace.yaml, backend: sim, at: '2026-12-15T17:47:47+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -32.8
    tick: 95
    time_s: 19.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  reach:
    value: 0.717311
    unit: m
    u: 0.717311
    tick: 135
    time_s: 27.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  lean_fwd:
    value: 80.132655
    unit: N
    u: 12.0
    tick: 274
    time_s: 54.8
    sensors: {F_lfoot: 40.066307, F_rfoot: 40.066347, F_lhip: 0.829638, F_rhip: 0.829638}
  pull:
    value: 0.418306
    unit: m
    u: 0.418306
    tick: 326
    time_s: 65.2
    sensors: {F_lfoot: 45.172548, F_rfoot: 45.172589, F_lhip: 0.796808, F_rhip: 0.796808}
