motion: move_forward
robot: musashi_olegs
source_sha256: 2267312968324b359b5447a9da8559f691f4688eaba5b2682f2061d9d3ac69ec
taught: {by: script motions/teach/sim/move_forward.yaml, backend: sim, at: '2026-12-15T16:12:45+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -32.8
    tick: 95
    time_s: 19.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 152
    time_s: 30.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  lean_fwd:
    value: 80.889255
    unit: N
    u: 7.2
    tick: 279
    time_s: 55.8
    sensors: {F_lfoot: 40.44458, F_rfoot: 40.444675, F_lhip: 0.829638, F_rhip: 0.829638}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 350
    time_s: 70.0
    sensors: {F_lfoot: 39.836535, F_rfoot: 39.836535, F_lhip: 0.830431, F_rhip: 0.830431}
