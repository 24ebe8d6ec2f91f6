motion: robust_forward
robot: musashi_olegs
source_sha256: 5c951dee21455eaace9de37c374408a78f3f2d9b5b5a05c2706b1a272a20fab2
taught: {by: script motions/teach/examples/sim/robust_forward.yaml, backend: sim, at: '2026-12-22T12:54:28+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -13.2
    tick: 46
    time_s: 9.2
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.795719, F_rhip: 0.795719}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 103
    time_s: 20.6
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.577514, F_rhip: 0.577514}
  lean_fwd:
    value: 84.52567
    unit: N
    u: 26.8
    tick: 216
    time_s: 43.2
    sensors: {F_lfoot: 42.262835, F_rfoot: 42.262835, F_lhip: 0.059121, F_rhip: 0.059121}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 287
    time_s: 57.4
    sensors: {F_lfoot: 50.722212, F_rfoot: 50.722212, F_lhip: 0.400729, F_rhip: 0.400729}
