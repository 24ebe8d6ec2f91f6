motion: move_forward
robot: musashi_olegs
source_sha256: 2267312968324b359b5447a9da8559f691f4688eaba5b2682f2061d9d3ac69ec
taught: {by: script motions/teach/sim/move_forward.yaml, backend: sim, at: '2026-12-13T04:48:58+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -32.4
    tick: 94
    time_s: 18.8
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 151
    time_s: 30.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  lean_fwd:
    value: 17.913962
    unit: N
    u: -16.4
    tick: 203
    time_s: 40.6
    sensors: {F_lfoot: 8.956981, F_rfoot: 8.956981, F_lhip: 1.033775, F_rhip: 1.033775}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 274
    time_s: 54.8
    sensors: {F_lfoot: 19.762933, F_rfoot: 19.762935, F_lhip: 0.96389, F_rhip: 0.96389}
