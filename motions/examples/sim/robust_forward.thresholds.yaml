motion: robust_forward
robot: musashi_olegs
source_sha256: 00292b7297d6a5a3eef17f864b7a0238daf2859d4ad5c8a5835bddfdd7093ab5
taught: {by: script motions/teach/examples/sim/robust_forward.yaml, backend: sim, at: '2026-12-15T13:57:42+00:00'}
thresholds:
  lean_back:
    value: 1.714426
    unit: N
    u: -30.8
    tick: 90
    time_s: 18.0
    sensors: {F_lfoot: 0.857213, F_rfoot: 0.857213, F_lhip: 1.086774, F_rhip: 1.086774}
  extend:
    value: 54.8
    unit: deg
    u: 54.8
    tick: 147
    time_s: 29.4
    sensors: {F_lfoot: 0.0, F_rfoot: 0.0, F_lhip: 1.098769, F_rhip: 1.098769}
  lean_fwd:
    value: 81.400088
    unit: N
    u: 6.0
    tick: 259
    time_s: 51.8
    sensors: {F_lfoot: 40.699687, F_rfoot: 40.7004, F_lhip: 0.829638, F_rhip: 0.829638}
  bend_knees:
    value: 90.2
    unit: deg
    u: 90.2
    tick: 330
    time_s: 66.0
    sensors: {F_lfoot: 36.746606, F_rfoot: 36.746609, F_lhip: 0.852704, F_rhip: 0.852704}
