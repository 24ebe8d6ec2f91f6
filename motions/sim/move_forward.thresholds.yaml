motion: move_forward
robot: musashi_olegs
source_sha256: 2267312968324b359b5447a9da8559f691f4688eaba5b2682f2061d9d3ac69ec
taught: {by: script motions/teach/sim/move_forward.yaml, backend: sim, at: '2026-12-13T06:00:43+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -32.0
    tick: 93
    time_s: 18.6
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 150
    time_s: 30.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  lean_fwd:
    value: 81.402152
    unit: N
    u: 6.0
    tick: 265
    time_s: 53.0
    sensors: {F_lfoot: 40.701523, F_rfoot: 40.700629, F_lhip: 0.829638, F_rhip: 0.829638}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 336
    time_s: 67.2
    sensors: {F_lfoot: 36.746609, F_rfoot: 36.746606, F_lhip: 0.852704, F_rhip: 0.852704}
