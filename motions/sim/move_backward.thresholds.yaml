motion: move_backward
robot: musashi_olegs
source_sha256: 49afa7e150c84571b1b651c85957623b497db600b403329177737bf0f4568299
taught: {by: script motions/teach/sim/move_backward.yaml, backend: sim, at: '2026-12-22T12:12:17+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -17.2
    tick: 56
    time_s: 11.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.953494, F_rhip: 0.953494}
  bend_knees:
    value: 90.0
    unit: deg
    u: 90.0
    tick: 68
    time_s: 13.6
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.953265, F_rhip: 0.953265}
  lean_fwd:
    value: 12.912641
    unit: N
    u: -11.2
    tick: 96
    time_s: 19.2
    sensors: {F_lfoot: 6.45632, F_rfoot: 6.45632, F_lhip: 0.862051, F_rhip: 0.862051}
  extend_knees:
    value: 49.8
    unit: deg
    u: 49.8
    tick: 175
    time_s: 35.0
    sensors: {F_lfoot: 5.050264, F_rfoot: 5.050253, F_lhip: 0.421753, F_rhip: 0.421753}
