motion: forward_taskspace
robot: musashi_olegs
source_sha256: e327f3a770f33a949799903ff9a13fa603f8772a4be641bf9f5470c5dca6f7d2
taught: {by: script motions/teach/examples/sim/forward_taskspace.yaml, backend: sim, at: '2026-12-22T12:54:27+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -13.6
    tick: 47
    time_s: 9.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.811449, F_rhip: 0.811449}
  reach:
    value: 0.677953
    unit: m
    u: 0.677953
    tick: 81
    time_s: 16.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.721839, F_rhip: 0.721839}
  lean_fwd:
    value: 83.455817
    unit: N
    u: 36.8
    tick: 219
    time_s: 43.8
    sensors: {F_lfoot: 41.727908, F_rfoot: 41.727908, F_lhip: 0.097404, F_rhip: 0.097404}
  pull:
    value: 0.412535
    unit: m
    u: 0.412535
    tick: 262
    time_s: 52.4
    sensors: {F_lfoot: 64.68541, F_rfoot: 64.68541, F_lhip: 0.315223, F_rhip: 0.315223}
