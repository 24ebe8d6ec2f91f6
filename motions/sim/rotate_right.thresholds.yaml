motion: rotate_right
robot: musashi_olegs
source_sha256: ab432cfd09f0bae5e1e33b9139f2236a3daf856b38630e96e3686ff357fceb26
taught: {by: script motions/teach/sim/rotate_right.yaml, backend: sim, at: '2026-12-22T12:54:25+00:00'}
thresholds:
  lift_right:
    value: 0.0
    unit: N
    u: -91.6
    tick: 14
    time_s: 2.8
    sensors: {F_lfoot: 41.19948, F_rfoot: 0.0, F_lhip: 0.512464, F_rhip: 0.707923}
  open_legs:
    value: 30.4
    unit: deg
    u: 30.4
    tick: 65
    time_s: 13.0
    sensors: {F_lfoot: 18.883768, F_rfoot: 14.095713, F_lhip: 0.536978, F_rhip: 0.649473}
  plant_right:
    value: 16.735465
    unit: N
    u: -91.6
    tick: 77
    time_s: 15.4
    sensors: {F_lfoot: 20.538346, F_rfoot: 16.735465, F_lhip: 0.53287, F_rhip: 0.63901}
  lift_left:
    value: 0.0
    unit: N
    u: -100.4
    tick: 103
    time_s: 20.6
    sensors: {F_lfoot: 0.0, F_rfoot: 24.974754, F_lhip: 0.912304, F_rhip: 0.332043}
  close_legs:
    value: 3.2
    unit: deg
    u: 3.2
    tick: 150
    time_s: 30.0
    sensors: {F_lfoot: 0.0, F_rfoot: 51.062796, F_lhip: 1.236792, F_rhip: 0.163762}
  plant_left:
    value: 8.349802
    unit: N
    u: -94.8
    tick: 170
    time_s: 34.0
    sensors: {F_lfoot: 8.349802, F_rfoot: 38.79541, F_lhip: 0.819237, F_rhip: 0.350786}
