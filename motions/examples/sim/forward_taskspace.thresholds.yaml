motion: forward_taskspace
robot: musashi_olegs
source_sha256: e327f3a770f33a949799903ff9a13fa603f8772a4be641bf9f5470c5dca6f7d2
taught: {by: script motions/teach/examples/sim/forward_taskspace.yaml, backend: sim, at: '2026-12-22T12:23:54+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -17.2
    tick: 56
    time_s: 11.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.953494, F_rhip: 0.953494}
  reach:
    value: 0.677953
    unit: m
    u: 0.677953
    tick: 90
    time_s: 18.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.845066, F_rhip: 0.845066}
  lean_fwd:
    value: 84.266331
    unit: N
    u: 34.0
    tick: 231
    time_s: 46.2
    sensors: {F_lfoot: 42.133166, F_rfoot: 42.133166, F_lhip: 0.267587, F_rhip: 0.267587}
  pull:
    value: 0.412535
    unit: m
    u: 0.412535
    tick: 274
    time_s: 54.8
    sensors: {F_lfoot: 66.86201, F_rfoot: 66.86201, F_lhip: 0.447256, F_rhip: 0.447256}
