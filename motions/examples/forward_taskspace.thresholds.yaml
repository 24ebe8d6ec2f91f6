motion: forward_taskspace
robot: musashi_olegs
source_sha256: e327f3a770f33a949799903ff9a13fa603f8772a4be641bf9f5470c5dca6f7d2
taught: {by: script motions/teach/examples/forward_taskspace.yaml, backend: mock, at: '2026-12-15T16:57:50+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -13.6
    tick: 52
    time_s: 10.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 2.0, F_rhip: 2.0}
  reach:
    value: 0.714692
    unit: m
    u: 0.714692
    tick: 96
    time_s: 19.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 2.0, F_rhip: 2.0}
  lean_fwd:
    value: 76.282849
    unit: N
    u: 14.0
    tick: 182
    time_s: 36.4
    sensors: {F_lfoot: 38.141425, F_rfoot: 38.141425, F_lhip: 1.809293, F_rhip: 1.809293}
  pull:
    value: 0.41255
    unit: m
    u: 0.41255
    tick: 233
    time_s: 46.6
    sensors: {F_lfoot: 41.042314, F_rfoot: 41.042314, F_lhip: 1.899417, F_rhip: 1.69016}
