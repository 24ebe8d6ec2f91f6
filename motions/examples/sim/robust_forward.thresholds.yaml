motion: robust_forward
robot: musashi_olegs
source_sha256: 5c951dee21455eaace9de37c374408a78f3f2d9b5b5a05c2706b1a272a20fab2
taught: {by: script motions/teach/examples/sim/robust_forward.yaml, backend: sim, at: '2026-12-15T16:15:02+00:00'}
thresholds:
  lean_back:
    value: 1.256965
    unit: N
    u: -32.0
    tick: 93
    time_s: 18.6
    sensors: {F_lfoot: 0.628482, F_rfoot: 0.628482, F_lhip: 1.097695, F_rhip: 1.097695}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 150
    time_s: 30.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.098832, F_rhip: 1.098832}
  lean_fwd:
    value: 80.890255
    unit: N
    u: 7.2
    tick: 274
    time_s: 54.8
    sensors: {F_lfoot: 40.445161, F_rfoot: 40.445094, F_lhip: 0.829638, F_rhip: 0.829638}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 345
    time_s: 69.0
    sensors: {F_lfoot: 39.836535, F_rfoot: 39.836535, F_lhip: 0.830431, F_rhip: 0.830431}
