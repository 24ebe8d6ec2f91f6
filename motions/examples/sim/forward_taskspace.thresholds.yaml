motion: forward_taskspace
robot: musashi_olegs
source_sha256: e327f3a770f33a949799903ff9a13fa603f8772a4be641bf9f5470c5dca6f7d2
taught: {by: script motions/teach/examples/sim/forward_taskspace.yaml, backend: sim, at: '2026-12-22T12:17:16+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -17.2
    tick: 56
    time_s: 11.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.953494, F_rhip: 0.953494}
  reach:
    value: 0.717311
    unit: m
    u: 0.717311
    tick: 96
    time_s: 19.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.630827, F_rhip: 0.630827}
  lean_fwd:
    value: 84.279093
    unit: N
    u: 18.0
    tick: 199
    time_s: 39.8
    sensors: {F_lfoot: 42.13968, F_rfoot: 42.139414, F_lhip: 0.699886, F_rhip: 0.699886}
  pull:
    value: 0.418306
    unit: m
    u: 0.418306
    tick: 251
    time_s: 50.2
    sensors: {F_lfoot: 46.310638, F_rfoot: 46.310072, F_lhip: 0.580715, F_rhip: 0.580715}
