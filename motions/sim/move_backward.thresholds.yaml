motion: move_backward
robot: musashi_olegs
source_sha256: 507301fd8a38d1a6415c3e3bde61379527b58eaea889eb1515b7c07a5f262bf9
taught: {by: script motions/teach/sim/move_backward.yaml, backend: sim, at: '2026-12-22T12:54:22+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -13.6
    tick: 47
    time_s: 9.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.811449, F_rhip: 0.811449}
  bend_knees:
    value: 90.0
    unit: deg
    u: 90.0
    tick: 59
    time_s: 11.8
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.809668, F_rhip: 0.809668}
  lean_fwd:
    value: 13.174142
    unit: N
    u: -7.6
    tick: 87
    time_s: 17.4
    sensors: {F_lfoot: 6.587071, F_rfoot: 6.587071, F_lhip: 0.721107, F_rhip: 0.721107}
  extend_knees:
    value: 49.8
    unit: deg
    u: 49.8
    tick: 166
    time_s: 33.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.311758, F_rhip: 0.311758}
