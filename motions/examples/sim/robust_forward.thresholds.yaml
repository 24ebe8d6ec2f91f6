motion: robust_forward
robot: musashi_olegs
source_sha256: 5c951dee21455eaace9de37c374408a78f3f2d9b5b5a05c2706b1a272a20fab2
taught: {by: script motions/teach/examples/sim/robust_forward.yaml, backend: sim, at: '2026-12-22T12:17:27+00:00'}
thresholds:
  lean_back:
    value: 0.0
    unit: N
    u: -16.8
    tick: 55
    time_s: 11.0
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.934202, F_rhip: 0.934202}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 112
    time_s: 22.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 0.687265, F_rhip: 0.687265}
  lean_fwd:
    value: 85.046068
    unit: N
    u: 22.8
    tick: 224
    time_s: 44.8
    sensors: {F_lfoot: 42.523034, F_rfoot: 42.523034, F_lhip: 0.303081, F_rhip: 0.303081}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 295
    time_s: 59.0
    sensors: {F_lfoot: 51.159521, F_rfoot: 51.159521, F_lhip: 0.545009, F_rhip: 0.545009}
