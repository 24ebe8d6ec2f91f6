motion: move_forward
robot: musashi_olegs
source_sha256: e6a80e4e43b4cb96e2799463a4a023e5985adb44ee8cd97d55d7614160145a85
taught: {by: script motions/teach/sim/move_forward.yaml, backend: sim, at: '2026-12-22T12:54:21+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -13.6
    tick: 47
    time_s: 9.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.811449, F_rhip: 0.811449}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 104
    time_s: 20.8
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.593549, F_rhip: 0.593549}
  lean_fwd:
    value: 84.519692
    unit: N
    u: 26.8
    tick: 218
    time_s: 43.6
    sensors: {F_lfoot: 42.259846, F_rfoot: 42.259846, F_lhip: 0.059121, F_rhip: 0.059121}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 289
    time_s: 57.8
    sensors: {F_lfoot: 50.722281, F_rfoot: 50.722281, F_lhip: 0.400729, F_rhip: 0.400729}
