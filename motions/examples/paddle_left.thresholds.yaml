motion: paddle_left
robot: musashi_olegs
source_sha256: b751748c4b5559884e588b6d64da04f09cd911b32fac210060e79c669a2e010d
taught: {by: script motions/teach/examples/paddle_left.yaml, backend: mock, at: '2026-12-15T13:21:53+00:00'}
thresholds:
  plant:
    value: 45.2
    unit: N
    u: -79.2
    tick: 125
    time_s: 12.5
    sensors: {F_lfoot: 45.2, F_rfoot: 20.0, F_lhip: 1.751647, F_rhip: 1.922353}
