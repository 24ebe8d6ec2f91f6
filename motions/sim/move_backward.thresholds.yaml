motion: move_backward
robot: musashi_olegs
source_sha256: 49afa7e150c84571b1b651c85957623b497db600b403329177737bf0f4568299
taught: {by: script motions/teach/sim/move_backward.yaml, backend: sim, at: '2026-12-13T06:00:00+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -32.0
    tick: 93
    time_s: 18.6
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  bend_knees:
    value: 90.0
    unit: deg
    u: 90.0
    tick: 105
    time_s: 21.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  lean_fwd:
    value: 52.764844
    unit: N
    u: -10.8
    tick: 170
    time_s: 34.0
    sensors: {F_lfoot: 26.382422, F_rfoot: 26.382422, F_lhip: 0.920703, F_rhip: 0.920703}
  extend_knees:
    value: 49.8
    unit: deg
    u: 49.8
    tick: 249
    time_s: 49.8
    sensors: {F_lfoot: 22.480101, F_rfoot: 22.481805, F_lhip: 0.944805, F_rhip: 0.944805}
