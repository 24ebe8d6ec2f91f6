motion: move_backward
robot: musashi_olegs
source_sha256: 49afa7e150c84571b1b651c85957623b497db600b403329177737bf0f4568299
taught: {by: script motions/teach/sim/move_backward.yaml, backend: sim, at: '2026-12-15T16:12:46+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -32.8
    tick: 95
    time_s: 19.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  bend_knees:
    value: 90.0
    unit: deg
    u: 90.0
    tick: 107
    time_s: 21.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.097695, F_rhip: 1.097695}
  lean_fwd:
    value: 48.112399
    unit: N
    u: -11.2
    tick: 173
    time_s: 34.6
    sensors: {F_lfoot: 24.0562, F_rfoot: 24.0562, F_lhip: 0.937744, F_rhip: 0.937744}
  extend_knees:
    value: 49.8
    unit: deg
    u: 49.8
    tick: 252
    time_s: 50.4
    sensors: {F_lfoot: 21.146163, F_rfoot: 21.146163, F_lhip: 0.9543, F_rhip: 0.9543}
