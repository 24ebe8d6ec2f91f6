motion: forward_taskspace
robot: musashi_olegs
source_sha256: e327f3a770f33a949799903ff9a13fa603f8772a4be641bf9f5470c5dca6f7d2
taught: {by: script motions/teach/examples/forward_taskspace.yaml, backend: mock, at: '2026-12-15T17:47:45+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -13.6
    tick: 52
    time_s: 10.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 2.0, F_rhip: 2.0}
  reach:
    value: 0.717311
    unit: m
    u: 0.717311
    tick: 97
    time_s: 19.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 2.0, F_rhip: 2.0}
  lean_fwd:
    value: 76.172372
    unit: N
    u: 14.0
    tick: 183
    time_s: 36.6
    sensors: {F_lfoot: 38.086186, F_rfoot: 38.086186, F_lhip: 1.809569, F_rhip: 1.809569}
  pull:
    value: 0.418306
    unit: m
    u: 0.418306
    tick: 240
    time_s: 48.0
    sensors: {F_lfoot: 41.009708, F_rfoot: 41.009708, F_lhip: 1.895188, F_rhip: 1.694715}
