motion: move_forward
robot: musashi_olegs
source_sha256: 2267312968324b359b5447a9da8559f691f4688eaba5b2682f2061d9d3ac69ec
taught: {by: script motions/teach/sim/move_forward.yaml, backend: sim, at: '2026-12-22T12:12:16+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -17.2
    tick: 56
    time_s: 11.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.953494, F_rhip: 0.953494}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 113
    time_s: 22.6
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.705075, F_rhip: 0.705075}
  lean_fwd:
    value: 85.039801
    unit: N
    u: 22.8
    tick: 226
    time_s: 45.2
    sensors: {F_lfoot: 42.519901, F_rfoot: 42.519901, F_lhip: 0.303081, F_rhip: 0.303081}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 297
    time_s: 59.4
    sensors: {F_lfoot: 51.15949, F_rfoot: 51.15949, F_lhip: 0.545009, F_rhip: 0.545009}
