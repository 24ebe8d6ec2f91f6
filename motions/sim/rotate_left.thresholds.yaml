motion: rotate_left
robot: musashi_olegs
source_sha256: 7f82365e0968a58b5ae9200f2388a65d8ec19b9b76dd6b374c1fa39b8945a796
taught: {by: script motions/teach/sim/rotate_left.yaml, backend: sim, at: '2026-12-22T12:54:24+00:00'}
thresholds:
  lift_left:
    value: 0.0
    unit: N
    u: -91.6
    tick: 14
    time_s: 2.8
    sensors: {F_lfoot: 0.0, F_rfoot: 41.19948, F_lhip: 0.707923, F_rhip: 0.512464}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 65
    time_s: 13.0
    sensors: {F_lfoot: 14.095713, F_rfoot: 18.883768, F_lhip: 0.649473, F_rhip: 0.536978}
  plant_left:
    value: 16.735465
    unit: N
    u: -91.6
    tick: 77
    time_s: 15.4
    sensors: {F_lfoot: 16.735465, F_rfoot: 20.538346, F_lhip: 0.63901, F_rhip: 0.53287}
  lift_right:
    value: 0.0
    unit: N
    u: -100.4
    tick: 103
    time_s: 20.6
    sensors: {F_lfoot: 24.974754, F_rfoot: 0.0, F_lhip: 0.332043, F_rhip: 0.912304}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 150
    time_s: 30.0
    sensors: {F_lfoot: 51.058506, F_rfoot: 0.0, F_lhip: 0.163762, F_rhip: 1.236792}
  plant_right:
    value: 8.338388
    unit: N
    u: -94.8
    tick: 170
    time_s: 34.0
    sensors: {F_lfoot: 38.796956, F_rfoot: 8.338388, F_lhip: 0.350786, F_rhip: 0.819237}
