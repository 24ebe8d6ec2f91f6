motion: robust_forward
robot: musashi_olegs
source_sha256: 5c951dee21455eaace9de37c374408a78f3f2d9b5b5a05c2706b1a272a20fab2
taught: {by: script motions/teach/examples/robust_forward.yaml, backend: mock, at: '2026-12-15T16:15:02+00:00'}
thresholds:
  lean_back:
    value: 1.6
    unit: N
    u: -12.8
    tick: 50
    time_s: 10.0
    sensors: {F_lfoot: 0.8, F_rfoot: 0.8, F_lhip: 1.996, F_rhip: 1.996}
  extend:
    value: 51.0
    unit: deg
    u: 51.0
    tick: 133
    time_s: 26.6
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 2.001551, F_rhip: 1.998449}
  lean_fwd:
    value: 76.9
    unit: N
    u: 13.6
    tick: 216
    time_s: 43.2
    sensors: {F_lfoot: 38.45, F_rfoot: 38.45, F_lhip: 1.808043, F_rhip: 1.807457}
  bend_knees:
    value: 90.0
    unit: deg
    u: 90.0
    tick: 272
    time_s: 54.4
    sensors: {F_lfoot: 40.4, F_rfoot: 40.4, F_lhip: 1.878069, F_rhip: 1.717931}
